// Helpers shared by the render_* tests: parse a scene from text, render it.
#pragma once
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "parser/parser.h"
#include "render/render.h"

namespace lsc::test {

inline std::unique_ptr<SceneDescription> ParseScene(const std::string &text) {
  return ParseString(text, "test.pbrt", ".");
}

inline LightGroupImage RenderText(const std::string &text, RenderOptions opts = {}) {
  auto desc = ParseScene(text);
  opts.quiet = true;
  return Render(*desc, opts);
}

// Bit-for-bit equality of two renders: shape, every half's weights and every
// group's sums (determinism and banded-vs-whole-film tests).
inline bool SameBits(const LightGroupImage &a, const LightGroupImage &b) {
  if (a.NumGroups() != b.NumGroups() || a.Width() != b.Width() || a.Height() != b.Height() ||
      a.NumHalves() != b.NumHalves())
    return false;
  for (int h = 0; h < a.NumHalves(); ++h) {
    if (std::memcmp(a.Weight(h), b.Weight(h), sizeof(float) * size_t(a.NumPixels())) != 0) return false;
    for (int g = 0; g < a.NumGroups(); ++g)
      if (std::memcmp(a.Sum(h, g), b.Sum(h, g), sizeof(float) * 3 * size_t(a.NumPixels())) != 0) return false;
  }
  return true;
}

// Mean and standard error of the mean over all pixels of one channel of rgb.
struct MeanStat {
  double mean = 0, stderr_ = 0;
};
inline MeanStat PixelMean(const std::vector<float> &rgb, int channel) {
  size_t n = rgb.size() / 3;
  double s = 0, s2 = 0;
  for (size_t i = 0; i < n; ++i) {
    double v = rgb[i * 3 + size_t(channel)];
    s += v;
    s2 += v * v;
  }
  MeanStat m;
  m.mean = s / double(n);
  double var = std::max(0.0, s2 / double(n) - m.mean * m.mean);
  m.stderr_ = std::sqrt(var / double(n));
  return m;
}

}  // namespace lsc::test
