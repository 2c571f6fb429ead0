#include "app/lsc_command.h"

#include <chrono>
#include <cstdio>

#include "app/mixer_command.h"
#include "app/outputs.h"
#include "image/light_group_exr.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/lsc_settings.h"
#include "render/render.h"

namespace lsc {
namespace {

void PrintMetrics(const char *label, const MetricValues &m) {
  std::printf("  %-22s mean dE %.3f  p99 dE %.3f  max dE %.2f  relL1 %.4f\n", label, m.meanDeltaE, m.p99DeltaE,
              m.maxDeltaE, m.relL1);
}

void PrintSummary(const LscResult &r) {
  std::printf("Light Source Cleaner (%s)\n", r.optimizer.c_str());
  std::printf("  lights: %d -> %d   (groups %d -> %d)\n", r.lightsBefore, r.lightsAfter, r.groupsBefore,
              r.groupsAfter);
  std::printf("  kept lights:\n");
  for (const LightReport &l : r.lights)
    if (l.kept)
      std::printf("    #%-4d %-9s %-34s scale %-8.4g share %5.1f%%  %s\n", l.light, l.type.c_str(),
                  l.location.c_str(), double(l.scale), 100 * l.contributionShare, l.groupName.c_str());
  std::printf("  bounds: %s\n", r.withinBounds ? "within" : "NOT within");
  PrintMetrics("fit (half A):", r.fitMetrics);
  PrintMetrics("check (noise-aware):", r.checkMetrics);
  PrintMetrics("full (merged halves):", r.fullMetrics);
  if (r.hasNoiseFloor) PrintMetrics("noise floor (A vs B):", r.noiseFloor);
  std::printf("  estimated saving of light-sampling work: %.0f%% (uniform selection), %.0f%% (power)\n",
              100 * r.estimatedSavingUniform, 100 * r.estimatedSavingPower);
  if (r.verified) {
    PrintMetrics("verify (reduced vs original):", r.verifyMetrics);
    PrintMetrics("verify noise floor:", r.verifyNoiseFloor);
    if (r.verifyNoiseAware) {
      PrintMetrics("verify (noise-aware):", r.verifyCheckMetrics);
      PrintMetrics("  its floor (orig/orig):", r.verifyCheckFloor);
    }
    std::printf("  render time: original %.2f s, reduced %.2f s (measured saving %.0f%%)\n",
                r.originalRenderSeconds, r.reducedRenderSeconds, 100 * r.measuredSaving);
    std::printf("  verification: %s%s%s\n", r.verifyPassed ? "passed" : "FAILED",
                r.verifyMessage.empty() ? "" : ": ", r.verifyMessage.c_str());
  }
  for (const std::string &w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  for (const std::string &f : r.writtenFiles) std::printf("  wrote %s\n", f.c_str());
  std::printf("  time: optimise %.2f s, rewrite %.2f s, verify %.2f s, total %.2f s\n", r.optimizeSeconds,
              r.rewriteSeconds, r.verifySeconds, r.totalSeconds);
}

}  // namespace

int RunLscCommand(SceneDescription &scene, const CommandLine &cl) {
  LscOptions options;
  try {
    ExtractLscIntegrator(&scene, &options);  // Integrator "lsc": lsc.* parameters first,
    for (const auto &[name, value] : cl.lscSettings)  // command-line flags override them
      ApplyLscSetting(&options, name, value);
    options.bounds.Validate();
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }

  RenderOptions base = MakeRenderOptions(cl);
  LightGroupImage buffers;
  std::string error;
  if (!cl.lscBuffers.empty()) {
    if (!ReadLightGroupExr(cl.lscBuffers, &buffers, &error)) {
      std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
      return 1;
    }
  } else {
    // Two independent half-sample estimates: fit on one, check on the other.
    RenderOptions ro = base;
    ro.halves = true;
    ro.wholeFilmReason = "the LSC fits light scales to all group buffers (both halves) at once";
    RenderStats stats;
    buffers = Render(scene, ro, &stats);
    if (buffers.NumPixels() == 0) return 1;
    if (!cl.quiet) std::fprintf(stderr, "lsc-pbrt %s\n", FilmMemoryReport(stats).c_str());
    if (!cl.outFile.empty()) {
      if (!WriteRenderOutput(cl.outFile, buffers, scene, cl, &error)) {
        std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
        return 1;
      }
    }
  }

  RenderCallback render = [&](const SceneDescription &s, const std::vector<float> &lightScale, uint64_t seed) {
    RenderOptions ro = base;
    ro.quiet = true;
    ro.seed = seed;
    ro.lightScale = lightScale;
    ro.halves = true;  // two half-sample sets: the noise-aware verdict
    auto t0 = std::chrono::steady_clock::now();
    VerifyRender v;
    v.image = Render(s, ro);
    v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return v;
  };
  try {
    LscResult result = LightSourceCleaner(options).Run(scene, buffers, render);
    if (!cl.quiet) PrintSummary(result);
    if (cl.mixer && !WriteMixerPageAfterLsc(scene, buffers, result, cl)) return 1;  // --lsc --mixer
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
