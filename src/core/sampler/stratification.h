// Stratified and Latin-hypercube sample patterns (pbrt-v3's sampling.h
// helpers), consuming the generator in the same order as pbrt-v3.
#pragma once
#include <algorithm>

#include "math/vecmath.h"
#include "sampler/rng.h"

namespace lsc {

inline void StratifiedSample1D(float *samples, int n, RNG &rng, bool jitter) {
  float inv = 1.f / float(n);
  for (int i = 0; i < n; ++i) {
    float delta = jitter ? rng.UniformFloat() : 0.5f;
    samples[i] = std::min((float(i) + delta) * inv, OneMinusEpsilon);
  }
}

inline void StratifiedSample2D(Vec2f *samples, int nx, int ny, RNG &rng, bool jitter) {
  float dx = 1.f / float(nx), dy = 1.f / float(ny);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      float jx = jitter ? rng.UniformFloat() : 0.5f;
      float jy = jitter ? rng.UniformFloat() : 0.5f;
      samples->x = std::min((float(x) + jx) * dx, OneMinusEpsilon);
      samples->y = std::min((float(y) + jy) * dy, OneMinusEpsilon);
      ++samples;
    }
}

// n samples in nDim dimensions, each dimension stratified into n strata and
// independently permuted. `samples` holds n * nDim floats, point-major.
inline void LatinHypercube(float *samples, int n, int nDim, RNG &rng) {
  float inv = 1.f / float(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < nDim; ++j) {
      float sj = (float(i) + rng.UniformFloat()) * inv;
      samples[nDim * i + j] = std::min(sj, OneMinusEpsilon);
    }
  for (int i = 0; i < nDim; ++i)
    for (int j = 0; j < n; ++j) {
      int other = j + int(rng.UniformUInt32(uint32_t(n - j)));
      std::swap(samples[nDim * j + i], samples[nDim * other + i]);
    }
}

}  // namespace lsc
