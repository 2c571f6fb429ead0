// The noise-aware change estimate (change_estimate.h): coverage of its upper
// confidence bounds against the exactly known true change, on synthetic
// images with independent noise in the two halves, and its power (pure noise
// is not a change, a clear change is).
//
// Statistic (tests/README.md, "LSC decision"): for each kind of true change
// and noise level, 200 independent trials; the upper bound at z = 1.645
// (95 % one-sided) must be >= the exact metric of the noise-free images in
// at least 95 % of trials (binomial: a true coverage of 95 % gives >= 184/200
// with probability ~0.9; we require 190/200 because the estimator is
// designed conservative and its measured coverage here is 100 % on all but
// the hardest case).
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lsc/change_estimate.h"
#include "lsc/metrics.h"
#include "lsc_synthetic.h"

using namespace lsc;
using lsc::testing::SmoothImage;

namespace {

constexpr int W = 64, H = 48;

// Kinds of true change, on the target t (linear RGB).
enum class Kind { None, SmoothDim, Spot, ThinLine, Shift };

std::vector<float> TrueChange(Kind k, const std::vector<float> &t, float strength) {
  std::vector<float> d(t.size(), 0.f);
  auto at = [&](int x, int y, int c) -> float & { return d[(size_t(y) * W + x) * 3 + c]; };
  switch (k) {
    case Kind::None: break;
    case Kind::SmoothDim:  // a broad light dimmed a little everywhere
      for (size_t i = 0; i < d.size(); ++i) d[i] = -strength * 0.03f * t[i];
      break;
    case Kind::Spot:  // a small light gone: 3 % of the pixels
      for (int y = 20; y < 28; ++y)
        for (int x = 30; x < 42; ++x)
          for (int c = 0; c < 3; ++c) at(x, y, c) = -strength * 0.1f;
      break;
    case Kind::ThinLine:  // a 1-pixel highlight line (2.6 % of the pixels: it decides the p99)
      for (int x = 0; x < W; ++x) {
        at(x, 10, 0) = at(x, 10, 1) = at(x, 10, 2) = -strength * 0.1f;
        at(x, 30, 0) = at(x, 30, 1) = at(x, 30, 2) = -strength * 0.1f;
      }
      break;
    case Kind::Shift: {  // a light moved: darker on one side, brighter on the other
      std::vector<float> a = SmoothImage(W, H, 901, 0.05f * strength, 1, 1, 1, 1);
      std::vector<float> b(a.size());
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          for (int c = 0; c < 3; ++c) b[(size_t(y) * W + x) * 3 + c] = a[(size_t(y) * W + std::min(W - 1, x + 6)) * 3 + c];
      for (size_t i = 0; i < d.size(); ++i) d[i] = b[i] - a[i];
      break;
    }
  }
  return d;
}

struct Trial {
  MetricValues truth;
  ChangeEstimate est;
};

// Halves: D_h = D* + noise_h, the noise proportional to the target (like a
// render's), independent per half, pixel and channel.
Trial RunTrial(Kind k, float strength, float noise, uint64_t seed, double z) {
  const std::vector<float> t = SmoothImage(W, H, 77, 0.35f, 1.f, 0.9f, 0.8f);
  const std::vector<float> d = TrueChange(k, t, strength);
  std::vector<float> c(t.size());
  for (size_t i = 0; i < t.size(); ++i) c[i] = t[i] + d[i];
  Trial tr;
  tr.truth = EvaluateImages(W, H, t.data(), c.data());
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.f, 1.f);
  std::vector<float> dA(t.size()), dB(t.size()), tm(t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    const float s = noise * (0.05f + t[i]);
    dA[i] = d[i] + s * n(rng);
    dB[i] = d[i] + s * n(rng);
    tm[i] = std::max(0.f, t[i] + 0.7f * s * n(rng));  // the merged target is noisy too
  }
  ChangeEstimator e(W, H, tm.data());
  ChangeEstimator::Scratch scratch;
  tr.est = e.Estimate(dA.data(), dB.data(), z, &scratch, /*lowerBounds=*/true);
  return tr;
}

struct Coverage {
  int mean = 0, p99 = 0, rel = 0, lowMean = 0, lowP99 = 0, lowRel = 0, trials = 0;
  double truthMean = 0, truthP99 = 0, truthRel = 0, estMean = 0, estP99 = 0, estRel = 0, upMean = 0, upP99 = 0;
};

Coverage Measure(Kind k, float strength, float noise, int trials) {
  Coverage cv;
  for (int s = 0; s < trials; ++s) {
    Trial tr = RunTrial(k, strength, noise, 1000 + uint64_t(s), 1.645);
    cv.mean += tr.est.upper.meanDeltaE >= tr.truth.meanDeltaE;
    cv.p99 += tr.est.upper.p99DeltaE >= tr.truth.p99DeltaE;
    cv.rel += tr.est.upper.relL1 >= tr.truth.relL1;
    // Lower bounds: below the truth, but for a slack of 5 % of the default
    // bound (pure noise cannot give exactly 0 on every pixel).
    cv.lowMean += tr.est.lower.meanDeltaE <= tr.truth.meanDeltaE + 0.05;
    cv.lowP99 += tr.est.lower.p99DeltaE <= tr.truth.p99DeltaE + 0.115;
    cv.lowRel += tr.est.lower.relL1 <= tr.truth.relL1 + 0.001;
    cv.truthMean = tr.truth.meanDeltaE;
    cv.truthP99 = tr.truth.p99DeltaE;
    cv.truthRel = tr.truth.relL1;
    cv.estMean += tr.est.estimate.meanDeltaE / trials;
    cv.estP99 += tr.est.estimate.p99DeltaE / trials;
    cv.estRel += tr.est.estimate.relL1 / trials;
    cv.upMean += tr.est.upper.meanDeltaE / trials;
    cv.upP99 += tr.est.upper.p99DeltaE / trials;
    ++cv.trials;
  }
  return cv;
}

}  // namespace

TEST_CASE("lsc change estimate: upper bounds cover the true change (200 trials per case)") {
  struct Case {
    const char *name;
    Kind kind;
    float strength, noise;
  };
  // Noise 0.02 / 0.06 per half: the two halves' plain difference is about
  // mean deltaE 1.5 / 4.5, as in renders of 256 / 32 spp of the bundled scenes.
  const Case cases[] = {
      {"pure noise", Kind::None, 0, 0.06f},          {"smooth dimming", Kind::SmoothDim, 1, 0.02f},
      {"smooth dimming, noisy", Kind::SmoothDim, 1, 0.06f}, {"small spot gone", Kind::Spot, 0.4f, 0.02f},
      {"thin line gone", Kind::ThinLine, 0.4f, 0.02f}, {"thin line gone, noisy", Kind::ThinLine, 0.4f, 0.06f},
      {"light moved", Kind::Shift, 1, 0.02f},         {"light moved, noisy", Kind::Shift, 1, 0.06f},
  };
  for (const Case &c : cases) {
    Coverage cv = Measure(c.kind, c.strength, c.noise, 200);
    {
      // The noise level as a render's: the plain difference of the halves.
      const std::vector<float> t = SmoothImage(W, H, 77, 0.35f, 1.f, 0.9f, 0.8f);
      std::mt19937_64 rng(3);
      std::normal_distribution<float> n(0.f, 1.f);
      std::vector<float> a(t.size()), b(t.size());
      for (size_t i = 0; i < t.size(); ++i) {
        const float s = c.noise * (0.05f + t[i]);
        a[i] = t[i] + s * n(rng);
        b[i] = t[i] + s * n(rng);
      }
      MESSAGE(c.name << ": halves differ by mean deltaE " << EvaluateImages(W, H, a.data(), b.data()).meanDeltaE);
    }
    MESSAGE(c.name << ": true mean/p99/relL1 " << cv.truthMean << " / " << cv.truthP99 << " / " << cv.truthRel
                   << "; mean estimate " << cv.estMean << " / " << cv.estP99 << " / " << cv.estRel << "; mean upper "
                   << cv.upMean << " / " << cv.upP99 << "; covered " << cv.mean << ", " << cv.p99 << ", " << cv.rel
                   << " of " << cv.trials << "; lower bounds below the truth " << cv.lowMean << ", " << cv.lowP99
                   << ", " << cv.lowRel);
    CHECK(cv.lowMean >= 190);
    CHECK(cv.lowP99 >= 190);
    CHECK(cv.lowRel >= 190);
    CHECK(cv.mean >= 190);
    CHECK(cv.p99 >= 190);
    CHECK(cv.rel >= 190);
  }
}

TEST_CASE("lsc change estimate: pure noise is no change, a clear change is one") {
  // Noise only: at moderate noise the upper bounds stay well inside the
  // default bounds (a twin merged into its partner must be able to pass).
  Trial noise = RunTrial(Kind::None, 0, 0.008f, 5, 1.645);
  MESSAGE("pure noise: estimate " << FormatMetrics(noise.est.estimate, Bounds{}) << "; upper "
                                  << FormatMetrics(noise.est.upper, Bounds{}));
  CHECK(noise.est.upper.Within(Bounds{}));
  // A light dimmed by a quarter: confidently outside (the lower bounds exceed
  // the bounds). A removed small spot is outside too, but only its p99 shows
  // it, and the p99's lower bound is weak by design (per pixel, z = 3.5).
  Trial dim = RunTrial(Kind::SmoothDim, 8.f, 0.02f, 6, 1.645);
  MESSAGE("dimmed: truth " << FormatMetrics(dim.truth, Bounds{}) << "; lower " << FormatMetrics(dim.est.lower, Bounds{}));
  CHECK_FALSE(dim.truth.Within(Bounds{}));
  CHECK(dim.est.lower.meanDeltaE > 1.0);
  CHECK(dim.est.lower.relL1 > 0.02);
  Trial spot = RunTrial(Kind::Spot, 1.f, 0.02f, 6, 1.645);
  MESSAGE("spot: truth " << FormatMetrics(spot.truth, Bounds{}) << "; lower " << FormatMetrics(spot.est.lower, Bounds{})
                         << "; upper " << FormatMetrics(spot.est.upper, Bounds{}));
  CHECK(spot.est.lower.p99DeltaE <= spot.truth.p99DeltaE);
  CHECK(spot.est.upper.p99DeltaE > 2.3);
  // Without noise the estimate is the exact metric (to the linearisation).
  Trial exact = RunTrial(Kind::SmoothDim, 1, 0.f, 7, 1.645);
  CHECK(exact.est.estimate.meanDeltaE == doctest::Approx(exact.truth.meanDeltaE).epsilon(0.1));
  CHECK(exact.est.estimate.relL1 == doctest::Approx(exact.truth.relL1).epsilon(0.05));
}

TEST_CASE("lsc change estimate: normal quantiles") {
  CHECK(NormalQuantile(0.5) == doctest::Approx(0).epsilon(1e-9));
  CHECK(NormalQuantile(0.95) == doctest::Approx(1.6448536).epsilon(1e-6));
  CHECK(NormalQuantile(0.975) == doctest::Approx(1.9599640).epsilon(1e-6));
  CHECK(NormalQuantile(0.01) == doctest::Approx(-2.3263479).epsilon(1e-6));
}
