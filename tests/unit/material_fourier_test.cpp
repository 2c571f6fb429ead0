// FourierBSDFTable parsing: valid synthetic tables load, damaged ones are
// rejected with a message (never a crash or an out-of-bounds read).
#include <doctest/doctest.h>

#include <cstring>

#include "material/fourier_bxdf.h"

using namespace lsc;

namespace {
void Put32(std::vector<unsigned char> &b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back((unsigned char)(v >> (8 * i)));
}
void PutF(std::vector<unsigned char> &b, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  Put32(b, u);
}
// A 2x2 one-channel table: constant BSDF value k in every direction pair
// (series of length 1), with a consistent cdf.
std::vector<unsigned char> MakeTable(float k, int nMu = 2) {
  std::vector<unsigned char> b = {'S', 'C', 'A', 'T', 'F', 'U', 'N', 1};
  int n2 = nMu * nMu;
  Put32(b, 1);        // flags
  Put32(b, uint32_t(nMu));
  Put32(b, uint32_t(n2));  // nCoeffs
  Put32(b, 1);        // mMax
  Put32(b, 1);        // nChannels
  Put32(b, 1);        // nBases
  for (int i = 0; i < 3; ++i) Put32(b, 0);
  PutF(b, 1.f);       // eta
  for (int i = 0; i < 4; ++i) Put32(b, 0);
  for (int i = 0; i < nMu; ++i) PutF(b, -1 + 2.f * i / float(nMu - 1));
  for (int o = 0; o < nMu; ++o)
    for (int i = 0; i < nMu; ++i) PutF(b, k * (1 + 2.f * i / float(nMu - 1)));  // cdf over mu_i
  for (int i = 0; i < n2; ++i) {
    Put32(b, uint32_t(i));  // offset
    Put32(b, 1);            // length
  }
  for (int i = 0; i < n2; ++i) PutF(b, k);
  return b;
}
}  // namespace

TEST_CASE("fourier: a synthetic table parses and evaluates to its constant") {
  FourierBSDFTable t;
  std::string err;
  REQUIRE(FourierBSDFTable::Parse(MakeTable(0.25f), "synthetic", &t, &err));
  FourierBSDF f(t, TransportMode::Importance);
  Vec3f wo = Normalize(Vec3f(0.2f, 0.1f, 0.9f)), wi = Normalize(Vec3f(-0.3f, 0.4f, 0.7f));
  // f = a0 / |mu_i| (pbrt-v3 stores f * |cos theta_i|).
  CHECK(f.f(wo, wi).r == doctest::Approx(0.25f / wi.z).epsilon(1e-4));
}

TEST_CASE("fourier: damaged files are rejected with a message") {
  FourierBSDFTable t;
  std::string err;
  std::vector<unsigned char> good = MakeTable(0.25f, 3);
  REQUIRE(FourierBSDFTable::Parse(good, "x", &t, &err));
  // Every truncation fails cleanly.
  for (size_t n = 0; n < good.size(); ++n) {
    std::vector<unsigned char> cut(good.begin(), good.begin() + long(n));
    err.clear();
    CHECK_FALSE(FourierBSDFTable::Parse(cut, "x", &t, &err));
    CHECK(!err.empty());
  }
  auto corrupt = [&](size_t at, uint32_t v) {
    std::vector<unsigned char> b = good;
    for (int i = 0; i < 4; ++i) b[at + size_t(i)] = (unsigned char)(v >> (8 * i));
    err.clear();
    bool ok = FourierBSDFTable::Parse(b, "x", &t, &err);
    return !ok && !err.empty();
  };
  CHECK(corrupt(0, 0x54414353u + 1));      // magic
  CHECK(corrupt(8, 3));                    // flags
  CHECK(corrupt(12, 0x7fffffffu));         // nMu huge
  CHECK(corrupt(12, 1));                   // nMu too small
  CHECK(corrupt(16, 0xffffffffu));         // nCoeffs negative
  CHECK(corrupt(20, 0));                   // mMax 0
  CHECK(corrupt(24, 2));                   // 2 channels
  CHECK(corrupt(28, 4));                   // textured
  // First coefficient block: offset beyond the coefficient array.
  size_t nMu = 3, blocks = 64 + 4 * (nMu + nMu * nMu);
  CHECK(corrupt(blocks, 1000));
  CHECK(corrupt(blocks + 4, 5));           // length > mMax
  // Unsorted zenith nodes.
  std::vector<unsigned char> b = good;
  std::swap_ranges(b.begin() + 64, b.begin() + 68, b.begin() + 72);
  CHECK_FALSE(FourierBSDFTable::Parse(b, "x", &t, &err));
  CHECK_FALSE(FourierBSDFTable::Read("/nonexistent/file.bsdf", &t, &err));
  CHECK(err.find("/nonexistent/file.bsdf") != std::string::npos);
}
