// BDPT: light-group invariants, linearity, agreement with the path tracer
// and determinism. Noise-aware statistics: see integrator_test_util.h.
#include <doctest/doctest.h>

#include <regex>

#include "integrator_test_util.h"

using namespace lsc;
using namespace lsc::test;

namespace {

const char *kBDPT = R"(Integrator "bdpt" "integer maxdepth" [4])";
const char *kBDPTUniform = R"(Integrator "bdpt" "integer maxdepth" [4] "string lightsamplestrategy" "uniform")";
const char *kPath = R"(Integrator "path" "integer maxdepth" [4])";

}  // namespace

TEST_CASE("bdpt: every group gets light, and the groups add up to a one-group render") {
  CheckGroupsAddUpToOneGroup(ThreeLightScene(kBDPT), 7);
}

// Statistical bounds (integrator_test_util.h): |t| < 6 (t with 2K - 2 = 10
// degrees of freedom exceeds 6 with probability 1e-4), pooled chi < 2.
constexpr int K = 6;

TEST_CASE("bdpt: each group buffer matches a render of that light alone") {
  CheckGroupsMatchLightsAlone(ThreeLightScene(kBDPT), K, /*minChi=*/0.3);
}

TEST_CASE("bdpt: scaling a light by 2 doubles exactly its group (uniform light sampling)") {
  // With uniform light selection no random decision depends on power, so
  // the same seed traces the same paths and only that light's terms double
  // (multiplying by 2 is exact in floating point). This also pins the
  // attribution down exactly: a contribution filed under the wrong group
  // would make that other group change.
  std::string scene = ThreeLightScene(kBDPTUniform);
  for (int light = 0; light < 3; ++light) {
    std::vector<float> scale(3, 1.f);
    scale[size_t(light)] = 2;
    LightGroupImage base = RenderSeeded(scene, 3), twice = RenderSeeded(scene, 3, scale);
    const char *names[3] = {"sky", "point", "area"};  // light order in the file
    int doubled = GroupIndex(base, names[light]);
    REQUIRE(doubled >= 0);
    for (int g = 0; g < base.NumGroups(); ++g) {
      std::vector<float> a = base.GroupRGB(g), b = twice.GroupRGB(g);
      size_t mismatches = 0;
      for (size_t i = 0; i < a.size(); ++i)
        if (b[i] != (g == doubled ? 2 * a[i] : a[i])) ++mismatches;
      CHECK_MESSAGE(mismatches == 0, "light " << light << " scaled, group " << g);
    }
  }
}

TEST_CASE("bdpt: scaling a light by 2 doubles its group statistically (power light sampling)") {
  CheckLightScalesItsGroup(ThreeLightScene(kBDPT), K, 1, 2.f);  // light 1 = point
}

TEST_CASE("bdpt: converges to the path tracer's image") {
  // Both estimators are unbiased for the same path set (bdpt maxdepth =
  // path maxdepth = bounces): their difference must be pure noise. Also
  // relMSE between them (refs/README.md formula) against its expectation
  // from the measured variances.
  Estimate b = Of(Renders(ThreeLightScene(kBDPT, 16), K, 400));
  Estimate p = Of(Renders(ThreeLightScene(kPath, 32), K, 410));
  Agreement c = Agree(b, p);
  double rel = 0, expected = 0;
  for (size_t i = 0; i < b.mean.size(); ++i) {
    double d = p.mean[i] * p.mean[i] + 1e-2;
    rel += (b.mean[i] - p.mean[i]) * (b.mean[i] - p.mean[i]) / d;
    expected += (b.varOfMean[i] + p.varOfMean[i]) / d;
  }
  INFO("t " << c.t << " chi " << c.chi << " relMSE " << rel / double(b.mean.size()) << " expected "
            << expected / double(b.mean.size()));
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
  CHECK(rel < 2 * expected);
}

TEST_CASE("bdpt: wide filter, crop window and orthographic camera stay unbiased") {
  // A gaussian of radius 2 makes the sample bounds larger than the frame and
  // a crop window smaller: light-tracing splats are normalised by the light
  // subpaths actually traced (pbrt-v3's 1/spp would be off by the ratio).
  std::string filter = R"(PixelFilter "gaussian" "float xwidth" [2] "float ywidth" [2])";
  auto cropped = [](const std::string &text, uint64_t seed0) {
    std::vector<LightGroupImage> out;
    for (int k = 0; k < K; ++k) {
      RenderOptions o;
      o.seed = seed0 + uint64_t(k);
      o.haveCrop = true;
      float window[4] = {0.25f, 0.75f, 0.25f, 0.75f};
      for (int i = 0; i < 4; ++i) o.crop[i] = window[i];
      out.push_back(RenderText(text, o));
    }
    return out;
  };
  std::vector<LightGroupImage> b = cropped(ThreeLightScene(kBDPT, 16, 32, filter), 500);
  REQUIRE(b[0].Width() == 16);
  Agreement c = Agree(Of(b), Of(cropped(ThreeLightScene(kPath, 32, 32, filter), 510)));
  INFO("crop + gaussian: t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);

  // No importance function: the t = 1 strategies leave the MIS.
  auto ortho = [](std::string s) {
    return std::regex_replace(s, std::regex("Camera \"perspective\" \"float fov\" \\[50\\]"),
                              "Camera \"orthographic\" \"float screenwindow\" [-1.2 1.2 -1.2 1.2]");
  };
  Agreement co =
      Agree(Of(Renders(ortho(ThreeLightScene(kBDPT, 16)), K, 520)), Of(Renders(ortho(ThreeLightScene(kPath, 32)), K, 530)));
  INFO("orthographic: t " << co.t << " chi " << co.chi << " means " << co.meanA << " " << co.meanB);
  CHECK(co.meanA > 1e-3);
  CHECK(std::abs(co.t) < 6);
  CHECK(co.chi < 2);
}

TEST_CASE("bdpt: same seed, same image for any thread count, other seed, other image") {
  std::string scene =
      ThreeLightScene(kBDPT, 8, 40, R"(PixelFilter "gaussian" "float xwidth" [2] "float ywidth" [2])");
  CheckDeterministicAcrossThreads(scene, 5);
}

TEST_CASE("bdpt: bad parameters give diagnostics, not crashes") {
  std::string scene = ThreeLightScene(R"(Integrator "bdpt" "integer maxdepth" [-3] "integer pixelbounds" [1 2 3]
    "string lightsamplestrategy" "nonsense")");
  RenderOptions o;
  o.quiet = true;
  RenderStats stats;
  auto desc = ParseScene(scene);
  LightGroupImage img = Render(*desc, o, &stats);
  CHECK(stats.errors >= 2);  // pixelbounds count, unknown strategy
  CHECK(img.Width() == 32);
  // pixelbounds restricts the camera samples to a window.
  LightGroupImage win = RenderText(
      ThreeLightScene(R"(Integrator "bdpt" "integer maxdepth" [2] "integer pixelbounds" [0 8 0 32])", 4), o);
  std::vector<float> rgb = win.Combine();
  double inside = 0, outside = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) (x < 8 ? inside : outside) += rgb[size_t(y * 32 + x) * 3 + 1];
  CHECK(inside > 0);
  CHECK(outside == 0);
}

TEST_CASE("bdpt: participating media agree with volpath") {
  // Global fog (camera and lights in it; the world's shapes keep the ray's
  // medium: MediumInterface "fog" "fog") and an interface sphere holding a
  // dense forward-scattering medium. Medium vertices, phase-function
  // connections and transmittance on every connection are exercised.
  // (A medium-TRANSITION floor with vacuum above it would make the scene
  // inconsistent: light paths and camera paths would see different media
  // on the same segment, and the integrators legitimately disagree.)
  auto scene = [](const std::string &integrator, int spp) {
    return R"(
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [0.05 0.05 0.05] "rgb sigma_s" [0.25 0.25 0.25]
MakeNamedMedium "dense" "string type" "homogeneous" "rgb sigma_a" [0.3 0.6 1.0] "rgb sigma_s" [2.5 2.5 2.5] "float g" [0.6]
LookAt 0 1.5 -5   0 0.8 0.5   0 1 0
MediumInterface "" "fog"
Camera "perspective" "float fov" [45]
Film "image" "integer xresolution" [32] "integer yresolution" [24]
Sampler "random" "integer pixelsamples" [)" +
           std::to_string(spp) + R"(]
)" + integrator + R"(
WorldBegin
MediumInterface "fog" "fog"
LightSource "point" "point from" [-1 3 -1] "rgb I" [10 10 10] "string lightgroup" "point"
LightSource "spot" "point from" [2 3 -2] "point to" [0.3 0.6 0.8] "rgb I" [30 25 20] "float coneangle" [20]
    "string lightgroup" "spot"
Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-6 0 -6  6 0 -6  6 0 3  -6 0 3]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-6 0 3  6 0 3  6 6 3  -6 6 3]
AttributeBegin
  MediumInterface "dense" "fog"
  Material ""
  Translate 0.3 0.7 0.8
  Shape "sphere" "float radius" [0.7]
AttributeEnd
WorldEnd
)";
  };
  std::vector<LightGroupImage> b = Renders(scene(R"(Integrator "bdpt" "integer maxdepth" [3])", 16), K, 600);
  std::vector<LightGroupImage> v = Renders(scene(R"(Integrator "volpath" "integer maxdepth" [3])", 32), K, 610);
  for (const char *g : {"", "point", "spot"}) {
    Agreement c = Agree(Of(b, g), Of(v, g));
    INFO("group '" << g << "': t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
    CHECK(c.meanA > 1e-3);
    CHECK(std::abs(c.t) < 6);
    CHECK(c.chi < 2);
  }
}
