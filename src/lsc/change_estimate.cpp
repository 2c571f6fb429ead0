#include "lsc/change_estimate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lsc/box_mean.h"
#include "lsc/display_colour.h"
#include "lsc/metrics.h"

namespace lsc {

using namespace colour;

double NormalQuantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("NormalQuantile: p must be in (0, 1)");
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425, hi = 1 - lo;
  if (p < lo) {
    double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > hi) return -NormalQuantile(1 - p);
  double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

namespace {

// Channels of the window statistics (per pixel, box-filtered over the
// sum window). The last group (the halves' window means and noise per
// channel) only for lower bounds.
enum SumChannel {
  kQE, kQE2,                        // Lab product and its square
  kQR, kQG, kQB, kQR2, kQG2, kQB2,  // RGB products and squares
  kQY, kQY2,                        // display-luminance product and square
  kNoiseU,                          // |u_A - u_B|^2: the halves' Lab noise
  kRel, kRel2,                      // sum_c d_Ac d_Bc / (T_c^2 + 0.01) (relMSE) and its square
  kSumChannels,
  kUA = kSumChannels, kUB = kUA + 3,  // window means of u_A, u_B
  kDA = kUB + 3, kDB = kDA + 3,       // window means of d_A, d_B
  kNoiseRGB = kDB + 3,                // (d_Ac - d_Bc)^2
  kAllChannels = kNoiseRGB + 3
};
// Per-pixel values kept unfiltered: the Lab product, |mean(u_A, u_B)|^2 and
// the pixel's own noise |u_A - u_B|^2.
enum PixelChannel { kPixQE, kPixU2, kPixNoise, kPixelChannels };

// The bias correction of a root of a window mean: E sqrt(max(0, Q + c sd +
// sd Z)) >= sqrt(Q) for every Q >= 0 at c = 0.3 (min over Q of the excess is
// +0.04 sd^(1/2), at Q ~ sd; c = 0 is biased low by up to 0.1 sd^(1/2) there). 0.4: the window's sd is itself estimated.
constexpr float kRootBias = 0.4f;
// The lower bounds' roots are biased low instead: sqrt(max(0, Q - c sd)).
constexpr float kLowerBias = 2.f;
// The lower per-pixel values of p99: far enough in the tail that fewer than
// 1 % of pure-noise pixels exceed it, so that the p99 of the lower values is
// not noise. A product of two 3-vectors of normals has heavy tails: it is
// above 2.5 / 3 / 3.5 of its standard deviations with probability 1.3 % /
// 0.57 % / 0.25 % (measured, 400k draws).
constexpr float kLowerPixelZ = 3.5f;

inline float SqrtPos(float v) { return v > 0 ? std::sqrt(v) : 0.f; }

// Secant slope of clamp(x, 0, 1) between a and b (the clipped part of a
// change is invisible); the tangent where a == b.
inline float ClampSecant(float a, float b) {
  const float d = b - a;
  if (std::fabs(d) > 1e-7f) return (Clamp01(b) - Clamp01(a)) / d;
  return a >= 0 && a < 1 ? 1.f : 0.f;
}

// Linearised display change of the two halves at one pixel (see the
// header): Lab changes uA, uB, display-luminance changes yA, yB.
struct PixelChange {
  float uA[3], uB[3];
  float yA, yB;
};
inline PixelChange LineariseDisplayChange(const float *t, const float *dA, const float *dB, float e) {
  PixelChange pc;
  float kA[3], kB[3], mid[3];  // display-linear changes and the clamped midpoint
  for (int c = 0; c < 3; ++c) {
    const float a = t[c] * e, b = (t[c] + 0.5f * (dA[c] + dB[c])) * e;
    const float k = ClampSecant(a, b);
    kA[c] = k * e * dA[c];
    kB[c] = k * e * dB[c];
    mid[c] = 0.5f * (Clamp01(a) + Clamp01(b));
  }
  float X = kM[0][0] * mid[0] + kM[0][1] * mid[1] + kM[0][2] * mid[2];
  float Y = kM[1][0] * mid[0] + kM[1][1] * mid[1] + kM[1][2] * mid[2];
  float Z = kM[2][0] * mid[0] + kM[2][1] * mid[1] + kM[2][2] * mid[2];
  const float sx = LabFPrime(X / kXn) / kXn, sy = LabFPrime(Y / kYn) / kYn, sz = LabFPrime(Z / kZn) / kZn;
  auto lab = [&](const float *k, float *u) {
    float dX = kM[0][0] * k[0] + kM[0][1] * k[1] + kM[0][2] * k[2];
    float dY = kM[1][0] * k[0] + kM[1][1] * k[1] + kM[1][2] * k[2];
    float dZ = kM[2][0] * k[0] + kM[2][1] * k[1] + kM[2][2] * k[2];
    float fx = sx * dX, fy = sy * dY, fz = sz * dZ;
    u[0] = 116.f * fy;
    u[1] = 500.f * (fx - fy);
    u[2] = 200.f * (fy - fz);
  };
  lab(kA, pc.uA);
  lab(kB, pc.uB);
  // Display luminance: clamp secant on the luminance, sRGB curve's tangent
  // at the midpoint.
  const float ya = e * Rec709Luminance(t[0], t[1], t[2]);
  const float yb = e * (Rec709Luminance(t[0], t[1], t[2]) +
                        0.5f * (Rec709Luminance(dA[0], dA[1], dA[2]) + Rec709Luminance(dB[0], dB[1], dB[2])));
  const float ky = ClampSecant(ya, yb);
  const float ym = 0.5f * (Clamp01(ya) + Clamp01(yb));
  const float slope = ym <= 0.0031308f ? 12.92f : (1.055f / 2.4f) * std::pow(ym, 1.f / 2.4f - 1.f);
  pc.yA = slope * ky * e * Rec709Luminance(dA[0], dA[1], dA[2]);
  pc.yB = slope * ky * e * Rec709Luminance(dB[0], dB[1], dB[2]);
  return pc;
}

inline float Finite(float v) { return std::isfinite(v) ? v : 1e30f; }

constexpr int kHistBins = 16384;  // deltaE76 in [0, 256) at 1/64
constexpr float kHistScale = 64.f;

struct Histogram {
  std::vector<uint32_t> bins = std::vector<uint32_t>(kHistBins, 0);
  void Add(float v) { bins[size_t(v < 256.f ? int(std::max(0.f, v) * kHistScale) : kHistBins - 1)]++; }
  void Join(const Histogram &o) {
    for (int i = 0; i < kHistBins; ++i) bins[size_t(i)] += o.bins[size_t(i)];
  }
  // Nearest-rank quantile, interpolated inside its bin; at most `max`.
  double Quantile(double q, uint64_t n, double max) const {
    const uint64_t rank = uint64_t(std::ceil(q * double(n)));
    uint64_t cum = 0;
    for (int i = 0; i < kHistBins; ++i) {
      const uint32_t c = bins[size_t(i)];
      if (cum + c >= rank) {
        double frac = c ? double(rank - cum) / double(c) : 0;
        return std::min(max, (i + frac) / kHistScale);
      }
      cum += c;
    }
    return max;
  }
};

// Sums of one metric's per-pixel values: estimate, and the variance terms of
// its standard error.
struct SumStat {
  double value = 0, variance = 0;
  void Add(float v, float var) {
    value += v;
    variance += var;
  }
  void Join(const SumStat &o) {
    value += o.value;
    variance += o.variance;
  }
};

struct Accum {
  SumStat dE, rgb, y, yMSE, rel, dELow, rgbLow;
  Histogram p99[3];  // estimate, upper, lower
  float maxDE = 0;
  float maxTile[3] = {0, 0, 0};
  float maskMax[3] = {0, 0, 0};
  double maskSum = 0, maskW = 0;
  std::vector<double> tileValue, tileVar;  // scratch for one band
  void Join(const Accum &o) {
    dE.Join(o.dE);
    rgb.Join(o.rgb);
    y.Join(o.y);
    yMSE.Join(o.yMSE);
    rel.Join(o.rel);
    dELow.Join(o.dELow);
    rgbLow.Join(o.rgbLow);
    for (int k = 0; k < 3; ++k) {
      p99[k].Join(o.p99[k]);
      maxTile[k] = std::max(maxTile[k], o.maxTile[k]);
      maskMax[k] = std::max(maskMax[k], o.maskMax[k]);
    }
    maxDE = std::max(maxDE, o.maxDE);
    maskSum += o.maskSum;
    maskW += o.maskW;
  }
};

}  // namespace

ChangeEstimator::ChangeEstimator(int width, int height, const float *target, float exposure, std::vector<float> mask,
                                 int tileSize, ChangeEstimatorOptions options)
    : width_(width), height_(height), tileSize_(std::max(1, tileSize)), exposure_(exposure), target_(target),
      mask_(std::move(mask)), options_(options) {
  const size_t n = size_t(width) * size_t(height);
  if (!mask_.empty() && mask_.size() != n)
    throw std::invalid_argument("LSC mask has " + std::to_string(mask_.size()) + " pixels, image has " +
                                std::to_string(n));
  double sum = 0;
  for (size_t i = 0; i < 3 * n; ++i) sum += std::fabs(double(target[i]));
  targetSumAbs_ = sum;
}

ChangeEstimate ChangeEstimator::Estimate(const float *dA, const float *dB, double zIn, Scratch *s,
                                        bool lowerBounds) const {
  ChangeEstimate out;
  const int W = width_, H = height_;
  const size_t n = size_t(W) * size_t(H);
  if (n == 0) return out;
  const float e = exposure_, z = float(zIn);
  const int rs = options_.sumRadius;
  const int C = lowerBounds ? int(kAllChannels) : int(kSumChannels);
  s->sums.resize(n * size_t(C));
  s->sumsTmp.resize(n * size_t(C));
  s->pixel.resize(n * kPixelChannels);
  float *q = s->sums.data(), *pix = s->pixel.data();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 2048), [&](const tbb::blocked_range<size_t> &r) {
    for (size_t p = r.begin(); p < r.end(); ++p) {
      const float *a = dA + 3 * p, *b = dB + 3 * p, *t = target_ + 3 * p;
      const PixelChange c = LineariseDisplayChange(t, a, b, e);
      float *o = q + size_t(C) * p;
      const float qE = Finite(c.uA[0] * c.uB[0] + c.uA[1] * c.uB[1] + c.uA[2] * c.uB[2]);
      o[kQE] = qE;
      o[kQE2] = Finite(qE * qE);
      float rel = 0;
      for (int k = 0; k < 3; ++k) {
        const float v = Finite(a[k] * b[k]);
        o[kQR + k] = v;
        o[kQR2 + k] = Finite(v * v);
        rel += v / (t[k] * t[k] + 0.01f);
      }
      o[kRel] = Finite(rel);
      o[kRel2] = Finite(rel * rel);
      const float qY = Finite(c.yA * c.yB);
      o[kQY] = qY;
      o[kQY2] = Finite(qY * qY);
      float nu = 0, m2 = 0;
      for (int k = 0; k < 3; ++k) {
        const float d = c.uA[k] - c.uB[k], m = 0.5f * (c.uA[k] + c.uB[k]);
        nu += d * d;
        m2 += m * m;
      }
      o[kNoiseU] = Finite(nu);
      if (lowerBounds)
        for (int k = 0; k < 3; ++k) {
          o[kUA + k] = Finite(c.uA[k]);
          o[kUB + k] = Finite(c.uB[k]);
          o[kDA + k] = Finite(a[k]);
          o[kDB + k] = Finite(b[k]);
          o[kNoiseRGB + k] = Finite((a[k] - b[k]) * (a[k] - b[k]));
        }
      pix[kPixelChannels * p + kPixQE] = qE;
      pix[kPixelChannels * p + kPixU2] = Finite(m2);
      pix[kPixelChannels * p + kPixNoise] = Finite(nu);
    }
  });
  if (rs > 0) BoxMean(q, s->sumsTmp.data(), W, H, C, rs);

  const int T = tileSize_;
  const int bands = (H + T - 1) / T, tilesX = (W + T - 1) / T;
  const bool hasMask = !mask_.empty();
  const float nW = float((2 * rs + 1) * (2 * rs + 1));

  struct Body {
    const ChangeEstimator *self;
    const float *q, *pix;
    int W, H, T, tilesX, rs, C;
    float z, nW;
    bool hasMask, lower;
    Accum acc;
    float WindowCount(int x, int y) const {
      return float((std::min(x + rs, W - 1) - std::max(x - rs, 0) + 1) *
                   (std::min(y + rs, H - 1) - std::max(y - rs, 0) + 1));
    }
    // The root of a window mean, bias-corrected to be conservative (see
    // kRootBias), and its variance (delta method, bounded near 0).
    static float Root(float mean, float meanSq, float count, float *var) {
      const float sd = std::sqrt(std::max(0.f, meanSq - mean * mean) / count);
      const float v = std::max(0.f, mean + kRootBias * sd);
      *var = sd * sd / (4.f * std::max({v, sd, 1e-30f}));
      return std::sqrt(v);
    }
    // Lower root of |mean_W x|^2 from the halves' window means a, b (3
    // each), with noise variance sigma2 per component of one half: biased
    // low (kLowerBias).
    static float LowerRoot(const float *a, const float *b, float sigma2, float count, int comps, float *var) {
      const float prod = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      const float s2 = sigma2 / count;  // variance of one half's window mean, per component
      const float m2 = std::max(0.f, 0.25f * ((a[0] + b[0]) * (a[0] + b[0]) + (a[1] + b[1]) * (a[1] + b[1]) +
                                              (a[2] + b[2]) * (a[2] + b[2])) - 0.5f * float(comps) * s2);
      const float sd = std::sqrt(2.f * s2 * m2 + float(comps) * s2 * s2);
      const float v = std::max(0.f, prod - kLowerBias * sd);
      *var = sd * sd / (4.f * std::max({v, sd, 1e-30f}));
      return std::sqrt(v);
    }
    void operator()(const tbb::blocked_range<int> &r) {
      acc.tileValue.assign(size_t(tilesX), 0.0);
      acc.tileVar.assign(size_t(tilesX), 0.0);
      for (int band = r.begin(); band < r.end(); ++band) {
        std::fill(acc.tileValue.begin(), acc.tileValue.end(), 0.0);
        std::fill(acc.tileVar.begin(), acc.tileVar.end(), 0.0);
        const int y0 = band * T, y1 = std::min(H, y0 + T);
        for (int y = y0; y < y1; ++y)
          for (int x = 0; x < W; ++x) {
            const size_t p = size_t(y) * size_t(W) + size_t(x);
            const float *o = q + size_t(C) * p;
            const float cs = WindowCount(x, y);
            float var;
            // Sum statistics: conservative window roots. (Each root is computed
            // before Add reads its variance: argument order is unspecified.)
            const float rE = Root(o[kQE], o[kQE2], cs, &var);
            acc.dE.Add(rE, var);
            acc.tileValue[size_t(x / T)] += rE;
            acc.tileVar[size_t(x / T)] += var;
            for (int k = 0; k < 3; ++k) {
              float v;
              const float r = Root(o[kQR + k], o[kQR2 + k], cs, &v);
              acc.rgb.Add(r, v);
            }
            {
              float v;
              const float r = Root(o[kQY], o[kQY2], cs, &v);
              acc.y.Add(r, v);
              acc.yMSE.Add(o[kQY], std::max(0.f, o[kQY2] - o[kQY] * o[kQY]) / cs);
              acc.rel.Add(o[kRel], std::max(0.f, o[kRel2] - o[kRel] * o[kRel]) / cs);
            }
            // Per component variance of one half's Lab change, pooled over
            // the window: E|u_A - u_B|^2 = 6 sigma^2.
            const float sigma2 = std::max(0.f, o[kNoiseU]) / 6.f;
            if (lower) {
              float v;
              const float r = LowerRoot(o + kUA, o + kUB, sigma2, nW, 3, &v);
              acc.dELow.Add(r, v);
              for (int k = 0; k < 3; ++k) {
                const float a1[3] = {o[kDA + k], 0, 0}, b1[3] = {o[kDB + k], 0, 0};
                const float s2 = std::max(0.f, o[kNoiseRGB + k]) / 2.f;
                float vk;
                const float r = LowerRoot(a1, b1, s2, nW, 1, &vk);
                acc.rgbLow.Add(r, vk);
              }
            }
            // p99: per pixel, the pixel's own product (no window: a window
            // would smooth thin features away) with its standard deviation
            // from the pooled noise: Var(u_A . u_B) = 2 sigma^2 |u|^2 + 3 sigma^4.
            const float q0 = pix[kPixelChannels * p + kPixQE];
            const float m0 = std::max(0.f, pix[kPixelChannels * p + kPixU2] - 1.5f * sigma2);
            const float sd0 = std::sqrt(2.f * sigma2 * m0 + 3.f * sigma2 * sigma2);
            // The lower value takes the larger of the pooled noise and the
            // pixel's own (|u_A - u_B|^2 / 6): a firefly in one half is
            // noise far beyond the window's, and the pooled sd alone made
            // it look like a confident change (a false verification
            // failure on the truth scene "hidden", where the true change
            // is 0).
            const float sigma2Own = std::max(sigma2, pix[kPixelChannels * p + kPixNoise] / 6.f);
            const float sdLow = std::sqrt(2.f * sigma2Own * m0 + 3.f * sigma2Own * sigma2Own);
            const float r99 = SqrtPos(q0), up99 = SqrtPos(q0 + z * sd0), lo99 = SqrtPos(q0 - kLowerPixelZ * sdLow);
            acc.p99[0].Add(r99);
            acc.p99[1].Add(up99);
            acc.p99[2].Add(lo99);
            acc.maxDE = std::max(acc.maxDE, up99);
            if (hasMask) {
              const float w = self->mask_[p];
              if (w > 0) {
                acc.maskMax[0] = std::max(acc.maskMax[0], w * r99);
                acc.maskMax[1] = std::max(acc.maskMax[1], w * up99);
                acc.maskMax[2] = std::max(acc.maskMax[2], w * lo99);
                acc.maskSum += double(w) * rE;
                acc.maskW += w;
              }
            }
          }
        for (int tx = 0; tx < tilesX; ++tx) {
          const int w = std::min(W, (tx + 1) * T) - tx * T, cnt = w * (y1 - y0);
          const float mean = float(acc.tileValue[size_t(tx)] / cnt);
          const float se = std::sqrt(float(acc.tileVar[size_t(tx)]) * std::min(nW, float(cnt))) / float(cnt);
          acc.maxTile[0] = std::max(acc.maxTile[0], mean);
          acc.maxTile[1] = std::max(acc.maxTile[1], mean + z * se);
          acc.maxTile[2] = std::max(acc.maxTile[2], std::max(0.f, mean - z * se));
        }
      }
    }
    Body(const ChangeEstimator *s_, const float *q_, const float *pix_, int W_, int H_, int T_, int tx, int rs_,
         int C_, float z_, float nW_, bool hm, bool lo)
        : self(s_), q(q_), pix(pix_), W(W_), H(H_), T(T_), tilesX(tx), rs(rs_), C(C_), z(z_), nW(nW_), hasMask(hm),
          lower(lo) {}
    Body(Body &o, tbb::split)
        : Body(o.self, o.q, o.pix, o.W, o.H, o.T, o.tilesX, o.rs, o.C, o.z, o.nW, o.hasMask, o.lower) {}
    void join(const Body &o) { acc.Join(o.acc); }
  };
  Body body(this, q, pix, W, H, T, tilesX, rs, C, z, nW, hasMask, lowerBounds);
  tbb::parallel_deterministic_reduce(tbb::blocked_range<int>(0, bands, 1), body);
  const Accum &a = body.acc;

  // Standard error of a mean over pixels of window values: about n_W pixels
  // share each window's noise.
  const double N = double(n);
  auto se = [&](const SumStat &st, double scale) { return std::sqrt(std::max(0.0, st.variance) * nW) / scale; };
  MetricValues &E = out.estimate, &U = out.upper, &L = out.lower;
  E.meanDeltaE = a.dE.value / N;
  U.meanDeltaE = E.meanDeltaE + zIn * se(a.dE, N);
  L.meanDeltaE = lowerBounds ? std::max(0.0, a.dELow.value / N - zIn * se(a.dELow, N)) : 0;
  if (targetSumAbs_ > 0) {
    E.relL1 = a.rgb.value / targetSumAbs_;
    U.relL1 = E.relL1 + zIn * se(a.rgb, targetSumAbs_);
    L.relL1 = lowerBounds ? std::max(0.0, a.rgbLow.value / targetSumAbs_ - zIn * se(a.rgbLow, targetSumAbs_)) : 0;
  } else {
    const double v = a.rgb.value > 0 ? 1e30 : 0;
    E.relL1 = U.relL1 = v;
    L.relL1 = 0;
  }
  E.simpleDifference = a.y.value / N;
  U.simpleDifference = E.simpleDifference + zIn * se(a.y, N);
  L.simpleDifference = 0;
  auto unbiasedMean = [&](const SumStat &st, double count, double *est, double *up, double *lo) {
    const double m = st.value / count, e2 = std::sqrt(std::max(0.0, st.variance) * nW) / count;
    *est = std::max(0.0, m);
    *up = std::max(0.0, m + zIn * e2);
    *lo = std::max(0.0, m - zIn * e2);
  };
  unbiasedMean(a.yMSE, N, &E.luminanceMSE, &U.luminanceMSE, &L.luminanceMSE);
  unbiasedMean(a.rel, 3 * N, &E.relMSE, &U.relMSE, &L.relMSE);
  E.p99DeltaE = a.p99[0].Quantile(0.99, n, a.maxDE);
  U.p99DeltaE = a.p99[1].Quantile(0.99, n, a.maxDE);
  L.p99DeltaE = a.p99[2].Quantile(0.99, n, a.maxDE);
  E.maxTileMeanDeltaE = a.maxTile[0];
  U.maxTileMeanDeltaE = a.maxTile[1];
  L.maxTileMeanDeltaE = 0;  // no valid lower bound from window roots
  for (MetricValues *m : {&E, &U, &L}) {
    m->maxDeltaE = a.maxDE;
    m->hasMask = hasMask;
    m->maskMeanDeltaE = a.maskW > 0 ? a.maskSum / a.maskW : 0;
  }
  E.maskMaxWeightedDeltaE = a.maskMax[0];
  U.maskMaxWeightedDeltaE = a.maskMax[1];
  L.maskMaxWeightedDeltaE = a.maskMax[2];
  return out;
}

ChangeEstimate EstimateChange(int width, int height, const std::vector<float> &target, const std::vector<float> &xA,
                              const std::vector<float> &xB, const std::vector<float> &yA, const std::vector<float> &yB,
                              double z, float exposure, const std::vector<float> &mask, int tileSize,
                              ChangeEstimatorOptions options) {
  const size_t n = size_t(width) * size_t(height) * 3;
  if (target.size() != n || xA.size() != n || xB.size() != n || yA.size() != n || yB.size() != n)
    throw std::invalid_argument("EstimateChange: images of different sizes");
  std::vector<float> dA(n), dB(n);
  for (size_t i = 0; i < n; ++i) {
    dA[i] = xA[i] - yA[i];
    dB[i] = xB[i] - yB[i];
  }
  ChangeEstimator est(width, height, target.data(), exposure, mask, tileSize, options);
  ChangeEstimator::Scratch scratch;
  return est.Estimate(dA.data(), dB.data(), z, &scratch, /*lowerBounds=*/true);
}

}  // namespace lsc
