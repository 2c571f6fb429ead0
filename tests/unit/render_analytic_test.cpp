// Analytic direct lighting: a point light of intensity I at height h above
// a matte plane of albedo rho gives radiance rho/pi * I cos(theta) / r^2.
// An orthographic camera looks straight down, so each pixel's expected value
// is that function averaged over the pixel (box filter), computed here by
// 8x8 sub-pixel quadrature; the remaining error is the 8x8 stratified
// sampler's noise on a smooth function (about 0.03% rms, max < 0.3%).
#include <doctest/doctest.h>

#include "math/vecmath.h"
#include "render_test_util.h"

using namespace lsc;

TEST_CASE("render: point light irradiance on a plane (directlighting)") {
  const float I = 3.f, h = 1.f, rho = 0.6f;
  const int res = 32;
  std::string scene = R"(
LookAt 0 0 5  0 0 0  0 1 0
Camera "orthographic" "float screenwindow" [-1 1 -1 1]
Sampler "stratified" "integer xsamples" [8] "integer ysamples" [8] "bool jitter" "true"
PixelFilter "box"
Film "image" "integer xresolution" [32] "integer yresolution" [32]
Integrator "directlighting" "integer maxdepth" [1]
WorldBegin
LightSource "point" "rgb I" [3 3 3] "point from" [0 0 1]
Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-4 -4 0  4 -4 0  4 4 0  -4 4 0]
WorldEnd
)";
  LightGroupImage img = test::RenderText(scene);
  REQUIRE(img.Width() == res);
  std::vector<float> rgb = img.Combine();
  double maxRel = 0;
  std::string worst;
  for (int py = 0; py < res; ++py)
    for (int px = 0; px < res; ++px) {
      // Pixel centre in world units; the function is radially symmetric about
      // the light's foot point, so the image's mirror convention does not matter.
      // Expected value: the function averaged over the pixel (box filter).
      double expected = 0;
      const int sub = 8;
      for (int sy = 0; sy < sub; ++sy)
        for (int sx = 0; sx < sub; ++sx) {
          double x = -1 + 2 * (px + (sx + .5) / sub) / res, y = 1 - 2 * (py + (sy + .5) / sub) / res;
          double r2 = x * x + y * y + double(h) * h;
          expected += rho * InvPi * I * (h / std::sqrt(r2)) / r2 / (sub * sub);
        }
      float got = rgb[(size_t(py) * res + size_t(px)) * 3];
      if (std::abs(got - expected) / expected > maxRel) {
        maxRel = std::abs(got - expected) / expected;
        worst = "pixel " + std::to_string(px) + "," + std::to_string(py) + " got " + std::to_string(got) +
                " expected " + std::to_string(expected);
      }
    }
  INFO("max relative error " << maxRel << " at " << worst);
  CHECK(maxRel < 0.003);
}

TEST_CASE("render: spot light cone cuts off outside coneangle") {
  std::string scene = R"(
LookAt 0 0 5  0 0 0  0 1 0
Camera "orthographic" "float screenwindow" [-1 1 -1 1]
Sampler "random" "integer pixelsamples" [4]
Film "image" "integer xresolution" [32] "integer yresolution" [32]
Integrator "directlighting" "integer maxdepth" [1]
WorldBegin
LightSource "spot" "rgb I" [3 3 3] "point from" [0 0 1] "point to" [0 0 0] "float coneangle" [20] "float conedeltaangle" [5]
Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-4 -4 0  4 -4 0  4 4 0  -4 4 0]
WorldEnd
)";
  LightGroupImage img = test::RenderText(scene);
  std::vector<float> rgb = img.Combine();
  // Centre pixel (inside the cone: tan 15deg = 0.27 > pixel offset) lit at
  // full intensity; a corner (30+ degrees off axis) dark.
  float centre = rgb[(size_t(16) * 32 + 16) * 3];
  float x = 2 * 16.5f / 32 - 1, y = 1 - 2 * 16.5f / 32, r2 = x * x + y * y + 1;
  CHECK(centre == doctest::Approx(0.6f * InvPi * 3 / std::pow(r2, 1.5f)).epsilon(0.02));
  CHECK(rgb[0] == 0.f);
}
