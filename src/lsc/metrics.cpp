#include "lsc/metrics.h"

#include "lsc/display_colour.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace lsc {

namespace {

using namespace colour;

// Display-space Lab of a linear pixel.
inline Lab PixelLab(const float *rgb, float exposure) {
  float r = Clamp01(rgb[0] * exposure), g = Clamp01(rgb[1] * exposure), b = Clamp01(rgb[2] * exposure);
  // NaN compares false everywhere above and stays NaN: map it to black so
  // that the metric stays defined (callers reject NaN inputs up front).
  if (r != r) r = 0;
  if (g != g) g = 0;
  if (b != b) b = 0;
  return LinearSrgbToLab(r, g, b);
}

constexpr int kHistBins = 16384;          // deltaE76 in [0, 256) at 1/64
constexpr float kHistScale = 64.f;

struct SrgbTable {
  static constexpr int N = 4096;
  float v[N + 2];
  SrgbTable() {
    for (int i = 0; i <= N; ++i) v[i] = SrgbEncode(float(i) / N);
    v[N + 1] = v[N];
  }
};
const SrgbTable &Table() {
  static const SrgbTable t;
  return t;
}

}  // namespace

Lab LinearSrgbToLab(float r, float g, float b) {
  float X = kM[0][0] * r + kM[0][1] * g + kM[0][2] * b;
  float Y = kM[1][0] * r + kM[1][1] * g + kM[1][2] * b;
  float Z = kM[2][0] * r + kM[2][1] * g + kM[2][2] * b;
  float fx = LabF(X / kXn), fy = LabF(Y / kYn), fz = LabF(Z / kZn);
  return {116.f * fy - 16.f, 500.f * (fx - fy), 200.f * (fy - fz)};
}

float SrgbEncodeFast(float v) {
  const SrgbTable &t = Table();
  v = Clamp01(v);
  if (v < 0.0031308f) return 12.92f * v;  // the linear toe, exactly
  float x = v * SrgbTable::N;
  int i = int(x);
  float f = x - float(i);
  return t.v[i] + f * (t.v[i + 1] - t.v[i]);
}

PerceptualMetrics::PerceptualMetrics(int width, int height, const float *target, float exposure,
                                     std::vector<float> mask, int tileSize)
    : width_(width), height_(height), tileSize_(std::max(1, tileSize)), exposure_(exposure), target_(target),
      mask_(std::move(mask)) {
  size_t n = size_t(width) * size_t(height);
  if (!mask_.empty() && mask_.size() != n)
    throw std::invalid_argument("LSC mask has " + std::to_string(mask_.size()) + " pixels, image has " +
                                std::to_string(n));
  targetLab_.resize(n);
  targetY_.resize(n);
  double sum = 0;
  for (size_t p = 0; p < n; ++p) {
    const float *t = target + 3 * p;
    targetLab_[p] = PixelLab(t, exposure);
    float y = Clamp01(exposure * Rec709Luminance(t[0], t[1], t[2]));
    targetY_[p] = SrgbEncodeFast(y != y ? 0.f : y);
    sum += double(std::fabs(t[0])) + std::fabs(t[1]) + std::fabs(t[2]);
  }
  targetSumAbs_ = sum;
}

namespace {
struct Accum {
  double sumDE = 0, sumAbs = 0, sumY = 0, sumY2 = 0, sumRel = 0, maskSum = 0, maskW = 0;
  float maxDE = 0, maskMax = 0, maxTile = 0;
  std::vector<uint32_t> hist;
  std::vector<float> tileSum;  // scratch for one band
  Accum() : hist(kHistBins, 0) {}
  void Join(const Accum &o) {
    sumDE += o.sumDE; sumAbs += o.sumAbs; sumY += o.sumY; sumY2 += o.sumY2; sumRel += o.sumRel;
    maskSum += o.maskSum; maskW += o.maskW;
    maxDE = std::max(maxDE, o.maxDE); maskMax = std::max(maskMax, o.maskMax); maxTile = std::max(maxTile, o.maxTile);
    for (int i = 0; i < kHistBins; ++i) hist[size_t(i)] += o.hist[size_t(i)];
  }
};
}  // namespace

// Per-pixel difference quantities that every metric is built from.
struct PixelDiff {
  float de;      // deltaE76
  float absRGB;  // |dR| + |dG| + |dB| (HDR, linear)
  float absY;    // |display luminance difference|
  float sqY;     // its square
  float relSq;   // sum over channels of (C - T)^2 / (T^2 + 0.01)
};

template <typename DiffAt>
MetricValues PerceptualMetrics::EvaluateDiffs(const DiffAt &diffAt) const {
  MetricValues out;
  const int W = width_, H = height_, T = tileSize_;
  const size_t n = size_t(W) * size_t(H);
  if (n == 0) return out;
  const int bands = (H + T - 1) / T, tilesX = (W + T - 1) / T;
  const bool hasMask = !mask_.empty();

  struct Body {
    const PerceptualMetrics *m;
    const DiffAt *diffAt;
    int W, H, T, tilesX;
    bool hasMask;
    Accum acc;
    Body(const PerceptualMetrics *m_, const DiffAt *d, int W_, int H_, int T_, int tx, bool hm)
        : m(m_), diffAt(d), W(W_), H(H_), T(T_), tilesX(tx), hasMask(hm) {}
    Body(Body &o, tbb::split) : m(o.m), diffAt(o.diffAt), W(o.W), H(o.H), T(o.T), tilesX(o.tilesX), hasMask(o.hasMask) {}
    void join(const Body &o) { acc.Join(o.acc); }
    void operator()(const tbb::blocked_range<int> &r) {
      acc.tileSum.assign(size_t(tilesX), 0.f);
      for (int band = r.begin(); band < r.end(); ++band) {
        std::fill(acc.tileSum.begin(), acc.tileSum.end(), 0.f);
        int y0 = band * T, y1 = std::min(H, y0 + T);
        for (int y = y0; y < y1; ++y) {
          for (int x = 0; x < W; ++x) {
            size_t p = size_t(y) * size_t(W) + size_t(x);
            PixelDiff d = (*diffAt)(p);
            float de = d.de;
            if (!(de == de)) de = 1e30f;
            acc.sumDE += de;
            acc.maxDE = std::max(acc.maxDE, de);
            int bin = de < 256.f ? int(de * kHistScale) : kHistBins - 1;
            acc.hist[size_t(bin)]++;
            acc.tileSum[size_t(x / T)] += de;
            acc.sumAbs += d.absRGB;
            acc.sumY += d.absY;
            acc.sumY2 += d.sqY;
            acc.sumRel += d.relSq;
            if (hasMask) {
              float w = m->mask_[p];
              if (w > 0) {
                acc.maskMax = std::max(acc.maskMax, w * de);
                acc.maskSum += double(w) * de;
                acc.maskW += w;
              }
            }
          }
        }
        for (int tx = 0; tx < tilesX; ++tx) {
          int w = std::min(W, (tx + 1) * T) - tx * T;
          acc.maxTile = std::max(acc.maxTile, acc.tileSum[size_t(tx)] / float(w * (y1 - y0)));
        }
      }
    }
  };
  Body body(this, &diffAt, W, H, T, tilesX, hasMask);
  tbb::parallel_deterministic_reduce(tbb::blocked_range<int>(0, bands, 1), body);
  const Accum &a = body.acc;

  out.meanDeltaE = a.sumDE / double(n);
  out.maxDeltaE = a.maxDE;
  out.maxTileMeanDeltaE = a.maxTile;
  // Nearest-rank 99th percentile, interpolated inside its histogram bin.
  uint64_t rank = uint64_t(std::ceil(0.99 * double(n)));
  uint64_t cum = 0;
  for (int i = 0; i < kHistBins; ++i) {
    uint32_t c = a.hist[size_t(i)];
    if (cum + c >= rank) {
      double frac = c ? double(rank - cum) / double(c) : 0;
      out.p99DeltaE = std::min(double(a.maxDE), (i + frac) / kHistScale);
      break;
    }
    cum += c;
  }
  if (targetSumAbs_ > 0) out.relL1 = a.sumAbs / targetSumAbs_;
  else out.relL1 = a.sumAbs > 0 ? 1e30 : 0;
  out.simpleDifference = a.sumY / double(n);
  out.luminanceMSE = std::max(0.0, a.sumY2 / double(n));
  out.relMSE = a.sumRel / double(3 * n);
  out.hasMask = hasMask;
  if (hasMask) {
    out.maskMaxWeightedDeltaE = a.maskMax;
    out.maskMeanDeltaE = a.maskW > 0 ? a.maskSum / a.maskW : 0;
  }
  return out;
}

MetricValues PerceptualMetrics::Evaluate(const float *candidate) const {
  const float e = exposure_;
  auto diffAt = [&](size_t p) {
    const float *c = candidate + 3 * p;
    const float *t = target_ + 3 * p;
    PixelDiff d;
    d.de = DeltaE76(targetLab_[p], PixelLab(c, e));
    d.absRGB = std::fabs(t[0] - c[0]) + std::fabs(t[1] - c[1]) + std::fabs(t[2] - c[2]);
    d.relSq = 0;
    for (int k = 0; k < 3; ++k) d.relSq += (c[k] - t[k]) * (c[k] - t[k]) / (t[k] * t[k] + 0.01f);
    float yc = Clamp01(e * Rec709Luminance(c[0], c[1], c[2]));
    float dy = targetY_[p] - SrgbEncodeFast(yc != yc ? 0.f : yc);
    d.absY = std::fabs(dy);
    d.sqY = dy * dy;
    return d;
  };
  return EvaluateDiffs(diffAt);
}

MetricValues EvaluateImages(int width, int height, const float *target, const float *candidate, float exposure,
                            const std::vector<float> &mask, int tileSize) {
  PerceptualMetrics m(width, height, target, exposure, mask, tileSize);
  return m.Evaluate(candidate);
}

}  // namespace lsc
