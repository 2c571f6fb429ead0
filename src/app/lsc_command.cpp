#include "app/lsc_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/mixer_command.h"
#include "app/outputs.h"
#include "image/light_group_exr.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/lsc_settings.h"
#include "render/render.h"

namespace lsc {
namespace {

// The samples per pixel a plain render of the scene takes (what the user
// renders with): --spp, --quick, or the Sampler's own (pbrt-v3's defaults).
int OwnSamplesPerPixel(const SceneDescription &scene, const CommandLine &cl) {
  if (cl.spp > 0) return cl.spp;
  if (cl.quick) return 1;
  const ParamSet &p = scene.sampler.params;
  if (scene.sampler.type == "stratified") return std::max(1, p.GetInt("xsamples", 4) * p.GetInt("ysamples", 4));
  return std::max(1, p.GetInt("pixelsamples", 16));
}

void PrintMetrics(const char *label, const MetricValues &m, const Bounds &b) {
  std::printf("  %-34s %s\n", label, FormatMetrics(m, b).c_str());
}

void PrintSummary(const LscResult &r) {
  const Bounds &b = r.bounds;
  const LscCandidate &c = r.Chosen();
  std::printf("Light Source Cleaner (%s, objective %s)\n", r.optimizer.c_str(),
              r.objective == LscObjective::Time ? "time" : "lights");
  if (r.verified) {
    std::printf("  measured equal-quality speed-up: %.2fx [%.2f, %.2f] (%d seeds)", r.measuredSpeedup,
                r.measuredSpeedupLow, r.measuredSpeedupHigh, r.verifySeeds);
    if (c.piloted) std::printf("   (predicted %.2fx [%.2f, %.2f])", c.predictedSpeedup, c.predictedSpeedupLow,
                               c.predictedSpeedupHigh);
    std::printf("\n");
  } else if (c.piloted && r.reduced) {
    std::printf("  predicted equal-quality speed-up: %.2fx [%.2f, %.2f] (not verified)\n", c.predictedSpeedup,
                c.predictedSpeedupLow, c.predictedSpeedupHigh);
  }
  std::printf("  lights: %d -> %d   (groups %d -> %d)%s\n", r.lightsBefore, r.lightsAfter, r.groupsBefore,
              r.groupsAfter, r.reduced ? "" : "   no reduction: the original scene is the answer");
  std::printf("  decision: %s\n", r.choiceReason.c_str());
  std::printf("  samples: %d spp in %zu passes (%s)\n", r.totalSpp, r.passes.size(), r.stopReason.c_str());
  if (r.reduced) {
    std::printf("  kept lights:\n");
    for (const LightReport &l : r.lights)
      if (l.kept)
        std::printf("    #%-4d %-9s %-34s scale %-8.4g share %5.1f%%  %s\n", l.light, l.type.c_str(),
                    l.location.c_str(), double(l.scale), 100 * l.contributionShare, l.groupName.c_str());
    std::printf("  bounds: %s at %.0f%% confidence%s\n", r.withinBounds ? "within" : "NOT confirmed",
                100 * r.confidence, r.confirmedOnFreshData ? " (confirmed on fresh samples)" : "");
    PrintMetrics("estimated true change:", c.change.estimate, b);
    PrintMetrics("upper confidence bounds:", c.change.upper, b);
  }
  for (size_t i = 1; i < r.candidates.size(); ++i) {
    const LscCandidate &k = r.candidates[i];
    if (!k.piloted) continue;
    std::printf("  candidate %d lights: predicted %.2fx [%.2f, %.2f]%s\n", k.lights, k.predictedSpeedup,
                k.predictedSpeedupLow, k.predictedSpeedupHigh, int(i) == r.chosen ? "  <- chosen" : "");
  }
  if (r.hasNoiseFloor) PrintMetrics("noise floor (half A vs B):", r.noiseFloor, b);
  if (r.verified) {
    PrintMetrics("verify: estimated change:", r.verifyChange.estimate, b);
    PrintMetrics("verify: lower bounds:", r.verifyChange.lower, b);
    std::printf("  verify renders: original %.2f CPU s, reduced %.2f CPU s at the scene's settings\n",
                r.originalRenderSeconds, r.reducedRenderSeconds);
    std::printf("  verification: %s\n", r.verifyPassed ? "passed" : "FAILED");
  } else if (!r.verifyMessage.empty()) {
    std::printf("  %s\n", r.verifyMessage.c_str());
  }
  for (const std::string &w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  for (const std::string &f : r.writtenFiles) std::printf("  wrote %s\n", f.c_str());
  const double frame = r.originalRenderSeconds;
  std::printf("  cost: %.1f CPU s of renders (buffers, pilots, verification); time %.2f s (decide %.2f, optimise "
              "%.2f, verify %.2f)",
              r.renderCpuSeconds, r.totalSeconds, r.decideSeconds, r.optimizeSeconds, r.verifySeconds);
  if (r.verified && r.measuredSpeedup > 1 && frame > 0)
    std::printf("; pays for itself after %.0f frames", std::ceil(r.renderCpuSeconds / (frame * (1 - 1 / r.measuredSpeedup))));
  std::printf("\n");
}

}  // namespace

int RunLscCommand(SceneDescription &scene, const CommandLine &cl) {
  LscOptions options;
  std::string error;
  // A scene may name only new files for the LSC to write (app/outputs.h).
  const Entity lscIntegrator = scene.integrator;  // before ExtractLscIntegrator
  if (!CheckSceneNamedLscOutputs(scene.integrator, scene, cl, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  try {
    ExtractLscIntegrator(&scene, &options);  // Integrator "lsc": lsc.* parameters first,
    for (const auto &[name, value] : cl.lscSettings)  // command-line flags override them
      ApplyLscSetting(&options, name, value);
    options.bounds.Validate();
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
  // Output names from the scene: every file the LSC writes must be new.
  options.replaceExisting = !LscOutputsMustBeNew(lscIntegrator, cl);
  options.sceneSpp = OwnSamplesPerPixel(scene, cl);
  options.seed = cl.seed;
  if (!cl.quiet) options.log = [](const std::string &line) { std::fprintf(stderr, "%s\n", line.c_str()); };

  const RenderOptions base = MakeRenderOptions(cl);
  // The LSC's renders: two half-sample sets each, the scene's own settings
  // unless a sample count is asked for.
  LscRenderer render = [&](const LscRenderRequest &req) {
    RenderOptions ro = base;
    ro.quiet = cl.quiet;
    ro.progressTitle = req.title;
    ro.seed = req.seed;
    if (req.spp > 0) ro.sppOverride = req.spp;
    ro.lightScale = req.lightScales;
    ro.halves = true;
    ro.wholeFilmReason = "the LSC fits light scales to all group buffers (both halves) at once";
    RenderStats stats;
    LscRender out;
    out.image = Render(*req.scene, ro, &stats);
    // Errors (without --permissive) or a film that cannot fit: no pixels,
    // nothing to conclude from.
    if (!stats.rendered) throw LscError(NotRenderedMessage(stats));
    out.cpuSeconds = stats.renderCpuSeconds;
    out.rays = stats.rays;
    out.wallSeconds = stats.seconds - stats.buildSeconds;
    return out;
  };

  std::error_code ec;
  if (!cl.outFile.empty() && !cl.lscBuffers.empty() && std::filesystem::exists(cl.outFile) &&
      std::filesystem::equivalent(cl.outFile, cl.lscBuffers, ec)) {
    std::fprintf(stderr, "lsc-pbrt: error: --outfile %s is the --lsc-buffers input; name another file\n",
                 cl.outFile.c_str());
    return 1;
  }
  try {
    LscResult result;
    if (!cl.lscBuffers.empty()) {
      LightGroupImage buffers;
      if (!ReadLightGroupExr(cl.lscBuffers, &buffers, &error) || !CheckBuffersForScene(buffers, scene, cl, &error)) {
        std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
        return 1;
      }
      result = LightSourceCleaner(options).Run(scene, buffers, render);
    } else {
      result = LightSourceCleaner(options).Run(scene, render);
    }
    if (!cl.outFile.empty()) {
      // --outfile with --lsc: the buffers the LSC searched on (every pass,
      // after the given --lsc-buffers when there are any), which are also
      // what a --mixer page holds. Never over the input buffers.
      if (!WriteRenderOutput(cl.outFile, result.searchBuffers, scene, cl, &error)) {
        std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
        return 1;
      }
    }
    if (!cl.quiet) PrintSummary(result);
    if (cl.mixer) {  // --lsc --mixer: the page holds what --outfile wrote, when it wrote it
      LightGroupImage written;
      const bool fromFile = !cl.outFile.empty() && ReadLightGroupExr(cl.outFile, &written, &error);
      if (!WriteMixerPageAfterLsc(scene, fromFile ? written : result.searchBuffers, result, cl)) return 1;
    }
    if (result.verified && !result.verifyPassed) {
      std::fprintf(stderr, "lsc-pbrt: error: verification failed: %s\n", result.verifyMessage.c_str());
      return 1;
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace lsc
