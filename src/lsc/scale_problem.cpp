#include "lsc/scale_problem.h"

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
  if (twoHalves_) {
    fullTarget_ = fullView_.Beauty();
    fullMetrics_ = PerceptualMetrics(W, H, fullTarget_.data(), problem.exposure, problem.mask, tile);
  }
  scratch_.resize(size_t(problem.buffers->NumPixels()) * 3);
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
