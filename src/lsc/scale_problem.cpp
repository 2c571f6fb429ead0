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

void BoundsChecker::CombineInto(const GroupImageView &view, const std::vector<float> &target,
                                const std::vector<float> &scales) {
  size_t nonzero = 0, changed = 0;
  delta_.resize(scales.size());
  for (size_t g = 0; g < scales.size(); ++g) {
    nonzero += scales[g] != 0;
    delta_[g] = scales[g] - 1.f;
    changed += delta_[g] != 0;
  }
  if (changed < nonzero) view.CombineDelta(target.data(), delta_.data(), scratch_.data());
  else view.Combine(scales.data(), scratch_.data());
}

BoundsChecker::Result BoundsChecker::Check(const std::vector<float> &scales, bool stopEarly, bool checkFull) {
  Result r;
  if (noiseAware_) {
    const size_t n = scratch_.size();
    CombineInto(viewA_, targetA_, scales);
    std::swap(scratch_, scratchA_);                 // scratchA_ = C_A
    CombineInto(checkView_, checkTarget_, scales);  // scratch_ = C_B
    // Both halves' changes around the merged target: T + D_A, T + D_B, and
    // their mean for the plain merged comparison.
    for (size_t i = 0; i < n; ++i) {
      float dA = scratchA_[i] - targetA_[i], dB = scratch_[i] - checkTarget_[i];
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
  CombineInto(checkView_, checkTarget_, scales);
  r.check = checkMetrics_.Evaluate(scratch_.data());
  ++evaluations_;
  bool ok = r.check.Within(problem_->bounds);
  if (!twoHalves_) {
    r.full = r.check;
    r.fullEvaluated = true;
    r.within = ok;
    return r;
  }
  if (checkFull && (ok || !stopEarly)) {
    CombineInto(fullView_, fullTarget_, scales);
    r.full = fullMetrics_.Evaluate(scratch_.data());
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
