// White furnace: a closed-form check of the path integrator, the infinite
// light and the BSDFs. A non-absorbing object inside a constant environment
// of radiance 0.5 must render 0.5 everywhere. The image mean is compared with
// 0.5 within 5 standard errors of the mean (computed from the pixel values
// themselves; the pixels are independent estimates) plus a small bias
// allowance (documented per case).
#include <doctest/doctest.h>

#include "render_test_util.h"

using namespace lsc;

static std::string FurnaceScene(const std::string &material, int maxdepth) {
  return R"(
LookAt 0 0 -4  0 0 0  0 1 0
Camera "perspective" "float fov" [40]
Sampler "random" "integer pixelsamples" [16]
Film "image" "integer xresolution" [32] "integer yresolution" [32]
Integrator "path" "integer maxdepth" [)" + std::to_string(maxdepth) + R"(]
WorldBegin
LightSource "infinite" "rgb L" [0.5 0.5 0.5]
)" + material + R"(
Shape "sphere" "float radius" [1]
WorldEnd
)";
}

static void CheckFurnace(const std::string &material, int maxdepth, double bias) {
  LightGroupImage img = test::RenderText(FurnaceScene(material, maxdepth));
  REQUIRE(img.Width() == 32);
  std::vector<float> rgb = img.Combine();
  for (int c = 0; c < 3; ++c) {
    test::MeanStat m = test::PixelMean(rgb, c);
    INFO("channel " << c << " mean " << m.mean << " stderr " << m.stderr_);
    CHECK(std::abs(m.mean - 0.5) <= 5 * m.stderr_ + bias);
  }
  // No pixel can be wildly off either (no NaNs, no fireflies from pdf bugs).
  for (float v : rgb) {
    CHECK(std::isfinite(v));
    CHECK(v >= 0.f);
  }
}

TEST_CASE("render: white furnace, matte Kd=1") {
  // Convex sphere: every scattered ray escapes; the estimate is unbiased.
  CheckFurnace(R"(Material "matte" "rgb Kd" [1 1 1])", 5, 1e-4);
}

TEST_CASE("render: white furnace, mirror Kr=1") {
  CheckFurnace(R"(Material "mirror" "rgb Kr" [1 1 1])", 5, 1e-4);
}

TEST_CASE("render: white furnace, smooth glass") {
  // Paths trapped by total internal reflection for more than maxdepth
  // bounces are lost: allow 1% bias at maxdepth 30.
  CheckFurnace(R"(Material "glass")", 30, 0.005);
}

TEST_CASE("render: white furnace, rough metal with k = 0, eta = 1 is invisible-ish") {
  // A conductor with eta=1, k=0 has F=0 everywhere: the sphere is black, so
  // this checks that the test can fail (mean ~ background fraction only).
  LightGroupImage img = test::RenderText(FurnaceScene(
      R"(Material "metal" "rgb eta" [1 1 1] "rgb k" [0 0 0] "float roughness" [0.3])", 5));
  test::MeanStat m = test::PixelMean(img.Combine(), 0);
  CHECK(m.mean < 0.45);
}
