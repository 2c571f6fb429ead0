#include "sampler/global_sampler.h"

namespace lsc {

void GlobalSampler::StartPixel(const Point2i &p) {
  Sampler::StartPixel(p);
  dimension_ = 0;
  intervalSampleIndex_ = GetIndexForSample(0);
  arrayEndDim_ =
      kArrayStartDim + int(sampleArray1D_.size()) + 2 * int(sampleArray2D_.size());
  // Array i of size n holds n * spp values: its entries are the array's
  // dimension of the pixel's first n * spp samples (pbrt-v3's layout).
  for (size_t i = 0; i < samples1DArraySizes_.size(); ++i) {
    int64_t nSamples = int64_t(samples1DArraySizes_[i]) * samplesPerPixel;
    for (int64_t j = 0; j < nSamples; ++j)
      sampleArray1D_[i][size_t(j)] = SampleDimension(GetIndexForSample(j), kArrayStartDim + int(i));
  }
  int dim = kArrayStartDim + int(samples1DArraySizes_.size());
  for (size_t i = 0; i < samples2DArraySizes_.size(); ++i) {
    int64_t nSamples = int64_t(samples2DArraySizes_[i]) * samplesPerPixel;
    for (int64_t j = 0; j < nSamples; ++j) {
      int64_t idx = GetIndexForSample(j);
      sampleArray2D_[i][size_t(j)] = Vec2f(SampleDimension(idx, dim), SampleDimension(idx, dim + 1));
    }
    dim += 2;
  }
}

bool GlobalSampler::StartNextSample() {
  dimension_ = 0;
  intervalSampleIndex_ = GetIndexForSample(currentPixelSampleIndex_ + 1);
  return Sampler::StartNextSample();
}

bool GlobalSampler::SetSampleNumber(int64_t sampleNum) {
  dimension_ = 0;
  intervalSampleIndex_ = GetIndexForSample(sampleNum);
  return Sampler::SetSampleNumber(sampleNum);
}

float GlobalSampler::Get1D() {
  if (dimension_ >= kArrayStartDim && dimension_ < arrayEndDim_) dimension_ = arrayEndDim_;
  return SampleDimension(intervalSampleIndex_, dimension_++);
}

Vec2f GlobalSampler::Get2D() {
  if (dimension_ + 1 >= kArrayStartDim && dimension_ < arrayEndDim_) dimension_ = arrayEndDim_;
  Vec2f p(SampleDimension(intervalSampleIndex_, dimension_),
          SampleDimension(intervalSampleIndex_, dimension_ + 1));
  dimension_ += 2;
  return p;
}

void GlobalSampler::Skip2D() {  // Get2D's dimension bookkeeping alone
  if (dimension_ + 1 >= kArrayStartDim && dimension_ < arrayEndDim_) dimension_ = arrayEndDim_;
  dimension_ += 2;
}

}  // namespace lsc
