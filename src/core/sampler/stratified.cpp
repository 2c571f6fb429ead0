// "stratified": jittered xsamples x ysamples grid per pixel for the first
// `dimensions` 1D/2D dimensions, randomly paired across dimensions; arrays
// are stratified (1D) or Latin hypercube (2D) (pbrt-v3's StratifiedSampler).
#include <algorithm>
#include <cmath>

#include "sampler/pixel_sampler.h"
#include "sampler/stratification.h"

namespace lsc {
namespace {

class StratifiedSampler final : public PixelSampler {
 public:
  StratifiedSampler(int xs, int ys, bool jitter, int nDims, uint64_t seed)
      : PixelSampler(int64_t(xs) * ys, nDims, seed), xSamples_(xs), ySamples_(ys), jitter_(jitter) {}

  std::unique_ptr<Sampler> Clone(uint64_t seed) const override {
    auto s = std::make_unique<StratifiedSampler>(*this);
    s->seed_ = CloneSeed(seed_, seed);
    return s;
  }

  void StartPixel(const Point2i &p) override {
    BeginPixel(p);
    const int n = xSamples_ * ySamples_;
    for (auto &d : samples1D_) {
      StratifiedSample1D(d.data(), n, rng_, jitter_);
      Shuffle(d.data(), n, 1, rng_);
    }
    for (auto &d : samples2D_) {
      StratifiedSample2D(d.data(), xSamples_, ySamples_, rng_, jitter_);
      Shuffle(d.data(), n, 1, rng_);
    }
    for (size_t i = 0; i < samples1DArraySizes_.size(); ++i) {
      int count = samples1DArraySizes_[i];
      for (int64_t j = 0; j < samplesPerPixel; ++j) {
        float *a = &sampleArray1D_[i][size_t(j * count)];
        StratifiedSample1D(a, count, rng_, jitter_);
        Shuffle(a, count, 1, rng_);
      }
    }
    for (size_t i = 0; i < samples2DArraySizes_.size(); ++i) {
      int count = samples2DArraySizes_[i];
      for (int64_t j = 0; j < samplesPerPixel; ++j)
        LatinHypercube(&sampleArray2D_[i][size_t(j * count)].x, count, 2, rng_);
    }
    PixelSampler::StartPixel(p);
  }

 private:
  int xSamples_, ySamples_;
  bool jitter_;
};

std::unique_ptr<Sampler> CreateStratifiedSampler(const ParamSet &params, const SamplerContext &ctx) {
  bool jitter = params.GetBool("jitter", true);
  int xs = params.GetInt("xsamples", 4);
  int ys = params.GetInt("ysamples", 4);
  int dims = params.GetInt("dimensions", 4);
  if (ctx.sppOverride > 0) {
    // pbrt-v3 has no --spp; like pbrt-v4, factor n into the most square grid.
    int n = ctx.sppOverride;
    int div = int(std::sqrt(double(n)));
    while (div > 1 && n % div != 0) --div;
    xs = n / div;
    ys = div;
  }
  if (xs < 1 || ys < 1) {
    SamplerWarning(ctx, "stratified sampler: \"xsamples\" and \"ysamples\" must be >= 1 (got " +
                            std::to_string(xs) + " x " + std::to_string(ys) + "); using 1.");
    xs = std::max(xs, 1);
    ys = std::max(ys, 1);
  }
  if (int64_t(xs) * ys > kMaxSamplesPerPixel) {
    SamplerWarning(ctx, "stratified sampler: " + std::to_string(xs) + " x " + std::to_string(ys) +
                            " samples is more than lsc supports; using 2048 x 2048.");
    xs = std::min(xs, 2048);
    ys = std::min(ys, 2048);
  }
  dims = std::clamp(dims, 0, 1024);
  return std::make_unique<StratifiedSampler>(xs, ys, jitter, dims, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "stratified", CreateStratifiedSampler);

}  // namespace lsc
