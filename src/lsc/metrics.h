// Perceptual and HDR image-difference metrics, and the bounds that define
// "no perceptible change" for the Light Source Cleaner.
//
// Pipeline per pixel (ARCHITECTURE.md, "The LSC's default"):
//   linear RGB --exposure--> clamp [0,1] --sRGB transfer curve--> display sRGB
//   --decode--> CIE XYZ (sRGB primaries, D65) --> CIELAB (D65 white)
//   deltaE76 = Euclidean distance in Lab.
// Encoding with the sRGB curve and decoding it again before the XYZ matrix is
// the identity on floats (no 8-bit quantisation), so the implementation goes
// straight from the clamped linear value to XYZ; the result is the Lab of the
// displayed colour.
//
// The thesis's own metrics work on "display luminance": Y = Rec. 709
// luminance of the linear RGB, times exposure, clamped to [0, 1] and encoded
// with the sRGB curve (what an 8-bit image viewer shows, as a grey value in
// [0, 1]):
//   simple difference  = mean_p |Y_T - Y_C|
//   luminance MSE      = mean_p (Y_T - Y_C)^2
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lsc {

// ---- colour helpers (inline so that tests and hot loops share them) ----

// Rec. 709 / sRGB luminance weights.
constexpr float kLumR = 0.2126f, kLumG = 0.7152f, kLumB = 0.0722f;
inline float Rec709Luminance(float r, float g, float b) { return kLumR * r + kLumG * g + kLumB * b; }

inline float SrgbEncode(float v) {  // linear [0,1] -> display [0,1]
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}
inline float SrgbDecode(float v) {  // display [0,1] -> linear
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

struct Lab { float L = 0, a = 0, b = 0; };

// Lab of a linear sRGB colour already clamped to [0,1] (D65 white = the XYZ
// of RGB (1,1,1), so white maps to exactly (100, 0, 0)).
Lab LinearSrgbToLab(float r, float g, float b);
inline float DeltaE76(const Lab &x, const Lab &y) {
  float dL = x.L - y.L, da = x.a - y.a, db = x.b - y.b;
  return std::sqrt(dL * dL + da * da + db * db);
}

// ---- bounds ----

// Every threshold that decides whether a candidate image is "the same" as the
// target. Each criterion has an on/off flag; defaults as ARCHITECTURE.md.
struct Bounds {
  bool useMeanDeltaE = true;  float maxMeanDeltaE = 1.0f;   // about one JND on average
  bool useP99DeltaE = true;   float maxP99DeltaE = 2.3f;    // 99 % of pixels within one JND (2.3)
  bool useRelL1 = true;       float maxRelL1 = 0.02f;       // HDR energy: sum|T-C| / sum|T|

  // Local bound (off by default): no tileSize x tileSize tile's mean deltaE
  // may exceed tileFactor * maxMeanDeltaE, so that small features (a
  // highlight, a small lit region) cannot disappear inside a good global mean.
  bool useTileBound = false;  float tileFactor = 4.0f;     int tileSize = 16;

  // Mask (used only when a mask is given to PerceptualMetrics): pixels with
  // weight w > 0 must stay "exact": max over masked pixels of w * deltaE <=
  // maxMaskDeltaE. Weight 1 = the plain bound, larger = stricter, 0 = free.
  float maxMaskDeltaE = 0.5f;

  // The thesis's luminance metrics used as bounds (off by default).
  bool useSimpleDifference = false; float maxSimpleDifference = 0.01f;
  bool useLuminanceMSE = false;     float maxLuminanceMSE = 1e-4f;

  // Throws std::invalid_argument naming the bound when an enabled bound is
  // <= 0 or not finite, or tileSize < 1.
  void Validate() const;
};

struct MetricValues {
  double meanDeltaE = 0, p99DeltaE = 0, maxDeltaE = 0;
  double relL1 = 0;                     // sum|T-C| / sum|T| (0 when both are black)
  double maxTileMeanDeltaE = 0;         // largest tile mean (always computed)
  double maskMaxWeightedDeltaE = 0;     // max w*deltaE over w > 0 (0 without mask)
  double maskMeanDeltaE = 0;            // w-weighted mean deltaE over the mask
  double simpleDifference = 0;          // thesis: mean |Y_T - Y_C| (display luminance)
  double luminanceMSE = 0;              // thesis: mean (Y_T - Y_C)^2
  bool hasMask = false;

  bool Within(const Bounds &b) const;
  // Human-readable list of violated bounds ("" when within).
  std::string Violations(const Bounds &b) const;
  // Every enabled bound satisfied with margin: value <= bound + slack(value).
  // Used by verification: slack is the noise floor's value of the metric.
  bool WithinWithSlack(const Bounds &b, const MetricValues &slack) const;
};

// Evaluates candidates against one fixed target. Construct once (precomputes
// the target's Lab, luminance and sums), then Evaluate() many candidates:
// one pass over the pixels, parallel over bands of tile rows, no per-pixel
// allocation. The p99 comes from a 1/64-deltaE histogram with linear
// interpolation inside the bin (accurate to ~0.016).
class PerceptualMetrics {
 public:
  PerceptualMetrics() = default;
  // target: width*height*3 linear RGB. mask: empty or width*height weights.
  PerceptualMetrics(int width, int height, const float *target, float exposure = 1.f,
                    std::vector<float> mask = {}, int tileSize = 16);

  MetricValues Evaluate(const float *candidate) const;

  // Noise-aware evaluation from two independent estimates of the candidate,
  // candA = T + D_A and candB = T + D_B, where D_A, D_B are unbiased,
  // independent estimates of the true change D (from the two half-sample
  // sets) and T is this object's target. Per pixel, the products
  // (J D_A) . (J D_B), J the Jacobian of the display Lab at T, and
  // (A_c - T_c)(B_c - T_c) are unbiased estimates of the TRUE squared change
  // dE^2 (to first order) and dC^2: the noise of the two halves is independent, so it
  // averages out of the product instead of adding to it, as it does in
  // |D_A|^2. They are averaged over a (2 radius + 1)^2 window (the noise
  // of the product falls with the window; a change that is consistent over
  // it, however far below the per-pixel noise, is kept in full), and the
  // square root of (window mean - its standard error)+ gives the per-pixel
  // deltaE (resp. |dC|, |dY|) that the usual statistics are taken of: pure
  // noise (D = 0) gives about zero, a change well above the window's
  // standard error is kept. The luminance MSE is the plain mean of the
  // products (unbiased).
  struct CrossScratch { std::vector<float> q, tmp; };
  MetricValues EvaluateCross(const float *candA, const float *candB, int radius, CrossScratch *scratch) const;

  int Width() const { return width_; }
  int Height() const { return height_; }
  float Exposure() const { return exposure_; }
  double TargetSumAbs() const { return targetSumAbs_; }
  const std::vector<float> &TargetDisplayLuminance() const { return targetY_; }

 private:
  int width_ = 0, height_ = 0, tileSize_ = 16;
  float exposure_ = 1;
  const float *target_ = nullptr;      // not owned; must outlive this object
  std::vector<Lab> targetLab_;
  std::vector<float> targetY_;         // display luminance
  std::vector<float> mask_;
  double targetSumAbs_ = 0;
  // EvaluateCross's per-pixel slopes at the target (the Lab Jacobian's cube
  // root derivatives and the display-luminance slope), computed on its first
  // call and shared by copies (they depend on the target only).
  struct CrossSlopes;
  std::shared_ptr<CrossSlopes> crossSlopes_;
  const float *CrossSlopesAt() const;

  template <typename DiffAt>
  MetricValues EvaluateDiffs(const DiffAt &diffAt) const;
};

// One-shot convenience: builds a PerceptualMetrics and evaluates.
MetricValues EvaluateImages(int width, int height, const float *target, const float *candidate,
                            float exposure = 1.f, const std::vector<float> &mask = {},
                            int tileSize = 16);

// Display luminance of a linear RGB pixel (see top of file).
inline float DisplayLuminance(float r, float g, float b, float exposure) {
  float y = exposure * Rec709Luminance(r, g, b);
  y = y < 0 ? 0 : (y > 1 ? 1 : y);
  return SrgbEncode(y);
}
// Fast table-driven SrgbEncode for v in [0,1] (abs error < 3e-5).
float SrgbEncodeFast(float v);

}  // namespace lsc
