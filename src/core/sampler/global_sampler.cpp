#include "sampler/global_sampler.h"

namespace lsc {

void GlobalSampler::StartPixel(const Point2i &p) {
  Sampler::StartPixel(p);
  dimension_ = 0;
  intervalSampleIndex_ = GetIndexForSample(0);
  arrayEndDim_ =
      kArrayStartDim + int(sampleArray1D_.size()) + 2 * int(sampleArray2D_.size());
}

const float *GlobalSampler::Get1DArray(int n) {
  const size_t i = array1DOffset_;
  const float *a = Sampler::Get1DArray(n);
  if (!a) return nullptr;
  float *out = &sampleArray1D_[i][size_t(currentPixelSampleIndex_) * size_t(n)];
  const int64_t j0 = currentPixelSampleIndex_ * n;
  const int dim = kArrayStartDim + int(i);
  for (int k = 0; k < n; ++k) out[k] = SampleDimension(GetIndexForSample(j0 + k), dim);
  return a;
}

const Vec2f *GlobalSampler::Get2DArray(int n) {
  const size_t i = array2DOffset_;
  const Vec2f *a = Sampler::Get2DArray(n);
  if (!a) return nullptr;
  Vec2f *out = &sampleArray2D_[i][size_t(currentPixelSampleIndex_) * size_t(n)];
  const int64_t j0 = currentPixelSampleIndex_ * n;
  const int dim = kArrayStartDim + int(samples1DArraySizes_.size()) + 2 * int(i);
  for (int k = 0; k < n; ++k) {
    int64_t idx = GetIndexForSample(j0 + k);
    out[k] = Vec2f(SampleDimension(idx, dim), SampleDimension(idx, dim + 1));
  }
  return a;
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

float GlobalSampler::Get1D() { return SampleDimension(intervalSampleIndex_, Next1DDim()); }

Vec2f GlobalSampler::Get2D() {
  const int d = Next2DDim();
  return Vec2f(SampleDimension(intervalSampleIndex_, d), SampleDimension(intervalSampleIndex_, d + 1));
}

void GlobalSampler::Skip2D() { Next2DDim(); }  // Get2D's dimension bookkeeping alone
void GlobalSampler::Skip1D() { Next1DDim(); }

}  // namespace lsc
