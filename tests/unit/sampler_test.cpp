// Samplers: registry names, pbrt-v3 sample counts, determinism per seed,
// stratification of the low-discrepancy patterns, uniformity.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "sampler/global_sampler.h"
#include "sampler/lowdiscrepancy.h"
#include "sampler/sampler.h"

using namespace lsc;

namespace {

Param IntParam(const std::string &name, int v) {
  Param p;
  p.type = ParamType::Integer;
  p.typeName = "integer";
  p.name = name;
  p.numbers = {double(v)};
  return p;
}

struct Made {
  std::unique_ptr<Sampler> sampler;
  std::vector<std::string> warnings;
};

Made Make(const std::string &name, const ParamSet &ps, uint64_t seed = 0, int sppOverride = -1,
          Bounds2i bounds = {{0, 0}, {32, 24}}) {
  Made m;
  const SamplerFactory *f = SamplerRegistry::Instance().Find(name);
  REQUIRE_MESSAGE(f != nullptr, "sampler " << name << " not registered");
  SamplerContext ctx;
  ctx.sampleBounds = bounds;
  ctx.seed = seed;
  ctx.sppOverride = sppOverride;
  ctx.warnings = &m.warnings;
  m.sampler = (*f)(ps, ctx);
  REQUIRE(m.sampler != nullptr);
  return m;
}
Made Make(const std::string &name, int spp, uint64_t seed = 0) {
  ParamSet ps;
  if (spp > 0) ps.Add(IntParam("pixelsamples", spp));
  return Make(name, ps, seed);
}

// The values a typical integrator draws for one sample: camera (2D), time
// (1D), lens (2D), then a mix that runs past the precomputed dimensions.
std::vector<float> DrawSample(Sampler &s) {
  std::vector<float> v;
  for (int k = 0; k < 8; ++k) {
    Vec2f a = s.Get2D();
    v.push_back(a.x);
    v.push_back(a.y);
    v.push_back(s.Get1D());
  }
  return v;
}

std::vector<float> DrawPixel(Sampler &s, Point2i p) {
  std::vector<float> all;
  s.StartPixel(p);
  do {
    auto v = DrawSample(s);
    all.insert(all.end(), v.begin(), v.end());
  } while (s.StartNextSample());
  return all;
}

const char *const kAllSamplers[] = {"random", "stratified", "halton", "sobol", "02sequence",
                                    "lowdiscrepancy", "maxmindist"};

}  // namespace

TEST_CASE("sampler: every pbrt-v3 sampler name is registered") {
  for (const char *n : kAllSamplers) CHECK_MESSAGE(SamplerRegistry::Instance().Find(n) != nullptr, n);
  CHECK(SamplerRegistry::Instance().Find("zerotwosequence") == nullptr);  // behaviour 8
}

TEST_CASE("sampler: pixelsamples defaults and rounding follow pbrt-v3") {
  CHECK(Make("random", 0).sampler->samplesPerPixel == 4);
  CHECK(Make("halton", 0).sampler->samplesPerPixel == 16);
  CHECK(Make("sobol", 0).sampler->samplesPerPixel == 16);
  CHECK(Make("02sequence", 0).sampler->samplesPerPixel == 16);
  CHECK(Make("maxmindist", 0).sampler->samplesPerPixel == 16);
  CHECK(Make("stratified", 0).sampler->samplesPerPixel == 16);  // 4 x 4

  // halton keeps any count; sobol/02sequence/maxmindist round up with a warning.
  auto h = Make("halton", 10);
  CHECK(h.sampler->samplesPerPixel == 10);
  CHECK(h.warnings.empty());
  auto so = Make("sobol", 10);
  CHECK(so.sampler->samplesPerPixel == 16);
  REQUIRE(so.warnings.size() == 1);
  CHECK(so.warnings[0].find("16") != std::string::npos);
  auto z = Make("02sequence", 9);
  CHECK(z.sampler->samplesPerPixel == 16);
  REQUIRE(z.warnings.size() == 1);
  CHECK(z.warnings[0].find("from 9 to 16") != std::string::npos);
  auto z8 = Make("lowdiscrepancy", 8);
  CHECK(z8.sampler->samplesPerPixel == 8);
  CHECK(z8.warnings.empty());
  auto mm = Make("maxmindist", 5);
  CHECK(mm.sampler->samplesPerPixel == 8);
  CHECK(mm.warnings.size() == 2);  // rounding + "differs from pbrt-v3"

  ParamSet st;
  st.Add(IntParam("xsamples", 3));
  st.Add(IntParam("ysamples", 5));
  CHECK(Make("stratified", st).sampler->samplesPerPixel == 15);

  // --spp replaces pixelsamples (and stratified's grid).
  CHECK(Make("halton", ParamSet(), 0, 7).sampler->samplesPerPixel == 7);
  CHECK(Make("stratified", st, 0, 8).sampler->samplesPerPixel == 8);
  CHECK(Make("sobol", ParamSet(), 0, 32).sampler->samplesPerPixel == 32);
  ParamSet neg;
  neg.Add(IntParam("pixelsamples", -3));
  auto bad = Make("random", neg);
  CHECK(bad.sampler->samplesPerPixel == 1);
  CHECK(bad.warnings.size() == 1);
}

TEST_CASE("sampler: deterministic per seed, pixel and sample index") {
  for (const char *name : kAllSamplers) {
    CAPTURE(name);
    auto a = Make(name, 8, 42), b = Make(name, 8, 42);
    // Same pixel, different visiting history.
    DrawPixel(*a.sampler, {1, 1});
    DrawPixel(*a.sampler, {7, 2});
    auto va = DrawPixel(*a.sampler, {5, 3});
    auto vb = DrawPixel(*b.sampler, {5, 3});
    CHECK(va == vb);
    // A clone with seed 0 reproduces its parent.
    auto c = b.sampler->Clone(0);
    CHECK(DrawPixel(*c, {5, 3}) == va);
    // SetSampleNumber(k) yields the same values as stepping to sample k.
    b.sampler->StartPixel({5, 3});
    REQUIRE(b.sampler->SetSampleNumber(5));
    auto s5 = DrawSample(*b.sampler);
    const size_t per = s5.size();
    CHECK(std::equal(s5.begin(), s5.end(), va.begin() + long(5 * per)));
    // Values are in [0, 1).
    for (float v : va) {
      CHECK(v >= 0.f);
      CHECK(v < 1.f);
    }
  }
}

TEST_CASE("sampler: different seeds give different values") {
  for (const char *name : kAllSamplers) {
    CAPTURE(name);
    auto a = Make(name, 16, 1), b = Make(name, 16, 2);
    auto va = DrawPixel(*a.sampler, {3, 4}), vb = DrawPixel(*b.sampler, {3, 4});
    size_t same = 0;
    for (size_t i = 0; i < va.size(); ++i) same += va[i] == vb[i];
    CHECK(same < va.size() / 4);
    // Pixel samplers: Clone(k != 0) decorrelates too.
    std::string n = name;
    if (n != "halton" && n != "sobol") {
      auto c = a.sampler->Clone(77);
      CHECK(DrawPixel(*c, {3, 4}) != va);
    }
  }
  // halton and sobol: seed 0 is pbrt-v3's fixed pattern, seeds change it
  // (scrambles), but the pixel-placement dimensions stay in the pixel.
  auto h0 = Make("halton", 16, 0), h0b = Make("halton", 16, 0);
  CHECK(DrawPixel(*h0.sampler, {2, 2}) == DrawPixel(*h0b.sampler, {2, 2}));
}

// Counts how many of `points` fall into each of nx x ny cells; true when
// every cell holds exactly one.
static bool OnePerCell(const std::vector<Vec2f> &points, int nx, int ny) {
  std::vector<int> count(size_t(nx * ny), 0);
  for (Vec2f p : points) {
    int x = std::min(int(p.x * float(nx)), nx - 1), y = std::min(int(p.y * float(ny)), ny - 1);
    ++count[size_t(y * nx + x)];
  }
  return std::all_of(count.begin(), count.end(), [](int c) { return c == 1; });
}
static bool OnePerStratum(const std::vector<float> &v, int n) {
  std::vector<int> count(size_t(n), 0);
  for (float x : v) ++count[size_t(std::min(int(x * float(n)), n - 1))];
  return std::all_of(count.begin(), count.end(), [](int c) { return c == 1; });
}

TEST_CASE("sampler: camera samples of a pixel are stratified (power-of-2 counts)") {
  const int n = 16;
  for (const char *name : {"stratified", "02sequence", "sobol", "maxmindist"}) {
    for (uint64_t seed : {uint64_t(0), uint64_t(9)}) {
      CAPTURE(name);
      CAPTURE(seed);
      auto m = Make(name, n, seed);
      if (std::string(name) == "stratified") {
        ParamSet ps;  // default 4 x 4
        m = Make(name, ps, seed);
      }
      for (Point2i px : {Point2i{0, 0}, Point2i{13, 7}, Point2i{31, 23}}) {
        std::vector<Vec2f> cam;
        std::vector<float> time;
        m.sampler->StartPixel(px);
        do {
          cam.push_back(m.sampler->Get2D());
          time.push_back(m.sampler->Get1D());
        } while (m.sampler->StartNextSample());
        REQUIRE(cam.size() == size_t(n));
        CHECK(OnePerCell(cam, 4, 4));
        std::vector<float> xs, ys;
        for (Vec2f p : cam) { xs.push_back(p.x); ys.push_back(p.y); }
        if (std::string(name) != "stratified") {
          // (0,2)-nets: also 16 x 1, 1 x 16, 8 x 2 and 2 x 8 cells.
          CHECK(OnePerStratum(xs, n));
          CHECK(OnePerStratum(ys, n));
          CHECK(OnePerCell(cam, 8, 2));
          CHECK(OnePerCell(cam, 2, 8));
        }
        if (std::string(name) != "sobol") CHECK(OnePerStratum(time, n));
      }
    }
  }
}

TEST_CASE("sampler: halton pixel samples are stratified in bases 2 and 3") {
  auto m = Make("halton", 18, 0);
  for (Point2i px : {Point2i{0, 0}, Point2i{5, 17}, Point2i{31, 23}}) {
    std::vector<Vec2f> cam;
    m.sampler->StartPixel(px);
    do cam.push_back(m.sampler->Get2D());
    while (m.sampler->StartNextSample());
    std::vector<float> xs, ys;
    for (int i = 0; i < 16; ++i) xs.push_back(cam[size_t(i)].x);
    for (int i = 0; i < 9; ++i) ys.push_back(cam[size_t(i)].y);
    CHECK(OnePerStratum(xs, 16));
    CHECK(OnePerStratum(ys, 9));
    CHECK(OnePerCell(std::vector<Vec2f>(cam.begin(), cam.begin() + 6), 2, 3));
    CHECK(OnePerCell(std::vector<Vec2f>(cam.begin(), cam.begin() + 18), 2, 9));
  }
}

TEST_CASE("sampler: sample arrays (02sequence) are stratified per sample and per pixel") {
  auto m = Make("02sequence", 16, 3);
  REQUIRE(m.sampler->RoundCount(3) == 4);
  m.sampler->Request2DArray(4);
  m.sampler->Request1DArray(4);
  m.sampler->StartPixel({4, 4});
  std::vector<Vec2f> all2;
  std::vector<float> all1;
  do {
    const Vec2f *a = m.sampler->Get2DArray(4);
    const float *b = m.sampler->Get1DArray(4);
    REQUIRE(a != nullptr);
    REQUIRE(b != nullptr);
    CHECK(m.sampler->Get2DArray(4) == nullptr);  // only one was requested
    std::vector<Vec2f> mine(a, a + 4);
    CHECK(OnePerCell(mine, 2, 2));
    CHECK(OnePerStratum(std::vector<float>(b, b + 4), 4));
    all2.insert(all2.end(), a, a + 4);
    all1.insert(all1.end(), b, b + 4);
  } while (m.sampler->StartNextSample());
  CHECK(OnePerCell(all2, 8, 8));
  CHECK(OnePerStratum(all1, 64));
}

TEST_CASE("sampler: global samplers serve arrays and skip their dimensions") {
  for (const char *name : {"halton", "sobol"}) {
    CAPTURE(name);
    auto m = Make(name, 4, 0);
    m.sampler->Request1DArray(3);
    m.sampler->StartPixel({2, 3});
    int count = 0;
    do {
      const float *a = m.sampler->Get1DArray(3);
      REQUIRE(a != nullptr);
      for (int i = 0; i < 3; ++i) {
        CHECK(a[i] >= 0.f);
        CHECK(a[i] < 1.f);
      }
      ++count;
    } while (m.sampler->StartNextSample());
    CHECK(count == 4);
  }
}

// GlobalSampler fills an array when Get1DArray / Get2DArray asks for it;
// the values must be those of pbrt-v3's layout (StartPixel filled them all):
// entry k of sample s's array of size n is the array's dimension of the
// pixel's sample s * n + k. Samples taken out of order (SetSampleNumber)
// and arrays skipped by one sample must not change another's.
TEST_CASE("sampler: global samplers' arrays are pbrt-v3's, filled on demand") {
  for (const char *name : {"halton", "sobol"}) {
    CAPTURE(name);
    auto m = Make(name, 8, 0);
    auto *g = dynamic_cast<GlobalSampler *>(m.sampler.get());
    REQUIRE(g != nullptr);
    g->Request1DArray(3);
    g->Request2DArray(2);
    g->Request2DArray(1);
    const int dim1 = 5, dim2a = 6, dim2b = 8;  // after the 5 camera dimensions, 1D arrays first
    for (Point2i p : {Point2i{3, 5}, Point2i{17, 2}}) {
      g->StartPixel(p);
      for (int s : {5, 0, 7, 2}) {
        CAPTURE(s);
        g->SetSampleNumber(s);
        const float *a = g->Get1DArray(3);
        REQUIRE(a != nullptr);
        for (int k = 0; k < 3; ++k) CHECK(a[k] == g->SampleDimension(g->GetIndexForSample(s * 3 + k), dim1));
        const Vec2f *b = g->Get2DArray(2);
        REQUIRE(b != nullptr);
        for (int k = 0; k < 2; ++k) {
          const int64_t idx = g->GetIndexForSample(s * 2 + k);
          CHECK(b[k].x == g->SampleDimension(idx, dim2a));
          CHECK(b[k].y == g->SampleDimension(idx, dim2a + 1));
        }
        if (s != 2) {  // sample 2 leaves its last array unread
          const Vec2f *c = g->Get2DArray(1);
          REQUIRE(c != nullptr);
          const int64_t idx = g->GetIndexForSample(s);
          CHECK(c[0].x == g->SampleDimension(idx, dim2b));
          CHECK(c[0].y == g->SampleDimension(idx, dim2b + 1));
          CHECK(g->Get2DArray(1) == nullptr);  // every array read
        }
        // Get1D / Get2D go on after the arrays' dimensions.
        const int64_t idx = g->GetIndexForSample(s);
        const Vec2f cam = g->Get2D();
        CHECK(cam.x == g->SampleDimension(idx, 0));
        CHECK(cam.y == g->SampleDimension(idx, 1));
        CHECK(g->Get1D() == g->SampleDimension(idx, 2));
        g->Skip2D();
        const Vec2f after = g->Get2D();
        CHECK(after.x == g->SampleDimension(idx, 10));
        CHECK(after.y == g->SampleDimension(idx, 11));
        CHECK(g->Get1D() == g->SampleDimension(idx, 12));
      }
    }
  }
}

// HaltonSampler's Get1D / Get2D compute the scrambled radical inverse
// inline from its per-dimension record: the values of
// ScrambledRadicalInverse(dim, index, perm, pairs), in every dimension.
TEST_CASE("sampler: halton's inline radical inverse is ScrambledRadicalInverse's") {
  RNG rng;
  LazyRadicalInversePermutations perms(rng);
  for (int dim : {2, 3, 7, 17, 18, 40, 200, 999}) {
    CAPTURE(dim);
    const RadicalInverseDim &d = perms.Dim(dim);
    for (uint64_t a : {uint64_t(0), uint64_t(1), uint64_t(12), uint64_t(31104), uint64_t(1990655),
                       uint64_t(4294967295u), uint64_t(4294967296u), uint64_t(1) << 40, ~uint64_t(0) >> 12}) {
      CAPTURE(a);
      CHECK(ScrambledRadicalInverse(d, a) ==
            ScrambledRadicalInverse(dim, a, perms.ForDimension(dim), perms.PairsForDimension(dim)));
      CHECK(ScrambledRadicalInverse(d, a) == ScrambledRadicalInverse(dim, a, perms.ForDimension(dim)));
    }
  }
}

TEST_CASE("sampler: sample means are ~0.5 in every dimension") {
  for (const char *name : kAllSamplers) {
    CAPTURE(name);
    auto m = Make(name, 16, 5);
    const int dims = 3 * 8;
    std::vector<double> sum(size_t(dims), 0.0);
    int n = 0;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        auto v = DrawPixel(*m.sampler, {x, y});
        for (size_t i = 0; i < v.size(); ++i) sum[i % size_t(dims)] += v[i];
        n += int(v.size() / size_t(dims));
      }
    for (int d = 0; d < dims; ++d) {
      CAPTURE(d);
      // 1024 samples: the standard error of a uniform mean is 0.009.
      CHECK(std::abs(sum[size_t(d)] / n - 0.5) < 0.04);
    }
  }
}

TEST_CASE("lowdiscrepancy: Sobol' matrices match pbrt-v3's (Joe-Kuo) columns") {
  // Spot checks of pbrt-v3's SobolMatrices32, including columns >= 32 whose
  // high bits are not zero.
  CHECK(SobolMatrix(0)[0] == 0x80000000u);
  CHECK(SobolMatrix(0)[31] == 1u);
  CHECK(SobolMatrix(0)[32] == 0u);
  CHECK(SobolMatrix(1)[3] == 0xf0000000u);
  CHECK(SobolMatrix(1)[31] == 0xffffffffu);
  CHECK(SobolMatrix(1)[51] == 0xf000f000u);
  CHECK(SobolMatrix(2)[5] == 0x5c000000u);
  CHECK(SobolMatrix(2)[31] == 0xc5005555u);
  CHECK(SobolMatrix(2)[32] == 0x68808000u);
  CHECK(SobolMatrix(2)[51] == 0x90000000u);
  CHECK(SobolMatrix(3)[4] == 0xf8000000u);
  // Every dimension is a (0,1)-sequence: 2^k points, one per 1/2^k stratum.
  for (int d = 0; d < kNumSobolDimensions; d += 7) {
    std::vector<float> v;
    for (int i = 0; i < 64; ++i) v.push_back(SobolSampleFloat(uint64_t(i), d));
    CHECK_MESSAGE(OnePerStratum(v, 64), "dimension " << d);
  }
}

TEST_CASE("lowdiscrepancy: interval mapping finds the points of each pixel") {
  for (int m : {1, 3, 5}) {
    SobolIntervalMapping map(m);
    const int res = 1 << m;
    for (int px = 0; px < res; px += std::max(1, res / 4))
      for (int py = 0; py < res; py += std::max(1, res / 3)) {
        std::set<uint64_t> seen;
        for (uint64_t f = 0; f < 8; ++f) {
          uint64_t idx = map.Index(f, px, py);
          CHECK((idx >> (2 * m)) == f);  // the frame-th block of 2^2m points
          CHECK(int(SobolSampleFloat(idx, 0) * float(res)) == px);
          CHECK(int(SobolSampleFloat(idx, 1) * float(res)) == py);
          seen.insert(idx);
        }
        CHECK(seen.size() == 8);
      }
  }
}

TEST_CASE("lowdiscrepancy: radical inverses and pbrt-v3's default permutations") {
  CHECK(RadicalInverse(0, 1) == doctest::Approx(0.5));
  CHECK(RadicalInverse(0, 3) == doctest::Approx(0.75));
  CHECK(RadicalInverse(1, 1) == doctest::Approx(1.0 / 3));
  CHECK(RadicalInverse(1, 5) == doctest::Approx(2.0 / 3 + 1.0 / 9));  // 5 = 12_3
  CHECK(InverseRadicalInverse(2, 3, 2) == 6);  // digits "20" reversed: 02_3 -> 20_3
  CHECK(Prime(999) == 7919);
  RNG rng;
  auto perms = ComputeRadicalInversePermutations(rng);
  for (int i : {0, 1, 10, 999}) {
    std::vector<uint16_t> p(perms.begin() + PrimeSum(i), perms.begin() + PrimeSum(i) + Prime(i));
    std::sort(p.begin(), p.end());
    for (int j = 0; j < Prime(i); ++j) CHECK(p[size_t(j)] == j);
  }
  // A permutation that swaps digits 0 and 1 in base 2: 0 -> 0.111... = 1.
  uint16_t swap01[2] = {1, 0};
  CHECK(ScrambledRadicalInverse(0, 0, swap01) == doctest::Approx(1.0).epsilon(1e-6));
}

// The radical inverses divide by multiplication below 2^32 and by plain
// division above: both must give exactly the digits of the textbook loop,
// for every prime base and at the values where the fast path switches.
TEST_CASE("lowdiscrepancy: radical inverses equal the plain-division digit loop bit for bit") {
  RNG rng;
  auto perms = ComputeRadicalInversePermutations(rng);
  auto reference = [](int baseIndex, uint64_t a, const uint16_t *perm) {
    const uint64_t base = uint64_t(Prime(baseIndex));
    const float invBase = 1.f / float(base);
    uint64_t reversed = 0;
    float invBaseN = 1;
    while (a) {
      uint64_t next = a / base, digit = a - next * base;
      reversed = reversed * base + (perm ? perm[digit] : digit);
      invBaseN *= invBase;
      a = next;
    }
    if (!perm) return std::min(float(reversed) * invBaseN, OneMinusEpsilon);
    return std::min(invBaseN * (float(reversed) + invBase * float(perm[0]) / (1 - invBase)), OneMinusEpsilon);
  };
  RNG values(12345);
  std::vector<uint64_t> as = {0, 1, 2, 3, 4294967294ull, 4294967295ull, 4294967296ull, 4294967297ull,
                              (1ull << 40) + 17, ~0ull};
  for (int i = 0; i < 40; ++i) as.push_back(values.UniformUInt32());
  for (int i = 0; i < 10; ++i) as.push_back((uint64_t(values.UniformUInt32()) << 32) | values.UniformUInt32());
  int mismatches = 0;
  for (int b = 1; b < kPrimeTableSize; ++b) {
    // Multiples of the base and their neighbours stress the quotient's rounding.
    const uint64_t p = uint64_t(Prime(b));
    std::vector<uint64_t> here = as;
    for (uint64_t k : {uint64_t(1), p, p * p, UINT32_MAX / p}) {
      here.push_back(k * p);
      here.push_back(k * p - 1);
      here.push_back(k * p + 1);
    }
    const uint16_t *perm = &perms[size_t(PrimeSum(b))];
    // The digit-pair table of the small bases (as the halton sampler uses them).
    std::vector<uint16_t> pairs;
    if (Prime(b) <= kMaxPairBase) {
      pairs.resize(size_t(p * p));
      PairPermutation(int(p), perm, pairs.data());
    }
    for (uint64_t a : here) {
      if (RadicalInverse(b, a) != reference(b, a, nullptr)) ++mismatches;
      if (ScrambledRadicalInverse(b, a, perm) != reference(b, a, perm)) ++mismatches;
      if (!pairs.empty() && ScrambledRadicalInverse(b, a, perm, pairs.data()) != reference(b, a, perm)) ++mismatches;
    }
  }
  CHECK(mismatches == 0);
  // Every index below 3^8 in the pair bases, digit by digit.
  LazyRadicalInversePermutations lazy(RNG{});
  for (int b = 1; Prime(b) <= kMaxPairBase; ++b)
    for (uint64_t a = 0; a < 6561; ++a)
      if (ScrambledRadicalInverse(b, a, lazy.ForDimension(b), lazy.PairsForDimension(b)) !=
          reference(b, a, lazy.ForDimension(b)))
        ++mismatches;
  CHECK(mismatches == 0);
  CHECK(Prime(kPairBaseCount - 1) == kMaxPairBase);
  CHECK(lazy.PairsForDimension(kPairBaseCount) == nullptr);  // the next base has no pair table
}

TEST_CASE("lowdiscrepancy: permutations drawn on demand equal the ones drawn all at once") {
  for (uint64_t seq : {uint64_t(0), uint64_t(7)}) {
    RNG rng;
    if (seq) rng.SetSequence(seq);
    LazyRadicalInversePermutations lazy(rng);
    auto all = ComputeRadicalInversePermutations(rng);
    // Out of order (a high dimension first draws every one below it), then
    // from two threads at once.
    int mismatches = 0;
    auto check = [&](int d, int *bad) {
      const uint16_t *p = lazy.ForDimension(d);
      for (int j = 0; j < Prime(d); ++j)
        if (p[j] != all[size_t(PrimeSum(d) + j)]) ++*bad;
    };
    check(40, &mismatches);
    check(3, &mismatches);
    int bad0 = 0, bad1 = 0;
    std::thread t0([&] { for (int d = 0; d < kPrimeTableSize; d += 2) check(d, &bad0); });
    std::thread t1([&] { for (int d = kPrimeTableSize - 1; d > 0; d -= 2) check(d, &bad1); });
    t0.join();
    t1.join();
    CHECK(mismatches + bad0 + bad1 == 0);
  }
}

// Skip2D stands for a Get2D whose value is not used: every later value must
// be the one the sampler gives after a real Get2D, for every sampler, with
// and without requested arrays (the global samplers skip their block).
TEST_CASE("sampler: Skip2D leaves the later dimensions where Get2D does") {
  for (const char *name : kAllSamplers)
    for (bool arrays : {false, true}) {
      CAPTURE(name);
      CAPTURE(arrays);
      Made a = Make(name, 16, 3), b = Make(name, 16, 3);
      if (arrays)
        for (Sampler *s : {a.sampler.get(), b.sampler.get()}) {
          s->Request2DArray(s->RoundCount(4));
          s->Request1DArray(s->RoundCount(2));
        }
      int mismatches = 0;
      for (Point2i p : {Point2i{0, 0}, Point2i{5, 3}}) {
        a.sampler->StartPixel(p);
        b.sampler->StartPixel(p);
        do {
          for (int k = 0; k < 6; ++k) {
            // k even: one 2D skipped in b (at the camera dimensions, across
            // the array block and beyond); then both must agree.
            Vec2f va = a.sampler->Get2D();
            if (k % 2 == 0) b.sampler->Skip2D();
            else if (b.sampler->Get2D().x != va.x) ++mismatches;
            if (a.sampler->Get1D() != b.sampler->Get1D()) ++mismatches;
          }
          b.sampler->StartNextSample();
        } while (a.sampler->StartNextSample());
      }
      CHECK(mismatches == 0);
    }
}

TEST_CASE("rng: PCG32 matches the reference sequence of pbrt-v3's default RNG") {
  // The PCG reference demo (pcg32_srandom(42, 54)) prints 0xa15c02b7 0x7b47f409 ...
  RNG rng;
  rng.SetSequence(54u, 42u);
  CHECK(rng.UniformUInt32() == 0xa15c02b7u);
  CHECK(rng.UniformUInt32() == 0x7b47f409u);
  CHECK(rng.UniformUInt32() == 0xba1d3330u);
  // Advance(k) skips exactly k outputs.
  RNG a(7), b(7);
  for (int i = 0; i < 1000; ++i) a.UniformUInt32();
  b.Advance(1000);
  CHECK(a.UniformUInt32() == b.UniformUInt32());
}

TEST_CASE("sampler: hostile parameters are clamped with warnings, never crash") {
  ParamSet huge;
  huge.Add(IntParam("pixelsamples", 1 << 30));
  auto r = Make("random", huge);
  CHECK(r.sampler->samplesPerPixel == kMaxSamplesPerPixel);
  CHECK(r.warnings.size() == 1);
  for (const char *name : kAllSamplers) {
    CAPTURE(name);
    ParamSet ps;
    ps.Add(IntParam("pixelsamples", 0));
    ps.Add(IntParam("dimensions", -5));
    ps.Add(IntParam("xsamples", 0));
    ps.Add(IntParam("ysamples", -2));
    auto m = Make(name, ps, 0, -1, Bounds2i{{0, 0}, {0, 0}});
    CHECK(m.sampler->samplesPerPixel >= 1);
    auto v = DrawPixel(*m.sampler, {0, 0});
    CHECK(!v.empty());
  }
}
