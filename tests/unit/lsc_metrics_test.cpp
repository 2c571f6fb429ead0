#include <doctest/doctest.h>

#include <stdexcept>
#include <vector>

#include "lsc/metrics.h"

using namespace lsc;

TEST_CASE("lsc metrics: CIELAB of known sRGB colours") {
  Lab w = LinearSrgbToLab(1, 1, 1);
  CHECK(w.L == doctest::Approx(100).epsilon(1e-5));
  CHECK(std::fabs(w.a) < 1e-3);
  CHECK(std::fabs(w.b) < 1e-3);
  Lab k = LinearSrgbToLab(0, 0, 0);
  CHECK(std::fabs(k.L) < 1e-4);
  // Published D65 values for the sRGB primaries.
  Lab red = LinearSrgbToLab(1, 0, 0);
  CHECK(red.L == doctest::Approx(53.24).epsilon(1e-3));
  CHECK(red.a == doctest::Approx(80.09).epsilon(1e-3));
  CHECK(red.b == doctest::Approx(67.20).epsilon(1e-3));
  Lab green = LinearSrgbToLab(0, 1, 0);
  CHECK(green.L == doctest::Approx(87.73).epsilon(1e-3));
  CHECK(green.a == doctest::Approx(-86.18).epsilon(1e-3));
  CHECK(green.b == doctest::Approx(83.18).epsilon(1e-3));
  // deltaE76(red, green) = sqrt(34.49^2 + 166.28^2 + 15.98^2) = 170.57
  CHECK(DeltaE76(red, green) == doctest::Approx(170.57).epsilon(1e-3));
  // Display grey 0.5 (linear 0.2140) has L* = 53.39.
  Lab grey = LinearSrgbToLab(SrgbDecode(0.5f), SrgbDecode(0.5f), SrgbDecode(0.5f));
  CHECK(grey.L == doctest::Approx(53.39).epsilon(1e-3));
  CHECK(SrgbEncode(SrgbDecode(0.3f)) == doctest::Approx(0.3f).epsilon(1e-5));
  for (float v = 0; v <= 1.f; v += 0.01f) CHECK(SrgbEncodeFast(v) == doctest::Approx(SrgbEncode(v)).epsilon(1e-4));
}

TEST_CASE("lsc metrics: mean, p99, relL1 and thesis metrics on hand-made images") {
  const int W = 10, H = 10;
  std::vector<float> t(W * H * 3), c;
  for (size_t i = 0; i < t.size(); i += 3) { t[i] = 1; t[i + 1] = 0; t[i + 2] = 0; }  // red
  c = t;
  // Two pixels turn green: dE = 170.57 each; nearest-rank p99 of 100 pixels
  // is the 99th smallest value = 170.57; mean = 2 * 170.57 / 100.
  for (int p : {17, 63}) { c[p * 3] = 0; c[p * 3 + 1] = 1; }
  MetricValues m = EvaluateImages(W, H, t.data(), c.data());
  CHECK(m.meanDeltaE == doctest::Approx(2 * 170.57 / 100).epsilon(1e-3));
  CHECK(m.p99DeltaE == doctest::Approx(170.57).epsilon(1e-3));
  CHECK(m.maxDeltaE == doctest::Approx(170.57).epsilon(1e-3));
  // relL1: each changed pixel differs by 2 (|1-0| + |0-1|); sum|T| = 100.
  CHECK(m.relL1 == doctest::Approx(4.0 / 100));
  // Display luminance: red = encode(0.2126) = 0.4985, green = encode(0.7152) = 0.8600.
  double dy = SrgbEncode(0.7152f) - SrgbEncode(0.2126f);
  CHECK(m.simpleDifference == doctest::Approx(2 * dy / 100).epsilon(1e-3));
  CHECK(m.luminanceMSE == doctest::Approx(2 * dy * dy / 100).epsilon(1e-3));

  // One pixel differs: the p99 ignores it.
  c = t;
  c[5 * 3] = 0;
  c[5 * 3 + 1] = 1;
  m = EvaluateImages(W, H, t.data(), c.data());
  CHECK(m.p99DeltaE < 0.02);
  CHECK(m.maxDeltaE == doctest::Approx(170.57).epsilon(1e-3));

  // Identical images: everything 0 and within the default bounds.
  m = EvaluateImages(W, H, t.data(), t.data());
  CHECK(m.meanDeltaE == 0);
  CHECK(m.relL1 == 0);
  CHECK(m.Within(Bounds{}));
  // Uniform 10 % darker: relL1 = 0.1 breaks the 0.02 bound.
  c = t;
  for (float &v : c) v *= 0.9f;
  m = EvaluateImages(W, H, t.data(), c.data());
  CHECK(m.relL1 == doctest::Approx(0.1).epsilon(1e-4));
  CHECK_FALSE(m.Within(Bounds{}));
  CHECK(m.Violations(Bounds{}).find("relative L1") != std::string::npos);
  // Exposure scales before the clamp: at exposure 0.5 a value 2 is white.
  std::vector<float> two(W * H * 3, 2.f), one(W * H * 3, 1.f);
  CHECK(EvaluateImages(W, H, two.data(), one.data(), 1.f).meanDeltaE == doctest::Approx(0).epsilon(1e-6));
  CHECK(EvaluateImages(W, H, two.data(), one.data(), 0.5f).meanDeltaE > 10);
}

TEST_CASE("lsc metrics: tile bound catches a small lost feature, mask is strict") {
  const int W = 64, H = 64;
  std::vector<float> t(W * H * 3, 0.5f), c = t;
  // A 16x16 tile loses 10 % of its light: ~ 3.5 dE inside, mean over the
  // image 1/16 of that.
  for (int y = 16; y < 32; ++y)
    for (int x = 32; x < 48; ++x)
      for (int k = 0; k < 3; ++k) c[(y * W + x) * 3 + k] = 0.45f;
  MetricValues m = EvaluateImages(W, H, t.data(), c.data());
  Bounds b;
  b.useP99DeltaE = false;
  b.useRelL1 = false;
  CHECK(m.Within(b));
  CHECK(m.maxTileMeanDeltaE == doctest::Approx(m.maxDeltaE).epsilon(1e-4));
  b.useTileMeanDeltaE = true;
  b.maxTileMeanDeltaE = 2 * b.maxMeanDeltaE;
  CHECK_FALSE(m.Within(b));

  std::vector<float> mask(W * H, 0.f);
  mask[20 * W + 40] = 1.f;  // inside the changed tile
  m = EvaluateImages(W, H, t.data(), c.data(), 1.f, mask);
  CHECK(m.hasMask);
  CHECK(m.maskMaxWeightedDeltaE == doctest::Approx(m.maxDeltaE).epsilon(1e-4));
  b.useTileMeanDeltaE = false;
  CHECK_FALSE(m.Within(b));
  mask.assign(W * H, 0.f);
  mask[0] = 1.f;  // outside: untouched
  m = EvaluateImages(W, H, t.data(), c.data(), 1.f, mask);
  CHECK(m.Within(b));
}

TEST_CASE("lsc metrics: bounds validation") {
  Bounds b;
  CHECK_NOTHROW(b.Validate());
  b.maxMeanDeltaE = 0;
  CHECK_THROWS_AS(b.Validate(), std::invalid_argument);
  b.useMeanDeltaE = false;
  CHECK_NOTHROW(b.Validate());
  b.maxRelL1 = -1;
  CHECK_THROWS_AS(b.Validate(), std::invalid_argument);
  b.maxRelL1 = NAN;
  CHECK_THROWS_AS(b.Validate(), std::invalid_argument);
}
