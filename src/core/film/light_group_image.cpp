#include "film/light_group_image.h"

namespace lsc {

LightGroupImage::LightGroupImage(int width, int height, std::vector<LightGroup> groups, int halves)
    : fullWidth(width), fullHeight(height), width_(width), height_(height), halves_(halves),
      groups_(std::move(groups)) {
  sums_.assign(size_t(halves_) * groups_.size() * size_t(NumPixels()) * 3, 0.f);
  weights_.assign(size_t(halves_) * size_t(NumPixels()), 0.f);
}

std::vector<float> LightGroupImage::GroupRGB(int group, int half) const {
  std::vector<float> out(size_t(NumPixels()) * 3, 0.f);
  int h0 = half < 0 ? 0 : half, h1 = half < 0 ? halves_ : half + 1;
  for (int p = 0; p < NumPixels(); ++p) {
    double w = 0, r = 0, g = 0, b = 0;
    for (int h = h0; h < h1; ++h) {
      const float *s = Sum(h, group) + size_t(p) * 3;
      r += s[0]; g += s[1]; b += s[2];
      w += Weight(h)[p];
    }
    if (w != 0) {
      out[size_t(p) * 3 + 0] = float(r / w);
      out[size_t(p) * 3 + 1] = float(g / w);
      out[size_t(p) * 3 + 2] = float(b / w);
    }
  }
  return out;
}

std::vector<float> LightGroupImage::Combine(const std::vector<float> &scales, int half) const {
  std::vector<float> out(size_t(NumPixels()) * 3, 0.f);
  for (int g = 0; g < NumGroups(); ++g) {
    float s = scales.empty() ? 1.f : scales[size_t(g)];
    if (s == 0) continue;
    std::vector<float> rgb = GroupRGB(g, half);
    for (size_t i = 0; i < out.size(); ++i) out[i] += s * rgb[i];
  }
  return out;
}

void LightGroupImage::SetNormalized(int half, int group, const std::vector<float> &rgb) {
  float *s = Sum(half, group);
  for (size_t i = 0; i < size_t(NumPixels()) * 3; ++i) s[i] = rgb[i];
}

void LightGroupImage::SetUnitWeights(int half) {
  float *w = Weight(half);
  for (int p = 0; p < NumPixels(); ++p) w[p] = 1.f;
}

}  // namespace lsc
