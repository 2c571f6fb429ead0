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

TEST_CASE("mlt: same seed, same image for any thread count, --spp sets mutationsperpixel") {
  std::string scene = ThreeLightScene(MLT(16));
  LightGroupImage a = CheckDeterministicAcrossThreads(scene, 5);
  // sppOverride is the mutation count: 16 via the override == 16 in the file.
  CHECK(SameBits(a, RenderSeeded(ThreeLightScene(MLT(999)), 5, {}, 0, true, 16)));
}

TEST_CASE("mlt: the reported normalisation error is the spread of the image's brightness over seeds") {
  // Every mutation splats luminance 1 (a to the proposal, 1 - a to the
  // current state), so the image's mean luminance is the bootstrap's b
  // itself and varies from seed to seed exactly as b does; the render
  // reports b's relative standard error (RenderStats::imageScaleRelativeError),
  // which the halves cannot show (they share b).
  const std::string text = ThreeLightScene(
      R"(Integrator "mlt" "integer maxdepth" [4] "integer bootstrapsamples" [2000] "integer chains" [64]
    "integer mutationsperpixel" [4])",
      16, 16);
  const int n = 16;
  std::vector<double> means;
  double reported = 0;
  for (int k = 0; k < n; ++k) {
    auto desc = ParseString(text, "mlt.pbrt", ".");
    RenderOptions o;
    o.seed = 100 + uint64_t(k);
    o.quiet = true;
    RenderStats stats;
    LightGroupImage img = Render(*desc, o, &stats);
    std::vector<float> rgb = img.Combine();
    double lum = 0;
    for (size_t p = 0; p < rgb.size(); p += 3) lum += 0.212671 * rgb[p] + 0.715160 * rgb[p + 1] + 0.072169 * rgb[p + 2];
    means.push_back(lum / double(rgb.size() / 3));
    CHECK(stats.imageScaleRelativeError > 0);
    reported += stats.imageScaleRelativeError / n;
  }
  double m = 0, v = 0;
  for (double x : means) m += x / n;
  for (double x : means) v += (x - m) * (x - m) / (n - 1);
  const double measured = std::sqrt(v) / m;
  INFO("measured relative spread " << measured << ", reported " << reported);
  // n = 16: the sample standard deviation is within 0.6-1.4 of the true one
  // with probability ~0.99 (for normal errors; b's are skewed).
  CHECK(measured > 0.5 * reported);
  CHECK(measured < 2 * reported);
}

TEST_CASE("mlt: a crop window gives the full frame's image of that region (unlike pbrt-v3)") {
  // The chains sample only the crop, so the light-tracing strategies (t = 1),
  // whose importance is normalised over the whole frame, are scaled by
  // (frame pixels) / (sampled pixels); pbrt-v3 does not, and its crop is
  // darker than the same region of its own full render (README, "deliberate
  // differences"; bench_parity row refs/int-mlt-crop).
  auto cropped = [](const std::string &text, uint64_t seed0) {
    std::vector<LightGroupImage> out;
    for (int k = 0; k < K; ++k) {
      RenderOptions o;
      o.seed = seed0 + uint64_t(k);
      o.haveCrop = true;
      const float window[4] = {0.25f, 0.75f, 0.25f, 0.75f};
      for (int i = 0; i < 4; ++i) o.crop[i] = window[i];
      out.push_back(RenderText(text, o));
    }
    return out;
  };
  std::vector<LightGroupImage> m = cropped(ThreeLightScene(MLT()), 600);
  REQUIRE(m[0].Width() == 16);
  Agreement c = Agree(Of(m), Of(cropped(ThreeLightScene(R"(Integrator "path" "integer maxdepth" [4])", 32), 610)));
  INFO("crop: t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
}
