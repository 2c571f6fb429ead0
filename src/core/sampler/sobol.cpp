// "sobol": pbrt-v3's SobolSampler. One Sobol' sequence covers the image
// (padded to a 2^m x 2^m square, m = log2 of the rounded-up larger side):
// dimensions 0 and 1 place the points, and the frame-th sample of a pixel is
// the frame-th Sobol' point inside it (SobolIntervalMapping). Samples per
// pixel are rounded up to a power of two with a warning, as in pbrt-v3.
//
// Direction numbers: Joe-Kuo new-joe-kuo-6.21201, 1024 dimensions as pbrt-v3
// (which is built from the same table, so seed 0 gives its exact points).
// pbrt-v3 aborts beyond 1024 dimensions; lsc returns hashed uniform values.
//
// Seeding: seed 0 is pbrt-v3's unscrambled sequence. Another seed applies a
// random digital shift (XOR) per dimension, which keeps every net property;
// in dimensions 0 and 1 only the bits below the pixel grid are shifted, so
// points stay in their pixel. Clone(seed) keeps the pattern (it is global).
#include "sampler/global_sampler.h"
#include "sampler/lowdiscrepancy.h"

namespace lsc {
namespace {

class SobolSampler final : public GlobalSampler {
 public:
  SobolSampler(int64_t spp, const Bounds2i &sampleBounds, uint64_t seed)
      : GlobalSampler(spp), sampleBounds_(sampleBounds), seed_(seed) {
    resolution_ = int(RoundUpPow2(std::max(sampleBounds.Width(), sampleBounds.Height())));
    log2Resolution_ = Log2Int(uint64_t(resolution_));
    mapping_ = SobolIntervalMapping(log2Resolution_);
    if (seed != 0) {
      for (int d = 0; d < kScrambledDims; ++d) scramble_[d] = uint32_t(HashValues(seed, uint64_t(d)) >> 32);
      uint32_t lowMask = log2Resolution_ >= 32 ? 0u : (0xffffffffu >> log2Resolution_);
      scramble_[0] &= lowMask;
      scramble_[1] &= lowMask;
    }
  }

  std::unique_ptr<Sampler> Clone(uint64_t) const override {
    return std::make_unique<SobolSampler>(*this);
  }

  int64_t GetIndexForSample(int64_t sampleNum) const override {
    return int64_t(mapping_.Index(uint64_t(sampleNum), currentPixel_.x - sampleBounds_.pMin.x,
                                  currentPixel_.y - sampleBounds_.pMin.y));
  }

  float SampleDimension(int64_t index, int dim) const override {
    if (dim >= kNumSobolDimensions) return HashedUniformFloat(seed_, uint64_t(index), uint64_t(dim));
    uint32_t scramble = 0;
    if (seed_ != 0)
      scramble = dim < kScrambledDims ? scramble_[dim] : uint32_t(HashValues(seed_, uint64_t(dim)) >> 32);
    float s = SobolSampleFloat(uint64_t(index), dim, scramble);
    if (dim == 0 || dim == 1) {
      // Remap from the image square to the current pixel.
      int pMin = dim == 0 ? sampleBounds_.pMin.x : sampleBounds_.pMin.y;
      int cur = dim == 0 ? currentPixel_.x : currentPixel_.y;
      s = s * float(resolution_) + float(pMin);
      s = Clamp(s - float(cur), 0.f, OneMinusEpsilon);
    }
    return s;
  }

 private:
  static constexpr int kScrambledDims = 64;  // cached shifts; more are hashed on demand
  Bounds2i sampleBounds_;
  uint64_t seed_;
  int resolution_ = 1, log2Resolution_ = 0;
  SobolIntervalMapping mapping_;
  uint32_t scramble_[kScrambledDims] = {};
};

std::unique_ptr<Sampler> CreateSobolSampler(const ParamSet &params, const SamplerContext &ctx) {
  int ns = SamplerPixelSamples(params, ctx, 16);
  int64_t rounded = RoundUpPow2(ns);
  if (rounded != ns)
    SamplerWarning(ctx, "Non power-of-two sample count rounded up to " + std::to_string(rounded) +
                            " for SobolSampler.");
  return std::make_unique<SobolSampler>(rounded, ctx.sampleBounds, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "sobol", CreateSobolSampler);

}  // namespace lsc
