// The display colour pipeline's building blocks, shared by the metrics
// (metrics.h) and the noise-aware change estimate (change_estimate.h):
// linear sRGB -> XYZ (D65) matrix, the CIELAB f() with a fast cube root, and
// its derivative. Inline: they sit in per-pixel loops.
#pragma once
#include <cstdint>
#include <cstring>

namespace lsc {
namespace colour {

// sRGB primaries, D65 (IEC 61966-2-1).
constexpr float kM[3][3] = {{0.4124564f, 0.3575761f, 0.1804375f},
                            {0.2126729f, 0.7151522f, 0.0721750f},
                            {0.0193339f, 0.1191920f, 0.9503041f}};
// White = XYZ of RGB (1,1,1): the row sums, so that white is exactly L=100, a=b=0.
constexpr float kXn = kM[0][0] + kM[0][1] + kM[0][2];
constexpr float kYn = kM[1][0] + kM[1][1] + kM[1][2];
constexpr float kZn = kM[2][0] + kM[2][1] + kM[2][2];

// Cube root for x >= 0: exponent trick + 2 Newton steps (rel. error < 1e-5,
// i.e. < 1e-3 in L*), several times faster than std::cbrt and vectorisable.
inline float FastCbrt(float x) {
  if (x <= 0) return 0;
  uint32_t i;
  std::memcpy(&i, &x, 4);
  i = i / 3 + 709921077u;
  float y;
  std::memcpy(&y, &i, 4);
  for (int k = 0; k < 2; ++k) y = (2.f * y + x / (y * y)) * (1.f / 3.f);
  return y;
}

// CIELAB's f(t) and its derivative.
inline float LabF(float t) {
  constexpr float d = 6.f / 29.f;
  return t > d * d * d ? FastCbrt(t) : t * (1.f / (3.f * d * d)) + 4.f / 29.f;
}
inline float LabFPrime(float t) {
  constexpr float d = 6.f / 29.f;
  if (!(t > d * d * d)) return 1.f / (3.f * d * d);
  float c = FastCbrt(t);
  return 1.f / (3.f * c * c);
}

inline float Clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

}  // namespace colour
}  // namespace lsc
