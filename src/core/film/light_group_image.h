// LightGroupImage: the per-light-group radiance a render produces, and the
// one data structure the film, the EXR writer/reader and the LSC share.
//
// Light transport is linear in emitted power, so the image for any light
// scales s is sum_g s_g * group_g. The beauty is the sum of all groups.
//
// Storage keeps unnormalised filter-weighted sums plus the filter-weight sum
// per pixel, so that independent renders (or the two half-sample sets used for
// noise estimation) merge exactly: value = sum / weight.
#pragma once
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "film/render_part.h"

namespace lsc {

struct LightGroup {
  std::string name;          // channel-safe: used as EXR layer name "<name>.R"
  std::vector<int> lights;   // indices into SceneDescription::lights; empty for
                             // contributions not caused by a light (e.g. "ao")
};

class LightGroupImage {
 public:
  LightGroupImage() = default;
  // halves: 1, or 2 to keep two independent half-sample estimates
  // (even / odd sample index) for noise-aware fitting.
  LightGroupImage(int width, int height, std::vector<LightGroup> groups, int halves = 1);

  int Width() const { return width_; }
  int Height() const { return height_; }
  // 64-bit: 65537 x 65537 is more pixels than an int holds.
  int64_t NumPixels() const { return int64_t(width_) * int64_t(height_); }
  int NumGroups() const { return int(groups_.size()); }
  int NumHalves() const { return halves_; }
  const std::vector<LightGroup> &Groups() const { return groups_; }
  std::vector<LightGroup> &MutableGroups() { return groups_; }

  // Display window (full frame) and the data window's origin inside it
  // (crop windows render a sub-rectangle).
  int fullWidth = 0, fullHeight = 0, originX = 0, originY = 0;
  // Samples per pixel actually taken (all halves together), for merging.
  int64_t samplesPerPixel = 0;
  uint64_t seed = 0;
  // A part of a render (--sample-range): which units it holds. Its sums and
  // weights are those units' alone; samplesPerPixel and seed are the whole
  // render's (what the merged file records).
  RenderPart part;

  // Unnormalised accumulators. sums: [half][group][pixel][3]; weights: [half][pixel].
  float *Sum(int half, int group) { return &sums_[(size_t(half) * groups_.size() + size_t(group)) * size_t(NumPixels()) * 3]; }
  const float *Sum(int half, int group) const { return &sums_[(size_t(half) * groups_.size() + size_t(group)) * size_t(NumPixels()) * 3]; }
  float *Weight(int half) { return &weights_[size_t(half) * size_t(NumPixels())]; }
  const float *Weight(int half) const { return &weights_[size_t(half) * size_t(NumPixels())]; }

  // Normalised RGB of one group (half = -1: all halves merged), width*height*3.
  std::vector<float> GroupRGB(int group, int half = -1) const;
  // The beauty for scales s (s.size() == NumGroups(); empty = all 1).
  std::vector<float> Combine(const std::vector<float> &scales = {}, int half = -1) const;
  // The same values for rows [y0, y1) only, into out (width*(y1-y0)*3).
  void CombineRows(int y0, int y1, float *out, const std::vector<float> &scales = {}, int half = -1) const;
  // Replaces the contents by normalised values with unit weight (used when
  // reading an EXR that stores normalised layers).
  void SetNormalized(int half, int group, const std::vector<float> &rgb);
  void SetUnitWeights(int half);

  // Light-tracing splats kept apart from the sums (a part of a bdpt render):
  // a splat adds weight * splatScale[half] * splat to a pixel's sum, which
  // needs the weight of the whole render, known only once the parts are
  // merged. Empty unless AllocateSplats() was called.
  bool HasSplats() const { return hasSplats_; }
  void AllocateSplats() {
    splats_.assign(sums_.size(), 0.f);
    hasSplats_ = true;
  }
  float *Splat(int half, int group) { return &splats_[(size_t(half) * groups_.size() + size_t(group)) * size_t(NumPixels()) * 3]; }
  const float *Splat(int half, int group) const { return &splats_[(size_t(half) * groups_.size() + size_t(group)) * size_t(NumPixels()) * 3]; }
  std::vector<float> splatScale;  // per half
  // sum += (weight * splatScale[half]) * splat, as SplatImage::AddTo; then
  // the splats are dropped.
  void FoldSplats();

  size_t MemoryBytes() const { return (sums_.size() + weights_.size() + splats_.size()) * sizeof(float); }
  // An image of `height` zero rows with this one's width, groups, halves,
  // windows and metadata (the film's window of rows, a band's receiver).
  LightGroupImage EmptyLike(int height) const {
    LightGroupImage w(width_, height, groups_, halves_);
    w.fullWidth = fullWidth;
    w.fullHeight = fullHeight;
    w.originX = originX;
    w.originY = originY;
    w.samplesPerPixel = samplesPerPixel;
    w.seed = seed;
    w.part = part;
    w.splatScale = splatScale;
    if (HasSplats()) w.AllocateSplats();
    return w;
  }
  // What an image of that shape takes (sums + weights), without allocating it.
  static size_t BytesFor(int width, int height, int groups, int halves) {
    return size_t(std::max(0, width)) * size_t(std::max(0, height)) * size_t(std::max(1, halves)) *
           (size_t(std::max(0, groups)) * 3 + 1) * sizeof(float);
  }
  // Moves rows [firstRow, Height()) to the top and zeroes the rows freed at
  // the bottom, in every half and group (the film's rolling window of rows).
  void ShiftRowsUp(int firstRow);

 private:
  int width_ = 0, height_ = 0, halves_ = 1;
  std::vector<LightGroup> groups_;
  std::vector<float> sums_;
  std::vector<float> weights_;
  std::vector<float> splats_;
  bool hasSplats_ = false;
};

}  // namespace lsc
