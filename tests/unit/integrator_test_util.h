// Shared by the bdpt / mlt integrator tests: a small scene with three
// lights of different kinds (one group each) and noise-aware comparisons.
//
// Noise model: see Repeat() / Agree() below. A wrong attribution or a bias
// moves t by many units and chi by orders of magnitude (the tests check
// that with a deliberately wrong pairing).
#pragma once
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "render_test_util.h"

namespace lsc::test {

// A box open towards the camera: a one-sided quad area light under the
// ceiling (group "area"), a point light (group "point") and a dim constant
// infinite light seen through the opening (group "sky"); diffuse walls, a
// diffuse sphere. `integrator` is the whole Integrator directive. Light
// indices (RenderOptions::lightScale): 0 sky, 1 point, 2 area.
// `header` is inserted before WorldBegin (filter, film crop, ...).
inline std::string ThreeLightScene(const std::string &integrator, int spp = 16, int res = 32,
                                   const std::string &header = "") {
  return R"(
LookAt 0 1 -3.2  0 1 0  0 1 0
Camera "perspective" "float fov" [50]
Sampler "random" "integer pixelsamples" [)" +
         std::to_string(spp) + R"(]
Film "image" "integer xresolution" [)" +
         std::to_string(res) + R"(] "integer yresolution" [)" + std::to_string(res) + R"(]
)" + integrator + "\n" + header + R"(
WorldBegin
LightSource "infinite" "rgb L" [0.3 0.35 0.4] "string lightgroup" "sky"
LightSource "point" "rgb I" [0.8 0.5 0.3] "point from" [0.5 0.4 -0.3] "string lightgroup" "point"
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [6 6 5] "string lightgroup" "area"
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
    "point P" [-0.4 1.98 -0.4  0.4 1.98 -0.4  0.4 1.98 0.4  -0.4 1.98 0.4]
AttributeEnd
Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 0 -1.5  -1 0 1  1 0 1  1 0 -1.5]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 2 -1.5  1 2 -1.5  1 2 1  -1 2 1]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 0 1  -1 2 1  1 2 1  1 0 1]
Material "matte" "rgb Kd" [0.6 0.15 0.1]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-1 0 -1.5  -1 2 -1.5  -1 2 1  -1 0 1]
Material "matte" "rgb Kd" [0.1 0.5 0.15]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [1 0 -1.5  1 0 1  1 2 1  1 2 -1.5]
Material "matte" "rgb Kd" [0.5 0.5 0.7]
AttributeBegin
  Translate -0.3 0.35 0.2
  Shape "sphere" "float radius" [0.35]
AttributeEnd
WorldEnd
)";
}

// K independent renders (seeds seed0 .. seed0 + K - 1) of one buffer: the
// per-pixel mean over the renders, the variance of that mean, and each
// render's image mean. Repeating renders (instead of using the two halves
// of one) also captures the correlation between pixels that light tracing
// (one light subpath splats into several pixels) and Markov chains (a chain
// deposits on a whole neighbourhood) introduce: the spread of the K image
// means is measured, not derived from per-pixel variances.
struct Estimate {
  std::vector<double> mean, varOfMean, imageMeans;
};

inline int GroupIndex(const LightGroupImage &im, const std::string &name) {
  for (int g = 0; g < im.NumGroups(); ++g)
    if (im.Groups()[size_t(g)].name == name) return g;
  return -1;
}

inline std::vector<LightGroupImage> Renders(const std::string &text, int K, uint64_t seed0,
                                           const std::vector<float> &lightScale = {}) {
  std::vector<LightGroupImage> out;
  for (int k = 0; k < K; ++k) {
    RenderOptions o;
    o.seed = seed0 + uint64_t(k);
    o.lightScale = lightScale;
    out.push_back(RenderText(text, o));
  }
  return out;
}

// One buffer (group "" = the beauty) of K renders, times scale.
inline Estimate Of(const std::vector<LightGroupImage> &renders, const std::string &group = "", double scale = 1) {
  Estimate e;
  const int K = int(renders.size());
  std::vector<std::vector<float>> imgs;
  for (auto &im : renders) {
    int g = group.empty() ? -1 : GroupIndex(im, group);
    imgs.push_back(g < 0 ? im.Combine() : im.GroupRGB(g));
  }
  size_t n = imgs[0].size();
  e.mean.assign(n, 0);
  e.varOfMean.assign(n, 0);
  for (auto &im : imgs) {
    double m = 0;
    for (size_t i = 0; i < n; ++i) {
      e.mean[i] += scale * im[i] / K;
      m += scale * im[i];
    }
    e.imageMeans.push_back(m / double(n));
  }
  for (auto &im : imgs)
    for (size_t i = 0; i < n; ++i) {
      double d = scale * im[i] - e.mean[i];
      e.varOfMean[i] += d * d / (double(K - 1) * K);
    }
  return e;
}

// t: difference of the image means over its standard error measured from
// the renders' image means (Welch; ~t with 2K - 2 degrees of freedom).
// chi: pooled sum (a - b)^2 / sum (Var a + Var b) over pixels (~1; pooled
// because a per-pixel ratio with few degrees of freedom has heavy tails).
struct Agreement {
  double t = 0, chi = 0, meanA = 0, meanB = 0;
};
inline double MeanOf(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}
inline double VarOfMean(const std::vector<double> &v) {
  double m = MeanOf(v), s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? s / (double(v.size() - 1) * double(v.size())) : 0;
}
inline Agreement Agree(const Estimate &a, const Estimate &b) {
  Agreement r;
  r.meanA = MeanOf(a.imageMeans);
  r.meanB = MeanOf(b.imageMeans);
  double se = std::sqrt(VarOfMean(a.imageMeans) + VarOfMean(b.imageMeans));
  r.t = se > 0 ? (r.meanA - r.meanB) / se : 0;
  double d2 = 0, v = 0;
  for (size_t i = 0; i < a.mean.size(); ++i) {
    d2 += (a.mean[i] - b.mean[i]) * (a.mean[i] - b.mean[i]);
    v += a.varOfMean[i] + b.varOfMean[i];
  }
  r.chi = v > 0 ? d2 / v : 0;
  return r;
}

inline double MeanOf(const std::vector<float> &v) {
  double s = 0;
  for (float x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}

// One render with the two sample halves kept; threads 0 = all; sppOverride
// as --spp (-1: the file's count).
inline LightGroupImage RenderSeeded(const std::string &text, uint64_t seed, std::vector<float> lightScale = {},
                                    int threads = 0, bool halves = true, int sppOverride = -1) {
  RenderOptions o;
  o.seed = seed;
  o.halves = halves;
  o.lightScale = std::move(lightScale);
  o.nThreads = threads;
  o.sppOverride = sppOverride;
  return RenderText(text, o);
}

// Every light of `scene` (ThreeLightScene) gets light into its own group,
// and the groups add up to the render of the same scene with all lights in
// one group at the same seed. The sampling does not depend on the grouping,
// so the estimates are the same numbers, only split differently.
inline void CheckGroupsAddUpToOneGroup(const std::string &scene, uint64_t seed) {
  LightGroupImage three = RenderSeeded(scene, seed);
  std::string one = std::regex_replace(scene, std::regex("\"string lightgroup\" \"[a-z]+\""),
                                       "\"string lightgroup\" \"all\"");
  LightGroupImage single = RenderSeeded(one, seed);
  REQUIRE(three.NumGroups() == 3);
  REQUIRE(single.NumGroups() == 1);
  for (const char *g : {"sky", "point", "area"}) {
    int gi = GroupIndex(three, g);
    REQUIRE(gi >= 0);
    CHECK_MESSAGE(MeanOf(three.GroupRGB(gi)) > 1e-3, g);
  }
  std::vector<float> sum = single.GroupRGB(0), beauty = three.Combine();
  double maxRel = 0;
  for (size_t i = 0; i < sum.size(); ++i)
    maxRel = std::max(maxRel, std::abs(double(sum[i]) - beauty[i]) / (std::abs(double(sum[i])) + 1e-4));
  CHECK(maxRel < 1e-4);
}

// Each group buffer of K renders (seeds 100..) agrees with K renders of
// that light alone (the others scaled to 0; seeds 200 + 10 i ..): |t| < 6,
// chi < 2 and chi > minChi; and a wrong pairing (the "point" buffer against
// the "area" light alone) is far outside those bounds (chi > 10).
inline void CheckGroupsMatchLightsAlone(const std::string &scene, int K, double minChi = 0) {
  std::vector<LightGroupImage> all = Renders(scene, K, 100);
  const char *names[3] = {"sky", "point", "area"};  // light order in ThreeLightScene
  Estimate lastAlone;
  for (int i = 0; i < 3; ++i) {
    std::vector<float> scale(3, 0.f);
    scale[size_t(i)] = 1;
    Estimate alone = Of(Renders(scene, K, 200 + 10 * uint64_t(i), scale));
    Agreement c = Agree(Of(all, names[i]), alone);
    INFO(std::string(names[i]) << ": t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
    CHECK(std::abs(c.t) < 6);
    CHECK(c.chi < 2);
    CHECK(c.chi > minChi);
    lastAlone = alone;
  }
  Agreement wrong = Agree(Of(all, "point"), lastAlone);
  CHECK(wrong.chi > 10);
}

// Scaling light `light` (ThreeLightScene order) by `factor` multiplies its
// group by `factor` in expectation, for integrators whose random choices
// follow the light powers (so only statistically): K renders at seeds
// 300.. and 310..; |t| < 6 and chi < 2, the unscaled group against the
// scaled one is far off (chi > 10, sensitivity), and group `unchanged`
// (when given) keeps its value.
inline void CheckLightScalesItsGroup(const std::string &scene, int K, int light, float factor,
                                     const std::string &unchanged = "") {
  const char *names[3] = {"sky", "point", "area"};
  std::vector<float> scale(3, 1.f);
  scale[size_t(light)] = factor;
  const std::string group = names[light];
  std::vector<LightGroupImage> base = Renders(scene, K, 300), scaled = Renders(scene, K, 310, scale);
  Agreement c = Agree(Of(base, group, factor), Of(scaled, group));
  INFO(group << " scaled by " << factor << ": t " << c.t << " chi " << c.chi << " means " << c.meanA << " "
             << c.meanB);
  CHECK(std::abs(c.t) < 6);
  CHECK(c.chi < 2);
  if (!unchanged.empty()) {
    Agreement other = Agree(Of(base, unchanged), Of(scaled, unchanged));
    INFO(unchanged << " unchanged: t " << other.t << " chi " << other.chi);
    CHECK(std::abs(other.t) < 6);
    CHECK(other.chi < 2);
  }
  CHECK(Agree(Of(base, group), Of(scaled, group)).chi > 10);
}

// Same seed, same bits with 1 and 2 threads; another seed, another image.
// Returns the 1-thread render.
inline LightGroupImage CheckDeterministicAcrossThreads(const std::string &scene, uint64_t seed) {
  LightGroupImage a = RenderSeeded(scene, seed, {}, 1), b = RenderSeeded(scene, seed, {}, 2),
                  c = RenderSeeded(scene, seed + 1, {}, 2);
  CHECK(SameBits(a, b));
  CHECK_FALSE(SameBits(a, c));
  return a;
}

}  // namespace lsc::test
