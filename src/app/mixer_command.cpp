#include "app/mixer_command.h"

#include "lsc/change_estimate.h"

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <filesystem>

#include "app/outputs.h"
#include "image/light_group_exr.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/lsc_settings.h"
#include "lsc/mixer_choice.h"
#include "lsc/mixer_page.h"
#include "lsc/report.h"
#include "lsc/scale_problem.h"
#include "lsc/scene_rewriter.h"
#include "parser/parser.h"
#include "render/render.h"
#include "scene/light_groups.h"

namespace lsc {

namespace fs = std::filesystem;

namespace {

// The LSC settings that make sense here (output, verification, exposure,
// bounds), parsed by the LSC's own table.
LscOptions SettingsFrom(const CommandLine &cl) {
  LscOptions o;
  for (const auto &[name, value] : cl.lscSettings) ApplyLscSetting(&o, name, value);
  o.bounds.Validate();
  if (!(o.exposure > 0)) throw LscError("lsc setting 'exposure' must be > 0");
  return o;
}

// The buffers: read (--lsc-buffers) or rendered with two half-sample sets
// (and written to --outfile when given).
bool GetBuffers(const SceneDescription &scene, const CommandLine &cl, LightGroupImage *buffers) {
  std::string error;
  if (!cl.lscBuffers.empty()) {
    if (!ReadLightGroupExr(cl.lscBuffers, buffers, &error) || !CheckBuffersForScene(*buffers, scene, cl, &error)) {
      std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
      return false;
    }
    return true;
  }
  RenderOptions ro = MakeRenderOptions(cl);
  ro.halves = true;
  ro.wholeFilmReason = "the light mixer needs every group buffer (both halves) at once";
  RenderStats stats;
  *buffers = Render(scene, ro, &stats);
  if (!stats.rendered) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", NotRenderedMessage(stats).c_str());
    return false;
  }
  if (!cl.quiet) std::fprintf(stderr, "lsc-pbrt %s\n", FilmMemoryReport(stats).c_str());
  if (!cl.outFile.empty()) {
    if (!WriteRenderOutput(cl.outFile, *buffers, scene, cl, &error)) {
      std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
      return false;
    }
    if (!cl.quiet) std::printf("wrote %s\n", cl.outFile.c_str());
  }
  return true;
}

std::string ScenePath(const SceneDescription &scene) {
  return scene.files.Count() ? scene.files.Get(0).path : std::string("-");
}

bool WritePage(const SceneDescription &scene, const LightGroupImage &buffers, const CommandLine &cl,
               const LscOptions &o, std::vector<MixerPreset> presets) {
  MixerPageInput in;
  in.scenePath = ScenePath(scene);
  in.title = fs::path(in.scenePath).filename().string();
  in.width = buffers.Width();
  in.height = buffers.Height();
  in.groups = MixerGroupsFor(scene, buffers);
  in.buffers = &buffers;
  in.presets = std::move(presets);
  in.exposure = o.exposure;
  in.bounds = o.bounds;
  MixerPageStats st;
  std::string html = MixerPageHtml(in, {}, &st);
  std::string path = cl.mixerOut.empty() ? DefaultMixerPagePath(scene) : cl.mixerOut;
  std::string error;
  if (!WriteMixerPage(path, html, &error)) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
    return false;
  }
  if (!cl.quiet)
    std::fprintf(stderr,
                 "lsc-pbrt mixer: %d groups, %dx%d: page %.1f MiB (pixel data %.1f MiB deflated from %.1f MiB of "
                 "half floats, %.0f%% of the group pixels lit), %.2f s\n",
                 buffers.NumGroups(), in.width, in.height, st.htmlBytes / 1048576.0, st.dataBytes / 1048576.0,
                 st.halfBytes / 1048576.0, 100.0 * double(st.runPixels) / std::max(1.0, double(st.halfBytes / 6)),
                 st.encodeSeconds);
  std::printf("%s\n", path.c_str());
  return true;
}

// A render with two half-sample sets for verification.
LightGroupImage RenderHalves(const SceneDescription &s, const CommandLine &cl, uint64_t seed, double *seconds) {
  RenderOptions ro = MakeRenderOptions(cl);
  ro.quiet = true;
  ro.seed = seed;
  ro.halves = true;
  ro.wholeFilmReason = "verification compares both half-sample sets";
  auto t0 = std::chrono::steady_clock::now();
  LightGroupImage img = Render(s, ro);
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

void PrintMetrics(const char *label, const MetricValues &m) {
  std::printf("  %-34s mean dE %.3f  p99 dE %.3f  max dE %.2f  relL1 %.4f\n", label, m.meanDeltaE, m.p99DeltaE,
              m.maxDeltaE, m.relL1);
}

}  // namespace

int RunMixerCommand(const SceneDescription &scene, const CommandLine &cl) {
  try {
    LscOptions o = SettingsFrom(cl);
    LightGroupImage buffers;
    if (!GetBuffers(scene, cl, &buffers)) return 1;
    CheckBuffersFinite(buffers);
    return WritePage(scene, buffers, cl, o, {}) ? 0 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
}

bool WriteMixerPageAfterLsc(const SceneDescription &scene, const LightGroupImage &buffers, const LscResult &result,
                            const CommandLine &cl) {
  try {
    LscOptions o;
    o.exposure = result.exposure;
    o.bounds = result.bounds;
    MixerPreset p{LscAnswerPresetName(result), result.groupScales};
    return WritePage(scene, buffers, cl, o, {p});
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: mixer page: %s\n", e.what());
    return false;
  }
}

int RunApplyCommand(SceneDescription &scene, const CommandLine &cl) {
  try {
    LscOptions o;
    std::string sceneOutputs;
    if (!CheckSceneNamedLscOutputs(scene.integrator, scene, cl, &sceneOutputs)) {
      std::fprintf(stderr, "%s\n", sceneOutputs.c_str());
      return 1;
    }
    const bool newFilesOnly = LscOutputsMustBeNew(scene.integrator, cl);  // before ExtractLscIntegrator
    ExtractLscIntegrator(&scene, &o);  // its lsc.* settings, then the command line's
    for (const auto &[name, value] : cl.lscSettings) ApplyLscSetting(&o, name, value);
    o.bounds.Validate();
    MixerChoice choice = ReadMixerChoice(cl.lscApply);
    const std::vector<LightGroup> groups = BuildLightGroups(scene);
    std::vector<std::vector<int>> groupLights(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) groupLights[g] = groups[g].lights;
    std::vector<LightChange> changes = ChoiceLightChanges(choice, groups, groupLights, scene.lights.size());
    if (scene.files.Count() == 0) throw LscError("--lsc-apply needs a scene file (not standard input)");

    // ---- rewrite ----
    SceneRewriter rewriter(scene);
    RewriteOptions ro;
    ro.inPlace = o.inPlace;
    if (!o.inPlace) {
      fs::path p(ScenePath(scene));
      ro.outputPath = !o.outputPath.empty() ? o.outputPath : (p.parent_path() / (p.stem().string() + ".mixer.pbrt")).string();
    }
    RewriteResult rr;
    try {
      rr = rewriter.Rewrite(changes, ro);
      SceneRewriter::Write(rr, newFilesOnly);
    } catch (const RewriteError &e) {
      throw LscError(e.what());
    }
    if (!cl.quiet) {
      std::printf("Light mixer choice %s: %d lights removed, %d scaled or tinted\n", cl.lscApply.c_str(),
                  rr.removedLights, rr.scaledLights);
      for (const std::string &n : rr.notes) std::printf("  note: %s\n", n.c_str());
      for (const RewrittenFile &f : rr.files) std::printf("  wrote %s\n", f.path.c_str());
    }
    if (!o.verify) return 0;

    // ---- verify: the rewritten scene's render against the recomposite ----
    LightGroupImage buffers;
    if (!GetBuffers(scene, cl, &buffers)) return 1;
    CheckBuffersMatchScene(scene, buffers);
    const std::vector<Spectrum> s = ChoiceGroupScales(choice, buffers.Groups());
    std::unique_ptr<SceneDescription> rewritten =
        ParseFiles(rr.topLevelFiles.empty() ? std::vector<std::string>{ro.outputPath} : rr.topLevelFiles);
    double tNew = 0, tOld = 0;
    LightGroupImage rv = RenderHalves(*rewritten, cl, o.verifySeed, &tNew);
    LightGroupImage ov = RenderHalves(scene, cl, o.verifySeed + 1, &tOld);
    if (rv.NumPixels() != buffers.NumPixels() || ov.NumPixels() != buffers.NumPixels())
      throw LscError("verification renders have another resolution than the buffers");
    CheckBuffersMatchScene(scene, ov);
    const int W = buffers.Width(), H = buffers.Height();
    // Target: the original's independent render recomposited with the
    // choice (what the page showed, from other samples).
    const std::vector<float> target = RecompositeRgb(ov, s, -1);
    const std::vector<float> got = RecompositeRgb(rv, std::vector<Spectrum>(size_t(rv.NumGroups()), Spectrum(1.f)), -1);
    const std::vector<float> page = RecompositeRgb(buffers, s, -1);
    PerceptualMetrics pm(W, H, target.data(), o.exposure, {}, o.bounds.tileSize);
    MetricValues plain = pm.Evaluate(got.data()), plainFloor = pm.Evaluate(page.data());
    bool passed = true;
    ChangeEstimate change;
    const bool noiseAware = rv.NumHalves() >= 2 && ov.NumHalves() >= 2;
    if (noiseAware) {
      // D_h = rewritten_h - recomposite(original_h): two independent
      // estimates of the true change. As the LSC's verification: it fails
      // when the change is confidently outside a bound (a lower confidence
      // bound above it), at 95 % for the bounds together.
      const std::vector<Spectrum> ones(size_t(rv.NumGroups()), Spectrum(1.f));
      int bounds = 0;
      for (const MetricSpec &m : MetricTable()) bounds += m.Active(o.bounds, nullptr);
      const double z = NormalQuantile(1 - 0.05 / std::max(1, bounds));
      change = EstimateChange(W, H, target, RecompositeRgb(rv, ones, 0), RecompositeRgb(rv, ones, 1),
                              RecompositeRgb(ov, s, 0), RecompositeRgb(ov, s, 1), z, o.exposure, {}, o.bounds.tileSize);
      passed = change.lower.Within(o.bounds);
    } else {
      // One sample set: the plain difference, with the buffers' own
      // difference from the independent render as slack.
      for (const MetricSpec &m : MetricTable())
        if (m.Active(o.bounds, &plain) && plain.*m.value > double(o.bounds.*m.bound) + plainFloor.*m.value) passed = false;
    }
    if (!cl.quiet) {
      std::printf("Verification (the rewritten scene rendered vs the original's groups recomposited):\n");
      PrintMetrics("plain (independent renders):", plain);
      PrintMetrics("plain noise floor (buffers):", plainFloor);
      if (noiseAware) {
        PrintMetrics("noise-aware estimate of the change:", change.estimate);
        PrintMetrics("  its lower confidence bounds:", change.lower);
      }
      std::printf("  render time: rewritten %.2f s, original %.2f s\n", tNew, tOld);
      std::printf("  verification: %s\n", passed ? "passed" : "FAILED");
    }
    if (!passed) {
      std::fprintf(stderr, "lsc-pbrt: error: verification failed: the rewritten scene differs from the mix beyond "
                           "the noise: %s\n",
                   (noiseAware ? change.lower : plain).Violations(o.bounds).c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace lsc
