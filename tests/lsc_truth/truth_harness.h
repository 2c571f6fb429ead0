// The LSC tested against the truth (issue 11, item 5): per-light converged
// ground truth, the true metrics of an answer, the exact optimum of a scene,
// and the LSC run as a user runs it (the lsc-pbrt command line).
//
// Ground truth. One high-spp render of the scene with lsc-pbrt itself keeps
// one buffer per light group (here every light is its own group), so it gives
// every light's converged image GT_l at once. It is rendered with two
// half-sample sets and cached in the build tree under a key of the scene's
// bytes and the render settings.
//
// True metrics of an answer (per-group scales s): the candidate C = sum s_l GT_l
// against the target T = sum GT_l, through the LSC's own metrics
// (lsc/metrics.h, EvaluateImages: mean and p99 deltaE76 after exposure-1 sRGB
// tone mapping, HDR relL1). The ground truth's own noise in that change is
// estimated from its halves: the change's noise-free value is
// D = sum (s_l - 1) GT_l, the full render's error in it has the distribution of
// (D_A - D_B) / 2 (two independent halves of equal spp: (D_A + D_B)/2 - D and
// (D_A - D_B)/2 have the same mean 0 and variance), so the metrics of
// T + (D_A - D_B)/2 against T are the metric value of the ground truth's noise
// for this answer ("gt noise"), printed beside every true metric.
//
// Exact optimum: the fewest lights that some non-negative scales keep within
// every bound on the ground truth. Subsets are enumerated exhaustively by
// increasing size (exact); per subset the scales are found by a local search:
// non-negative least squares on two surrogates (the Lab-lightness-weighted
// squared error of lsc/gram.h, and the relative squared error), then a
// coordinate search on the true metrics' largest bound ratio when the better
// start is within `searchRatio` of the bounds. A subset whose scales the search
// does not find is counted as infeasible, so the optimum is exact up to the
// local search for the scales (an upper bound on the true fewest count, and
// the true value whenever the search is right about the subsets one smaller).
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lsc/metrics.h"

namespace lsc::truth {

namespace fs = std::filesystem;

// The bounds an answer must hold (the LSC's defaults).
struct TruthBounds {
  double maxMeanDeltaE = 1.0, maxP99DeltaE = 2.3, maxRelL1 = 0.02;
  float exposure = 1.f;
  // Largest value / bound over the three metrics (<= 1: within every bound).
  double Ratio(const MetricValues &m) const;
  bool Within(const MetricValues &m) const { return Ratio(m) <= 1.0; }
  // m breaks some bound, and each bound it breaks by less than noise's value
  // of that metric (the mean and relL1 of the ground truth are biased upwards
  // by its noise, by at most the noise's own value: a verdict "holds" is
  // reliable, a verdict "breaks" within the noise is not).
  bool BrokenOnlyWithinNoise(const MetricValues &m, const MetricValues &noise) const;
};

// ---------------------------------------------------------------- ground truth

struct GroundTruthOptions {
  // perGroup: one render per light group with only that group's lights on,
  // every render with the same seed (common random numbers: the same camera
  // paths and light samples, so the differences between similar lights, e.g.
  // twins, converge far faster than the lights themselves; and no light-
  // selection noise). false: one render with every light (one buffer per group).
  bool perGroup = true;
  int spp = 4096;             // per render
  // The ground truth's sampler ("" = the scene's own). The expectation does
  // not depend on the sampler, the convergence does: "sobol" converges much
  // faster than "random" on these small smooth scenes.
  std::string sampler = "sobol";
  uint64_t seed = 7;
  int threads = 0;        // 0 = all cores
  fs::path cacheDir;      // <cacheDir>/<stem>-<key>.exr
  bool quiet = true;
};

struct GroundTruth {
  fs::path scene;
  std::string key;        // hex hash of the scene's bytes and the render settings
  fs::path exrPath;
  bool fromCache = false;
  double renderSeconds = 0;  // wall time of the render (0 when read from the cache)
  double renderCpuSeconds = 0;  // its CPU time (user + system, all threads)
  int spp = 0;
  int width = 0, height = 0, numLights = 0;
  std::vector<int> lightGroup;                   // light id -> group
  std::vector<std::vector<int>> groupLights;     // group -> light ids
  std::vector<std::string> groupNames;
  // Normalised linear RGB (width*height*3) per group: both halves merged, half A, half B.
  std::vector<std::vector<float>> group, groupA, groupB;
  std::vector<float> target;                     // sum of the merged groups: the original image
  int NumGroups() const { return int(group.size()); }
  int NumPixels() const { return width * height; }
};

// Reads the cached ground truth of `scene` or renders (and caches) it.
// Throws std::runtime_error on parse or render errors.
GroundTruth LoadOrRenderGroundTruth(const fs::path &scene, const GroundTruthOptions &options);

// ---------------------------------------------------------------- true metrics

struct TrueEvaluation {
  MetricValues truth;  // C(s) vs T on the merged ground truth
  MetricValues noise;  // T + (D_A - D_B)/2 vs T: the ground truth's own noise in this change
};
TrueEvaluation EvaluateAnswer(const GroundTruth &gt, const std::vector<double> &groupScales, float exposure);
// The ground truth's noise in its own image: T + (T_A - T_B)/2 vs T (every
// light changed by its full value: an upper end for any answer's noise).
MetricValues GroundTruthImageNoise(const GroundTruth &gt, float exposure);

// ---------------------------------------------------------------- exact optimum

struct OptimumOptions {
  double searchRatio = 2.5;   // coordinate search when the NNLS start's ratio is at most this
  int maxSearchEvals = 400;   // metric evaluations per coordinate search
};

struct Optimum {
  int fewest = -1;                     // groups kept (-1: not even all of them, impossible)
  std::vector<double> scales;          // per group, of one optimal subset
  MetricValues metrics;                // its true metrics
  int feasibleAtFewest = 0;            // subsets of that size found feasible
  int64_t subsets = 0, searched = 0;   // subsets evaluated, coordinate searches run
  // The best the search found one light fewer: its largest bound ratio (> 1)
  // and scales (how far the next smaller answer is from the bounds).
  double nearestBelowRatio = 0;
  std::vector<double> nearestBelowScales;
  double seconds = 0;
};
Optimum FindOptimum(const GroundTruth &gt, const TruthBounds &bounds, const OptimumOptions &options = {});

// ---------------------------------------------------------------- the LSC, as a user runs it

struct LscRunOptions {
  fs::path exe;               // lsc-pbrt
  std::string flags;          // extra command-line flags (the run configuration)
  fs::path workDir;           // the run writes <workDir>/out.pbrt, out.json, log.txt
  int threads = 0;            // > 0: --nthreads (a user passes none)
};

struct LscRun {
  uint64_t seed = 0;
  int exitCode = -1;
  // What the user ends up with:
  //   answer      exit 0, reduced scene written: the answer's scales
  //   original    exit 0, no reduced scene (the LSC found nothing worth it): all scales 1
  //   rejected    exit 1 after a failed verification: the user keeps the original
  //   error       anything else (crash, error message): counts as not holding
  enum class Kind { Answer, Original, Rejected, Error } kind = Kind::Error;
  std::string message;                 // error text, or notes (e.g. rejected answer left under the output name)
  std::vector<double> groupScales;     // what the user renders (all 1 for original / rejected)
  int keptLights = 0;                  // lights with scale > 0 in that
  TrueEvaluation eval;                 // its true metrics
  bool holds = false;                  // eval.truth within every bound (error: false)
  // Not holding, but only by less than the ground truth's noise: every broken
  // bound is within eval.noise of the value (the verdict may be the noise's).
  bool uncertain = false;
  // The LSC's own estimate of its answer's change, if its report has one
  // (lsc-report-1: metrics.check; lsc-report-2: the chosen candidate's
  // change.estimate and its upper confidence bound change.upper).
  bool haveEstimate = false, haveUpper = false;
  MetricValues estimate, upper;
  int totalSpp = -1;                   // report-2: decision.totalSpp (the samples it rendered per pixel)
  double measuredSpeedup = NAN;        // report-2: speedup.measured (verification), NaN if none
  // A rejected run's answer, judged too (was the rejection right?).
  bool haveRejectedAnswer = false;
  int rejectedKept = 0;
  TrueEvaluation rejectedEval;
  bool rejectedWouldHold = false;
  bool leftUnderOutputName = false;    // a rejected answer still written as out.pbrt
  double seconds = 0;                  // wall time of the run
};

LscRun RunLsc(const fs::path &scene, uint64_t seed, const LscRunOptions &options, const GroundTruth &gt,
              const TruthBounds &bounds);

const char *KindName(LscRun::Kind k);

// A 64-bit FNV-1a hash of bytes, as 16 hex digits (cache keys).
std::string HashHex(const std::string &bytes);
std::string ReadFile(const fs::path &p);

}  // namespace lsc::truth
