// SPPM: convergence to the path tracer, light-group invariants (beauty ==
// sum of groups, group buffer == that light alone, linearity), halves and
// determinism. See the estimator notes in src/integrators/sppm.cpp.
//
// Noise-aware statistic (integrator_test_util.h, Agree): K renders with
// independent seeds per configuration; per pixel, the variance of the mean
// over the K renders is measured from their spread (so it includes the
// correlation between neighbouring pixels that share photons). chi = pooled
// sum over pixels of (mean_a - mean_b)^2 / sum (Var a + Var b): about 1 when
// both converge to the same image, and t = difference of the image means
// over its standard error. SPPM is consistent, not unbiased: its kernel blur
// is a bias that the seed-to-seed spread does not contain. Near edges and
// corners the search disk reaches past the surface, where no photons land,
// so SPPM comes out slightly darker there (pbrt-v3's does too): measured
// against the path tracer on this scene at 32 iterations, chi is about 1.5
// for an initial radius 0.05, 1.35 for 0.03 and 1.2 for 0.02 (it does not
// fall with more iterations at this image size, because the noise falls as
// fast as the blur). The tests use radius 0.02, so the bounds below say that
// the blur bias is under the noise of K renders; larger radii would need a
// bias term in the bound.
#include <doctest/doctest.h>

#include "integrator_test_util.h"

using namespace lsc;
using namespace lsc::test;

namespace {

std::string SPPM(int iterations = 32, int maxDepth = 4, int photons = 4096, const char *radius = "0.02") {
  return R"(Integrator "sppm" "integer maxdepth" [)" + std::to_string(maxDepth) + R"(] "integer iterations" [)" +
         std::to_string(iterations) + R"(] "float radius" [)" + radius + R"(] "integer photonsperiteration" [)" +
         std::to_string(photons) + "]";
}

constexpr int K = 4;  // renders per configuration; |t| < 6 (6 dof: p ~ 1e-3), chi < 2

double MaxRelDiff(const std::vector<float> &a, const std::vector<float> &b, double scaleB = 1) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::abs(double(a[i]) - scaleB * b[i]) / (std::abs(double(a[i])) + 1e-4));
  return m;
}

}  // namespace

TEST_CASE("sppm: converges to the path tracer's image") {
  // maxdepth 4 for both: SPPM's camera path ends at the first diffuse
  // vertex, its photons carry the remaining bounces.
  Estimate sppm = Of(Renders(ThreeLightScene(SPPM()), K, 400));
  Agreement c = Agree(sppm, Of(Renders(ThreeLightScene(R"(Integrator "path" "integer maxdepth" [4])", 32), K, 410)));
  MESSAGE("sppm vs path: t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
  // Sensitivity: the path tracer without indirect light (about 5% of the
  // image mean here) is far away in the image mean (|t| ~ 80; per pixel the
  // indirect share is small against the pixel noise, so chi only ~ 6).
  Agreement direct =
      Agree(sppm, Of(Renders(ThreeLightScene(R"(Integrator "path" "integer maxdepth" [1])", 32), K, 420)));
  MESSAGE("sppm vs path without indirect light: t " << direct.t << " chi " << direct.chi);
  CHECK(std::abs(direct.t) > 20);
}

TEST_CASE("sppm: every group gets light, and the groups add up to a one-group render") {
  // Light choice (by power), photon paths and radii do not depend on the
  // grouping: same seed, same numbers, split differently.
  CheckGroupsAddUpToOneGroup(ThreeLightScene(SPPM(8)), 7);
}

TEST_CASE("sppm: scaling every light by 2 doubles every group exactly") {
  // The radius sequence depends on photon counts only, and the light
  // choice on relative powers: doubling all lights (exact in floating
  // point) keeps every photon, visible point and radius, and doubles every
  // contribution.
  std::string scene = ThreeLightScene(SPPM(8));
  LightGroupImage base = RenderSeeded(scene, 9), twice = RenderSeeded(scene, 9, {2, 2, 2});
  REQUIRE(base.NumGroups() == twice.NumGroups());
  for (int g = 0; g < base.NumGroups(); ++g) CHECK(MaxRelDiff(twice.GroupRGB(g), base.GroupRGB(g), 2.0) < 1e-6);
}

TEST_CASE("sppm: each group buffer matches a render of that light alone") {
  // |t| < 6 and chi < 2 per group; a wrong pairing (sensitivity) has chi > 10.
  CheckGroupsMatchLightsAlone(ThreeLightScene(SPPM()), K);
}

TEST_CASE("sppm: scaling one light by 3 triples its group (statistically)") {
  // The light choice follows the new powers, so other photons are shot:
  // equality in expectation only.
  CheckLightScalesItsGroup(ThreeLightScene(SPPM()), K, 2, 3.f, "sky");  // light 2 = area
}

TEST_CASE("sppm: the two halves are consistent estimates, and halves do not change the image") {
  std::string scene = ThreeLightScene(SPPM(16));
  LightGroupImage withHalves = RenderSeeded(scene, 11, {}, 0, true), without = RenderSeeded(scene, 11, {}, 0, false);
  REQUIRE(withHalves.NumHalves() == 2);
  CHECK(MaxRelDiff(withHalves.Combine(), without.Combine()) < 1e-4);
  // Each half holds half of the iterations (even / odd).
  CHECK(withHalves.Weight(0)[0] == doctest::Approx(8));
  CHECK(withHalves.Weight(1)[0] == doctest::Approx(8));
  // Same expectation: d_k = mean(half 0) - mean(half 1) of K renders, t =
  // mean(d) / its standard error from the spread of d (~t, K - 1 dof).
  std::vector<double> d;
  for (int k = 0; k < K; ++k) {
    LightGroupImage im = RenderSeeded(scene, 500 + uint64_t(k));
    d.push_back(MeanOf(im.Combine({}, 0)) - MeanOf(im.Combine({}, 1)));
  }
  const double se = std::sqrt(VarOfMean(d)), t = MeanOf(d) / se;
  MESSAGE("half 0 - half 1: mean " << MeanOf(d) << " se " << se << " t " << t);
  REQUIRE(std::isfinite(t));
  CHECK(std::abs(t) < 8);  // t with 3 dof exceeds 8 with probability 0.004
}

TEST_CASE("sppm: same seed, same image for any thread count, and --spp sets iterations") {
  std::string scene = ThreeLightScene(SPPM(8));
  LightGroupImage a = CheckDeterministicAcrossThreads(scene, 5);
  // sppOverride is the iteration count: 8 via the override == 8 in the file.
  CHECK(SameBits(a, RenderSeeded(ThreeLightScene(SPPM(999)), 5, {}, 0, true, 8)));
}

TEST_CASE("sppm: photons gathered in several batches give the single-batch image") {
  // Hits are gathered in batches of about 2^20 / maxdepth photons: 16384
  // photons are one batch at maxdepth 40 and four at maxdepth 300. With
  // albedo <= 0.6 and Russian roulette no photon lives 40 bounces (p ~
  // 0.6^40), and camera paths end at the first diffuse hit, so both render the
  // same paths; only the order of the floating-point sums differs.
  LightGroupImage one = RenderSeeded(ThreeLightScene(SPPM(4, 40, 16384)), 3),
                  four = RenderSeeded(ThreeLightScene(SPPM(4, 300, 16384)), 3);
  CHECK(MaxRelDiff(one.Combine(), four.Combine()) < 1e-4);
  CHECK_FALSE(SameBits(one, four));  // the batches were really summed separately
}

TEST_CASE("sppm: bad parameters are reported, not fatal") {
  auto desc = ParseScene(ThreeLightScene(R"(Integrator "sppm" "integer iterations" [0] "float radius" [-1]
    "integer maxdepth" [0] "integer photonsperiteration" [256])",
                                         1, 8));
  RenderOptions o;
  o.quiet = true;
  RenderStats stats;
  LightGroupImage img = Render(*desc, o, &stats);
  CHECK(stats.warnings >= 3);  // iterations, radius, maxdepth
  CHECK(img.Width() == 8);
  CHECK(MeanOf(img.Combine()) > 0);
}

TEST_CASE("sppm and mlt: the image records iterations / mutations per pixel as its samples per pixel") {
  // Written to the EXR as lsc:spp, the weight when independent renders are merged.
  CHECK(RenderSeeded(ThreeLightScene(SPPM(8)), 1).samplesPerPixel == 8);
  CHECK(RenderSeeded(ThreeLightScene(R"(Integrator "mlt" "integer maxdepth" [3] "integer bootstrapsamples" [1000]
    "integer chains" [64] "integer mutationsperpixel" [3])"), 1).samplesPerPixel == 3);
  CHECK(RenderSeeded(ThreeLightScene(R"(Integrator "path")", 5), 1).samplesPerPixel == 5);
}
