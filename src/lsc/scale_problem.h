// The problem every LSC optimizer solves, its answer, and the check of the
// bounds on the pixels.
//
// Given per-group images B_g (a LightGroupImage) find scales s_g >= 0, as
// many of them 0 as possible, such that the image sum_g s_g B_g stays within
// the Bounds of the target T = sum_g B_g (all scales 1).
//
// Noise: with two half-sample sets the optimizers FIT on half A (index 0)
// and CHECK the bounds by the noise-aware ChangeEstimator on both halves
// (change_estimate.h): a candidate passes when the upper bound
// estimate + searchZ x se of every metric is inside its bound. The LSC then
// confirms the answer on data the search has not seen (light_source_cleaner.h).
// With one half, fit and check use the same data (no confidence).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "lsc/change_estimate.h"
#include "lsc/group_basis.h"
#include "lsc/metrics.h"

namespace lsc {

struct ScaleProblem {
  const LightGroupImage *buffers = nullptr;
  // Per group: true = the scale is fixed at 1 (contains a light the rewriter
  // cannot edit, or contributions not caused by a light). Empty = none fixed.
  std::vector<bool> fixedGroups;
  Bounds bounds;
  float exposure = 1.f;
  std::vector<float> mask;  // empty or one weight per pixel (see Bounds::maxMaskDeltaE)
  // The optimizers' checks accept a candidate when estimate + searchZ x se is
  // within the bounds (0 = the point estimate). The final decision is taken
  // elsewhere, on fresh data, at a higher confidence.
  double searchZ = 0.5;
  ChangeEstimatorOptions estimator;

  bool IsFixed(int g) const { return !fixedGroups.empty() && fixedGroups[size_t(g)]; }
  int FitHalf() const { return buffers && buffers->NumHalves() >= 2 ? 0 : -1; }
  int NumGroups() const { return buffers ? buffers->NumGroups() : 0; }
};

// One line of an optimizer's trace (GA: one per generation; sparse: one per
// elimination step).
struct TraceEntry {
  int iteration = 0;
  double fitness = 0;     // GA fitness of the best individual; sparse: surrogate RMS error
  int lightsOn = 0;       // groups with a non-zero scale
  double difference = 0;  // GA: the thesis difference; sparse: same as fitness
};

// Called after each generation / step; returning false cancels the run.
using ProgressCallback = std::function<bool(int iteration, int total, double bestFitness, int lightsOn)>;

struct ScaleSolution {
  std::vector<float> scales;           // per group
  bool withinBounds = false;           // the checks' verdict on the search data
  MetricValues checkMetrics;           // the upper bounds the verdict is on (or the only image's metrics)
  MetricValues estimateMetrics;        // the point estimate of the true change
  MetricValues fullMetrics;            // plain comparison of the merged images (noise included)
  // Other answers the search accepted, each with fewer lights than the one
  // before (the original is not among them; `scales` is the last). The LSC
  // picks among them by its objective (render time or light count).
  std::vector<std::vector<float>> frontier;
  std::vector<TraceEntry> trace;
  std::vector<int> essentialGroups;    // never removable (skipped by the search)
  int trueEvaluations = 0;             // full-resolution metric evaluations
  double seconds = 0;
  std::string notes;                   // human-readable remarks (cancelled, fell back, ...)

  int GroupsOn() const {
    int n = 0;
    for (float s : scales) n += s != 0;
    return n;
  }
};

// The bounds checked on the pixels of one data set (the search buffers, or
// fresh data for the final decision). Holds the targets and the scratch
// images, so repeated checks allocate nothing.
//
// With two halves, D_h = sum_g (s_g - 1) B_g^h on each half and the
// ChangeEstimator's estimate and confidence bounds at z; the verdict is on
// the upper bounds ("check"). With one half, the plain comparison of the
// only image decides (no confidence). "full" is the plain comparison of the
// merged images (noise included), for reports.
class BoundsChecker {
 public:
  // data: the images to check on (default: problem.buffers); z: default
  // problem.searchZ.
  explicit BoundsChecker(const ScaleProblem &problem, const LightGroupImage *data = nullptr, double z = -1);
  struct Result {
    bool within = false;
    MetricValues check;       // what the verdict is on (upper bounds, or the plain metrics with one half)
    ChangeEstimate change;    // estimate / upper / lower (two halves)
    MetricValues full;
    bool fullEvaluated = false;
  };
  // Decides on "check"; "full" is evaluated when checkFull and (the check
  // passed or stopEarly is false).
  Result Check(const std::vector<float> &scales, bool stopEarly = true, bool checkFull = true);
  bool TwoHalves() const { return twoHalves_; }
  double Z() const { return z_; }
  int Evaluations() const { return evaluations_; }
  const GroupImageView &FullView() const { return fullView_; }
  const std::vector<float> &FullTarget() const { return fullTarget_; }

 private:
  const ScaleProblem *problem_;
  const LightGroupImage *data_;
  double z_;
  GroupImageView fullView_, viewA_, viewB_;
  // The last candidate's change on one view, kept so that the next one is
  // built from it when it differs in few groups (the optimizers' greedy
  // steps change one or two scales at a time).
  struct Combination {
    std::vector<float> scales, change, spare;
  };
  // sum_g (s_g - 1) group_g on `view`; valid until the next call with the
  // same Combination.
  const float *ChangeOn(const GroupImageView &view, const std::vector<float> &scales, Combination *last);
  Combination lastA_, lastB_, lastFull_;
  std::vector<float> fullTarget_, scratch_, delta_, zeros_;
  ChangeEstimator estimator_;
  ChangeEstimator::Scratch estimatorScratch_;
  PerceptualMetrics fullMetrics_;
  bool twoHalves_ = false;
  int evaluations_ = 0;
};

// Rounds scales for the rewritten scene: within 1e-3 of 1 -> exactly 1 (the
// light's statement stays untouched); otherwise 3 significant digits (a
// relative change <= 0.5 %; the optimizers check the bounds on the rounded
// scales, so rounding can never break them). A fit on noisy buffers gives
// 1.9996 for a light that replaces its coincident twin: it is written as 2.
float RoundScale(float s);

}  // namespace lsc
