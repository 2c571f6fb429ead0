// The light BVH ("string lightsamplestrategy" "bvh", integrator/light_bvh.h):
// its pmf is a distribution, sampling follows it, it is zero only where a
// light cannot contribute, and renders with it equal the pbrt-v3 strategies'
// per light group in expectation.
//
// Statistics. Frequencies: Pearson's chi-square over the lights (lights
// expected fewer than 5 times pooled into one bin) against its 0.999
// quantile (Wilson-Hilferty). Renders: K independent seeds per strategy,
// integrator_test_util.h's Agree() per group: |t| < 6 on the image means
// (2K - 2 = 10 dof: p ~ 1e-4 per group) and the pooled per-pixel chi < 2; a
// light scaled by 1.25 in one of them is caught (chi > 10).
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "integrator/integrator.h"
#include "integrator/light_bvh.h"
#include "integrator_test_util.h"
#include "light/light.h"
#include "sampler/rng.h"
#include "scene/build_context.h"
#include "scene/scene_builder.h"

using namespace lsc;
using namespace lsc::test;

namespace {

// A room (floor, back wall, ceiling) lit by every kind of bounded light in
// assorted positions and orientations, plus a sky and a sun: 8 points, 6
// spots, 12 one-sided quads (2 triangles each) facing down, up, sideways
// and at angles, 3 two-sided quads, 3 spheres, an infinite and a distant
// light; each light directive is its own group ("l<k>").
std::string ManyLightScene(const std::string &integrator, int spp = 64, int res = 16) {
  std::ostringstream s;
  s << "LookAt 0 1.6 -4.5  0 1.2 0  0 1 0\nCamera \"perspective\" \"float fov\" [55]\n"
    << "Sampler \"random\" \"integer pixelsamples\" [" << spp << "]\n"
    << "Film \"image\" \"integer xresolution\" [" << res << "] \"integer yresolution\" [" << res << "]\n"
    << integrator << "\nWorldBegin\n";
  int k = 0;
  auto group = [&] { return " \"string lightgroup\" \"l" + std::to_string(k++) + "\""; };
  s << "LightSource \"infinite\" \"rgb L\" [0.05 0.06 0.08]" << group() << "\n";
  s << "LightSource \"distant\" \"point from\" [1 3 -1] \"point to\" [0 0 0] \"rgb L\" [0.3 0.3 0.25]" << group()
    << "\n";
  RNG rng(7);
  auto U = [&](float a, float b) { return a + (b - a) * rng.UniformFloat(); };
  for (int i = 0; i < 8; ++i)
    s << "LightSource \"point\" \"rgb I\" [" << U(0.1f, 0.6f) << " 0.3 0.2] \"point from\" [" << U(-2.5f, 2.5f) << " "
      << U(0.2f, 2.8f) << " " << U(-1, 2.5f) << "]" << group() << "\n";
  for (int i = 0; i < 6; ++i)
    s << "LightSource \"spot\" \"rgb I\" [2 2 1.5] \"float coneangle\" [" << U(10, 40) << "] \"float conedeltaangle\" ["
      << U(0, 8) << "] \"point from\" [" << U(-2, 2) << " 2.8 " << U(-1, 2) << "] \"point to\" [" << U(-2.5f, 2.5f)
      << " 0 " << U(-1, 3) << "]" << group() << "\n";
  auto quad = [&](bool twoSided) {
    // A 0.4 x 0.4 square about a random centre with normal (sin t cos p, cos t, sin t sin p).
    float cx = U(-2.2f, 2.2f), cy = U(0.3f, 2.7f), cz = U(-0.8f, 2.2f);
    float t = U(0, Pi), p = U(0, 2 * Pi);
    Vec3f n(std::sin(t) * std::cos(p), std::cos(t), std::sin(t) * std::sin(p)), a, b;
    CoordinateSystem(n, &a, &b);
    a = a * 0.2f;
    b = b * 0.2f;
    Vec3f c(cx, cy, cz), q[4] = {c - a - b, c + a - b, c + a + b, c - a + b};
    s << "AttributeBegin\n  AreaLightSource \"diffuse\" \"rgb L\" [" << U(1, 4) << " 2 1.5]"
      << (twoSided ? " \"bool twosided\" true" : "") << group()
      << "\n  Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point P\" [";
    // Winding (a, b) gives the geometric normal Cross(a, b) = n.
    for (auto &v : q) s << v.x << " " << v.y << " " << v.z << " ";
    s << "]\nAttributeEnd\n";
  };
  for (int i = 0; i < 12; ++i) quad(false);
  for (int i = 0; i < 3; ++i) quad(true);
  for (int i = 0; i < 3; ++i)
    s << "AttributeBegin\n  AreaLightSource \"diffuse\" \"rgb L\" [3 3 4]" << group() << "\n  Translate " << U(-2, 2)
      << " " << U(0.5f, 2.5f) << " " << U(0, 2) << "\n  Shape \"sphere\" \"float radius\" [0.1]\nAttributeEnd\n";
  s << R"(Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-3 0 -2  -3 0 3  3 0 3  3 0 -2]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-3 0 3  -3 3 3  3 3 3  3 0 3]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-3 3 -2  3 3 -2  3 3 3  -3 3 3]
Material "matte" "rgb Kd" [0.3 0.5 0.7]
AttributeBegin
  Translate 0.4 0.5 0.8
  Shape "sphere" "float radius" [0.5]
AttributeEnd
WorldEnd
)";
  return s.str();
}

constexpr int kManyDirectives = 2 + 8 + 6 + 12 + 3 + 3;      // light directives = groups
constexpr int kManyLights = 2 + 8 + 6 + 2 * 12 + 2 * 3 + 3;  // Light objects (a quad is two)

struct Built {
  std::unique_ptr<SceneDescription> desc;
  std::unique_ptr<Scene> scene;
};
Built Build(const std::string &text) {
  Built b;
  b.desc = ParseScene(text);
  BuildOptions bo;
  bo.quiet = true;
  b.scene = BuildScene(*b.desc, bo);
  REQUIRE(b.scene);
  return b;
}

Vec3f RandomDirection(RNG &rng) {
  float z = 1 - 2 * rng.UniformFloat(), r = std::sqrt(std::max(0.f, 1 - z * z)), phi = 2 * Pi * rng.UniformFloat();
  return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

// Query points: inside the room and around it (some beyond every light's
// bounds), with a random unit normal, or none (a medium point) for a
// quarter; half of them also with a random horizon (a reflecting surface).
struct Query {
  Vec3f p, n, h;
};
std::vector<Query> Queries(int count, uint64_t seed) {
  RNG rng(seed);
  std::vector<Query> q;
  for (int i = 0; i < count; ++i) {
    Vec3f p(-4 + 8 * rng.UniformFloat(), -0.5f + 4 * rng.UniformFloat(), -3 + 7 * rng.UniformFloat());
    Vec3f n = (i % 4 == 3) ? Vec3f(0, 0, 0) : RandomDirection(rng);
    Vec3f h = (i % 4 == 1 || i % 4 == 2) ? RandomDirection(rng) : Vec3f(0, 0, 0);
    q.push_back({p, n, h});
  }
  return q;
}

// 0.999 quantile of chi-square with dof degrees of freedom (Wilson-Hilferty).
double ChiSquare999(int dof) {
  double d = dof, z = 3.090;
  double c = 1 - 2 / (9 * d) + z * std::sqrt(2 / (9 * d));
  return d * c * c * c;
}

}  // namespace

TEST_CASE("light bvh: every kind of light is bounded except the sky and the sun") {
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  REQUIRE(int(b.scene->lights.size()) == kManyLights);
  LightBVH bvh(b.scene->lights);
  CHECK(bvh.NumUnbounded() == 2);
  CHECK(bvh.NumBounded() == kManyLights - 2);
  // A binary tree above clusters of at most 8 lights (LightBVH::kClusterSize):
  // 2 c - 1 nodes for c clusters, at least n / 8 of them.
  CHECK(bvh.NumNodes() % 2 == 1);
  CHECK((bvh.NumNodes() + 1) / 2 >= (bvh.NumBounded() + LightBVH::kClusterSize - 1) / LightBVH::kClusterSize);
  CHECK(bvh.NumNodes() < bvh.NumBounded());
}

TEST_CASE("light bvh: the pmf sums to 1 over the lights (less the no-light share), Sample's pmf is Pmf's") {
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  const Scene &scene = *b.scene;
  LightBVH bvh(scene.lights);
  RNG rng(11);
  int culledPairs = 0, nulls = 0, draws = 0;
  double deficit = 0;
  for (const Query &q : Queries(300, 3)) {
    double sum = 0;
    for (const auto &l : scene.lights) {
      float pmf = bvh.Pmf(q.p, q.n, *l, q.h);
      CHECK(pmf >= 0);
      culledPairs += pmf == 0;
      sum += pmf;
    }
    // Where a node's bound is looser than its children's the walk can end
    // on two zero-importance children and choose no light (the lights
    // there cannot contribute, so the estimate stays unbiased); NoLightProbability
    // is that share, and Sample returns null that often (next test).
    CHECK(sum + bvh.NoLightProbability(q.p, q.n, q.h) == doctest::Approx(1).epsilon(1e-5));
    deficit += 1 - sum;
    for (int k = 0; k < 20; ++k, ++draws) {
      SampledLight s = bvh.Sample(q.p, q.n, rng.UniformFloat(), q.h);
      if (!s.light) {
        ++nulls;
        continue;
      }
      CHECK(s.pmf == doctest::Approx(bvh.Pmf(q.p, q.n, *s.light, q.h)).epsilon(1e-5));
      CHECK(scene.lights[size_t(s.index)].get() == s.light);
    }
  }
  MESSAGE("mean no-light share " << deficit / 300 << ", draws without a light " << nulls << " of " << draws);
  // The orientation bounds do remove lights somewhere (one-sided quads seen
  // from behind, points outside spot cones); without that this test would
  // not tell a BVH from a power distribution.
  CHECK(culledPairs > 300);
}

// Pearson's chi-square of `count` against `expected` (bins expected fewer
// than 5 times pooled; bins expected never must stay empty), the statistic
// and its number of bins.
std::pair<double, int> ChiSquare(const std::vector<double> &expected, const std::vector<double> &count) {
  double chi2 = 0, pooledE = 0, pooledC = 0;
  int bins = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] == 0) {
      CHECK(count[i] == 0);  // probability 0: never drawn
      continue;
    }
    if (expected[i] < 5) {
      pooledE += expected[i];
      pooledC += count[i];
      continue;
    }
    chi2 += (count[i] - expected[i]) * (count[i] - expected[i]) / expected[i];
    ++bins;
  }
  if (pooledE > 0) {
    chi2 += (pooledC - pooledE) * (pooledC - pooledE) / pooledE;
    ++bins;
  }
  return {chi2, bins};
}

TEST_CASE("light bvh: sampled frequencies match Pmf (chi-square, 0.999 quantile), the BVH and the strategy") {
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  const Scene &scene = *b.scene;
  LightBVH bvh(scene.lights);
  // The strategy is the BVH behind LightDistribution.
  LightDistribution strategy(scene, "bvh", *scene.ctx, SourceSpan{});
  std::map<const Light *, int> index;
  for (size_t i = 0; i < scene.lights.size(); ++i) index[scene.lights[i].get()] = int(i);
  const int N = 200000;
  RNG rng(5);
  for (int which = 0; which < 2; ++which)
    for (const Query &q : Queries(8, 21)) {
      // One bin per light and a last one for "no light".
      const size_t nl = scene.lights.size();
      std::vector<double> expected(nl + 1), count(nl + 1, 0);
      double sum = 0;
      for (size_t i = 0; i < nl; ++i) {
        const Light &l = *scene.lights[i];
        expected[i] = N * double(which ? strategy.Pmf(q.p, q.n, l, q.h) : bvh.Pmf(q.p, q.n, l, q.h));
        sum += expected[i];
      }
      expected[nl] = std::max(0.0, N - sum);
      if (which == 0) CHECK(std::abs(expected[nl] - N * double(bvh.NoLightProbability(q.p, q.n, q.h))) < 1);
      for (int k = 0; k < N; ++k) {
        SampledLight s = which ? strategy.Sample(q.p, q.n, rng.UniformFloat(), q.h)
                               : bvh.Sample(q.p, q.n, rng.UniformFloat(), q.h);
        count[s.light ? size_t(index[s.light]) : nl] += 1;
      }
      if (expected[nl] < 1e-3 * N && count[nl] == 0) expected[nl] = 0;  // rounding of the sum, not a share
      auto [chi2, bins] = ChiSquare(expected, count);
      const std::string what = which ? "strategy" : "bvh";
      INFO(what << " at " << q.p.x << " " << q.p.y << " " << q.p.z << ": chi2 " << chi2 << " over " << bins << " bins");
      REQUIRE(bins >= 2);
      CHECK(chi2 < ChiSquare999(bins - 1));
    }
}

TEST_CASE("light bvh: a light that can light a point has pmf > 0 there (behind a one-sided light: 0)") {
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  const Scene &scene = *b.scene;
  LightBVH bvh(scene.lights);
  RNG rng(17);
  int contributing = 0, zeroBehind = 0;
  for (const Query &q : Queries(400, 9)) {
    Interaction ref;
    ref.p = q.p;
    ref.n = q.n;
    for (const auto &l : scene.lights) {
      bool canLight = false;
      for (int k = 0; k < 16 && !canLight; ++k) {
        Vec3f wi;
        float pdf = 0;
        VisibilityTester vis;
        Spectrum Li = l->Sample_Li(ref, Vec2f(rng.UniformFloat(), rng.UniformFloat()), &wi, &pdf, &vis);
        bool faces = q.n.x == 0 && q.n.y == 0 && q.n.z == 0 ? true : AbsDot(wi, q.n) > 0;
        bool above = q.h.x == 0 && q.h.y == 0 && q.h.z == 0 ? true : Dot(wi, q.h) > 0;  // a reflecting BSDF
        canLight = pdf > 0 && !Li.IsBlack() && faces && above;
      }
      float pmf = bvh.Pmf(q.p, q.n, *l, q.h);
      if (canLight) {
        ++contributing;
        CHECK_MESSAGE(pmf > 0, "a light that reaches (" << q.p.x << ", " << q.p.y << ", " << q.p.z << ") has pmf 0");
      } else if (pmf == 0) {
        ++zeroBehind;
      }
    }
  }
  CHECK(contributing > 1000);
  CHECK(zeroBehind > 100);

  // One one-sided quad facing down at y = 2 (and a point light so that
  // something is always sampled): below it has probability, above none.
  Built one = Build(R"(
LookAt 0 1 -3  0 1 0  0 1 0
Camera "perspective"
Sampler "random" "integer pixelsamples" [1]
Film "image" "integer xresolution" [4] "integer yresolution" [4]
WorldBegin
LightSource "point" "rgb I" [1 1 1] "point from" [3 1 0]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [5 5 5]
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-0.5 2 -0.5  0.5 2 -0.5  0.5 2 0.5  -0.5 2 0.5]
AttributeEnd
WorldEnd
)");
  REQUIRE(one.scene->lights.size() == 3);
  LightBVH small(one.scene->lights);
  const Light *pointLight = nullptr, *triLight = nullptr;
  for (const auto &l : one.scene->lights) (IsDeltaLight(l->flags) ? pointLight : triLight) = l.get();
  const Light &tri = *triLight;  // one of the quad's two triangles
  for (float x : {-3.f, 0.f, 0.3f, 4.f})
    for (Vec3f n : {Vec3f(0, 1, 0), Vec3f(0, 0, 0), Normalize(Vec3f(1, 1, 0))}) {
      CHECK(small.Pmf(Vec3f(x, 1.5f, 0), n, tri) > 0);   // below: lit
      CHECK(small.Pmf(Vec3f(x, 2.5f, 0), n, tri) == 0);  // above: behind the light
      for (int k = 0; k < 200; ++k) CHECK(small.Sample(Vec3f(x, 2.5f, 0), n, rng.UniformFloat()).light != &tri);
    }
  // A reflecting surface at y = 1.5 facing up (horizon +y) sees the quad
  // above it, not the point light at y = 1; facing down, the reverse.
  const Light &point = *pointLight;
  const Vec3f p(0.1f, 1.5f, 0), up(0, 1, 0), down(0, -1, 0);
  CHECK(small.Pmf(p, up, tri, up) > 0);
  CHECK(small.Pmf(p, up, point, up) == 0);
  CHECK(small.Pmf(p, down, tri, down) == 0);
  CHECK(small.Pmf(p, down, point, down) > 0);
  for (int k = 0; k < 200; ++k) CHECK(small.Sample(p, up, rng.UniformFloat(), up).light != &point);
}

TEST_CASE("light bvh: a spot light gets probability inside its cone only") {
  Built b = Build(R"(
LookAt 0 1 -3  0 1 0  0 1 0
Camera "perspective"
Sampler "random" "integer pixelsamples" [1]
Film "image" "integer xresolution" [4] "integer yresolution" [4]
WorldBegin
LightSource "point" "rgb I" [1 1 1] "point from" [3 1 0]
LightSource "spot" "rgb I" [5 5 5] "point from" [0 3 0] "point to" [0 0 0] "float coneangle" [20] "float conedeltaangle" [5]
WorldEnd
)");
  LightBVH bvh(b.scene->lights);
  const Light &spot = *b.scene->lights[1];
  const Vec3f up(0, 1, 0);
  // At y = 0 the cone (20 degrees about -y from height 3) reaches r = 3 tan 20 = 1.09.
  CHECK(bvh.Pmf(Vec3f(0, 0, 0), up, spot) > 0);
  CHECK(bvh.Pmf(Vec3f(1.0f, 0, 0), up, spot) > 0);
  CHECK(bvh.Pmf(Vec3f(1.2f, 0, 0), up, spot) == 0);
  CHECK(bvh.Pmf(Vec3f(0, 4, 0), up, spot) == 0);
}

TEST_CASE("light bvh: a fan of spots aimed at one point leaves no dead ends; a spot outside its cone gets 0") {
  // Six spots in a row converging on one point (as in dragon_extra) and
  // three point lights over a floor. The spots' union cone and box reach
  // most of the floor where no spot does; a walk that entered them ended
  // without a light on 79 % of this scene's camera hits before clusters.
  // In a cluster (at most 8 lights) each light weighs its own importance.
  std::ostringstream s;
  s << "LookAt 0 2.5 -7  0 0.5 0.5  0 1 0\nCamera \"perspective\"\nSampler \"random\" \"integer pixelsamples\" [1]\n"
    << "Film \"image\" \"integer xresolution\" [4] \"integer yresolution\" [4]\nWorldBegin\n";
  for (int i = 0; i < 6; ++i)
    s << "LightSource \"spot\" \"point from\" [" << -3 + 1.2 * i
      << " 5.5 -3] \"point to\" [0 0 0.3] \"rgb I\" [40 38 34] "
      << "\"float coneangle\" [18] \"float conedeltaangle\" [6]\n";
  s << "LightSource \"point\" \"point from\" [-3 3 2] \"rgb I\" [2 2 2]\n"
    << "LightSource \"point\" \"point from\" [3 3 2] \"rgb I\" [2 2 2]\n"
    << "LightSource \"point\" \"point from\" [0 4 4] \"rgb I\" [2 2 2]\nWorldEnd\n";
  Built b = Build(s.str());
  const Scene &scene = *b.scene;
  LightBVH bvh(scene.lights);
  const Vec3f up(0, 1, 0);
  int lit = 0, unlit = 0;
  for (int i = 0; i < 41; ++i)
    for (int j = 0; j < 41; ++j) {
      Interaction it;
      it.p = Vec3f(-4 + 0.2f * float(i), 0, -3 + 0.2f * float(j));
      it.n = up;
      CHECK(bvh.NoLightProbability(it.p, up, up) < 1e-6f);
      bool anySpot = false;
      double sum = 0;
      for (int k = 0; k < 9; ++k) {
        const Light &l = *scene.lights[size_t(k)];
        Vec3f wi;
        float pdf = 0;
        VisibilityTester vis;
        bool reaches = !l.Sample_Li(it, Vec2f(0.5f, 0.5f), &wi, &pdf, &vis).IsBlack();
        float pmf = bvh.Pmf(it.p, up, l, up);
        sum += pmf;
        if (k < 6) {
          anySpot = anySpot || reaches;
          // A spot only where its cone reaches: zero beyond (all of the fan's
          // exact bounds), positive within.
          if (reaches) CHECK(pmf > 0);
          else CHECK(pmf == 0);
        }
      }
      CHECK(sum == doctest::Approx(1).epsilon(1e-5));
      (anySpot ? lit : unlit)++;
    }
  MESSAGE(lit << " floor points in some spot's cone, " << unlit << " in none");
  CHECK(lit > 20);
  CHECK(unlit > 800);
}

TEST_CASE("light bvh: path and volpath renders equal power's and spatial's per light group in expectation") {
  const int K = 6;
  auto scene = [](const std::string &integrator, const std::string &strategy) {
    return ManyLightScene("Integrator \"" + integrator +
                          "\" \"integer maxdepth\" [3] \"string lightsamplestrategy\" \"" + strategy + "\"");
  };
  std::vector<LightGroupImage> bvh = Renders(scene("path", "bvh"), K, 100);
  std::vector<LightGroupImage> power = Renders(scene("path", "power"), K, 200);
  std::vector<LightGroupImage> spatial = Renders(scene("path", "spatial"), K, 300);
  const int nGroups = bvh[0].NumGroups();
  REQUIRE(nGroups == kManyDirectives);
  auto compare = [&](const std::vector<LightGroupImage> &a, const std::vector<LightGroupImage> &b,
                     const std::string &label) {
    double sumT2 = 0;
    int lit = 0;
    for (int g = 0; g < nGroups; ++g) {
      const std::string name = a[0].Groups()[size_t(g)].name;
      Agreement c = Agree(Of(a, name), Of(b, name));
      INFO(label << " group " << name << ": t " << c.t << " chi " << c.chi << " means " << c.meanA << " " << c.meanB);
      CHECK(std::abs(c.t) < 6);
      sumT2 += c.t * c.t;
      lit += c.meanB > 1e-4;
    }
    INFO(label << ": sum t^2 " << sumT2 << " over " << nGroups << " groups, " << lit << " lit");
    CHECK(sumT2 < 1.25 * nGroups + 4 * std::sqrt(4.69 * nGroups));
    CHECK(lit > 25);  // most groups light the image: the comparison is about something
    Agreement beauty = Agree(Of(a), Of(b));
    INFO(label << " beauty: t " << beauty.t << " chi " << beauty.chi);
    CHECK(std::abs(beauty.t) < 6);
    CHECK(beauty.chi < 2);
  };
  compare(bvh, power, "path bvh vs power");
  compare(bvh, spatial, "path bvh vs spatial");

  // Sensitivity: the bvh render with the brightest group's light 25 %
  // brighter is told apart (group "l<k>" is light directive k).
  int brightest = 0;
  for (int g = 1; g < nGroups; ++g)
    if (MeanOf(power[0].GroupRGB(g)) > MeanOf(power[0].GroupRGB(brightest))) brightest = g;
  std::vector<float> scale(kManyDirectives, 1.f);
  scale[size_t(std::stoi(bvh[0].Groups()[size_t(brightest)].name.substr(1)))] = 1.25f;
  std::vector<LightGroupImage> scaled = Renders(scene("path", "bvh"), K, 400, scale);
  double worst = 0;
  for (int g = 0; g < nGroups; ++g) {
    const std::string name = bvh[0].Groups()[size_t(g)].name;
    worst = std::max(worst, std::abs(Agree(Of(scaled, name), Of(power, name)).t));
  }
  CHECK(worst > 6);

  // volpath in a thin fog: surface and medium vertices (no normal) both use the BVH.
  const std::string fog = R"(MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [0.02 0.02 0.02]
  "rgb sigma_s" [0.15 0.15 0.15]
MediumInterface "" "fog"
)";
  std::vector<LightGroupImage> vb = Renders(fog + scene("volpath", "bvh"), K, 500);
  std::vector<LightGroupImage> vp = Renders(fog + scene("volpath", "power"), K, 600);
  compare(vb, vp, "volpath bvh vs power");
}

TEST_CASE("light bvh: same seed, same image for any thread count; the sampler is built the same every time") {
  CheckDeterministicAcrossThreads(ManyLightScene(R"(Integrator "path" "string lightsamplestrategy" "bvh")"), 42);
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  LightBVH x(b.scene->lights), y(b.scene->lights);
  REQUIRE(x.NumNodes() == y.NumNodes());
  for (const Query &q : Queries(50, 4))
    for (float u : {0.f, 0.3f, 0.77f, 0.999f}) {
      SampledLight a = x.Sample(q.p, q.n, u), c = y.Sample(q.p, q.n, u);
      CHECK(a.light == c.light);
      CHECK(a.pmf == c.pmf);
    }
}

TEST_CASE("light bvh: the strategy names; bdpt serves bvh by power; the strategy's pmf is the BVH's") {
  LightSampleStrategy s;
  CHECK(FindLightSampleStrategy("bvh", &s));
  CHECK(s == LightSampleStrategy::BVH);
  CHECK(FindLightSampleStrategy("spatial", &s));
  CHECK(s == LightSampleStrategy::Spatial);
  CHECK_FALSE(FindLightSampleStrategy("BVH", &s));
  // bdpt's MIS needs a position-independent light choice: "bvh" renders
  // bdpt's "power" image bit for bit (it notes so; "uniform" differs).
  auto bdpt = [](const std::string &strategy) {
    return ThreeLightScene(
        R"(Integrator "bdpt" "integer maxdepth" [3] "string lightsamplestrategy" ")" + strategy + "\"", 4, 16);
  };
  CHECK(SameBits(RenderSeeded(bdpt("bvh"), 3), RenderSeeded(bdpt("power"), 3)));
  CHECK_FALSE(SameBits(RenderSeeded(bdpt("uniform"), 3), RenderSeeded(bdpt("power"), 3)));
  // Through LightDistribution: the BVH's choice and pmf, to the bit.
  Built b = Build(ManyLightScene(R"(Integrator "path")"));
  LightDistribution d(*b.scene, "bvh", *b.scene->ctx, SourceSpan{});
  LightBVH bvh(b.scene->lights);
  RNG rng(9);
  for (const Query &q : Queries(20, 8)) {
    for (const auto &l : b.scene->lights) CHECK(d.Pmf(q.p, q.n, *l, q.h) == bvh.Pmf(q.p, q.n, *l, q.h));
    for (int k = 0; k < 10; ++k) {
      float u = rng.UniformFloat();
      SampledLight x = d.Sample(q.p, q.n, u, q.h), y = bvh.Sample(q.p, q.n, u, q.h);
      CHECK(x.light == y.light);
      CHECK(x.pmf == y.pmf);
    }
  }
}
