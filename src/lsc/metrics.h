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

#include "lsc/metric_table.h"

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
