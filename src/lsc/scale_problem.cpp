#include "lsc/scale_problem.h"

#include <algorithm>
#include <cmath>

namespace lsc {

BoundsChecker::BoundsChecker(const ScaleProblem &problem, const LightGroupImage *data, double z)
    : problem_(&problem),
      data_(data ? data : problem.buffers),
      z_(z >= 0 ? z : problem.searchZ),
      fullView_(*data_, -1),
      twoHalves_(data_->NumHalves() >= 2) {
  const int W = data_->Width(), H = data_->Height();
  const int tile = problem.bounds.tileSize;
  const size_t n = size_t(data_->NumPixels()) * 3;
  fullTarget_ = fullView_.Beauty();
  fullMetrics_ = PerceptualMetrics(W, H, fullTarget_.data(), problem.exposure, problem.mask, tile);
  if (twoHalves_) {
    viewA_ = GroupImageView(*data_, 0);
    viewB_ = GroupImageView(*data_, 1);
    estimator_ = ChangeEstimator(W, H, fullTarget_.data(), problem.exposure, problem.mask, tile, problem.estimator);
  }
  scratch_.resize(n);
  zeros_.assign(n, 0.f);
}

const float *BoundsChecker::ChangeOn(const GroupImageView &view, const std::vector<float> &scales, Combination *last) {
  const size_t G = scales.size();
  size_t changed = 0, fromLast = G + 1;
  for (size_t g = 0; g < G; ++g) changed += scales[g] != 1.f;
  if (last->scales.size() == G && last->change.size() == zeros_.size()) {  // a last candidate exists
    fromLast = 0;
    for (size_t g = 0; g < G; ++g) fromLast += scales[g] != last->scales[g];
    if (fromLast == 0) return last->change.data();
  }
  // Cheapest of: the changed groups from zero, or the last candidate plus
  // the groups that differ from it.
  last->spare.resize(zeros_.size());
  delta_.resize(G);
  if (fromLast < changed) {
    for (size_t g = 0; g < G; ++g) delta_[g] = scales[g] - last->scales[g];
    view.CombineDelta(last->change.data(), delta_.data(), last->spare.data());
  } else {
    for (size_t g = 0; g < G; ++g) delta_[g] = scales[g] - 1.f;
    view.CombineDelta(zeros_.data(), delta_.data(), last->spare.data());
  }
  std::swap(last->change, last->spare);
  last->scales = scales;
  return last->change.data();
}

BoundsChecker::Result BoundsChecker::Check(const std::vector<float> &scales, bool stopEarly, bool checkFull) {
  Result r;
  const size_t n = scratch_.size();
  auto plainFull = [&]() {
    const float *d = ChangeOn(fullView_, scales, &lastFull_);
    for (size_t i = 0; i < n; ++i) scratch_[i] = fullTarget_[i] + d[i];
    ++evaluations_;
    return fullMetrics_.Evaluate(scratch_.data());
  };
  if (twoHalves_) {
    const float *dA = ChangeOn(viewA_, scales, &lastA_);
    const float *dB = ChangeOn(viewB_, scales, &lastB_);
    r.change = estimator_.Estimate(dA, dB, z_, &estimatorScratch_);
    ++evaluations_;
    r.check = r.change.upper;
    r.within = r.check.Within(problem_->bounds);
    if (checkFull && (r.within || !stopEarly)) {
      r.full = plainFull();
      r.fullEvaluated = true;
    }
    return r;
  }
  r.full = r.check = plainFull();
  r.change.estimate = r.change.upper = r.change.lower = r.check;
  r.fullEvaluated = true;
  r.within = r.check.Within(problem_->bounds);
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
