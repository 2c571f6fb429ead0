// Views of a LightGroupImage as the columns of the linear model the LSC
// optimizes: image(s) = sum_g s_g * group_g.
//
// GroupImageView reads the film's unnormalised sums directly (no copy of the
// buffers): for one half h, value = Sum(h,g) / Weight(h); for the merged
// image, (sum over halves of Sum) / (sum over halves of Weight). Both are
// linear in the per-group sums, so a combination is one weighted sum of the
// raw arrays followed by one multiply by the inverse weight per pixel.
//
// DownsampledBasis is a compact, contiguous copy of all groups, box-filtered
// by an integer factor, either RGB or display-free linear luminance: the
// working set of the optimizers' inner loops (surrogate Gram matrix, GA
// fitness). Box filtering is linear, so the model stays exact there too.
#pragma once
#include <cstddef>
#include <vector>

#include "film/light_group_image.h"

namespace lsc {

class GroupImageView {
 public:
  GroupImageView() = default;
  // half: 0 or 1 for one half-sample set, -1 for all halves merged.
  GroupImageView(const LightGroupImage &img, int half);

  int Width() const { return img_ ? img_->Width() : 0; }
  int Height() const { return img_ ? img_->Height() : 0; }
  int NumPixels() const { return img_ ? img_->NumPixels() : 0; }
  int NumGroups() const { return img_ ? img_->NumGroups() : 0; }
  int Half() const { return half_; }

  // out[3 * NumPixels()] = sum_g scales[g] * group_g. Groups with scale 0 are
  // not read, so the cost is O(pixels * nonzero scales). Parallel.
  void Combine(const float *scales, float *out) const;
  std::vector<float> Combine(const std::vector<float> &scales) const;
  // out = base + sum_g delta[g] * group_g (groups with delta 0 not read):
  // with base = the beauty and delta = s - 1 this costs O(pixels * groups
  // whose scale changed), cheaper than Combine when most scales stay 1.
  void CombineDelta(const float *base, const float *delta, float *out) const;
  // All scales 1: the beauty.
  std::vector<float> Beauty() const;
  // One group, normalised.
  std::vector<float> Group(int g) const;
  // Normalised value of one channel entry i (= 3 * pixel + c) of group g.
  float At(int g, size_t i) const;
  // Normalised RGB of pixels [p0, p1) of group g into out[3 * (p1 - p0)].
  void GroupSpan(int g, size_t p0, size_t p1, float *out) const;

 private:
  // out = (base +) sum_g weights[g] * group_g, base optional: Combine and
  // CombineDelta in one pass.
  void WeightedSum(const float *weights, const float *base, float *out) const;

  const LightGroupImage *img_ = nullptr;
  int half_ = -1, h0_ = 0, h1_ = 1;
  std::vector<float> invWeight_;  // per pixel: 1 / (sum of selected weights), 0 where none
};

class DownsampledBasis {
 public:
  enum class Channels { RGB, Luminance };
  DownsampledBasis() = default;
  // factor >= 1: each output pixel is the mean of a factor x factor block
  // (partial blocks at the border average what they cover).
  DownsampledBasis(const GroupImageView &view, int factor, Channels ch);
  // Picks the smallest factor giving at most maxPixels pixels.
  static int FactorFor(int width, int height, size_t maxPixels);

  int NumGroups() const { return groups_; }
  int Width() const { return w_; }
  int Height() const { return h_; }
  int Factor() const { return factor_; }
  int NumChannels() const { return ch_ == Channels::RGB ? 3 : 1; }
  size_t Stride() const { return stride_; }  // floats per group (= pixels * channels)
  const float *Group(int g) const { return data_.data() + size_t(g) * stride_; }
  // sum_g s_g group_g into out[Stride()], skipping zero scales.
  void Combine(const float *scales, float *out) const;

 private:
  int groups_ = 0, w_ = 0, h_ = 0, factor_ = 1;
  Channels ch_ = Channels::RGB;
  size_t stride_ = 0;
  std::vector<float> data_;  // [group][pixel][channel]
};

}  // namespace lsc
