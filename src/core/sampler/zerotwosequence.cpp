// "02sequence" / "lowdiscrepancy": per-pixel (0,2)-sequence samples, van der
// Corput in 1D and the first two Sobol' dimensions in 2D, randomised by a
// digital scramble per pixel and dimension (pbrt-v3's ZeroTwoSequenceSampler).
// Sample counts and array sizes are rounded up to powers of two.
#include <algorithm>

#include "sampler/lowdiscrepancy.h"
#include "sampler/pixel_sampler.h"

namespace lsc {
namespace {

class ZeroTwoSequenceSampler final : public PixelSampler {
 public:
  ZeroTwoSequenceSampler(int64_t spp, int nDims, uint64_t seed) : PixelSampler(spp, nDims, seed) {}

  std::unique_ptr<Sampler> Clone(uint64_t seed) const override {
    auto s = std::make_unique<ZeroTwoSequenceSampler>(*this);
    s->seed_ = CloneSeed(seed_, seed);
    return s;
  }

  int RoundCount(int n) const override { return int(RoundUpPow2(n)); }

  void StartPixel(const Point2i &p) override {
    BeginPixel(p);
    const int spp = int(samplesPerPixel);
    for (auto &d : samples1D_) VanDerCorput(1, spp, d.data(), rng_);
    for (auto &d : samples2D_) Sobol2D(1, spp, d.data(), rng_);
    for (size_t i = 0; i < samples1DArraySizes_.size(); ++i)
      VanDerCorput(samples1DArraySizes_[i], spp, sampleArray1D_[i].data(), rng_);
    for (size_t i = 0; i < samples2DArraySizes_.size(); ++i)
      Sobol2D(samples2DArraySizes_[i], spp, sampleArray2D_[i].data(), rng_);
    PixelSampler::StartPixel(p);
  }
};

std::unique_ptr<Sampler> CreateZeroTwoSequenceSampler(const ParamSet &params,
                                                      const SamplerContext &ctx) {
  int ns = SamplerPixelSamples(params, ctx, 16);
  int dims = std::clamp(params.GetInt("dimensions", 4), 0, 1024);
  int64_t rounded = RoundUpPow2(ns);
  if (rounded != ns)
    SamplerWarning(ctx, "Pixel samples being rounded up to power of 2 (from " + std::to_string(ns) +
                            " to " + std::to_string(rounded) + ").");
  return std::make_unique<ZeroTwoSequenceSampler>(rounded, dims, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "02sequence", CreateZeroTwoSequenceSampler);
LSC_REGISTER_PLUGIN(SamplerRegistry, "lowdiscrepancy", CreateZeroTwoSequenceSampler);

}  // namespace lsc
