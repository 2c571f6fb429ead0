#include "sampler/pixel_sampler.h"

#include <algorithm>

namespace lsc {

namespace {
constexpr uint64_t kFallbackStreamTag = 0x6c73632d66616c6cULL;  // "lsc-fall"
constexpr int64_t kFallbackValuesPerSample = 1 << 16;
inline uint64_t PixelKey(const Point2i &p) {
  return (uint64_t(uint32_t(p.x)) << 32) | uint64_t(uint32_t(p.y));
}
}  // namespace

PixelSampler::PixelSampler(int64_t samplesPerPixel, int nSampledDimensions, uint64_t seed)
    : Sampler(samplesPerPixel), seed_(seed) {
  // Bound the precomputed table (about 12 bytes per dimension and sample);
  // dimensions past it fall back to uniform random values.
  constexpr int64_t kMaxTableEntries = int64_t(1) << 26;
  if (int64_t(nSampledDimensions) * samplesPerPixel > kMaxTableEntries)
    nSampledDimensions = int(std::max<int64_t>(1, kMaxTableEntries / std::max<int64_t>(samplesPerPixel, 1)));
  for (int i = 0; i < nSampledDimensions; ++i) {
    samples1D_.emplace_back(size_t(samplesPerPixel));
    samples2D_.emplace_back(size_t(samplesPerPixel));
  }
}

void PixelSampler::BeginPixel(const Point2i &p) {
  rng_.SetSequence(HashValues(seed_, PixelKey(p)));
}

void PixelSampler::ResetFallbackStream() {
  fallbackRng_.SetSequence(HashValues(seed_, PixelKey(currentPixel_), kFallbackStreamTag));
  fallbackRng_.Advance(currentPixelSampleIndex_ * kFallbackValuesPerSample);
}

void PixelSampler::StartPixel(const Point2i &p) {
  Sampler::StartPixel(p);
  current1DDimension_ = current2DDimension_ = 0;
  ResetFallbackStream();
}

bool PixelSampler::StartNextSample() {
  current1DDimension_ = current2DDimension_ = 0;
  bool more = Sampler::StartNextSample();
  ResetFallbackStream();
  return more;
}

bool PixelSampler::SetSampleNumber(int64_t sampleNum) {
  current1DDimension_ = current2DDimension_ = 0;
  bool valid = Sampler::SetSampleNumber(sampleNum);
  ResetFallbackStream();
  return valid;
}

float PixelSampler::Get1D() {
  if (current1DDimension_ < samples1D_.size() && currentPixelSampleIndex_ < samplesPerPixel)
    return samples1D_[current1DDimension_++][size_t(currentPixelSampleIndex_)];
  return fallbackRng_.UniformFloat();
}

Vec2f PixelSampler::Get2D() {
  if (current2DDimension_ < samples2D_.size() && currentPixelSampleIndex_ < samplesPerPixel)
    return samples2D_[current2DDimension_++][size_t(currentPixelSampleIndex_)];
  float x = fallbackRng_.UniformFloat();
  float y = fallbackRng_.UniformFloat();
  return {x, y};
}

}  // namespace lsc
