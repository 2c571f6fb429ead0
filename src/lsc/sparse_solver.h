// SparseScaleSolver: the default LSC optimizer ("sparse").
//
// The image is linear in the scales, so "fewest lights with s >= 0 such that
// the image stays within the bounds" is a sparse non-negative regression.
//
// 1. Surrogate. A weighted least-squares error in a linearised CIELAB
//    lightness space: each pixel's squared RGB difference is weighted by
//    (dL*/dY)^2 evaluated at the target's luminance Y (times exposure):
//       w_p = (exposure * 116/3 * max(Y, 0.008856)^(-2/3))^2   for Y <= 1,
//    i.e. an error of dY at that pixel costs about (dL*)^2. Pixels the
//    display clips (Y > 1) get a quarter of the slope at Y = 1 (a change is
//    only partly visible there). The Gram matrix G = B^T W B and B^T W t are
//    computed once, on box-downsampled buffers (at most gramMaxPixels;
//    box filtering is linear, so the model stays exact). After that no step
//    touches a pixel: one refit is an NNLS solve on a k x k system.
// 2. Backward elimination on the surrogate: start from the NNLS fit of all
//    free groups (this already drops zero-contribution groups and one of each
//    exactly coincident pair, whose partner gets scale 2), then repeatedly
//    remove the group whose removal (followed by an NNLS refit of the rest)
//    increases the surrogate least. Candidates are pre-ranked by the
//    closed-form downdate x_j^2 / [G_PP^-1]_jj and the best few refit
//    exactly. This gives a path of ever sparser solutions.
// 3. True bounds. The path is checked against the real metrics on the check
//    data (half B during the search, full resolution; the final answer also
//    on the merged image) by binary search for
//    the sparsest passing state (the error grows along the path), then a few
//    states past it are probed in case it is not monotone.
// 4. Greedy continuation with true checks: from the accepted state, try the
//    surrogate's best removals one by one (a few per step) and accept the
//    first that passes. A group that fails here is marked as not removable
//    and skipped from then on: this is the thesis's "skip lights that can
//    never be removed", applied lazily where it saves checks (its binary
//    form - removal without refit breaks the bounds - is wrong once other
//    lights may compensate, e.g. for a coincident pair).
// 5. Swap refinement: add back a removed group with the largest surrogate
//    gradient, remove the two best groups on the surrogate, accept when the
//    true bounds hold (net one light fewer). Repeat while it helps.
// 6. Simplest scales: each kept light's scale is set to its nearest whole
//    number >= 1 (1 = its statement stays untouched, 2 = it replaces a
//    coincident twin) when the true bounds still hold, closest first.
// 7. Local removals: from the snapped scales, remove one light and refit only
//    the 1-3 lights that best take over its light on the surrogate (forward
//    selection; everyone else keeps its scale). Full refits spread the change
//    over every light and lose on the per-pixel p99; this is the move a GA
//    makes ("drop light 5, raise light 4 to 1.28"). Candidates ranked on the
//    surrogate; when none passes but one is within 2x of the bounds, a
//    coordinate search on the true metrics over the scales it changed
//    (steps 0.1, 0.05, 0.025) polishes it. Bounded: localRemovalChecks +
//    localSearchChecks true checks in all.
// With two half-sample sets and ScaleProblem::noiseAware (default), the
// surrogate is fitted on half A and the true checks are noise-aware
// (scale_problem.h).
// Deterministic: no randomness, ties broken by group index.
#pragma once
#include <cstddef>

#include "lsc/scale_optimizer.h"

namespace lsc {

struct SparseSolverOptions {
  size_t gramMaxPixels = 40000;  // surrogate resolution (box downsampling; 640x480 -> 214x160)
  int exactRefitsPerStep = 8;   // candidates per elimination step refit by exact NNLS
  int trueChecksPerStep = 4;    // greedy continuation: true checks tried per step
  int swapRounds = 6;           // swap refinement: rounds (each removes one light net)
  int swapCandidates = 3;       // removed groups tried per round
  int localRemovalChecks = 8;   // local removals (step 7): true checks in all at 640x480 (up to 8x on smaller images)
  int localRefitPartners = 3;   // local removals: at most this many partners refit
  int localSearchStarts = 2;    // nearest failed candidates polished on the true metrics
  double localSearchMaxRatio = 2.0;  // ... only when within 2x of the bounds (metric / bound)
  int localSearchChecks = 40;   // ... true checks for that in all at <= 320x192 (none from 640x480 up)
  ProgressCallback progress;    // after every elimination step
};

class SparseScaleSolver : public ScaleOptimizer {
 public:
  explicit SparseScaleSolver(SparseSolverOptions options = {}) : options_(std::move(options)) {}
  ScaleSolution Solve(const ScaleProblem &problem) const override;

 private:
  SparseSolverOptions options_;
};

}  // namespace lsc
