// ChangeEstimator: what a candidate's light scales change in the NOISE-FREE
// image, estimated from two independent half-sample renders, with
// confidence bounds. The LSC accepts an answer only when the upper bound of
// every metric is inside its bound.
//
// Data. The film keeps each light group twice, from two independent halves
// of the samples (A, B). For scales s the change is D = sum_g (s_g - 1) B_g;
// D_A and D_B are independent, unbiased estimates of the true change D*
// (groups come from the same samples, so lights kept at scale 1 add no noise
// to D). T is the merged target (all scales 1).
//
// Per pixel. The display change is linearised, the same way for both halves:
// the clamp by its secant over [T, T + mean(D_A, D_B)] and CIELAB's f() by its
// tangent at the midpoint of that interval (exact for the merged change to
// second order; the same matrix for both halves, so that the products below
// stay free of curvature bias: pure noise does not look like a change). u_A,
// u_B are the two Lab changes, d_A, d_B the RGB ones. Their products
// q = u_A . u_B and d_Ac d_Bc are unbiased estimates of |u*|^2 and d*_c^2,
// where |u_A|^2 would add twice the noise variance to it.
//
// Sum statistics (mean deltaE, relative L1, simple difference, tile means).
// The products are averaged over a (2 r + 1)^2 window W(p) (r = sumRadius):
// Q(p) estimates the window's mean square change, and R(p) = sqrt(max(0, Q))
// its root mean square. Because RMS >= mean absolute value on every window,
// mean_p R*(p) >= mean_p |u*(p)|: the estimate is CONSERVATIVE for these
// metrics, exactly where the old one (sqrt(Q - se), a window minus one
// standard error) was biased towards accepting. Noise adds a positive bias
// of about 0.41 sqrt(se(Q)) per pixel where nothing changes, which falls as
// 1/sqrt(spp). The standard error of the mean of R uses the delta method per
// pixel, var R = var Q / (4 max(Q, sd Q)), and n_W pixels per independent
// window (overlapping windows); the upper bound is estimate + z se.
//
// p99. A window smooths a thin feature (a 1-pixel line loses sqrt(3) at
// r = 1), so p99 uses a smaller window (p99Radius) and, per pixel, the
// larger of it and the pixel's own product minus z_pixel of its standard
// deviation (strong thin changes are kept). Per pixel, the upper value is
// sqrt(max(0, Q + z sd Q)) (and the lower one with - z): the p99 of the
// upper values is >= the true p99 whenever at most 1 % of pixels are
// under-covered, which at z = 1.645 per pixel holds with far more than 95 %
// probability; noise makes it conservative (fireflies in noisy regions).
//
// Coverage is tested against converged ground truth (tests/lsc_truth), and
// documented in tests/README.md. The luminance MSE is the plain mean of the
// display-luminance products (unbiased).
#pragma once
#include <vector>

#include "lsc/metric_table.h"

namespace lsc {

struct ChangeEstimate {
  MetricValues estimate;  // point estimate of the true change (conservative, see above)
  MetricValues upper;     // upper confidence bounds at the requested z
  MetricValues lower;     // lower confidence bounds
};

struct ChangeEstimatorOptions {
  int sumRadius = 3;    // window of the sum statistics: (2 r + 1)^2
  int p99Radius = 1;    // window of the p99 per-pixel values
  float pixelZ = 2.5f;  // a pixel's own product counts when it is this many sd above 0
};

class ChangeEstimator {
 public:
  ChangeEstimator() = default;
  // target: width*height*3 linear RGB (merged halves), not owned (must
  // outlive this object). mask: empty or one weight per pixel.
  ChangeEstimator(int width, int height, const float *target, float exposure = 1.f, std::vector<float> mask = {},
                  int tileSize = 16, ChangeEstimatorOptions options = {});

  struct Scratch {
    std::vector<float> sums, sumsTmp, p99, p99Tmp, pixel;
  };
  // dA, dB: the two halves' changes C_h - T_h (width*height*3 each).
  // z: the one-sided normal quantile of the bounds (1.645 = 95 %).
  ChangeEstimate Estimate(const float *dA, const float *dB, double z, Scratch *scratch) const;

  int Width() const { return width_; }
  int Height() const { return height_; }
  float Exposure() const { return exposure_; }
  double TargetSumAbs() const { return targetSumAbs_; }

 private:
  int width_ = 0, height_ = 0, tileSize_ = 16;
  float exposure_ = 1;
  const float *target_ = nullptr;
  std::vector<float> mask_;
  double targetSumAbs_ = 0;
  ChangeEstimatorOptions options_;
};

// One-sided standard normal quantile (Acklam's rational approximation,
// |error| < 1.2e-9): NormalQuantile(0.95) = 1.645.
double NormalQuantile(double p);

}  // namespace lsc
