// Deterministic light-tracing splats for BDPT and MLT.
//
// Splats land on arbitrary pixels, so workers cannot own disjoint parts of
// the image. Instead every work unit (a strip of pixels, a Markov chain)
// records its splats in order in a SplatList, and the lists are replayed
// into one SplatImage strictly in unit order. Floating-point sums are then
// the same for any thread count and any scheduling: same seed, same image.
// (LightGroupFilm::AddSplat accumulates under a lock in arrival order, which
// is not reproducible, and gives both halves the same splats.)
//
// Halves: each splat belongs to one half-sample set, so the two halves stay
// independent estimates (needed for noise-aware fitting and tests).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "film/light_group_image.h"
#include "sampler/sampler.h"
#include "spectrum/spectrum.h"

namespace lsc {

struct SplatRecord {
  uint32_t pixel;  // index into the cropped image
  uint16_t group;
  uint8_t half;
  Spectrum v;
};

class SplatList {
 public:
  void Clear() { records_.clear(); }
  // Consecutive splats to the same (pixel, group, half) are summed in place
  // (a rejected MLT proposal splats the same state again and again).
  void Add(uint32_t pixel, int group, int half, const Spectrum &v) {
    if (v.IsBlack()) return;
    if (!records_.empty()) {
      SplatRecord &b = records_.back();
      if (b.pixel == pixel && b.group == uint16_t(group) && b.half == uint8_t(half)) {
        b.v += v;
        return;
      }
    }
    records_.push_back({pixel, uint16_t(group), uint8_t(half), v});
  }
  const std::vector<SplatRecord> &Records() const { return records_; }

 private:
  std::vector<SplatRecord> records_;
};

// Pixel index of raster point p inside `cropped` (pbrt-v3's AddSplat: the
// pixel containing p, no filter); false outside.
inline bool SplatPixel(const Bounds2i &cropped, Vec2f p, uint32_t *pixel) {
  if (!(p.x >= float(cropped.pMin.x) && p.y >= float(cropped.pMin.y))) return false;  // also rejects NaN
  int x = int(std::floor(p.x)), y = int(std::floor(p.y));
  if (x < cropped.pMin.x || x >= cropped.pMax.x || y < cropped.pMin.y || y >= cropped.pMax.y) return false;
  *pixel = uint32_t(y - cropped.pMin.y) * uint32_t(cropped.Width()) + uint32_t(x - cropped.pMin.x);
  return true;
}

// [half][group][pixel] RGB sums of splats.
class SplatImage {
 public:
  SplatImage(int halves, int groups, int pixels) : halves_(halves), groups_(groups), pixels_(pixels) {}
  void Merge(const SplatList &list) {
    if (list.Records().empty()) return;
    if (sums_.empty()) sums_.assign(size_t(halves_) * size_t(groups_) * size_t(pixels_) * 3, 0.f);
    for (const SplatRecord &r : list.Records()) {
      if (r.group >= groups_ || r.half >= halves_ || r.pixel >= uint32_t(pixels_)) continue;
      float *s = &sums_[((size_t(r.half) * size_t(groups_) + r.group) * size_t(pixels_) + r.pixel) * 3];
      s[0] += r.v.r;
      s[1] += r.v.g;
      s[2] += r.v.b;
    }
  }
  // image sum += (byWeight ? pixel weight : 1) * splat * halfScale[half].
  // byWeight = true adds splats on top of camera samples (BDPT: value =
  // sum / weight gains splat * scale, as pbrt-v3's Film); false for
  // splat-only images whose weights the caller set (MLT).
  void AddTo(LightGroupImage *img, const std::vector<float> &halfScale, bool byWeight) const {
    if (sums_.empty()) return;
    for (int h = 0; h < halves_ && h < img->NumHalves(); ++h) {
      const float *w = img->Weight(h);
      for (int g = 0; g < groups_ && g < img->NumGroups(); ++g) {
        float *dst = img->Sum(h, g);
        const float *src = &sums_[(size_t(h) * size_t(groups_) + size_t(g)) * size_t(pixels_) * 3];
        for (int p = 0; p < pixels_; ++p) {
          float k = (byWeight ? w[p] : 1.f) * halfScale[size_t(h)];
          for (int c = 0; c < 3; ++c) dst[size_t(p) * 3 + size_t(c)] += k * src[size_t(p) * 3 + size_t(c)];
        }
      }
    }
  }
  // Keeps the sums apart in img's splat planes (a part of a render: the
  // weights to fold them with are known once all parts are merged,
  // LightGroupImage::FoldSplats, which computes what AddTo(byWeight) does).
  void StoreInto(LightGroupImage *img, const std::vector<float> &halfScale) const {
    img->AllocateSplats();
    img->splatScale = halfScale;
    if (sums_.empty()) return;
    for (int h = 0; h < halves_ && h < img->NumHalves(); ++h)
      for (int g = 0; g < groups_ && g < img->NumGroups(); ++g)
        std::copy_n(&sums_[(size_t(h) * size_t(groups_) + size_t(g)) * size_t(pixels_) * 3], size_t(pixels_) * 3,
                    img->Splat(h, g));
  }

 private:
  int halves_, groups_, pixels_;
  std::vector<float> sums_;
};

}  // namespace lsc
