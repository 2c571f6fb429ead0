// The film's two half-sample sets must each be an unbiased estimate whose
// difference measures noise only: the LSC's noise floor and its noise-aware
// check (lsc/scale_problem.h) rely on it.
//
// Statistic: for a sampler, render the scene twice with independent seeds
// (X1, X2, halves on) and compare
//   h = mean over pixels and channels of (A - B)^2   (half A vs half B of X1)
//   f = mean of (X1 - X2)^2                          (two independent full renders)
// Independent halves of n/2 samples give E[h] = 2 var(n/2) and E[f] = 2 var(n),
// so h / f = var(n/2) / var(n): 2 for random sampling; for stratified and
// low-discrepancy samplers more (they converge faster than 1/n; a variance
// falling as n^-3, smooth integrands with a (0,2)-sequence, gives 8).
// A split that is not a pair of equally good sample sets makes the halves
// differ systematically at every edge. Measured on this scene at 16 spp
// (block split / index-parity split, which the film used before):
//   random 2.0 / 2.3, stratified 7.2 / 6.6, halton 3.7 / 12.0,
//   sobol 7.5 / 6.6, 02sequence 8.7 / 8.8, maxmindist 10.8 / 10.9.
// (For the (0,2)-sequences the parity split happens to be a good split too;
// for halton it is not: on scenes/simple at 64 spp the parity halves gave a
// noise floor 60x the true error.) Bounds: random 1.5..3 (theory 2), halton
// 1..6 (the regression), the others 1..16 (sanity: unbiased halves whose
// difference is of the order of the noise).
#include <doctest/doctest.h>

#include <string>

#include "render_test_util.h"

using namespace lsc;
using namespace lsc::test;

namespace {

// Sharp edges everywhere: a checkerboard floor and a sphere silhouette under
// a point light and a small area light.
std::string EdgeScene(const std::string &sampler) {
  return R"(
LookAt 0 2 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" 40
Film "image" "integer xresolution" 32 "integer yresolution" 24
Sampler ")" + sampler + R"(" "integer pixelsamples" 16
Integrator "path" "integer maxdepth" 2
WorldBegin
LightSource "point" "point from" [2 4 -2] "rgb I" [10 10 10]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate -1.5 3 0
  Shape "sphere" "float radius" 0.3
AttributeEnd
Texture "checks" "spectrum" "checkerboard" "float uscale" 8 "float vscale" 8
    "rgb tex1" [0.9 0.9 0.9] "rgb tex2" [0.05 0.05 0.05]
Material "matte" "texture Kd" "checks"
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
    "point P" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "float uv" [0 0 1 0 1 1 0 1]
Material "matte" "rgb Kd" [0.6 0.3 0.2]
Translate 0 0.6 0
Shape "sphere" "float radius" 0.6
WorldEnd
)";
}

double MeanSquaredDifference(const std::vector<float> &a, const std::vector<float> &b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return s / double(a.size());
}

}  // namespace

TEST_CASE("render: the two half-sample sets differ by noise only, for every sampler") {
  for (const char *sampler : {"random", "stratified", "halton", "sobol", "02sequence", "maxmindist"}) {
    CAPTURE(sampler);
    RenderOptions o;
    o.halves = true;
    o.seed = 1;
    LightGroupImage x1 = RenderText(EdgeScene(sampler), o);
    o.seed = 2;
    LightGroupImage x2 = RenderText(EdgeScene(sampler), o);
    REQUIRE(x1.NumHalves() == 2);
    std::vector<float> a = x1.Combine({}, 0), b = x1.Combine({}, 1);
    double h = MeanSquaredDifference(a, b);
    double f = MeanSquaredDifference(x1.Combine(), x2.Combine());
    MESSAGE(sampler << ": half-vs-half " << h << ", full-vs-full " << f << ", ratio " << h / f);
    REQUIRE(f > 0);
    const std::string name = sampler;
    const double lo = name == "random" ? 1.5 : 1.0, hi = name == "random" ? 3.0 : name == "halton" ? 6.0 : 16.0;
    CHECK(h / f >= lo);
    CHECK(h / f <= hi);
  }
}
