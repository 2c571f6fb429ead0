// Light groups: naming/membership, beauty == sum of groups, and each group
// buffer equals (statistically) a render in which only that group's lights
// emit. The noise bound is measured, not assumed: the per-pixel variance of
// each render is estimated from its two half-sample images,
// Var(mean) ~ (h0 - h1)^2 / 4, and the difference D of two independent
// renders is tested with (a) z = sum D / sqrt(sum Var D), |z| < 5, and (b)
// the pooled ratio sum D^2 / sum Var D, which is ~1 for matching images
// (here < 2; a wrong group assignment makes it orders of magnitude larger).
// (Pooled, because a per-pixel ratio with a one-degree-of-freedom variance
// estimate has no finite mean.)
#include <doctest/doctest.h>

#include "render_test_util.h"
#include "scene/light_groups.h"

using namespace lsc;

static const char *kGroupsScene = R"(
LookAt 0 3 -6  0 0.5 0  0 1 0
Camera "perspective" "float fov" [45]
Sampler "random" "integer pixelsamples" [32]
Film "image" "integer xresolution" [32] "integer yresolution" [24]
Integrator "path" "integer maxdepth" [3]
WorldBegin
LightSource "point" "rgb I" [4 1 1] "point from" [-1.5 2 0] "string lightgroup" "pair"
LightSource "point" "rgb I" [1 4 1] "point from" [1.5 2 0] "string lightgroup" "pair"
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [2 2 6]
  Translate 0 2.5 1
  Rotate 90 1 0 0
  Shape "disk" "float radius" [0.5]
AttributeEnd
Material "matte" "rgb Kd" [0.7 0.7 0.7]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]
Shape "sphere" "float radius" [0.6]
WorldEnd
)";

struct NoiseCompare {
  double z = 0, chi = 0;
};

// Compares the rgb image `a` (variance estimated from halves of ia) with `b`.
static NoiseCompare Compare(const std::vector<float> &a, const LightGroupImage &ia, int groupA,
                            const std::vector<float> &b, const LightGroupImage &ib, int groupB) {
  auto var = [](const LightGroupImage &im, int g) {
    std::vector<float> h0 = g < 0 ? im.Combine({}, 0) : im.GroupRGB(g, 0);
    std::vector<float> h1 = g < 0 ? im.Combine({}, 1) : im.GroupRGB(g, 1);
    std::vector<double> v(h0.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = double(h0[i] - h1[i]) * (h0[i] - h1[i]) / 4;
    return v;
  };
  std::vector<double> va = var(ia, groupA), vb = var(ib, groupB);
  double sumD = 0, sumV = 0, sumD2 = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double d = double(a[i]) - b[i], v = va[i] + vb[i];
    sumD += d;
    sumD2 += d * d;
    sumV += v;
  }
  NoiseCompare c;
  c.z = sumV > 0 ? sumD / std::sqrt(sumV) : 0;
  c.chi = sumV > 0 ? sumD2 / sumV : 0;
  return c;
}

TEST_CASE("render: light groups are named and assigned like the contract says") {
  auto desc = test::ParseScene(kGroupsScene);
  std::vector<LightGroup> groups = BuildLightGroups(*desc);
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].name == "pair");
  CHECK(groups[0].lights == std::vector<int>{0, 1});
  CHECK(groups[1].name.rfind("light2_test_L", 0) == 0);
  CHECK(groups[1].lights == std::vector<int>{2});
  CHECK(ChannelSafeName("a.b c/d") == "a_b_c_d");
}

TEST_CASE("render: beauty is the sum of groups, each group matches a render of its lights alone") {
  auto desc = test::ParseScene(kGroupsScene);
  RenderOptions o;
  o.quiet = true;
  o.halves = true;
  o.seed = 1;
  LightGroupImage all = Render(*desc, o);
  REQUIRE(all.NumGroups() == 2);
  REQUIRE(all.NumHalves() == 2);

  std::vector<float> beauty = all.Combine();
  std::vector<float> g0 = all.GroupRGB(0), g1 = all.GroupRGB(1);
  for (size_t i = 0; i < beauty.size(); ++i) CHECK(beauty[i] == doctest::Approx(g0[i] + g1[i]).epsilon(1e-5));
  // Both groups really contribute.
  double s0 = 0, s1 = 0;
  for (size_t i = 0; i < g0.size(); ++i) { s0 += g0[i]; s1 += g1[i]; }
  CHECK(s0 > 0.01 * double(g0.size()) * 0.01);
  CHECK(s1 > 0.01 * double(g1.size()) * 0.01);

  // Only the "pair" lights, and only the disk light (independent seeds).
  o.seed = 2;
  o.lightScale = {1, 1, 0};
  LightGroupImage pairOnly = Render(*desc, o);
  o.seed = 3;
  o.lightScale = {0, 0, 1};
  LightGroupImage diskOnly = Render(*desc, o);

  NoiseCompare c0 = Compare(g0, all, 0, pairOnly.Combine(), pairOnly, -1);
  NoiseCompare c1 = Compare(g1, all, 1, diskOnly.Combine(), diskOnly, -1);
  INFO("pair z " << c0.z << " chi " << c0.chi << "; disk z " << c1.z << " chi " << c1.chi);
  CHECK(std::abs(c0.z) < 5);
  CHECK(std::abs(c1.z) < 5);
  CHECK(c0.chi < 2);
  CHECK(c1.chi < 2);
  CHECK(c0.chi > 0.5);
  CHECK(c1.chi > 0.5);
  // The comparison is sensitive: the wrong group does not match.
  NoiseCompare wrong = Compare(g0, all, 0, diskOnly.Combine(), diskOnly, -1);
  CHECK(wrong.chi > 10);
}
