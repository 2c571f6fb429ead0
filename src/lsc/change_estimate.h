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
// Q(p) estimates the window's mean square change and R(p) its root mean
// square. RMS >= mean absolute value on every window, so mean_p R*(p) >=
// mean_p |u*(p)|: conservative, exactly where the old estimate (sqrt(Q - se))
// was biased towards accepting. The root of a noisy Q is biased low near
// Q ~ sd(Q) (Jensen), so R = sqrt(max(0, Q + 0.4 sd(Q))), which is >= the
// true root in expectation for every Q (a constant change, whose RMS equals
// its mean, is covered too). Where nothing changes noise adds about
// 0.55 sqrt(sd Q) per pixel; it falls as 1/sqrt(spp). The standard error of
// the mean uses the delta method per pixel and n_W pixels per independent
// window; upper bound = estimate + z se.
//
// p99. Any window would smooth a thin feature away (a 1-pixel line loses
// sqrt(3) at r = 1), so p99 is taken of per-pixel values: the pixel's own
// product q = u_A . u_B, with its standard deviation from the noise pooled
// over the window (Var q = 2 sigma^2 |u|^2 + 3 sigma^4, sigma^2 the per
// component variance of one half): estimate sqrt(max(0, q)) (median
// unbiased), upper sqrt(max(0, q + z sd)), lower sqrt(max(0, q - 3.5 sd'))
// where sd' takes the larger of the pooled noise and the pixel's own
// (|u_A - u_B|^2 / 6; robust to fireflies, which pooled noise misses).
// The p99 of the upper values is >= the true p99 whenever the pixels above
// the true p99 are covered, each with probability ~1 - alpha; noise makes it
// conservative elsewhere. It needs per-pixel noise of the change below about
// a third of the bound: the LSC adds samples until then.
//
// Lower bounds (verification fails only when a lower bound exceeds a
// bound): the magnitude of the window's SIGNED mean change, |mean_W u| <=
// mean_W |u|, from the product of the halves' window means, biased low.
//
// Coverage is tested on synthetic changes with known truth
// (tests/unit/lsc_change_estimate_test.cpp) and end to end against converged
// renders (tests/lsc_truth); tests/README.md documents both.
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
  int sumRadius = 3;    // window of the sum statistics and of the pooled noise: (2 r + 1)^2
};

class ChangeEstimator {
 public:
  ChangeEstimator() = default;
  // target: width*height*3 linear RGB (merged halves), not owned (must
  // outlive this object). mask: empty or one weight per pixel.
  ChangeEstimator(int width, int height, const float *target, float exposure = 1.f, std::vector<float> mask = {},
                  int tileSize = 16, ChangeEstimatorOptions options = {});

  struct Scratch {
    std::vector<float> sums, sumsTmp, pixel;
  };
  // dA, dB: the two halves' changes C_h - T_h (width*height*3 each).
  // z: the one-sided normal quantile of the bounds (1.645 = 95 %).
  // lowerBounds: also the lower bounds of the sum statistics (costs about
  // twice the time); without, lower holds only p99's and the mask's.
  ChangeEstimate Estimate(const float *dA, const float *dB, double z, Scratch *scratch,
                          bool lowerBounds = false) const;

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

// The change from y to x where both are two-half renders given as their
// halves' images (linear RGB, width*height*3): D_h = x_h - y_h, estimated
// around `target` (usually the merged y). With lower bounds. What the LSC's
// verification and the light mixer's --lsc-apply judge a rewritten scene by.
ChangeEstimate EstimateChange(int width, int height, const std::vector<float> &target, const std::vector<float> &xA,
                              const std::vector<float> &xB, const std::vector<float> &yA, const std::vector<float> &yB,
                              double z, float exposure = 1.f, const std::vector<float> &mask = {}, int tileSize = 16,
                              ChangeEstimatorOptions options = {});

// One-sided standard normal quantile (Acklam's rational approximation,
// |error| < 1.2e-9): NormalQuantile(0.95) = 1.645.
double NormalQuantile(double p);

}  // namespace lsc
