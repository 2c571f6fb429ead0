#include "texture/noise.h"

#include <array>

namespace lsc {

namespace {

// Ken Perlin's permutation of 0..255 from his public reference
// implementation of improved noise (the table pbrt-v3 uses).
constexpr int kPerm[256] = {
    151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,  103, 30,  69,  142,
    8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,  0,   26,  197, 62,  94,  252, 219, 203,
    117, 35,  11,  32,  57,  177, 33,  88,  237, 149, 56,  87,  174, 20,  125, 136, 171, 168, 68,  175, 74,  165,
    71,  134, 139, 48,  27,  166, 77,  146, 158, 231, 83,  111, 229, 122, 60,  211, 133, 230, 220, 105, 92,  41,
    55,  46,  245, 40,  244, 102, 143, 54,  65,  25,  63,  161, 1,   216, 80,  73,  209, 76,  132, 187, 208, 89,
    18,  169, 200, 196, 135, 130, 116, 188, 159, 86,  164, 100, 109, 198, 173, 186, 3,   64,  52,  217, 226, 250,
    124, 123, 5,   202, 38,  147, 118, 126, 255, 82,  85,  212, 207, 206, 59,  227, 47,  16,  58,  17,  182, 189,
    28,  42,  223, 183, 170, 213, 119, 248, 152, 2,   44,  154, 163, 70,  221, 153, 101, 155, 167, 43,  172, 9,
    129, 22,  39,  253, 19,  98,  108, 110, 79,  113, 224, 232, 178, 185, 112, 104, 218, 246, 97,  228, 251, 34,
    242, 193, 238, 210, 144, 12,  191, 179, 162, 241, 81,  51,  145, 235, 249, 14,  239, 107, 49,  192, 214, 31,
    181, 199, 106, 157, 184, 84,  204, 176, 115, 121, 50,  45,  127, 4,   150, 254, 138, 236, 205, 93,  222, 114,
    67,  29,  24,  72,  243, 141, 128, 195, 78,  66,  215, 61,  156, 180};

constexpr std::array<int, 512> MakeDoubled() {
  std::array<int, 512> a{};
  for (int i = 0; i < 512; ++i) a[size_t(i)] = kPerm[i & 255];
  return a;
}
constexpr std::array<int, 512> kPerm2 = MakeDoubled();

// Perlin's gradient for hash h: +-u +- v with (u, v) = (dx, dy), (dx, dz) or
// (dy, dz) by h's bits (pbrt-v3's Grad). As a table of +-1 / 0 weights per
// axis, so that the hash selects no branch (its bits are random: the
// branches mispredicted). u precedes v in x, y, z order, so gx dx + gy dy +
// gz dz adds the same two terms in the same order (the zero term changes
// nothing but the sign of a zero).
struct Gradient {
  float x, y, z;
};
constexpr Gradient MakeGradient(int h) {
  const bool uIsX = h < 8 || h == 12 || h == 13, vIsY = h < 4 || h == 12 || h == 13;
  const float su = (h & 1) ? -1.f : 1.f, sv = (h & 2) ? -1.f : 1.f;
  Gradient g{0, 0, 0};
  if (uIsX) g.x = su;
  else g.y = su;
  if (vIsY) g.y = sv;
  else g.z = sv;
  return g;
}
constexpr std::array<Gradient, 16> MakeGradients() {
  std::array<Gradient, 16> a{};
  for (int h = 0; h < 16; ++h) a[size_t(h)] = MakeGradient(h);
  return a;
}
constexpr std::array<Gradient, 16> kGradients = MakeGradients();

inline float Grad(int x, int y, int z, float dx, float dy, float dz) {
  const Gradient &g = kGradients[size_t(kPerm2[size_t(kPerm2[size_t(kPerm2[size_t(x)] + y)] + z)] & 15)];
  return g.x * dx + g.y * dy + g.z * dz;
}

// Quintic fade 6t^5 - 15t^4 + 10t^3 (C2-continuous lattice blending).
inline float NoiseWeight(float t) {
  float t3 = t * t * t, t4 = t3 * t;
  return 6 * t4 * t - 15 * t4 + 10 * t3;
}

inline float SmoothStep(float lo, float hi, float v) {
  float t = Clamp((v - lo) / (hi - lo), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

// Lattice cell of a coordinate; huge or non-finite values are folded to a
// valid cell instead of overflowing the int conversion.
inline int Cell(float x) {
  float f = std::floor(x);
  if (!(std::abs(f) < 2e9f)) return 0;
  return int(f);
}

// Number of octaves below the Nyquist limit of the footprint.
inline float OctaveCount(const Vec3f &dpdx, const Vec3f &dpdy, int maxOctaves) {
  float len2 = std::max(LengthSquared(dpdx), LengthSquared(dpdy));
  float n = -1 - .5f * std::log2(len2);  // +inf for a zero footprint
  if (std::isnan(n)) n = 0;
  return Clamp(n, 0.f, float(std::max(maxOctaves, 0)));
}

}  // namespace

const int *NoisePermutation() { return kPerm2.data(); }

float Noise(float x, float y, float z) {
  int ix = Cell(x), iy = Cell(y), iz = Cell(z);
  float dx = x - float(ix), dy = y - float(iy), dz = z - float(iz);
  if (!std::isfinite(dx) || !std::isfinite(dy) || !std::isfinite(dz)) return 0;
  ix &= 255;
  iy &= 255;
  iz &= 255;
  float w000 = Grad(ix, iy, iz, dx, dy, dz);
  float w100 = Grad(ix + 1, iy, iz, dx - 1, dy, dz);
  float w010 = Grad(ix, iy + 1, iz, dx, dy - 1, dz);
  float w110 = Grad(ix + 1, iy + 1, iz, dx - 1, dy - 1, dz);
  float w001 = Grad(ix, iy, iz + 1, dx, dy, dz - 1);
  float w101 = Grad(ix + 1, iy, iz + 1, dx - 1, dy, dz - 1);
  float w011 = Grad(ix, iy + 1, iz + 1, dx, dy - 1, dz - 1);
  float w111 = Grad(ix + 1, iy + 1, iz + 1, dx - 1, dy - 1, dz - 1);
  float wx = NoiseWeight(dx), wy = NoiseWeight(dy), wz = NoiseWeight(dz);
  float x00 = Lerp(wx, w000, w100), x10 = Lerp(wx, w010, w110);
  float x01 = Lerp(wx, w001, w101), x11 = Lerp(wx, w011, w111);
  float y0 = Lerp(wy, x00, x10), y1 = Lerp(wy, x01, x11);
  return Lerp(wz, y0, y1);
}

float FBm(const Vec3f &p, const Vec3f &dpdx, const Vec3f &dpdy, float omega, int maxOctaves) {
  float n = OctaveCount(dpdx, dpdy, maxOctaves);
  int nInt = int(std::floor(n));
  float sum = 0, lambda = 1, o = 1;
  for (int i = 0; i < nInt; ++i) {
    sum += o * Noise(lambda * p);
    lambda *= 1.99f;
    o *= omega;
  }
  float nPartial = n - float(nInt);
  sum += o * SmoothStep(.3f, .7f, nPartial) * Noise(lambda * p);
  return sum;
}

float Turbulence(const Vec3f &p, const Vec3f &dpdx, const Vec3f &dpdy, float omega, int maxOctaves) {
  float n = OctaveCount(dpdx, dpdy, maxOctaves);
  int nInt = int(std::floor(n));
  float sum = 0, lambda = 1, o = 1;
  for (int i = 0; i < nInt; ++i) {
    sum += o * std::abs(Noise(lambda * p));
    lambda *= 1.99f;
    o *= omega;
  }
  // The clamped octaves contribute their average |noise| of about 0.2.
  float nPartial = n - float(nInt);
  sum += o * Lerp(SmoothStep(.3f, .7f, nPartial), 0.2f, std::abs(Noise(lambda * p)));
  for (int i = nInt; i < maxOctaves; ++i) {
    sum += o * 0.2f;
    o *= omega;
  }
  return sum;
}

}  // namespace lsc
