// Participating media: Henyey-Greenstein sampling, shadow-ray transmittance
// through interface shapes (analytic Beer-Lambert), the grid medium's
// ratio tracking, and volpath renders: a light seen through a purely
// absorbing medium (exp(-sigma_t d)), beauty == sum of light groups.
#include <doctest/doctest.h>

#include <cmath>

#include "light/light.h"
#include "math/warp.h"
#include "medium/medium.h"
#include "render_test_util.h"
#include "sampler/rng.h"
#include "scene/scene_builder.h"

using namespace lsc;
using namespace lsc::test;

namespace {

std::unique_ptr<Scene> Build(const std::string &text, std::unique_ptr<SceneDescription> *keep) {
  *keep = ParseScene(text);
  BuildOptions bo;
  bo.quiet = true;
  return BuildScene(**keep, bo);
}

// Camera and film; the world is appended.
const char *kHeader = R"(
LookAt 0 0 -5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 30 ]
Film "image" "integer xresolution" [ 16 ] "integer yresolution" [ 16 ]
Sampler "random" "integer pixelsamples" [ 16 ]
)";

}  // namespace

TEST_CASE("medium: Henyey-Greenstein sampling is proportional to p and has mean cosine g") {
  for (float g : {-0.7f, 0.f, 0.3f, 0.85f}) {
    HenyeyGreenstein hg(g);
    // p integrates to 1 over the sphere (midpoint rule in cos theta).
    double integral = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      float c = -1 + 2 * (float(i) + .5f) / float(n);
      integral += double(PhaseHG(c, g)) * 2 * Pi * 2.0 / n;
    }
    CHECK(integral == doctest::Approx(1.0).epsilon(2e-3));
    // Sampled directions: returned value == p(wo, wi); E[cos(wi, -wo)] = g.
    RNG rng(7);
    Vec3f wo = Normalize(Vec3f(0.3f, -0.5f, 0.8f));
    double sumCos = 0, sumCos2 = 0;
    int mismatches = 0;
    const int m = 200000;
    for (int i = 0; i < m; ++i) {
      Vec3f wi;
      float pv = hg.Sample_p(wo, &wi, Vec2f(rng.UniformFloat(), rng.UniformFloat()));
      if (std::abs(pv - hg.p(wo, wi)) > 1e-3f * pv || std::abs(Length(wi) - 1) > 1e-4f) ++mismatches;
      double c = Dot(wi, -wo);
      sumCos += c;
      sumCos2 += c * c;
    }
    CHECK(mismatches == 0);
    double mean = sumCos / m, se = std::sqrt((sumCos2 / m - mean * mean) / m);
    CHECK(std::abs(mean - g) < 5 * se + 1e-4);
  }
}

TEST_CASE("medium: shadow-ray transmittance through an interface sphere is exp(-sigma_t d)") {
  std::unique_ptr<SceneDescription> desc;
  auto scene = Build(std::string(kHeader) + R"(
MakeNamedMedium "ink" "string type" "homogeneous" "rgb sigma_a" [ 0.5 1 2 ] "rgb sigma_s" [ 0.25 0 0 ]
WorldBegin
AttributeBegin
  MediumInterface "ink" ""
  Material "none"
  Shape "sphere" "float radius" [ 1 ]
AttributeEnd
AttributeBegin
  Translate 0 3 0
  Shape "sphere" "float radius" [ 0.5 ]
AttributeEnd
WorldEnd
)", &desc);
  REQUIRE(scene);
  REQUIRE(scene->media.size() == 1);
  auto sampler = scene->sampler->Clone(3);
  sampler->StartPixel(Point2i{0, 0});
  Interaction a, b;
  a.p = Vec3f(-3, 0, 0);
  b.p = Vec3f(3, 0, 0);
  Spectrum tr = Transmittance(*scene, a, b, *sampler);
  // The chord through the unit sphere is 2 long; sigma_t = (0.75, 1, 2).
  CHECK(tr.r == doctest::Approx(std::exp(-1.5f)).epsilon(1e-4));
  CHECK(tr.g == doctest::Approx(std::exp(-2.f)).epsilon(1e-4));
  CHECK(tr.b == doctest::Approx(std::exp(-4.f)).epsilon(1e-4));
  // Symmetric, and a chord off-centre (y = 0.6: length 2 * 0.8).
  a.p = Vec3f(3, 0.6f, 0);
  b.p = Vec3f(-3, 0.6f, 0);
  tr = Transmittance(*scene, a, b, *sampler);
  CHECK(tr.g == doctest::Approx(std::exp(-1.6f)).epsilon(1e-3));
  // A segment missing the sphere is unattenuated; one ending inside it
  // only counts the part inside (from the surface at x = -1 to x = 0).
  a.p = Vec3f(-3, 1.5f, 0);
  b.p = Vec3f(3, 1.5f, 0);
  CHECK(Transmittance(*scene, a, b, *sampler).g == doctest::Approx(1.f));
  a.p = Vec3f(-3, 0, 0);
  b.p = Vec3f(0, 0, 0);
  CHECK(Transmittance(*scene, a, b, *sampler).g == doctest::Approx(std::exp(-1.f)).epsilon(1e-4));
  // An opaque shape (with a material) blocks.
  a.p = Vec3f(0, 1.5f, 0);
  b.p = Vec3f(0, 5, 0);
  CHECK(Transmittance(*scene, a, b, *sampler).IsBlack());
}

TEST_CASE("medium: grid medium ratio tracking is unbiased for a constant density") {
  // 2x2x2 grid of density 0.5 over [0,2]^3 with sigma_t 2 (sigma_a 1.5, sigma_s 0.5); the
  // trilinear reconstruction is constant 0.5 only away from the outer half voxels.
  std::unique_ptr<SceneDescription> desc;
  // (Defined before the camera's LookAt: the medium's space is the CTM at
  // MakeNamedMedium.)
  auto scene = Build(std::string(R"(
MakeNamedMedium "smoke" "string type" "heterogeneous" "rgb sigma_a" [ 1.5 1.5 1.5 ] "rgb sigma_s" [ 0.5 0.5 0.5 ]
  "point p0" [ -1 -1 -1 ] "point p1" [ 1 1 1 ] "integer nx" 2 "integer ny" 2 "integer nz" 2
  "float density" [ 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 ]
)") + kHeader + R"(
WorldBegin
AttributeBegin
  MediumInterface "smoke" ""
  Material "none"
  Shape "sphere" "float radius" [ 0.5 ]
AttributeEnd
WorldEnd
)", &desc);
  REQUIRE(scene);
  REQUIRE(scene->media.size() == 1);
  REQUIRE(scene->media[0]);
  auto sampler = scene->sampler->Clone(5);
  // Along the x axis through the sphere (|x| <= 0.5, inside the half-voxel
  // margin at |x| >= 0.5): Tr = exp(-2 * 0.5 * 1).
  Interaction a, b;
  a.p = Vec3f(-3, 0, 0);
  b.p = Vec3f(3, 0, 0);
  double s = 0, s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    // A pixel (a stream of the random sampler) per estimate: repeating 256
    // pixels gave 256 distinct estimates, far fewer than se assumes.
    sampler->StartPixel(Point2i{i % 256, i / 256});
    float t = Transmittance(*scene, a, b, *sampler).g;
    s += t;
    s2 += double(t) * t;
  }
  double mean = s / n, se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / n);
  CHECK(std::abs(mean - std::exp(-1.0)) < 5 * se + 1e-3);
}

TEST_CASE("medium: grid medium tracking is unbiased for a varying, mostly empty density") {
  // A 24x20x12 grid over [-1,1]^3 with two blobs and empty space around
  // them: the majorant cells (up to 16 per axis, pbrt-v4-style; pbrt-v3 has
  // one majorant) range from 0 to the maximum. Along a few rays, ratio
  // tracking's mean Tr and delta tracking's escape frequency must both be
  // exp(-sigma_t * the integral of the trilinear density along the ray).
  const int nx = 24, ny = 20, nz = 12;
  std::vector<float> d(size_t(nx) * ny * nz);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        Vec3f c((x + .5f) / nx, (y + .5f) / ny, (z + .5f) / nz);
        float a = 1 - 40 * LengthSquared(c - Vec3f(.3f, .4f, .5f));
        float b = 2 - 25 * LengthSquared(c - Vec3f(.7f, .6f, .4f));
        d[(size_t(z) * ny + y) * nx + x] = std::max(0.f, a) + std::max(0.f, b);
      }
  // The trilinear reconstruction, as the medium's (zero outside the samples).
  auto density = [&](Vec3f p) {
    float s[3] = {p.x * nx - .5f, p.y * ny - .5f, p.z * nz - .5f};
    int i0[3];
    float f[3];
    for (int k = 0; k < 3; ++k) i0[k] = int(std::floor(s[k])), f[k] = s[k] - float(i0[k]);
    double v = 0;
    for (int k = 0; k < 8; ++k) {
      int x = i0[0] + (k & 1), y = i0[1] + (k >> 1 & 1), z = i0[2] + (k >> 2 & 1);
      if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
      double w = ((k & 1) ? f[0] : 1 - f[0]) * ((k >> 1 & 1) ? f[1] : 1 - f[1]) * ((k >> 2 & 1) ? f[2] : 1 - f[2]);
      v += w * d[(size_t(z) * ny + y) * nx + x];
    }
    return v;
  };
  std::string text = R"(
MakeNamedMedium "blobs" "string type" "heterogeneous" "rgb sigma_a" [ 1 1 1 ] "rgb sigma_s" [ 2 2 2 ]
  "point p0" [ -1 -1 -1 ] "point p1" [ 1 1 1 ] "integer nx" 24 "integer ny" 20 "integer nz" 12
  "float density" [ )";
  for (float v : d) text += std::to_string(v) + " ";
  text += "]\n";
  text += kHeader;
  text += "WorldBegin\nWorldEnd\n";
  std::unique_ptr<SceneDescription> desc;
  auto scene = Build(text, &desc);
  REQUIRE(scene);
  REQUIRE(scene->media.size() == 1);
  REQUIRE(scene->media[0]);
  const Medium &medium = *scene->media[0];
  auto sampler = scene->sampler->Clone(9);
  const Vec3f from[] = {Vec3f(-2, -.2f, 0), Vec3f(-1.5f, -1.5f, -1.2f), Vec3f(.1f, 2, .05f), Vec3f(2, .3f, -.1f)};
  const Vec3f to[] = {Vec3f(2, .2f, 0), Vec3f(1.3f, 1.4f, 1.1f), Vec3f(.2f, -2, -.1f), Vec3f(-.5f, .1f, .2f)};
  for (int r = 0; r < 4; ++r) {
    CAPTURE(r);
    // Optical depth by the midpoint rule in the grid's unit cube.
    const int steps = 200000;
    double tau = 0;
    const Vec3f o = (from[r] + Vec3f(1, 1, 1)) * .5f, e = (to[r] + Vec3f(1, 1, 1)) * .5f;
    for (int i = 0; i < steps; ++i) tau += density(o + (e - o) * ((float(i) + .5f) / float(steps)));
    tau *= 3.0 * double(Length(to[r] - from[r])) / steps;
    const double expected = std::exp(-tau);
    Ray ray(from[r], to[r] - from[r], 1.f);
    double s = 0, s2 = 0, escaped = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      sampler->StartPixel(Point2i{i % 256, i / 256});  // a stream of its own per ray
      float t = medium.Tr(ray, *sampler).g;
      s += t;
      s2 += double(t) * t;
      MediumInteraction mi;
      Spectrum w = medium.Sample(ray, *sampler, &mi);
      if (!mi.IsValid()) {
        escaped += 1;
        CHECK(w.g == 1.f);
      } else {
        CHECK(w.g == doctest::Approx(2.f / 3.f));
      }
    }
    const double mean = s / n, se = std::sqrt(std::max(0.0, s2 / n - mean * mean) / n);
    const double pEsc = escaped / n, seEsc = std::sqrt(expected * (1 - expected) / n);
    MESSAGE("ray " << r << ": exp(-tau) " << expected << ", ratio tracking " << mean << " +- " << se
                   << ", delta tracking escapes " << pEsc << " +- " << seEsc);
    CHECK(std::abs(mean - expected) < 5 * se + 1e-3);
    CHECK(std::abs(pEsc - expected) < 5 * seEsc + 1e-3);
  }
}

TEST_CASE("medium: bad heterogeneous media are reported, not built") {
  std::unique_ptr<SceneDescription> desc;
  auto scene = Build(std::string(kHeader) + R"(
MakeNamedMedium "short" "string type" "heterogeneous" "integer nx" 2 "integer ny" 2 "integer nz" 2
  "float density" [ 1 2 3 ]
MakeNamedMedium "neg" "string type" "homogeneous" "rgb sigma_a" [ -1 0 0 ]
MakeNamedMedium "what" "string type" "jelly"
MakeNamedMedium "milk" "string type" "homogeneous" "string preset" "Regular Milk"
WorldBegin
WorldEnd
)", &desc);
  REQUIRE(scene);
  REQUIRE(scene->media.size() == 4);
  CHECK(!scene->media[0]);
  CHECK(!scene->media[1]);
  CHECK(!scene->media[2]);
  CHECK(scene->media[3]);
  int errors = 0;
  for (auto &d : scene->ctx->diagnostics) errors += d.severity == Diagnostic::Severity::Error;
  CHECK(errors == 3);
}

TEST_CASE("volpath: an emitter seen through a purely absorbing medium is attenuated by exp(-sigma_a d)") {
  // The camera sits in the absorbing medium; a diffuse emitter fills the
  // view at distance 4 along the axis. Camera rays that reach it carry
  // weight Tr / P(no collision) = 1 with probability Tr (grey medium), so the
  // pixel mean estimates exp(-sigma_a d) * L, up to the small spread of path
  // lengths across the 10-degree view (accounted for below).
  const float sigma = 0.3f;
  std::string text = std::string(R"(
MakeNamedMedium "absorb" "string type" "homogeneous" "rgb sigma_a" [ 0.3 0.3 0.3 ] "rgb sigma_s" [ 0 0 0 ]
LookAt 0 0 0  0 0 1  0 1 0
MediumInterface "" "absorb"
Camera "perspective" "float fov" [ 10 ]
Film "image" "integer xresolution" [ 16 ] "integer yresolution" [ 16 ]
Sampler "random" "integer pixelsamples" [ 256 ]
PixelFilter "box"
Integrator "volpath" "integer maxdepth" [ 1 ]
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 2 2 2 ]
  Shape "trianglemesh" "integer indices" [ 0 2 1 0 3 2 ]
      "point P" [ -5 -5 4  5 -5 4  5 5 4  -5 5 4 ]
AttributeEnd
WorldEnd
)");
  LightGroupImage img = RenderText(text);
  MeanStat m = PixelMean(img.Combine(), 1);
  // Expected: mean over the image plane of L exp(-sigma 4 / cos(theta));
  // pixel centres on a 16x16 grid over the tan(5 deg) square.
  double expect = 0;
  float tanHalf = std::tan(Radians(5.f));
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      float sx = ((float(x) + .5f) / 8 - 1) * tanHalf, sy = ((float(y) + .5f) / 8 - 1) * tanHalf;
      float len = 4 * std::sqrt(1 + sx * sx + sy * sy);
      expect += 2 * std::exp(-sigma * len) / 256;
    }
  MESSAGE("pixel mean " << m.mean << " +- " << m.stderr_ << ", expected " << expect);
  CHECK(std::abs(m.mean - expect) < 5 * m.stderr_ + 2e-3);
}

TEST_CASE("volpath: beauty is the sum of the light groups in a scattering scene") {
  std::string text = R"(
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [ 0.05 0.05 0.05 ] "rgb sigma_s" [ 0.3 0.3 0.3 ]
  "float g" [ 0.4 ]
LookAt 0 1 -4  0 0.5 0  0 1 0
MediumInterface "" "fog"
Camera "perspective" "float fov" [ 40 ]
Film "image" "integer xresolution" [ 24 ] "integer yresolution" [ 16 ]
Sampler "random" "integer pixelsamples" [ 8 ]
Integrator "volpath" "integer maxdepth" [ 4 ]
WorldBegin
AttributeBegin
  MediumInterface "" "fog"
  LightSource "point" "point from" [ -1 2 0 ] "rgb I" [ 4 4 4 ] "string lightgroup" "key"
  LightSource "spot" "point from" [ 1 2 -1 ] "point to" [ 0 0 0 ] "rgb I" [ 6 5 4 ] "string lightgroup" "fill"
AttributeEnd
LightSource "infinite" "rgb L" [ 0.1 0.1 0.1 ] "string lightgroup" "sky"
Material "matte"
Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3 ] "point P" [ -5 0 -5  5 0 -5  5 0 5  -5 0 5 ]
AttributeBegin
  MediumInterface "fog" "fog"
  Translate 0 0.5 0
  Shape "sphere" "float radius" [ 0.5 ]
AttributeEnd
WorldEnd
)";
  LightGroupImage img = RenderText(text);
  REQUIRE(img.NumGroups() == 3);
  std::vector<float> beauty = img.Combine();
  std::vector<std::vector<float>> groups;
  for (int g = 0; g < img.NumGroups(); ++g) groups.push_back(img.GroupRGB(g));
  double total = 0;
  for (size_t i = 0; i < beauty.size(); ++i) {
    float s = 0;
    for (auto &g : groups) s += g[i];
    CHECK(beauty[i] == doctest::Approx(s).epsilon(1e-4));
    total += beauty[i];
  }
  for (auto &g : groups) {  // every light contributes something
    double sum = 0;
    for (float v : g) sum += v;
    CHECK(sum > 0);
  }
  CHECK(total > 0);
}

// White furnaces for volpath: a non-absorbing medium (sigma_a = 0) lit by a
// constant radiance from every direction has that radiance everywhere, so
// every pixel's expectation is 0.5 exactly (up to paths cut at maxdepth, far
// beyond what these optical depths reach). Any bias in distance sampling,
// transmittance along shadow rays, phase sampling against its pdf, the MIS
// pairing of next-event estimation with the continuation (area and infinite
// lights), interface crossing or chromatic sigma_s shows as a mean off 0.5.
// Statistic: the random sampler's pixels are independent estimates of the
// same value, so the spread of the pixel values gives the image mean's
// standard error (over 20 seeds it matched the seeds' spread within 20 %);
// |mean - 0.5| <= 4 se per channel (tests/README.md's kMeanZ). At these
// settings se is 0.1-0.15 % of 0.5, so a 1 % bias fails at z >= 6.
namespace {

void CheckVolpathFurnace(const std::string &world, int spp, const std::string &camera = "") {
  std::string text = R"(
LookAt 0 0 -4  0 0 0  0 1 0
)" + camera + R"(
Camera "perspective" "float fov" [ 34 ]
Film "image" "integer xresolution" [ 32 ] "integer yresolution" [ 32 ]
Sampler "random" "integer pixelsamples" [ )" +
                     std::to_string(spp) + R"( ]
PixelFilter "box"
Integrator "volpath" "integer maxdepth" [ 100 ]
WorldBegin
)" + world + "WorldEnd\n";
  LightGroupImage img = RenderText(text);
  std::vector<float> rgb = img.Combine();
  for (int c = 0; c < 3; ++c) {
    MeanStat m = PixelMean(rgb, c);
    MESSAGE("channel " << c << ": mean " << m.mean << " +- " << m.stderr_ << " (z " << (m.mean - 0.5) / m.stderr_
                       << ")");
    CHECK(std::abs(m.mean - 0.5) <= 4 * m.stderr_);
  }
  for (float v : rgb) CHECK((std::isfinite(v) && v >= 0.f));
}

}  // namespace

TEST_CASE("volpath: white furnace, homogeneous chromatic medium in a sphere under an infinite light") {
  // With a white matte sphere in the medium: a surface in a homogeneous
  // medium, where volpath pairs the sky's light sample with the
  // continuation as at medium vertices.
  CheckVolpathFurnace(R"(
LightSource "infinite" "rgb L" [ 0.5 0.5 0.5 ]
MakeNamedMedium "m" "string type" "homogeneous" "rgb sigma_a" [ 0 0 0 ] "rgb sigma_s" [ 0.8 1.2 1.6 ]
  "float g" [ 0.6 ]
AttributeBegin
  MediumInterface "m" ""
  Material ""
  Shape "sphere" "float radius" [ 1 ]
AttributeEnd
AttributeBegin
  Material "matte" "rgb Kd" [ 1 1 1 ]
  Translate 0.2 0.1 -0.2
  Shape "sphere" "float radius" [ 0.4 ]
AttributeEnd
)",
                      128);
}

TEST_CASE("volpath: white furnace, grid medium in a sphere under an infinite light") {
  std::string density;
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 6; ++x) density += std::to_string(0.2 + 0.5 * ((x * 7 + y * 3 + z * 5) % 6)) + " ";
  CheckVolpathFurnace(R"(
LightSource "infinite" "rgb L" [ 0.5 0.5 0.5 ]
MakeNamedMedium "m" "string type" "heterogeneous" "rgb sigma_a" [ 0 0 0 ] "rgb sigma_s" [ 1 1 1 ]
  "float g" [ -0.3 ] "point p0" [ -1 -1 -1 ] "point p1" [ 1 1 1 ] "integer nx" 6 "integer ny" 6 "integer nz" 6
  "float density" [ )" + density +
                          R"( ]
AttributeBegin
  MediumInterface "m" ""
  Material ""
  Shape "sphere" "float radius" [ 1 ]
AttributeEnd
)",
                      64);
}

TEST_CASE("volpath: white furnace, camera in a fog inside an emitting sphere, a denser sphere in it") {
  // The outer sphere emits 0.5 on both sides and reflects nothing; the fog
  // fills it (the emitter does not change the ray's medium; paths end there).
  CheckVolpathFurnace(R"(
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [ 0 0 0 ] "rgb sigma_s" [ 0.3 0.3 0.3 ]
  "float g" [ 0.3 ]
MakeNamedMedium "dense" "string type" "homogeneous" "rgb sigma_a" [ 0 0 0 ] "rgb sigma_s" [ 2 1.5 1 ]
  "float g" [ -0.5 ]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 0.5 0.5 0.5 ] "bool twosided" "true"
  Material "matte" "rgb Kd" [ 0 0 0 ]
  Shape "sphere" "float radius" [ 4.5 ]
AttributeEnd
AttributeBegin
  MediumInterface "dense" "fog"
  Material ""
  Shape "sphere" "float radius" [ 1 ]
AttributeEnd
)",
                      128, R"(MediumInterface "" "fog")");
}
