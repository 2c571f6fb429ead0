// Procedural textures: Perlin noise properties, fbm/wrinkled/windy/marble
// determinism and range, and pbrt-v3's dots inside/outside swap.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "material_test_util.h"
#include "texture/noise.h"

using namespace lsc;
using namespace lsc::test;

TEST_CASE("noise: the permutation table is Perlin's, doubled") {
  const int *p = NoisePermutation();
  std::vector<int> seen(256, 0);
  for (int i = 0; i < 256; ++i) {
    REQUIRE(p[i] >= 0);
    REQUIRE(p[i] < 256);
    seen[size_t(p[i])]++;
    CHECK(p[i + 256] == p[i]);
  }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  // First and last entries of Ken Perlin's reference table.
  CHECK(p[0] == 151);
  CHECK(p[1] == 160);
  CHECK(p[255] == 180);
}

TEST_CASE("noise: zero on the lattice, bounded, continuous, deterministic") {
  for (int x = -3; x <= 3; ++x)
    for (int y = -3; y <= 3; ++y)
      for (int z = -3; z <= 3; ++z) CHECK(Noise(float(x), float(y), float(z)) == 0.f);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> U(-50.f, 50.f);
  float lo = 0, hi = 0;
  for (int i = 0; i < 100000; ++i) {
    Vec3f p(U(rng), U(rng), U(rng));
    float n = Noise(p);
    REQUIRE(n >= -1.f);
    REQUIRE(n <= 1.f);
    lo = std::min(lo, n);
    hi = std::max(hi, n);
    CHECK(n == Noise(p));
    // Gradients are bounded by ~2.5 per unit for this noise: tiny steps give tiny changes.
    CHECK(std::abs(Noise(p + Vec3f(1e-3f, 0, 0)) - n) < 5e-3f);
  }
  CHECK(lo < -0.5f);
  CHECK(hi > 0.5f);
  // Non-finite and huge inputs do not crash.
  CHECK(std::isfinite(Noise(INFINITY, 0, 0)));
  CHECK(std::isfinite(Noise(NAN, 1e30f, -1e30f)));
}

TEST_CASE("noise: FBm and Turbulence bounds and footprint band-limiting") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> U(-10.f, 10.f);
  Vec3f zero(0, 0, 0);
  const float omega = .5f;
  const int octaves = 6;
  float bound = 0;
  for (int i = 0; i < octaves; ++i) bound += std::pow(omega, float(i));
  for (int i = 0; i < 20000; ++i) {
    Vec3f p(U(rng), U(rng), U(rng));
    float f = FBm(p, zero, zero, omega, octaves);
    CHECK(std::abs(f) <= bound + 1e-4f);
    float t = Turbulence(p, zero, zero, omega, octaves);
    CHECK(t >= 0);
    CHECK(t <= bound + 1e-4f);
  }
  // A footprint wider than the first octave leaves only the base noise
  // (FBm) or the clamped octaves' average 0.2 per octave (Turbulence).
  Vec3f p(0.3f, 0.7f, 0.1f), big(4, 0, 0);
  CHECK(FBm(p, big, big, omega, octaves) == 0.f);
  float expect = 0;
  for (int i = 0; i < octaves; ++i) expect += 0.2f * std::pow(omega, float(i));
  // Partial octave: Lerp(SmoothStep(0) = 0, 0.2, |noise|) = 0.2 for the first.
  CHECK(Turbulence(p, big, big, omega, octaves) == doctest::Approx(expect + 0.2f));
}

namespace {
SurfaceInteraction At(Vec3f p, Vec2f uv = Vec2f(0.5f, 0.5f)) { return FlatInteraction(uv, p); }
}  // namespace

TEST_CASE("textures: fbm, wrinkled, windy, marble are deterministic, in range and follow the CTM") {
  MiniScene scene(
      "Texture \"f\" \"float\" \"fbm\" \"integer octaves\" [6] \"float roughness\" [0.5]\n"
      "Texture \"w\" \"float\" \"wrinkled\"\n"
      "Texture \"y\" \"float\" \"windy\"\n"
      "Texture \"m\" \"spectrum\" \"marble\" \"float scale\" [3] \"float variation\" [0.5]\n"
      "Texture \"bands\" \"spectrum\" \"marble\" \"float variation\" [0]\n"
      "TransformBegin Scale 3 3 3\n"
      "Texture \"f3\" \"float\" \"fbm\" \"integer octaves\" [6] \"float roughness\" [0.5]\n"
      "TransformEnd\n");
  auto f = scene.FloatTex("f"), w = scene.FloatTex("w"), y = scene.FloatTex("y"), f3 = scene.FloatTex("f3");
  auto m = scene.SpectrumTex("m"), bands = scene.SpectrumTex("bands");
  REQUIRE(bands);
  REQUIRE(f);
  REQUIRE(w);
  REQUIRE(y);
  REQUIRE(m);
  REQUIRE(f3);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<float> U(-5.f, 5.f);
  for (int i = 0; i < 5000; ++i) {
    Vec3f p(U(rng), U(rng), U(rng));
    SurfaceInteraction si = At(p);
    float a = f->Evaluate(si);
    CHECK(a == f->Evaluate(si));
    CHECK(std::abs(a) < 2.f);
    CHECK(w->Evaluate(si) >= 0.f);
    CHECK(std::abs(y->Evaluate(si)) < 4.f);
    Spectrum c = m->Evaluate(si);
    // pbrt-v3 picks the spline segment with min(1, ...), so t runs up to 5
    // and the cubic extrapolates far beyond the colour table (the marble
    // tile of refs/textures.pbrt averages ~4.9); only finiteness is a bound.
    for (int k = 0; k < 3; ++k) CHECK(std::isfinite(c[k]));
    CHECK(c == m->Evaluate(si));
    // Without variation marble is a function of y alone (bands).
    CHECK(bands->Evaluate(si) == bands->Evaluate(At(Vec3f(p.x + 1.7f, p.y, p.z - 2.3f))));
    // Behaviour 3: texture space = CTM * p, so Scale 3 samples at 3p.
    SurfaceInteraction s3 = At(p * 3.f);
    CHECK(f3->Evaluate(si) == doctest::Approx(f->Evaluate(s3)).epsilon(1e-4));
  }
}

TEST_CASE("textures: dots swaps inside and outside like pbrt-v3") {
  // "inside" 1, "outside" 0: pbrt-v3 shows the inside value OUTSIDE the
  // dots, so most of the area (outside the dots) is 1.
  MiniScene scene("Texture \"d\" \"float\" \"dots\" \"float uscale\" [5] \"float vscale\" [5] "
                  "\"float inside\" [1] \"float outside\" [0]");
  auto d = scene.FloatTex("d");
  REQUIRE(d);
  int ones = 0, zeros = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      float v = d->Evaluate(At(Vec3f(0, 0, 0), Vec2f((i + .5f) / n, (j + .5f) / n)));
      REQUIRE((v == 0.f || v == 1.f));
      (v == 1.f ? ones : zeros)++;
    }
  CHECK(zeros > 0);
  CHECK(ones > 2 * zeros);  // dots (r = 0.35 in about half the cells) cover < 40% of the area
  // Outside every possible dot: a cell corner is at least 0.5 - 0.15 > 0.35
  // from any dot centre, so it shows "inside" (= 1).
  CHECK(d->Evaluate(At(Vec3f(0, 0, 0), Vec2f(0.1f, 0.1f))) == 1.f);  // (s, t) = (0.5, 0.5)
}
