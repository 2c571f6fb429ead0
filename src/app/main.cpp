// lsc-pbrt: pbrt-v3's command line, rendering with light groups, and the
// Light Source Cleaner.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/command_line.h"
#include "app/lsc_command.h"
#include "app/mixer_command.h"
#include "app/outputs.h"
#include "app/toply.h"
#include "image/light_group_exr.h"
#include "lsc/lsc_settings.h"
#include "parser/parser.h"
#include "render/render.h"
#include "scene/light_groups.h"
#include "scene/scene_builder.h"
#include "util/input_files.h"
#include "util/repeat_limiter.h"

using namespace lsc;

namespace {

// The parser's diagnostics, each message at most RepeatLimiter::kShown
// times; returns the number of errors.
int PrintDiagnostics(const SceneDescription &scene, bool quiet) {
  RepeatLimiter repeats;
  int errors = 0;
  for (const Diagnostic &d : scene.diagnostics) {
    errors += d.severity == Diagnostic::Severity::Error;
    if (quiet && d.severity != Diagnostic::Severity::Error) continue;
    const char *what = d.severity == Diagnostic::Severity::Error   ? "error"
                       : d.severity == Diagnostic::Severity::Warning ? "warning"
                                                                     : "note";
    if (!repeats.Admit(std::string(what) + ": " + d.message)) continue;
    std::fprintf(stderr, "%s: %s: %s\n", scene.Location(d.span).c_str(), what, d.message.c_str());
  }
  for (const auto &[key, n] : repeats.TakeSuppressed())
    std::fprintf(stderr, "%s ... and %s more like it\n", key.c_str(), WithThousands(n).c_str());
  return errors;
}

std::string ErrorCount(int errors) { return std::to_string(errors) + (errors == 1 ? " error" : " errors"); }

// --list-lights: id, type, group, file:line, power estimate (the light's
// total emitted power Phi as pbrt-v3's Light::Power() defines it, summed
// over the triangles of an area light; luminance of the RGB power).
int ListLights(const SceneDescription &desc, const CommandLine &cl) {
  BuildOptions bo;
  bo.quiet = cl.quiet;
  std::unique_ptr<Scene> scene = BuildScene(desc, bo);
  int errors = 0;
  for (const Diagnostic &d : scene->ctx->diagnostics) errors += d.severity == Diagnostic::Severity::Error;
  std::vector<Spectrum> power(desc.lights.size());
  for (const auto &l : scene->lights)
    if (l->descIndex >= 0 && size_t(l->descIndex) < power.size()) power[size_t(l->descIndex)] += l->Power();
  std::vector<int> groupOf = LightGroupIndexOfLights(scene->lightGroups, desc.lights.size());
  std::printf("%-5s %-10s %-36s %-28s %12s\n", "id", "type", "group", "location", "power");
  for (size_t i = 0; i < desc.lights.size(); ++i) {
    const LightEntity &l = desc.lights[i];
    std::string type = l.isArea ? "area:" + l.type : l.type;
    std::string group = groupOf[i] >= 0 ? scene->lightGroups[size_t(groupOf[i])].name : "-";
    std::printf("%-5zu %-10s %-36s %-28s %12.5g\n", i, type.c_str(), group.c_str(),
                desc.Location(l.span).c_str(), double(power[i].Luminance()));
  }
  if (errors > 0 && !cl.permissive) {
    std::fprintf(stderr, "lsc-pbrt: error: the scene has %s (listed above)\n", ErrorCount(errors).c_str());
    return 1;
  }
  return 0;
}

// --merge OUT PART...: parts of one render into the file the whole render
// writes (light_group_exr.h, MergePartialExrs).
int Merge(const CommandLine &cl) {
  if (cl.files.empty()) {
    std::fprintf(stderr, "lsc-pbrt: error: --merge %s: no partial renders given\n", cl.mergeOut.c_str());
    return 1;
  }
  auto t0 = std::chrono::steady_clock::now();
  PartialMergeOptions mo;
  mo.allowIncomplete = cl.mergeIncomplete;
  PartialMergeReport report;
  std::string error;
  if (!MergePartialExrs(cl.files, cl.mergeOut, mo, &report, &error)) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
    return 1;
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!report.complete)
    std::fprintf(stderr, "lsc-pbrt: warning: %s: a partial merge: %s %s of 0:%lld are missing\n",
                 cl.mergeOut.c_str(), report.part.unit.c_str(), FormatRanges(report.missing).c_str(),
                 static_cast<long long>(report.part.total));
  if (!cl.quiet)
    std::fprintf(stderr, "lsc-pbrt merge: %zu parts, %s %s of 0:%lld -> %s in %.3f s\n", cl.files.size(),
                 report.part.unit.c_str(), FormatRanges(report.part.ranges).c_str(),
                 static_cast<long long>(report.part.total), cl.mergeOut.c_str(), s);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  auto wallStart = std::chrono::steady_clock::now();
  CommandLine cl;
  std::string error;
  if (!ParseCommandLine(argc, argv, &cl, &error)) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
    return 1;
  }
  if (cl.help) {
    std::fputs(UsageText().c_str(), stdout);
    return 0;
  }
  // No output of this run replaces a file it reads (util/input_files.h).
  SetProtectInputFiles(true);
  if (!cl.mergeOut.empty()) return Merge(cl);
  std::vector<std::string> files = cl.files;
  if (files.empty()) files.push_back("-");  // pbrt-v3 reads standard input

  std::unique_ptr<SceneDescription> scene;
  try {
    scene = ParseFiles(files);
  } catch (const ParseError &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
  const int parseErrors = PrintDiagnostics(*scene, cl.quiet);

  try {
    if (cl.cat) {
      // The scene is printed as it was read; the errors still say exit 1.
      std::fputs(FormatScene(*scene).c_str(), stdout);
      return parseErrors > 0 && !cl.permissive ? 1 : 0;
    }
    if (parseErrors > 0 && !cl.permissive) {
      std::fprintf(stderr, "lsc-pbrt: error: nothing rendered: the scene has %s (listed above; --permissive "
                           "renders anyway, as pbrt-v3 does)\n",
                   ErrorCount(parseErrors).c_str());
      return 1;
    }
    if (cl.toPly) return RunToPly(*scene, cl.quiet, cl.permissive);
    if (cl.listLights) return ListLights(*scene, cl);

    // The light mixer: the page (unless --lsc runs first), or a saved choice.
    if (!cl.lscApply.empty()) return RunApplyCommand(*scene, cl);
    if (cl.mixer && !cl.lscFlag && scene->integrator.type != "lsc") return RunMixerCommand(*scene, cl);
    // The scene may ask for the LSC itself: Integrator "lsc".
    // A part of a farm render of a scene that asks for the LSC renders the
    // LSC's buffers (its inner integrator); the LSC runs on the merged file.
    if (cl.sampleRange.active && scene->integrator.type == "lsc") {
      LscOptions ignored;
      ExtractLscIntegrator(scene.get(), &ignored);
    }
    if (cl.lsc || scene->integrator.type == "lsc") return RunLscCommand(*scene, cl);

    RenderOptions ro = MakeRenderOptions(cl);
    RenderStats stats;
    const std::string outPath = OutputFileName(*scene, cl);
    if (IsInputFile(outPath)) {  // before rendering; AtomicFile would refuse it after
      std::fprintf(stderr, "lsc-pbrt: error: the output %s is a file this scene reads; refusing to overwrite it\n",
                   outPath.c_str());
      return 1;
    }
    if (!RenderToOutput(*scene, outPath, cl, ro, &stats, &error)) {
      if (!error.empty()) std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
      return 1;
    }
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    if (!cl.quiet) PrintRenderStats(stats, wall);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
