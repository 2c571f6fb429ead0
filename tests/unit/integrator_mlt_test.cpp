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
  CheckLightScalesItsGroup(ThreeLightScene(MLT()), K, 2, 2.f, "sky");  // light 2 = area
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
  CHECK(SameBits(a, RenderSeeded(ThreeLightScene(MLT(999)), 5, {}, 0, true, 16)));
}
