// Base for samplers defined by one sequence over the whole image (pbrt-v3's
// GlobalSampler: halton, sobol). A subclass maps (pixel, sample number) to a
// global sequence index and evaluates any dimension of any index; this class
// hands out dimensions in order, skipping the block [5, 5 + arrays) that is
// reserved for the requested sample arrays (precomputed in StartPixel).
#pragma once
#include "sampler/sampler.h"

namespace lsc {

class GlobalSampler : public Sampler {
 public:
  explicit GlobalSampler(int64_t samplesPerPixel) : Sampler(samplesPerPixel) {}

  void StartPixel(const Point2i &p) override;
  bool StartNextSample() override;
  bool SetSampleNumber(int64_t sampleNum) override;
  float Get1D() override;
  Vec2f Get2D() override;
  void Skip2D() override;
  void Skip1D() override;
  // Arrays are filled when the integrator asks for them, for the current
  // sample only: entry k of sample s's array is the array's dimension of
  // the pixel's sample s * n + k (pbrt-v3's layout, which fills every
  // sample's arrays in StartPixel). The same values; arrays an integrator
  // never reaches (directlighting's deeper bounces) are never computed.
  const float *Get1DArray(int n) override;
  const Vec2f *Get2DArray(int n) override;

  // Global index of the current pixel's sampleNum-th sample.
  virtual int64_t GetIndexForSample(int64_t sampleNum) const = 0;
  // Dimension `dimension` of global sample `index`; dimensions 0 and 1 are
  // returned relative to the current pixel (in [0, 1)).
  virtual float SampleDimension(int64_t index, int dimension) const = 0;

 protected:
  // Get1D / Get2D's dimension bookkeeping, for a sampler that overrides them
  // with its own SampleDimension (HaltonSampler: no virtual call per value).
  // The dimension the next Get1D (pair: Get2D) takes, moved past the arrays.
  int Next1DDim() {
    if (dimension_ >= kArrayStartDim && dimension_ < arrayEndDim_) dimension_ = arrayEndDim_;
    return dimension_++;
  }
  int Next2DDim() {
    if (dimension_ + 1 >= kArrayStartDim && dimension_ < arrayEndDim_) dimension_ = arrayEndDim_;
    const int d = dimension_;
    dimension_ += 2;
    return d;
  }
  int64_t IntervalSampleIndex() const { return intervalSampleIndex_; }

 private:
  static constexpr int kArrayStartDim = 5;  // camera sample dims come first
  int dimension_ = 0;
  int64_t intervalSampleIndex_ = 0;
  int arrayEndDim_ = kArrayStartDim;
};

}  // namespace lsc
