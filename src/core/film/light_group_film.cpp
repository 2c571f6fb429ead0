#include "film/light_group_film.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <stdexcept>

namespace lsc {

LightGroupFilm::LightGroupFilm(const FilmParams &params, const Filter &filter, std::vector<LightGroup> groups,
                               int halves, int windowRows)
    : params_(params), filterRadius_(filter.radius),
      invFilterRadius_(1 / filter.radius.x, 1 / filter.radius.y) {
  // pbrt-v3's float arithmetic, converted without overflow: at 2147483647
  // pixels float(x) rounds up to 2^31, one past what an int holds.
  auto edge = [](int res, float c) { return int(std::clamp(double(std::ceil(float(res) * c)), 0.0, double(res))); };
  cropped_.pMin = {edge(params.xResolution, params.crop[0]), edge(params.yResolution, params.crop[2])};
  cropped_.pMax = {edge(params.xResolution, params.crop[1]), edge(params.yResolution, params.crop[3])};
  cropped_.pMax.x = std::max(cropped_.pMax.x, cropped_.pMin.x);
  cropped_.pMax.y = std::max(cropped_.pMax.y, cropped_.pMin.y);
  for (int y = 0, o = 0; y < FilterTableWidth; ++y)
    for (int x = 0; x < FilterTableWidth; ++x, ++o) {
      Vec2f p((float(x) + 0.5f) * filter.radius.x / FilterTableWidth,
              (float(y) + 0.5f) * filter.radius.y / FilterTableWidth);
      filterTable_[o] = filter.Evaluate(p);
    }
  const int rows = windowRows < 0 ? cropped_.Height() : std::min(windowRows, cropped_.Height());
  image_ = LightGroupImage(cropped_.Width(), rows, std::move(groups), halves);
  image_.fullWidth = params.xResolution;
  image_.fullHeight = params.yResolution;
  image_.originX = cropped_.pMin.x;
  image_.originY = cropped_.pMin.y;
}

Bounds2i LightGroupFilm::SampleBounds() const {
  // pbrt-v3's float arithmetic; the int conversion saturates (a huge film
  // or filter radius must not wrap around).
  auto toInt = [](float v) { return int(std::clamp(double(v), -double(1 << 30), double(1 << 30))); };
  Bounds2i b;
  b.pMin = {toInt(std::floor(float(cropped_.pMin.x) + 0.5f - filterRadius_.x)),
            toInt(std::floor(float(cropped_.pMin.y) + 0.5f - filterRadius_.y))};
  b.pMax = {toInt(std::ceil(float(cropped_.pMax.x) - 0.5f + filterRadius_.x)),
            toInt(std::ceil(float(cropped_.pMax.y) - 0.5f + filterRadius_.y))};
  return b;
}

// Pixels [*p0, *p1) along one axis that samples in [s0, s1) reach through
// the filter, clipped to the cropped image [c0, c1).
static void FilterReach(int s0, int s1, float radius, int c0, int c1, int *p0, int *p1) {
  *p0 = std::max(int(std::ceil(float(s0) - 0.5f - radius)), c0);
  *p1 = std::max(*p0, std::min(int(std::floor(float(s1) - 0.5f + radius)) + 1, c1));
}

void LightGroupFilm::TileRows(int sy0, int sy1, int *y0, int *y1) const {
  FilterReach(sy0, sy1, filterRadius_.y, cropped_.pMin.y, cropped_.pMax.y, y0, y1);
  *y0 -= cropped_.pMin.y;
  *y1 -= cropped_.pMin.y;
}

void LightGroupFilm::SetWindowRows(int rows) {
  rows = std::clamp(rows, 0, cropped_.Height());
  if (rows == image_.Height() && windowY0_ == 0) return;
  LightGroupImage shape = image_.EmptyLike(0);
  image_ = LightGroupImage();  // free the old storage first
  image_ = shape.EmptyLike(rows);
  windowY0_ = 0;
}

void LightGroupFilm::SlideWindow(int y) {
  if (y <= windowY0_) return;
  image_.ShiftRowsUp(y - windowY0_);
  windowY0_ = y;
}

void LightGroupFilm::InitTile(const Bounds2i &sb, Tile *tile) const {
  Bounds2i b;
  FilterReach(sb.pMin.x, sb.pMax.x, filterRadius_.x, cropped_.pMin.x, cropped_.pMax.x, &b.pMin.x, &b.pMax.x);
  FilterReach(sb.pMin.y, sb.pMax.y, filterRadius_.y, cropped_.pMin.y, cropped_.pMax.y, &b.pMin.y, &b.pMax.y);
  tile->film_ = this;
  tile->bounds_ = b;
  tile->nGroups_ = image_.NumGroups();
  tile->halves_ = image_.NumHalves();
  size_t np = size_t(b.Area());
  tile->sums_.assign(size_t(tile->halves_) * size_t(tile->nGroups_) * np * 3, 0.f);
  tile->weights_.assign(size_t(tile->halves_) * np, 0.f);
}

void LightGroupFilm::Tile::AddSample(Vec2f pFilm, const GroupRadiance &Lin, int half) {
  const LightGroupFilm &f = *film_;
  // Film scale and pbrt-v3's maxsampleluminance clamp (on the sample's total).
  float scale = f.params_.scale;
  if (std::isfinite(f.params_.maxSampleLuminance)) {
    float y = Lin.Total().Luminance();
    if (y > f.params_.maxSampleLuminance) scale *= f.params_.maxSampleLuminance / y;
  }
  scratch_.clear();
  for (auto &e : Lin.entries)
    if (e.group >= 0 && e.group < nGroups_) scratch_.push_back({e.group, e.L * scale});

  float dx = pFilm.x - 0.5f, dy = pFilm.y - 0.5f;
  int x0 = int(std::ceil(dx - f.filterRadius_.x)), y0 = int(std::ceil(dy - f.filterRadius_.y));
  int x1 = int(std::floor(dx + f.filterRadius_.x)) + 1, y1 = int(std::floor(dy + f.filterRadius_.y)) + 1;
  x0 = std::max(x0, bounds_.pMin.x);
  y0 = std::max(y0, bounds_.pMin.y);
  x1 = std::min(x1, bounds_.pMax.x);
  y1 = std::min(y1, bounds_.pMax.y);
  if (x0 >= x1 || y0 >= y1) return;
  int ifx[64], ify[64];
  int nx = std::min(x1 - x0, 64), ny = std::min(y1 - y0, 64);
  for (int x = 0; x < nx; ++x) {
    float fx = std::abs((float(x0 + x) - dx) * f.invFilterRadius_.x * FilterTableWidth);
    ifx[x] = std::min(int(std::floor(fx)), FilterTableWidth - 1);
  }
  for (int y = 0; y < ny; ++y) {
    float fy = std::abs((float(y0 + y) - dy) * f.invFilterRadius_.y * FilterTableWidth);
    ify[y] = std::min(int(std::floor(fy)), FilterTableWidth - 1);
  }
  const int w = bounds_.Width();
  const size_t np = size_t(bounds_.Area());
  float *wts = &weights_[size_t(half) * np];
  float *sums = &sums_[size_t(half) * size_t(nGroups_) * np * 3];
#if defined(__AVX512F__)
  // A footprint row of up to 16 pixels in 16-float vectors: its weights
  // (one permutation of the filter table's row, 16 entries), the weight
  // sums, and per group the row's RGB sums as up to three vectors, each
  // updated with the same fused multiply-add the scalar loop below
  // compiles to (s += L x weight) and the same single addition per weight:
  // the same values. camera-env's 6x6 sinc footprint was 9 % of its
  // profile, 250 scalar read-modify-writes per sample with two groups.
  if (nx <= FilterTableWidth && scratch_.size() <= kMaxVectorGroups) {
    if (nx == 1 && ny == 1) {
      // One pixel (a box filter's footprint): the same addition and fused
      // multiply-adds as the vectors below, without their set-up.
      const float wgt = f.filterTable_[ify[0] * FilterTableWidth + ifx[0]];
      const size_t pix = size_t(y0 - bounds_.pMin.y) * size_t(w) + size_t(x0 - bounds_.pMin.x);
      wts[pix] += wgt;
      for (const auto &e : scratch_) {
        float *s = sums + (size_t(e.group) * np + pix) * 3;
        s[0] = std::fma(e.L.r, wgt, s[0]);
        s[1] = std::fma(e.L.g, wgt, s[1]);
        s[2] = std::fma(e.L.b, wgt, s[2]);
      }
      return;
    }
    alignas(64) int ifx16[16] = {};
    for (int x = 0; x < nx; ++x) ifx16[x] = ifx[x];
    const __m512i ifxv = _mm512_load_si512(ifx16);
    const __mmask16 mw = __mmask16((1u << nx) - 1);
    const int n3 = 3 * nx;
    __mmask16 mc[3];
    for (int c = 0; c < 3; ++c) {
      const int count = std::clamp(n3 - 16 * c, 0, 16);
      mc[c] = __mmask16(count == 16 ? 0xFFFFu : (1u << count) - 1);
    }
    // Lane k of RGB chunk c holds channel (16 c + k) % 3 of pixel (16 c + k) / 3.
    const __m512i channel[3] = {_mm512_setr_epi32(0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0),
                                _mm512_setr_epi32(1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1),
                                _mm512_setr_epi32(2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2)};
    const __m512i pixel[3] = {_mm512_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5),
                              _mm512_setr_epi32(5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8, 9, 9, 9, 10, 10),
                              _mm512_setr_epi32(10, 11, 11, 11, 12, 12, 12, 13, 13, 13, 14, 14, 14, 15, 15, 15)};
    __m512 lrgb[kMaxVectorGroups][3];
    for (size_t k = 0; k < scratch_.size(); ++k) {
      const Spectrum &L = scratch_[k].L;
      const __m512 l = _mm512_setr_ps(L.r, L.g, L.b, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
      for (int c = 0; c < 3; ++c) lrgb[k][c] = _mm512_maskz_permutexvar_ps(0xFFFF, channel[c], l);
    }
    for (int y = 0; y < ny; ++y) {
      const __m512 wv = _mm512_maskz_permutexvar_ps(0xFFFF, ifxv,
                                                    _mm512_loadu_ps(&f.filterTable_[ify[y] * FilterTableWidth]));
      const size_t pix = size_t(y0 + y - bounds_.pMin.y) * size_t(w) + size_t(x0 - bounds_.pMin.x);
      _mm512_mask_storeu_ps(wts + pix, mw, _mm512_add_ps(_mm512_maskz_loadu_ps(mw, wts + pix), wv));
      __m512 wc[3];
      for (int c = 0; c < 3; ++c) wc[c] = _mm512_maskz_permutexvar_ps(0xFFFF, pixel[c], wv);
      for (size_t k = 0; k < scratch_.size(); ++k) {
        float *s = sums + (size_t(scratch_[k].group) * np + pix) * 3;
        for (int c = 0; c < 3 && mc[c]; ++c) {
          const __m512 v = _mm512_maskz_loadu_ps(mc[c], s + 16 * c);
          _mm512_mask_storeu_ps(s + 16 * c, mc[c], _mm512_fmadd_ps(lrgb[k][c], wc[c], v));
        }
      }
    }
    return;
  }
#endif
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      float wgt = f.filterTable_[ify[y] * FilterTableWidth + ifx[x]];
      size_t pix = size_t(y0 + y - bounds_.pMin.y) * size_t(w) + size_t(x0 + x - bounds_.pMin.x);
      wts[pix] += wgt;
      for (auto &e : scratch_) {
        float *s = sums + (size_t(e.group) * np + pix) * 3;
        s[0] += e.L.r * wgt;
        s[1] += e.L.g * wgt;
        s[2] += e.L.b * wgt;
      }
    }
}

void LightGroupFilm::MergeTile(const Tile &t) {
  const Bounds2i &b = t.bounds_;
  if (b.Area() == 0) return;
  const size_t np = size_t(b.Area());
  const int W = image_.Width();
  // Row of the window that holds image row y.
  const int rowOrigin = cropped_.pMin.y + windowY0_;
  if (b.pMin.y < rowOrigin || b.pMax.y > rowOrigin + image_.Height())
    throw std::logic_error("LightGroupFilm::MergeTile: tile rows outside the film's window of rows");
  for (int h = 0; h < t.halves_; ++h) {
    float *wDst = image_.Weight(h);
    const float *wSrc = &t.weights_[size_t(h) * np];
    for (int y = b.pMin.y; y < b.pMax.y; ++y)
      for (int x = b.pMin.x; x < b.pMax.x; ++x) {
        size_t src = size_t(y - b.pMin.y) * size_t(b.Width()) + size_t(x - b.pMin.x);
        size_t dst = size_t(y - rowOrigin) * size_t(W) + size_t(x - cropped_.pMin.x);
        wDst[dst] += wSrc[src];
      }
    for (int g = 0; g < t.nGroups_; ++g) {
      float *sDst = image_.Sum(h, g);
      const float *sSrc = &t.sums_[(size_t(h) * size_t(t.nGroups_) + size_t(g)) * np * 3];
      for (int y = b.pMin.y; y < b.pMax.y; ++y) {
        size_t src = (size_t(y - b.pMin.y) * size_t(b.Width())) * 3;
        size_t dst = (size_t(y - rowOrigin) * size_t(W) + size_t(b.pMin.x - cropped_.pMin.x)) * 3;
        for (int i = 0; i < b.Width() * 3; ++i) sDst[dst + size_t(i)] += sSrc[src + size_t(i)];
      }
    }
  }
}

void LightGroupFilm::AddSplat(Vec2f p, int group, const Spectrum &v) {
  if (v.HasNaN() || group < 0 || group >= image_.NumGroups()) return;
  int x = int(std::floor(p.x)), y = int(std::floor(p.y));
  if (x < cropped_.pMin.x || x >= cropped_.pMax.x || y < cropped_.pMin.y || y >= cropped_.pMax.y) return;
  std::lock_guard<std::mutex> lock(splatMutex_);
  if (splats_.empty()) splats_.assign(size_t(image_.NumGroups()) * size_t(image_.NumPixels()) * 3, 0.f);
  size_t pix = size_t(y - cropped_.pMin.y) * size_t(image_.Width()) + size_t(x - cropped_.pMin.x);
  float *s = &splats_[(size_t(group) * size_t(image_.NumPixels()) + pix) * 3];
  s[0] += v.r;
  s[1] += v.g;
  s[2] += v.b;
}

void LightGroupFilm::FinishSplats(float splatScale) {
  if (splats_.empty()) return;
  const size_t np = size_t(image_.NumPixels());
  for (int h = 0; h < image_.NumHalves(); ++h) {
    // Each half gets the full splat estimate (both halves stay unbiased).
    const float *w = image_.Weight(h);
    for (int g = 0; g < image_.NumGroups(); ++g) {
      float *s = image_.Sum(h, g);
      const float *sp = &splats_[size_t(g) * np * 3];
      for (size_t p = 0; p < np; ++p)
        for (int c = 0; c < 3; ++c) s[p * 3 + size_t(c)] += w[p] * sp[p * 3 + size_t(c)] * splatScale * params_.scale;
    }
  }
  splats_.clear();
}

}  // namespace lsc
