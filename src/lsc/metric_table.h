// The LSC's metrics and bounds, as one table.
//
// Every image-difference metric that can bound the LSC's answer is one row
// of MetricTable(): its name, the command-line flag of its bound, its default
// bound, and where its value and bound live (member pointers into
// MetricValues and Bounds). The settings (--lsc-max-...), the bounds checks
// (Within, Violations, BoundsRatio), the printed summary and the report's
// rows and JSON are all derived from the table, so a new metric is a field in
// MetricValues, a pair in Bounds and one row here.
//
//   mean deltaE76      mean over pixels of the CIELAB deltaE76 of the display
//                      images (exposure, clamp, sRGB curve; metrics.h)
//   p99 deltaE76       its 99th percentile over pixels
//   relative L1        sum |T - C| / sum |T| of the linear HDR images
//   tile mean deltaE   the largest mean deltaE of a tileSize^2 tile (off)
//   mask deltaE        max over masked pixels of weight x deltaE (with a mask)
//   simple difference  the thesis's mean |Y_T - Y_C| of display luminance (off)
//   luminance MSE      the thesis's mean (Y_T - Y_C)^2 (off)
//   relMSE             pbrt's mean (C - T)^2 / (T^2 + 0.01) (off)
#pragma once
#include <string>
#include <vector>

namespace lsc {

// Every threshold that decides whether a candidate image is "the same" as the
// target. Defaults: ARCHITECTURE.md's "no perceptible change".
struct Bounds {
  bool useMeanDeltaE = true;        float maxMeanDeltaE = 1.0f;       // about one JND on average
  bool useP99DeltaE = true;         float maxP99DeltaE = 2.3f;        // 99 % of pixels within one JND (2.3)
  bool useRelL1 = true;             float maxRelL1 = 0.02f;           // HDR energy
  // Local bound: no tile's mean deltaE above this, so that a small feature (a
  // highlight, a small lit region) cannot vanish inside a good global mean.
  bool useTileMeanDeltaE = false;   float maxTileMeanDeltaE = 4.0f;
  // Masked pixels must stay "exact": max over them of weight x deltaE.
  // Active only when a mask is given (MetricValues::hasMask).
  bool useMaskDeltaE = true;        float maxMaskDeltaE = 0.5f;
  bool useSimpleDifference = false; float maxSimpleDifference = 0.01f;
  bool useLuminanceMSE = false;     float maxLuminanceMSE = 1e-4f;
  // pbrt's relMSE, mean (C - T)^2 / (T^2 + 0.01) over pixels and channels:
  // the error measure of the equal-quality speed-up (off as a bound).
  bool useRelMSE = false;           float maxRelMSE = 1e-3f;
  int tileSize = 16;  // of the tile bound

  // Throws std::invalid_argument naming the bound when an enabled bound is
  // <= 0 or not finite, or tileSize < 1.
  void Validate() const;
};

struct MetricValues {
  double meanDeltaE = 0, p99DeltaE = 0, relL1 = 0;
  double maxTileMeanDeltaE = 0;       // largest tile mean (always computed)
  double maskMaxWeightedDeltaE = 0;   // max w*deltaE over w > 0 (0 without mask)
  double simpleDifference = 0;        // thesis: mean |Y_T - Y_C| (display luminance)
  double luminanceMSE = 0;            // thesis: mean (Y_T - Y_C)^2
  double relMSE = 0;                  // mean (C - T)^2 / (T^2 + 0.01), linear HDR
  // Reported, never bounded.
  double maxDeltaE = 0;
  double maskMeanDeltaE = 0;          // w-weighted mean deltaE over the mask
  bool hasMask = false;

  bool Within(const Bounds &b) const;
  // Human-readable list of violated bounds ("" when within).
  std::string Violations(const Bounds &b) const;
};

struct MetricSpec {
  const char *key;     // identifier in the JSON report: "meanDeltaE"
  const char *label;   // for people: "mean deltaE"
  const char *flag;    // setting of its bound: --lsc-<flag>, "lsc.<flag without dashes>"
  const char *help;
  int digits;          // decimals when printed
  double MetricValues::*value;
  bool Bounds::*use;
  float Bounds::*bound;
  // False for metrics that apply only with extra input (the mask).
  bool always = true;
  bool Active(const Bounds &b, const MetricValues *m = nullptr) const {
    return b.*use && (always || (m && m->hasMask));
  }
};

// The rows, in the order they are printed.
const std::vector<MetricSpec> &MetricTable();

// How far outside the bounds: the largest value / bound over the active
// metrics (<= 1 inside).
double BoundsRatio(const MetricValues &m, const Bounds &b);
// The active metrics' values next to their bounds, one line:
// "mean deltaE 0.31 (<= 1), p99 deltaE 2.1 (<= 2.3), relative L1 0.012 (<= 0.02)".
std::string FormatMetrics(const MetricValues &m, const Bounds &b);

}  // namespace lsc
