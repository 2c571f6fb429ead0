// volpath in fog: per-group buffers against renders of each light alone,
// linearity in a light's scale, beauty == sum of groups. The scene is
// integrator_test_util.h's three-light box with a scattering medium around
// everything (camera, lights and shapes outside the fog's boundary-less
// interface), so every group also gets in-scattered light.
//
// Noise: K independent renders per configuration (integrator_test_util.h):
// |t| < 6 (6 dof: p ~ 1e-3) and chi < 2 on the per-pixel means.
#include <doctest/doctest.h>

#include "integrator_test_util.h"

using namespace lsc;
using namespace lsc::test;

namespace {

constexpr int K = 4;

std::string FoggyThreeLightScene() {
  // MediumInterface before the Camera puts the camera in the fog; it stays
  // the current outside medium into the world (pbrt-v3's graphics state),
  // so lights and shapes have the fog outside as well.
  return R"(MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [0.05 0.05 0.05]
  "rgb sigma_s" [0.4 0.4 0.4] "float g" [0.3]
MediumInterface "" "fog"
)" + ThreeLightScene(R"(Integrator "volpath" "integer maxdepth" [4])", 64, 24);
}

}  // namespace

TEST_CASE("volpath: in fog, the groups add up to a one-group render") {
  CheckGroupsAddUpToOneGroup(FoggyThreeLightScene(), 7);
}

TEST_CASE("volpath: in fog, each group buffer matches a render of that light alone") {
  CheckGroupsMatchLightsAlone(FoggyThreeLightScene(), K);
}

TEST_CASE("volpath: in fog, scaling a light by 2 doubles its group (statistically)") {
  CheckLightScalesItsGroup(FoggyThreeLightScene(), K, 2, 2.f, "sky");  // light 2 = area
}
