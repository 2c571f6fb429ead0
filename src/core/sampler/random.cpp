// "random": independent uniform samples (pbrt-v3's RandomSampler).
// Every value is a function of (seed, pixel, sample index, dimension): the
// stream of sample i starts at offset i * 2^16 of the pixel's PCG32 stream.
#include "sampler/rng.h"
#include "sampler/sampler.h"

namespace lsc {
namespace {

constexpr int64_t kValuesPerSample = 1 << 16;

class RandomSampler final : public Sampler {
 public:
  RandomSampler(int64_t spp, uint64_t seed) : Sampler(spp), seed_(seed) {}

  std::unique_ptr<Sampler> Clone(uint64_t seed) const override {
    auto s = std::make_unique<RandomSampler>(*this);
    s->seed_ = CloneSeed(seed_, seed);
    return s;
  }

  void StartPixel(const Point2i &p) override {
    Sampler::StartPixel(p);
    pixelStream_ = HashValues(seed_, (uint64_t(uint32_t(p.x)) << 32) | uint32_t(p.y));
    // Arrays use their own stream so that they do not shift sample values.
    RNG arrayRng(HashValues(pixelStream_, 0x61727261797321ULL));
    for (auto &a : sampleArray1D_)
      for (float &v : a) v = arrayRng.UniformFloat();
    for (auto &a : sampleArray2D_)
      for (Vec2f &v : a) {
        v.x = arrayRng.UniformFloat();
        v.y = arrayRng.UniformFloat();
      }
    ResetStream();
  }
  bool StartNextSample() override {
    bool more = Sampler::StartNextSample();
    ResetStream();
    return more;
  }
  bool SetSampleNumber(int64_t n) override {
    bool valid = Sampler::SetSampleNumber(n);
    ResetStream();
    return valid;
  }
  float Get1D() override { return rng_.UniformFloat(); }
  Vec2f Get2D() override {
    float x = rng_.UniformFloat();
    float y = rng_.UniformFloat();
    return {x, y};
  }

 private:
  void ResetStream() {
    rng_.SetSequence(pixelStream_);
    rng_.Advance(currentPixelSampleIndex_ * kValuesPerSample);
  }
  uint64_t seed_;
  uint64_t pixelStream_ = 0;
  RNG rng_;
};

std::unique_ptr<Sampler> CreateRandomSampler(const ParamSet &params, const SamplerContext &ctx) {
  int ns = SamplerPixelSamples(params, ctx, 4);
  return std::make_unique<RandomSampler>(ns, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "random", CreateRandomSampler);

}  // namespace lsc
