#include "sampler/sampler.h"

#include <cstdio>

namespace lsc {

void Sampler::StartPixel(const Point2i &p) {
  currentPixel_ = p;
  currentPixelSampleIndex_ = 0;
  array1DOffset_ = array2DOffset_ = 0;
}

bool Sampler::StartNextSample() {
  array1DOffset_ = array2DOffset_ = 0;
  return ++currentPixelSampleIndex_ < samplesPerPixel;
}

bool Sampler::SetSampleNumber(int64_t sampleNum) {
  array1DOffset_ = array2DOffset_ = 0;
  currentPixelSampleIndex_ = sampleNum;
  return currentPixelSampleIndex_ < samplesPerPixel;
}

// pbrt-v3 asserts RoundCount(n) == n here; callers are expected to round
// first. A count that the sampler would round is still honoured as given.
void Sampler::Request1DArray(int n) {
  if (n < 1) n = 1;
  samples1DArraySizes_.push_back(n);
  sampleArray1D_.emplace_back(size_t(n) * size_t(samplesPerPixel));
}

void Sampler::Request2DArray(int n) {
  if (n < 1) n = 1;
  samples2DArraySizes_.push_back(n);
  sampleArray2D_.emplace_back(size_t(n) * size_t(samplesPerPixel));
}

// nullptr when every requested array has been consumed for this sample (the
// integrator then falls back to Get1D/Get2D, as in pbrt-v3), or when the
// size does not match the request (pbrt-v3 would abort).
const float *Sampler::Get1DArray(int n) {
  if (array1DOffset_ >= sampleArray1D_.size()) return nullptr;
  if (samples1DArraySizes_[array1DOffset_] != n || currentPixelSampleIndex_ >= samplesPerPixel ||
      currentPixelSampleIndex_ < 0)
    return nullptr;
  return &sampleArray1D_[array1DOffset_++][size_t(currentPixelSampleIndex_) * size_t(n)];
}

const Vec2f *Sampler::Get2DArray(int n) {
  if (array2DOffset_ >= sampleArray2D_.size()) return nullptr;
  if (samples2DArraySizes_[array2DOffset_] != n || currentPixelSampleIndex_ >= samplesPerPixel ||
      currentPixelSampleIndex_ < 0)
    return nullptr;
  return &sampleArray2D_[array2DOffset_++][size_t(currentPixelSampleIndex_) * size_t(n)];
}

void SamplerWarning(const SamplerContext &ctx, const std::string &message) {
  if (ctx.warnings)
    ctx.warnings->push_back(message);
  else
    std::fprintf(stderr, "Warning: %s\n", message.c_str());
}

int SamplerPixelSamples(const ParamSet &params, const SamplerContext &ctx, int def) {
  int n = params.GetInt("pixelsamples", def);
  if (ctx.sppOverride > 0) n = ctx.sppOverride;
  if (n < 1) {
    SamplerWarning(ctx, "\"pixelsamples\" must be at least 1 (got " + std::to_string(n) +
                            "); using 1.");
    n = 1;
  }
  // Pixel samplers hold all of a pixel's samples in memory: keep absurd
  // counts from exhausting it (pbrt-v3 would try and fail).
  if (n > kMaxSamplesPerPixel) {
    SamplerWarning(ctx, "\"pixelsamples\" " + std::to_string(n) + " is more than lsc supports; using " +
                            std::to_string(kMaxSamplesPerPixel) + ".");
    n = kMaxSamplesPerPixel;
  }
  return n;
}

}  // namespace lsc
