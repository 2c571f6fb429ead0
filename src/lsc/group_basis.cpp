#include "lsc/group_basis.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "lsc/metrics.h"

namespace lsc {

GroupImageView::GroupImageView(const LightGroupImage &img, int half) : img_(&img), half_(half) {
  h0_ = half < 0 ? 0 : half;
  h1_ = half < 0 ? img.NumHalves() : half + 1;
  invWeight_.assign(size_t(img.NumPixels()), 0.f);
  for (int p = 0; p < img.NumPixels(); ++p) {
    double w = 0;
    for (int h = h0_; h < h1_; ++h) w += img.Weight(h)[p];
    invWeight_[size_t(p)] = w != 0 ? float(1.0 / w) : 0.f;
  }
}

void GroupImageView::Combine(const float *scales, float *out) const { WeightedSum(scales, nullptr, out); }

void GroupImageView::CombineDelta(const float *base, const float *delta, float *out) const {
  WeightedSum(delta, base, out);
}

void GroupImageView::WeightedSum(const float *weights, const float *base, float *out) const {
  if (!img_) return;
  const size_t n = size_t(NumPixels());
  const int G = NumGroups();
  // Pixel chunks small enough that the output chunk stays in L1/L2 while
  // every group's slice is streamed through it.
  constexpr size_t kChunk = 2048;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, (n + kChunk - 1) / kChunk), [&](const tbb::blocked_range<size_t> &r) {
    for (size_t chunk = r.begin(); chunk < r.end(); ++chunk) {
      size_t p0 = chunk * kChunk, p1 = std::min(n, p0 + kChunk);
      float *o = out + 3 * p0;
      const size_t len = 3 * (p1 - p0);
      std::fill(o, o + len, 0.f);
      for (int g = 0; g < G; ++g) {
        const float w = weights[g];
        if (w == 0) continue;
        for (int h = h0_; h < h1_; ++h) {
          const float *src = img_->Sum(h, g) + 3 * p0;
          for (size_t i = 0; i < len; ++i) o[i] += w * src[i];
        }
      }
      if (base) {
        for (size_t p = p0; p < p1; ++p) {
          float iw = invWeight_[p];
          float *q = out + 3 * p;
          const float *b = base + 3 * p;
          q[0] = b[0] + q[0] * iw; q[1] = b[1] + q[1] * iw; q[2] = b[2] + q[2] * iw;
        }
      } else {
        for (size_t p = p0; p < p1; ++p) {
          float iw = invWeight_[p];
          float *q = out + 3 * p;
          q[0] *= iw; q[1] *= iw; q[2] *= iw;
        }
      }
    }
  });
}

std::vector<float> GroupImageView::Combine(const std::vector<float> &scales) const {
  std::vector<float> out(size_t(NumPixels()) * 3);
  Combine(scales.data(), out.data());
  return out;
}

std::vector<float> GroupImageView::Beauty() const {
  return Combine(std::vector<float>(size_t(NumGroups()), 1.f));
}

std::vector<float> GroupImageView::Group(int g) const {
  std::vector<float> s(size_t(NumGroups()), 0.f);
  s[size_t(g)] = 1.f;
  return Combine(s);
}

float GroupImageView::At(int g, size_t i) const {
  float v = 0;
  for (int h = h0_; h < h1_; ++h) v += img_->Sum(h, g)[i];
  return v * invWeight_[i / 3];
}

void GroupImageView::GroupSpan(int g, size_t p0, size_t p1, float *out) const {
  const size_t len = 3 * (p1 - p0);
  const float *a = img_->Sum(h0_, g) + 3 * p0;
  for (size_t i = 0; i < len; ++i) out[i] = a[i];
  for (int h = h0_ + 1; h < h1_; ++h) {
    const float *b = img_->Sum(h, g) + 3 * p0;
    for (size_t i = 0; i < len; ++i) out[i] += b[i];
  }
  for (size_t p = p0; p < p1; ++p) {
    float iw = invWeight_[p];
    float *q = out + 3 * (p - p0);
    q[0] *= iw; q[1] *= iw; q[2] *= iw;
  }
}

int DownsampledBasis::FactorFor(int width, int height, size_t maxPixels) {
  int f = 1;
  while (size_t((width + f - 1) / f) * size_t((height + f - 1) / f) > std::max<size_t>(1, maxPixels)) ++f;
  return f;
}

DownsampledBasis::DownsampledBasis(const GroupImageView &view, int factor, Channels ch)
    : groups_(view.NumGroups()), factor_(std::max(1, factor)), ch_(ch) {
  const int W = view.Width(), H = view.Height(), f = factor_;
  w_ = (W + f - 1) / f;
  h_ = (H + f - 1) / f;
  const int C = NumChannels();
  stride_ = size_t(w_) * size_t(h_) * size_t(C);
  data_.assign(stride_ * size_t(groups_), 0.f);
  tbb::parallel_for(0, groups_, [&](int g) {
    float *dst = data_.data() + size_t(g) * stride_;
    std::vector<float> row(size_t(W) * 3);
    for (int y = 0; y < H; ++y) {
      int oy = y / f;
      view.GroupSpan(g, size_t(y) * size_t(W), size_t(y + 1) * size_t(W), row.data());
      for (int x = 0; x < W; ++x) {
        const float *v = &row[size_t(x) * 3];
        float r = v[0], gg = v[1], b = v[2];
        float *o = dst + (size_t(oy) * size_t(w_) + size_t(x / f)) * size_t(C);
        if (C == 3) { o[0] += r; o[1] += gg; o[2] += b; }
        else o[0] += Rec709Luminance(r, gg, b);
      }
    }
    for (int oy = 0; oy < h_; ++oy)
      for (int ox = 0; ox < w_; ++ox) {
        int cw = std::min(W, (ox + 1) * f) - ox * f, chh = std::min(H, (oy + 1) * f) - oy * f;
        float inv = 1.f / float(cw * chh);
        float *o = dst + (size_t(oy) * size_t(w_) + size_t(ox)) * size_t(C);
        for (int c = 0; c < C; ++c) o[c] *= inv;
      }
  });
}

void DownsampledBasis::Combine(const float *scales, float *out) const {
  std::fill(out, out + stride_, 0.f);
  for (int g = 0; g < groups_; ++g) {
    const float s = scales[g];
    if (s == 0) continue;
    const float *src = Group(g);
    for (size_t i = 0; i < stride_; ++i) out[i] += s * src[i];
  }
}

}  // namespace lsc
