#include "film/light_group_image.h"

#include <cstring>

namespace lsc {

LightGroupImage::LightGroupImage(int width, int height, std::vector<LightGroup> groups, int halves)
    : fullWidth(width), fullHeight(height), width_(width), height_(height), halves_(halves),
      groups_(std::move(groups)) {
  sums_.assign(size_t(halves_) * groups_.size() * size_t(NumPixels()) * 3, 0.f);
  weights_.assign(size_t(halves_) * size_t(NumPixels()), 0.f);
}

// Normalised RGB of one group for pixels [p0, p1), into out.
static void GroupRGBPixels(const LightGroupImage &img, int group, int half, size_t p0, size_t p1, float *out) {
  int h0 = half < 0 ? 0 : half, h1 = half < 0 ? img.NumHalves() : half + 1;
  for (size_t p = p0; p < p1; ++p) {
    double w = 0, r = 0, g = 0, b = 0;
    for (int h = h0; h < h1; ++h) {
      const float *s = img.Sum(h, group) + p * 3;
      r += s[0]; g += s[1]; b += s[2];
      w += img.Weight(h)[p];
    }
    float *o = out + (p - p0) * 3;
    o[0] = o[1] = o[2] = 0.f;
    if (w != 0) {
      o[0] = float(r / w);
      o[1] = float(g / w);
      o[2] = float(b / w);
    }
  }
}

std::vector<float> LightGroupImage::GroupRGB(int group, int half) const {
  std::vector<float> out(size_t(NumPixels()) * 3, 0.f);
  GroupRGBPixels(*this, group, half, 0, size_t(NumPixels()), out.data());
  return out;
}

std::vector<float> LightGroupImage::Combine(const std::vector<float> &scales, int half) const {
  std::vector<float> out(size_t(NumPixels()) * 3, 0.f);
  CombineRows(0, height_, out.data(), scales, half);
  return out;
}

void LightGroupImage::CombineRows(int y0, int y1, float *out, const std::vector<float> &scales, int half) const {
  const size_t p0 = size_t(y0) * size_t(width_), p1 = size_t(y1) * size_t(width_), n = (p1 - p0) * 3;
  std::fill(out, out + n, 0.f);
  std::vector<float> rgb(n);
  for (int g = 0; g < NumGroups(); ++g) {
    float s = scales.empty() ? 1.f : scales[size_t(g)];
    if (s == 0) continue;
    GroupRGBPixels(*this, g, half, p0, p1, rgb.data());
    for (size_t i = 0; i < n; ++i) out[i] += s * rgb[i];
  }
}

void LightGroupImage::SetNormalized(int half, int group, const std::vector<float> &rgb) {
  float *s = Sum(half, group);
  for (size_t i = 0; i < size_t(NumPixels()) * 3; ++i) s[i] = rgb[i];
}

void LightGroupImage::SetUnitWeights(int half) {
  float *w = Weight(half);
  std::fill_n(w, size_t(NumPixels()), 1.f);
}

void LightGroupImage::ShiftRowsUp(int firstRow) {
  firstRow = std::clamp(firstRow, 0, height_);
  if (firstRow == 0) return;
  const size_t W = size_t(width_), keep = size_t(height_ - firstRow), drop = size_t(firstRow);
  auto shift = [&](float *plane, size_t channels) {
    std::memmove(plane, plane + drop * W * channels, keep * W * channels * sizeof(float));
    std::fill(plane + keep * W * channels, plane + size_t(height_) * W * channels, 0.f);
  };
  for (int h = 0; h < halves_; ++h) {
    shift(Weight(h), 1);
    for (int g = 0; g < NumGroups(); ++g) shift(Sum(h, g), 3);
    if (HasSplats())
      for (int g = 0; g < NumGroups(); ++g) shift(Splat(h, g), 3);
  }
}

void LightGroupImage::FoldSplats() {
  if (!HasSplats()) return;
  const size_t np = size_t(NumPixels());
  for (int h = 0; h < halves_; ++h) {
    const float scale = size_t(h) < splatScale.size() ? splatScale[size_t(h)] : 0.f;
    const float *w = Weight(h);
    for (int g = 0; g < NumGroups(); ++g) {
      float *dst = Sum(h, g);
      const float *src = Splat(h, g);
      for (size_t p = 0; p < np; ++p) {
        const float k = w[p] * scale;
        for (int c = 0; c < 3; ++c) dst[p * 3 + size_t(c)] += k * src[p * 3 + size_t(c)];
      }
    }
  }
  splats_.clear();
  splats_.shrink_to_fit();
  hasSplats_ = false;
  splatScale.clear();
}

}  // namespace lsc
