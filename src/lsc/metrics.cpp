#include "lsc/metrics.h"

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

// sRGB primaries, D65 (IEC 61966-2-1).
constexpr float kM[3][3] = {{0.4124564f, 0.3575761f, 0.1804375f},
                            {0.2126729f, 0.7151522f, 0.0721750f},
                            {0.0193339f, 0.1191920f, 0.9503041f}};
// White = XYZ of RGB (1,1,1): the row sums, so that white is exactly L=100, a=b=0.
constexpr float kXn = kM[0][0] + kM[0][1] + kM[0][2];
constexpr float kYn = kM[1][0] + kM[1][1] + kM[1][2];
constexpr float kZn = kM[2][0] + kM[2][1] + kM[2][2];

// Cube root for x >= 0: exponent trick + 2 Newton steps (rel. error < 1e-5,
// i.e. < 1e-3 in L*),
// several times faster than std::cbrt and vectorisable.
inline float FastCbrt(float x) {
  if (x <= 0) return 0;
  uint32_t i;
  std::memcpy(&i, &x, 4);
  i = i / 3 + 709921077u;
  float y;
  std::memcpy(&y, &i, 4);
  for (int k = 0; k < 2; ++k) y = (2.f * y + x / (y * y)) * (1.f / 3.f);
  return y;
}

inline float LabF(float t) {
  constexpr float d = 6.f / 29.f;
  return t > d * d * d ? FastCbrt(t) : t * (1.f / (3.f * d * d)) + 4.f / 29.f;
}

inline float Clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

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

void Bounds::Validate() const {
  auto check = [](bool on, float v, const char *name) {
    if (on && !(v > 0 && std::isfinite(v)))
      throw std::invalid_argument(std::string("LSC bound ") + name + " must be a finite value > 0 (got " +
                                  std::to_string(v) + ")");
  };
  check(useMeanDeltaE, maxMeanDeltaE, "max mean deltaE");
  check(useP99DeltaE, maxP99DeltaE, "max p99 deltaE");
  check(useRelL1, maxRelL1, "max relative L1");
  check(useTileBound, tileFactor, "tile factor");
  check(true, maxMaskDeltaE, "max mask deltaE");
  check(useSimpleDifference, maxSimpleDifference, "max simple difference");
  check(useLuminanceMSE, maxLuminanceMSE, "max luminance MSE");
  if (useTileBound && tileSize < 1) throw std::invalid_argument("LSC tile size must be >= 1");
}

namespace {
struct Check {
  const char *name;
  double value, bound;
};
template <typename F>
void ForEachCheck(const MetricValues &m, const Bounds &b, F &&f) {
  if (b.useMeanDeltaE) f(Check{"mean deltaE", m.meanDeltaE, b.maxMeanDeltaE});
  if (b.useP99DeltaE) f(Check{"p99 deltaE", m.p99DeltaE, b.maxP99DeltaE});
  if (b.useRelL1) f(Check{"relative L1", m.relL1, b.maxRelL1});
  if (b.useTileBound) f(Check{"tile mean deltaE", m.maxTileMeanDeltaE, double(b.tileFactor) * b.maxMeanDeltaE});
  if (m.hasMask) f(Check{"mask weighted deltaE", m.maskMaxWeightedDeltaE, b.maxMaskDeltaE});
  if (b.useSimpleDifference) f(Check{"simple difference", m.simpleDifference, b.maxSimpleDifference});
  if (b.useLuminanceMSE) f(Check{"luminance MSE", m.luminanceMSE, b.maxLuminanceMSE});
}
double ValueOf(const MetricValues &m, const char *name) {
  double v = 0;
  ForEachCheck(m, Bounds{.useTileBound = true, .useSimpleDifference = true, .useLuminanceMSE = true},
               [&](const Check &c) {
                 if (std::strcmp(c.name, name) == 0) v = c.value;
               });
  return v;
}
}  // namespace

bool MetricValues::Within(const Bounds &b) const {
  bool ok = true;
  ForEachCheck(*this, b, [&](const Check &c) { ok = ok && c.value <= c.bound; });
  return ok;
}

bool MetricValues::WithinWithSlack(const Bounds &b, const MetricValues &slack) const {
  bool ok = true;
  ForEachCheck(*this, b, [&](const Check &c) { ok = ok && c.value <= c.bound + ValueOf(slack, c.name); });
  return ok;
}

std::string MetricValues::Violations(const Bounds &b) const {
  std::ostringstream os;
  ForEachCheck(*this, b, [&](const Check &c) {
    if (!(c.value <= c.bound)) {
      if (os.tellp() > 0) os << "; ";
      os << c.name << " " << c.value << " > " << c.bound;
    }
  });
  return os.str();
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
  crossSlopes_ = std::make_shared<CrossSlopes>();
}

namespace {
struct Accum {
  double sumDE = 0, sumAbs = 0, sumY = 0, sumY2 = 0, maskSum = 0, maskW = 0;
  float maxDE = 0, maskMax = 0, maxTile = 0;
  std::vector<uint32_t> hist;
  std::vector<float> tileSum;  // scratch for one band
  Accum() : hist(kHistBins, 0) {}
  void Join(const Accum &o) {
    sumDE += o.sumDE; sumAbs += o.sumAbs; sumY += o.sumY; sumY2 += o.sumY2;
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
  float sqY;     // its square (may be a signed unbiased estimate, see EvaluateCross)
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
    float yc = Clamp01(e * Rec709Luminance(c[0], c[1], c[2]));
    float dy = targetY_[p] - SrgbEncodeFast(yc != yc ? 0.f : yc);
    d.absY = std::fabs(dy);
    d.sqY = dy * dy;
    return d;
  };
  return EvaluateDiffs(diffAt);
}

namespace {
// In-place (2r+1)^2 box mean (clipped at the borders) of an image with C
// interleaved channels; tmp has the same size.
void BoxMean(float *img, float *tmp, int W, int H, int C, int r) {
  // Horizontal pass: all channels of a pixel together, one running sum each.
  tbb::parallel_for(0, H, [&](int y) {
    const float *in = img + size_t(y) * W * C;
    float *out = tmp + size_t(y) * W * C;
    std::vector<double> acc(size_t(C), 0.0);
    int cnt = 0;
    for (int x = 0; x <= std::min(r, W - 1); ++x, ++cnt)
      for (int c = 0; c < C; ++c) acc[size_t(c)] += in[x * C + c];
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < C; ++c) out[x * C + c] = float(acc[size_t(c)] / cnt);
      int add = x + r + 1, rem = x - r;
      if (add < W) {
        for (int c = 0; c < C; ++c) acc[size_t(c)] += in[add * C + c];
        ++cnt;
      }
      if (rem >= 0) {
        for (int c = 0; c < C; ++c) acc[size_t(c)] -= in[rem * C + c];
        --cnt;
      }
    }
  });
  // Vertical pass row by row over strips of columns, one running sum per
  // column and channel (the same additions in the same order as a walk down
  // each column, but streaming rows through the cache).
  tbb::parallel_for(tbb::blocked_range<int>(0, W, 32), [&](const tbb::blocked_range<int> &cols) {
    const size_t x0 = size_t(cols.begin()) * C, len = size_t(cols.end() - cols.begin()) * C;
    const size_t row = size_t(W) * C;
    std::vector<double> acc(len, 0.0);
    int cnt = 0;
    for (int y = 0; y <= std::min(r, H - 1); ++y, ++cnt) {
      const float *in = tmp + size_t(y) * row + x0;
      for (size_t k = 0; k < len; ++k) acc[k] += in[k];
    }
    for (int y = 0; y < H; ++y) {
      float *out = img + size_t(y) * row + x0;
      for (size_t k = 0; k < len; ++k) out[k] = float(acc[k] / cnt);
      int add = y + r + 1, rem = y - r;
      if (add < H) {
        const float *in = tmp + size_t(add) * row + x0;
        for (size_t k = 0; k < len; ++k) acc[k] += in[k];
        ++cnt;
      }
      if (rem >= 0) {
        const float *in = tmp + size_t(rem) * row + x0;
        for (size_t k = 0; k < len; ++k) acc[k] -= in[k];
        --cnt;
      }
    }
  });
}
inline float SqrtPos(float v) { return v > 0 ? std::sqrt(v) : 0.f; }

// First-order (Jacobian) Lab change caused by a linear-RGB change d at the
// target t. Linear in d, so that the product of two halves' changes carries
// no curvature bias: Lab's cube root and the display clamp are not linear,
// their second-order terms have the same sign in both halves and would make
// pure noise look like a change (measured: mean deltaE 0.6 for a noisy twin
// merge with finite differences). Channels the display clips (t e >= 1) are
// linearised at the clip point: a dimming there counts (conservative).
// Split in two: the slopes at t (CrossSlopesAt, once per target) and their
// application to d (per candidate).
inline void LabDifferentialSlopes(const float *t, float e, float *s) {
  const float r = Clamp01(t[0] * e), g = Clamp01(t[1] * e), b = Clamp01(t[2] * e);
  auto fPrime = [](float u) {  // derivative of LabF
    constexpr float k = 6.f / 29.f;
    if (!(u > k * k * k)) return 1.f / (3.f * k * k);
    float c = FastCbrt(u);
    return 1.f / (3.f * c * c);
  };
  float X = kM[0][0] * r + kM[0][1] * g + kM[0][2] * b;
  float Y = kM[1][0] * r + kM[1][1] * g + kM[1][2] * b;
  float Z = kM[2][0] * r + kM[2][1] * g + kM[2][2] * b;
  s[0] = fPrime(X / kXn);
  s[1] = fPrime(Y / kYn);
  s[2] = fPrime(Z / kZn);
}
inline Lab LabDifferential(const float *s, float e, const float *d) {
  const float dr = d[0] * e, dg = d[1] * e, db = d[2] * e;
  float dX = kM[0][0] * dr + kM[0][1] * dg + kM[0][2] * db;
  float dY = kM[1][0] * dr + kM[1][1] * dg + kM[1][2] * db;
  float dZ = kM[2][0] * dr + kM[2][1] * dg + kM[2][2] * db;
  float fx = s[0] * dX / kXn, fy = s[1] * dY / kYn, fz = s[2] * dZ / kZn;
  return Lab{116.f * fy, 500.f * (fx - fy), 200.f * (fy - fz)};
}

// Slope (times exposure) of the display luminance (see DisplayLuminance) at
// t: its first-order change is this times Rec709Luminance(d).
inline float DisplayLuminanceSlope(const float *t, float e) {
  float y = Clamp01(e * Rec709Luminance(t[0], t[1], t[2]));
  float slope = y <= 0.0031308f ? 12.92f : (1.055f / 2.4f) * std::pow(y, 1.f / 2.4f - 1.f);
  return slope * e;
}

// Floats per pixel of the cross slopes: 3 Lab, 1 display luminance.
constexpr int kSlopes = 4;
}  // namespace

struct PerceptualMetrics::CrossSlopes {
  std::once_flag once;
  std::vector<float> v;
};

const float *PerceptualMetrics::CrossSlopesAt() const {
  const size_t n = size_t(width_) * size_t(height_);
  auto fill = [&](std::vector<float> &v) {
    v.resize(n * kSlopes);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t> &r) {
      for (size_t p = r.begin(); p < r.end(); ++p) {
        const float *t = target_ + 3 * p;
        float *s = v.data() + kSlopes * p;
        LabDifferentialSlopes(t, exposure_, s);
        s[3] = DisplayLuminanceSlope(t, exposure_);
      }
    });
  };
  if (!crossSlopes_) return nullptr;  // default-constructed: no pixels
  std::call_once(crossSlopes_->once, [&] { fill(crossSlopes_->v); });
  return crossSlopes_->v.data();
}

MetricValues PerceptualMetrics::EvaluateCross(const float *candA, const float *candB, int radius,
                                              CrossScratch *scratch) const {
  const size_t n = size_t(width_) * size_t(height_);
  // Lab, R, G, B and display-luminance cross products, then their squares
  // (for the standard error of the window means).
  constexpr int C = 10;
  scratch->q.resize(n * C);
  scratch->tmp.resize(n * C);
  float *q = scratch->q.data();
  const float e = exposure_;
  const float *slopes = CrossSlopesAt();
  tbb::parallel_for(size_t(0), n, [&](size_t p) {
    const float *a = candA + 3 * p, *b = candB + 3 * p, *t = target_ + 3 * p, *s = slopes + kSlopes * p;
    const float dA[3] = {a[0] - t[0], a[1] - t[1], a[2] - t[2]}, dB[3] = {b[0] - t[0], b[1] - t[1], b[2] - t[2]};
    Lab la = LabDifferential(s, e, dA), lb = LabDifferential(s, e, dB);
    float *o = q + C * p;
    o[0] = la.L * lb.L + la.a * lb.a + la.b * lb.b;
    for (int c = 0; c < 3; ++c) o[1 + c] = dA[c] * dB[c];
    o[4] = (s[3] * Rec709Luminance(dA[0], dA[1], dA[2])) * (s[3] * Rec709Luminance(dB[0], dB[1], dB[2]));
    for (int c = 0; c < 5; ++c) {
      if (!(o[c] == o[c]) || std::isinf(o[c])) o[c] = 1e30f;  // NaN/Inf in a candidate: never within bounds
      o[5 + c] = o[c] * o[c];
    }
  });
  if (radius > 0) BoxMean(q, scratch->tmp.data(), width_, height_, C, radius);
  const int W = width_, H = height_;
  auto diffAt = [&](size_t p) {
    const float *o = q + C * p;
    const int x = int(p % size_t(W)), y = int(p / size_t(W));
    const float count = float((std::min(x + radius, W - 1) - std::max(x - radius, 0) + 1) *
                              (std::min(y + radius, H - 1) - std::max(y - radius, 0) + 1));
    // The window mean S of a product minus one standard error of it: pure
    // noise (S ~ 0 +- se) gives about 0 instead of the positive part's bias
    // (which falls only as count^-1/4), a clear change is barely touched.
    auto estimate = [&](int c) {
      float S = o[c], se = std::sqrt(std::max(0.f, o[5 + c] - S * S) / count);
      return SqrtPos(S - se);
    };
    PixelDiff d;
    d.de = estimate(0);
    d.absRGB = estimate(1) + estimate(2) + estimate(3);
    d.absY = estimate(4);
    d.sqY = o[4];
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
