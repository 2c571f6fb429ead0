// MLT: per-group buffers are unbiased estimates of each group's share (see
// the derivation in src/integrators/mlt.cpp), beauty == sum of groups,
// linearity, agreement with BDPT / path tracing, determinism.
//
// Noise: K independent renders per configuration (integrator_test_util.h);
// their spread includes the chains' correlation between pixels and the
// bootstrap normalisation's own error. Many short chains: the split of a
// chain's samples between the lights is strongly autocorrelated (a chain
// changes light only through large steps), so few long chains would give
// very noisy group buffers (not biased ones).
#include <doctest/doctest.h>

#include "integrator_test_util.h"

using namespace lsc;
using namespace lsc::test;

namespace {

std::string MLT(int mutations = 64) {
  return R"(Integrator "mlt" "integer maxdepth" [4] "integer bootstrapsamples" [20000] "integer chains" [1024]
    "integer mutationsperpixel" [)" +
         std::to_string(mutations) + "]";
}

constexpr int K = 4;  // renders per configuration; |t| < 6 (6 dof: p = 1e-3), chi < 2

}  // namespace

TEST_CASE("mlt: every group gets light, and the groups add up to a one-group render") {
  // The chains sample by the luminance of the whole path, whatever the
  // grouping: same seed, same chains, same splats split differently.
  CheckGroupsAddUpToOneGroup(ThreeLightScene(MLT(16)), 7);
}

TEST_CASE("mlt: each group buffer matches a render of that light alone") {
  CheckGroupsMatchLightsAlone(ThreeLightScene(MLT()), K);
}

TEST_CASE("mlt: scaling a light by 2 doubles its group (statistically)") {
  // The chains now sample a different target (the luminance changed), so
  // the equality holds in expectation only.
  std::string scene = ThreeLightScene(MLT());
  std::vector<LightGroupImage> base = Renders(scene, K, 300), twice = Renders(scene, K, 310, {1, 1, 2});
  Agreement c = Agree(Of(base, "area", 2.0), Of(twice, "area"));
  INFO("area doubled: t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
  Agreement other = Agree(Of(base, "sky"), Of(twice, "sky"));
  INFO("sky unchanged: t " << other.t << " chi " << other.chi);
  CHECK(std::abs(other.t) < 6);
  CHECK(other.chi < 2);
  CHECK(Agree(Of(base, "area"), Of(twice, "area")).chi > 10);
}

TEST_CASE("mlt: converges to the path tracer's image") {
  Agreement c = Agree(Of(Renders(ThreeLightScene(MLT()), K, 400)),
                      Of(Renders(ThreeLightScene(R"(Integrator "path" "integer maxdepth" [4])", 32), K, 410)));
  INFO("t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
}

TEST_CASE("mlt: same seed, same image for any thread count; --spp sets mutationsperpixel") {
  std::string scene = ThreeLightScene(MLT(16));
  LightGroupImage a = CheckDeterministicAcrossThreads(scene, 5);
  // sppOverride is the mutation count: 16 via the override == 16 in the file.
  RenderOptions o;
  o.seed = 5;
  o.halves = true;
  o.sppOverride = 16;
  LightGroupImage d = RenderText(ThreeLightScene(MLT(999)), o);
  CHECK(SameBits(a, d));
}
