#include "lsc/scale_problem.h"

#include <algorithm>
#include <cmath>

namespace lsc {

BoundsChecker::BoundsChecker(const ScaleProblem &problem)
    : problem_(&problem),
      checkView_(*problem.buffers, problem.CheckHalf()),
      fullView_(*problem.buffers, -1),
      twoHalves_(problem.buffers->NumHalves() >= 2) {
  const int W = problem.buffers->Width(), H = problem.buffers->Height();
  const int tile = problem.bounds.tileSize;
  checkTarget_ = checkView_.Beauty();
  checkMetrics_ = PerceptualMetrics(W, H, checkTarget_.data(), problem.exposure, problem.mask, tile);
  const size_t n = size_t(problem.buffers->NumPixels()) * 3;
  if (twoHalves_) {
    fullTarget_ = fullView_.Beauty();
    fullMetrics_ = PerceptualMetrics(W, H, fullTarget_.data(), problem.exposure, problem.mask, tile);
    noiseAware_ = problem.noiseAware;
  }
  if (noiseAware_) {
    viewA_ = GroupImageView(*problem.buffers, 0);
    targetA_ = viewA_.Beauty();
    scratchA_.resize(n);
    merged_.resize(n);
  }
  scratch_.resize(n);
}

const float *BoundsChecker::Combine(const GroupImageView &view, const std::vector<float> &target,
                                   const std::vector<float> &scales, Combination *last) {
  const size_t G = scales.size();
  size_t nonzero = 0, changed = 0, fromLast = G + 1;
  for (size_t g = 0; g < G; ++g) {
    nonzero += scales[g] != 0;
    changed += scales[g] != 1.f;
  }
  if (last->scales.size() == G && last->image.size() == target.size()) {  // a last candidate exists
    fromLast = 0;
    for (size_t g = 0; g < G; ++g) fromLast += scales[g] != last->scales[g];
    if (fromLast == 0) return last->image.data();
  }
  // Cheapest of: sum of the non-zero groups, the target plus the changed
  // ones, the last candidate plus the ones that differ from it.
  last->spare.resize(target.size());
  delta_.resize(G);
  if (fromLast < std::min(changed, nonzero)) {
    for (size_t g = 0; g < G; ++g) delta_[g] = scales[g] - last->scales[g];
    view.CombineDelta(last->image.data(), delta_.data(), last->spare.data());
  } else if (changed < nonzero) {
    for (size_t g = 0; g < G; ++g) delta_[g] = scales[g] - 1.f;
    view.CombineDelta(target.data(), delta_.data(), last->spare.data());
  } else {
    view.Combine(scales.data(), last->spare.data());
  }
  std::swap(last->image, last->spare);
  last->scales = scales;
  return last->image.data();
}

BoundsChecker::Result BoundsChecker::Check(const std::vector<float> &scales, bool stopEarly, bool checkFull) {
  Result r;
  if (noiseAware_) {
    const size_t n = scratch_.size();
    const float *cA = Combine(viewA_, targetA_, scales, &lastA_);
    const float *cB = Combine(checkView_, checkTarget_, scales, &lastCheck_);
    // Both halves' changes around the merged target: T + D_A, T + D_B, and
    // their mean for the plain merged comparison.
    for (size_t i = 0; i < n; ++i) {
      float dA = cA[i] - targetA_[i], dB = cB[i] - checkTarget_[i];
      scratchA_[i] = fullTarget_[i] + dA;
      scratch_[i] = fullTarget_[i] + dB;
      merged_[i] = fullTarget_[i] + 0.5f * (dA + dB);
    }
    r.check = fullMetrics_.EvaluateCross(scratchA_.data(), scratch_.data(), kNoiseWindowRadius, &cross_);
    ++evaluations_;
    r.within = r.check.Within(problem_->bounds);
    if (checkFull && (r.within || !stopEarly)) {
      r.full = fullMetrics_.Evaluate(merged_.data());
      r.fullEvaluated = true;
      ++evaluations_;
    }
    return r;
  }
  r.check = checkMetrics_.Evaluate(Combine(checkView_, checkTarget_, scales, &lastCheck_));
  ++evaluations_;
  bool ok = r.check.Within(problem_->bounds);
  if (!twoHalves_) {
    r.full = r.check;
    r.fullEvaluated = true;
    r.within = ok;
    return r;
  }
  if (checkFull && (ok || !stopEarly)) {
    r.full = fullMetrics_.Evaluate(Combine(fullView_, fullTarget_, scales, &lastFull_));
    r.fullEvaluated = true;
    ++evaluations_;
    ok = ok && r.full.Within(problem_->bounds);
  }
  r.within = ok;
  return r;
}

float RoundScale(float s) {
  if (!(s > 0)) return 0.f;
  if (std::fabs(s - 1.f) <= 1e-3f) return 1.f;
  double e = std::floor(std::log10(double(s)));
  double q = std::pow(10.0, 2 - e);
  return float(std::round(double(s) * q) / q);
}

}  // namespace lsc
