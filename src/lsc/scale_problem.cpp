#include "lsc/scale_problem.h"

#include <tbb/parallel_for.h>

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
    prod_.resize(n);
    prodSq_.resize(n);
    meanSq_.resize(n);
    tmp_.resize(n);
  }
  scratch_.resize(n);
}

namespace {
// In-place (2r+1)^2 box mean of an interleaved 3-channel image, via tmp.
void BoxMean3(float *img, float *tmp, int W, int H, int r) {
  tbb::parallel_for(0, H, [&](int y) {
    const float *in = img + size_t(y) * W * 3;
    float *out = tmp + size_t(y) * W * 3;
    for (int c = 0; c < 3; ++c) {
      double acc = 0;
      int cnt = 0;
      for (int x = 0; x <= std::min(r, W - 1); ++x) { acc += in[x * 3 + c]; ++cnt; }
      for (int x = 0; x < W; ++x) {
        out[x * 3 + c] = float(acc / cnt);
        int add = x + r + 1, rem = x - r;
        if (add < W) { acc += in[add * 3 + c]; ++cnt; }
        if (rem >= 0) { acc -= in[rem * 3 + c]; --cnt; }
      }
    }
  });
  tbb::parallel_for(0, W, [&](int x) {
    for (int c = 0; c < 3; ++c) {
      double acc = 0;
      int cnt = 0;
      for (int y = 0; y <= std::min(r, H - 1); ++y) { acc += tmp[(size_t(y) * W + x) * 3 + c]; ++cnt; }
      for (int y = 0; y < H; ++y) {
        img[(size_t(y) * W + x) * 3 + c] = float(acc / cnt);
        int add = y + r + 1, rem = y - r;
        if (add < H) { acc += tmp[(size_t(add) * W + x) * 3 + c]; ++cnt; }
        if (rem >= 0) { acc -= tmp[(size_t(rem) * W + x) * 3 + c]; --cnt; }
      }
    }
  });
}
}  // namespace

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
    const int W = problem_->buffers->Width(), H = problem_->buffers->Height();
    const size_t n = scratch_.size();
    CombineInto(viewA_, targetA_, scales);
    std::swap(scratch_, scratchA_);                 // scratchA_ = C_A
    CombineInto(checkView_, checkTarget_, scales);  // scratch_ = C_B
    for (size_t i = 0; i < n; ++i) {
      float dA = scratchA_[i] - targetA_[i], dB = scratch_[i] - checkTarget_[i];
      float m = 0.5f * (dA + dB);
      scratchA_[i] = m;
      prod_[i] = dA * dB;
      prodSq_[i] = prod_[i] * prod_[i];
      meanSq_[i] = m * m;
    }
    // Plain merged comparison (equal-weight mean of the halves' changes).
    auto plainFull = [&]() {
      for (size_t i = 0; i < n; ++i) scratch_[i] = fullTarget_[i] + scratchA_[i];
      r.full = fullMetrics_.Evaluate(scratch_.data());
      r.fullEvaluated = true;
      ++evaluations_;
    };
    constexpr int R = kNoiseWindowRadius;
    BoxMean3(prod_.data(), tmp_.data(), W, H, R);
    BoxMean3(prodSq_.data(), tmp_.data(), W, H, R);
    BoxMean3(meanSq_.data(), tmp_.data(), W, H, R);
    tbb::parallel_for(0, H, [&](int y) {
      int cy = std::min(y + R, H - 1) - std::max(y - R, 0) + 1;
      for (int x = 0; x < W; ++x) {
        int cx = std::min(x + R, W - 1) - std::max(x - R, 0) + 1;
        float count = float(cx * cy);
        for (int c = 0; c < 3; ++c) {
          size_t i = (size_t(y) * W + x) * 3 + c;
          // Signal power minus one standard error of its estimate: pure
          // noise (S ~ 0 +- se) is suppressed, clear signal kept.
          float S = prod_[i], se = std::sqrt(std::max(0.f, prodSq_[i] - S * S) / count);
          float P = meanSq_[i], g = P > 0 ? std::min(1.f, std::max(0.f, (S - se) / P)) : 1.f;
          scratch_[i] = fullTarget_[i] + g * scratchA_[i];
        }
      }
    });
    r.check = fullMetrics_.Evaluate(scratch_.data());
    ++evaluations_;
    r.within = r.check.Within(problem_->bounds);
    if (checkFull && (r.within || !stopEarly)) plainFull();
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
