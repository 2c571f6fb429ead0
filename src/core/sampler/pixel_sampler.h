// Base for samplers that generate all samples of a pixel at once (pbrt-v3's
// PixelSampler): `nSampledDimensions` precomputed 1D and 2D dimensions, then
// uniform random values for any dimension beyond them.
//
// Determinism: the pattern of a pixel comes from an RNG stream selected by
// (seed, pixel), and the fallback values of sample i from a stream selected
// by (seed, pixel) advanced to i * 2^16, so the values depend only on (seed,
// pixel, sample index, dimension), never on the order pixels are visited.
// (pbrt-v3 instead keeps one stream per tile, so its exact values cannot be
// reproduced; the distribution of each pattern is the same.)
#pragma once
#include <vector>

#include "sampler/rng.h"
#include "sampler/sampler.h"

namespace lsc {

class PixelSampler : public Sampler {
 public:
  PixelSampler(int64_t samplesPerPixel, int nSampledDimensions, uint64_t seed);

  // Derived classes: BeginPixel(p), fill samples1D_/samples2D_/arrays from
  // rng_, then PixelSampler::StartPixel(p).
  void StartPixel(const Point2i &p) override;
  bool StartNextSample() override;
  bool SetSampleNumber(int64_t sampleNum) override;
  float Get1D() override;
  Vec2f Get2D() override;

  uint64_t Seed() const { return seed_; }

 protected:
  void BeginPixel(const Point2i &p);
  void ResetFallbackStream();

  std::vector<std::vector<float>> samples1D_;
  std::vector<std::vector<Vec2f>> samples2D_;
  size_t current1DDimension_ = 0, current2DDimension_ = 0;
  RNG rng_;          // draws the current pixel's patterns
  RNG fallbackRng_;  // dimensions past the precomputed ones, per sample
  uint64_t seed_;
};

}  // namespace lsc
