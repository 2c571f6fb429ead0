// The problem every LSC optimizer solves, its answer, and the exact check of
// the bounds on the pixels.
//
// Given per-group images B_g (a LightGroupImage) find scales s_g >= 0, as
// many of them 0 as possible, such that the image sum_g s_g B_g stays within
// the Bounds of the target T = sum_g B_g (all scales 1).
//
// Noise: with two half-sample sets the optimizers FIT on half A (index 0)
// and CHECK the bounds on half B (index 1) and on the merged image, so that
// a solution that only fits half A's noise is rejected. With one half, fit
// and check use the same data.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "film/light_group_image.h"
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
  // With two halves: judge the estimated TRUE change instead of the noisy
  // one (see BoundsChecker). Off: check on half B and the merged image.
  bool noiseAware = true;

  bool IsFixed(int g) const { return !fixedGroups.empty() && fixedGroups[size_t(g)]; }
  int FitHalf() const { return buffers && buffers->NumHalves() >= 2 ? 0 : -1; }
  int CheckHalf() const { return buffers && buffers->NumHalves() >= 2 ? 1 : -1; }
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
  bool withinBounds = false;           // true bounds on the check data
  MetricValues checkMetrics;           // check half (or the only image)
  MetricValues fullMetrics;            // merged halves (== check with one half)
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

// Full-resolution check of the true bounds. Holds the check targets and the
// scratch images, so repeated checks allocate nothing.
//
// Noise-aware mode (two halves, ScaleProblem::noiseAware): the change a
// candidate makes, D = C - T, is computed on both independent halves, D_A and
// D_B. Noise is independent between halves while the real change is not, so
// the product of the two halves' differences (in Lab, and per channel) is an
// unbiased estimate of the TRUE squared change, where |D_A|^2 would add the
// noise to it. The bounds are judged on these products averaged over a
// (2 kNoiseWindowRadius + 1)^2 window (PerceptualMetrics::EvaluateCross),
// around the merged target ("check"). That keeps a change that is consistent
// over the window in full however far below the per-pixel noise it is (a
// moved light's smooth footprint), and gives about zero for pure noise (the
// noise difference between a light and the coincident twin that replaces it
// at scale 2, which a plain comparison on half B counts as a change). The
// plain merged comparison T_full vs C_full is reported as "full".
// Without noise-aware mode: "check" = half B (or the only image), "full" =
// the merged image.
class BoundsChecker {
 public:
  // Window of the noise-aware estimate: (2 r + 1)^2 pixels.
  static constexpr int kNoiseWindowRadius = 3;
  explicit BoundsChecker(const ScaleProblem &problem);
  struct Result {
    bool within = false;
    MetricValues check, full;
    bool fullEvaluated = false;
  };
  // Decides on "check"; "full" is evaluated when checkFull and (the check
  // passed or stopEarly is false). In plain two-half mode "full" must pass too.
  Result Check(const std::vector<float> &scales, bool stopEarly = true, bool checkFull = true);
  bool NoiseAware() const { return noiseAware_; }
  int Evaluations() const { return evaluations_; }
  const GroupImageView &CheckView() const { return checkView_; }
  const GroupImageView &FullView() const { return fullView_; }
  const std::vector<float> &CheckTarget() const { return checkTarget_; }
  const std::vector<float> &FullTarget() const { return fullTarget_; }

 private:
  const ScaleProblem *problem_;
  GroupImageView checkView_, fullView_;
  // The last candidate combined on one view, kept so that the next one is
  // built from it when it differs in fewer groups than from the target (the
  // optimizers' greedy steps change one or two scales at a time).
  struct Combination {
    std::vector<float> scales, image, spare;
  };
  // The candidate's image on `view` (= target + sum (s_g - 1) group_g); valid
  // until the next call with the same Combination.
  const float *Combine(const GroupImageView &view, const std::vector<float> &target, const std::vector<float> &scales,
                       Combination *last);
  Combination lastCheck_, lastFull_, lastA_;
  std::vector<float> checkTarget_, fullTarget_, scratch_, delta_;
  // Noise-aware mode.
  GroupImageView viewA_;
  std::vector<float> targetA_, scratchA_, merged_;
  PerceptualMetrics::CrossScratch cross_;
  PerceptualMetrics checkMetrics_, fullMetrics_;
  bool twoHalves_ = false, noiseAware_ = false;
  int evaluations_ = 0;
};

// Rounds scales for the rewritten scene: within 1e-3 of 1 -> exactly 1 (the
// light's statement stays untouched); otherwise 3 significant digits (a
// relative change <= 0.5 %; the optimizers check the bounds on the rounded
// scales, so rounding can never break them). A fit on noisy buffers gives
// 1.9996 for a light that replaces its coincident twin: it is written as 2.
float RoundScale(float s);

}  // namespace lsc
