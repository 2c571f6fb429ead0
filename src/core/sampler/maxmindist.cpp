// "maxmindist": pbrt-v3's MaxMinDistSampler is a pixel sampler whose first
// 2D dimension is the net (i / n, C_n * i) with the max-min-distance
// generator matrices C_n of Gruenschloss and Keller (2009), other dimensions
// as 02sequence.
//
// DIFFERENCE FROM pbrt-v3: those 17 published matrices are not reproduced
// here. C_n is replaced by the generator matrix of Sobol' dimension 1 (the
// upper-triangular Pascal matrix mod 2), which makes (i / n, C_n * i) a
// (0, log2 n, 2)-net: the same stratification guarantees (every elementary
// interval of area 1/n holds one sample), without the max-min-distance
// optimisation. Images converge to the same result; noise patterns differ.
// The factory reports this as a warning so that it appears in the scene log.
#include <algorithm>

#include "sampler/lowdiscrepancy.h"
#include "sampler/pixel_sampler.h"

namespace lsc {
namespace {

class MaxMinDistSampler final : public PixelSampler {
 public:
  MaxMinDistSampler(int64_t spp, int nDims, uint64_t seed)
      : PixelSampler(spp, std::max(nDims, 1), seed), C_(SobolMatrix(1)) {}

  std::unique_ptr<Sampler> Clone(uint64_t seed) const override {
    auto s = std::make_unique<MaxMinDistSampler>(*this);
    s->seed_ = CloneSeed(seed_, seed);
    return s;
  }

  int RoundCount(int n) const override { return int(RoundUpPow2(n)); }

  void StartPixel(const Point2i &p) override {
    BeginPixel(p);
    const int spp = int(samplesPerPixel);
    const float invSPP = 1.f / float(spp);
    for (int i = 0; i < spp; ++i) {
      uint32_t v = 0;
      for (uint32_t a = uint32_t(i), b = 0; a != 0; a >>= 1, ++b)
        if (a & 1) v ^= C_[b];
      samples2D_[0][size_t(i)] =
          Vec2f(float(i) * invSPP, std::min(float(v) * 0x1p-32f, OneMinusEpsilon));
    }
    Shuffle(samples2D_[0].data(), spp, 1, rng_);
    for (auto &d : samples1D_) VanDerCorput(1, spp, d.data(), rng_);
    for (size_t i = 1; i < samples2D_.size(); ++i) Sobol2D(1, spp, samples2D_[i].data(), rng_);
    for (size_t i = 0; i < samples1DArraySizes_.size(); ++i)
      VanDerCorput(samples1DArraySizes_[i], spp, sampleArray1D_[i].data(), rng_);
    for (size_t i = 0; i < samples2DArraySizes_.size(); ++i)
      Sobol2D(samples2DArraySizes_[i], spp, sampleArray2D_[i].data(), rng_);
    PixelSampler::StartPixel(p);
  }

 private:
  const uint32_t *C_;
};

std::unique_ptr<Sampler> CreateMaxMinDistSampler(const ParamSet &params, const SamplerContext &ctx) {
  int64_t ns = SamplerPixelSamples(params, ctx, 16);
  int dims = std::clamp(params.GetInt("dimensions", 4), 0, 1024);
  // pbrt-v3 tabulates C_n up to n = 2^16.
  if (ns > (int64_t(1) << 16)) {
    SamplerWarning(ctx, "No more than 65536 samples per pixel are supported with "
                        "MaxMinDistSampler. Rounding down.");
    ns = int64_t(1) << 16;
  }
  if (!IsPowerOf2(ns)) {
    ns = RoundUpPow2(ns);
    SamplerWarning(ctx, "Non power-of-two sample count rounded up to " + std::to_string(ns) +
                            " for MaxMinDistSampler.");
  }
  SamplerWarning(ctx, "maxmindist sampler: lsc uses a (0,2)-net with Sobol' generator matrices "
                      "instead of pbrt-v3's max-min-distance matrices (same stratification, "
                      "different noise pattern).");
  return std::make_unique<MaxMinDistSampler>(ns, dims, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "maxmindist", CreateMaxMinDistSampler);

}  // namespace lsc
