// Synthetic light-group images for the LSC tests and benchmark: smooth
// random "light footprints" (sums of Gaussian blobs), duplicates, zero
// groups, coloured groups, optional per-half noise.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "film/light_group_image.h"

namespace lsc::testing {

// A smooth non-negative RGB image: a few Gaussian blobs of the given colour.
inline std::vector<float> SmoothImage(int W, int H, uint64_t seed, float intensity, float r = 1, float g = 1,
                                      float b = 1, int blobs = 3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> img(size_t(W) * H * 3, 0.f);
  for (int k = 0; k < blobs; ++k) {
    float cx = u(rng) * W, cy = u(rng) * H, sig = (0.15f + 0.35f * u(rng)) * float(std::max(W, H));
    float a = intensity * (0.5f + u(rng));
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        float d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sig * sig);
        float v = a * std::exp(-d2);
        float *p = &img[(size_t(y) * W + x) * 3];
        p[0] += v * r; p[1] += v * g; p[2] += v * b;
      }
  }
  return img;
}

// Builds a LightGroupImage with unit weights; group g lists light g.
// halves == 2: each half gets independent multiplicative noise of relative
// std-dev `noise` (0 = identical halves).
inline LightGroupImage MakeLightGroupImage(int W, int H, const std::vector<std::vector<float>> &groups, int halves = 1,
                                           float noise = 0.f, uint64_t seed = 7) {
  std::vector<LightGroup> lg;
  for (size_t g = 0; g < groups.size(); ++g) lg.push_back({"light" + std::to_string(g), {int(g)}});
  LightGroupImage img(W, H, lg, halves);
  // Cheap zero-mean noise of std-dev `noise` (uniform, xorshift): the
  // benchmark's 100 groups x 2 halves x 640x480x3 values need it fast.
  uint64_t state = seed * 0x9E3779B97F4A7C15ull + 1;
  auto u = [&]() {
    state ^= state << 13; state ^= state >> 7; state ^= state << 17;
    return float(state >> 40) * (1.f / 16777216.f);
  };
  for (int h = 0; h < halves; ++h) {
    img.SetUnitWeights(h);
    for (size_t g = 0; g < groups.size(); ++g) {
      std::vector<float> v = groups[g];
      if (noise > 0)
        for (float &x : v) x = std::max(0.f, x * (1 + noise * 1.7320508f * (2 * u() - 1)));
      img.SetNormalized(h, int(g), v);
    }
  }
  img.samplesPerPixel = halves;
  return img;
}

}  // namespace lsc::testing
