// "halton": pbrt-v3's HaltonSampler. One Halton sequence covers the image:
// the first two dimensions (bases 2 and 3) are scaled so that each pixel of a
// tile of up to 128 x 128 pixels receives every (2^j * 3^k)-th point, found by
// inverting the radical inverse with the Chinese remainder theorem
// (GetIndexForSample). Dimensions >= 2 use the radical inverse in the next
// prime bases with a random permutation of the digits per base.
//
// Seeding: the permutations are drawn from PCG32. Seed 0 uses the
// default-seeded generator exactly as pbrt-v3 does (so seed 0 reproduces
// pbrt-v3's permutations); any other seed selects the stream `seed`. The
// pattern is global, so Clone(seed) keeps it (pbrt-v3 ignores the clone seed
// as well). pbrt-v3 stops at 1000 dimensions (the prime table); lsc returns
// hashed uniform values beyond that instead of aborting.
#include <map>
#include <memory>
#include <mutex>

#include "sampler/global_sampler.h"
#include "sampler/lowdiscrepancy.h"

namespace lsc {
namespace {

constexpr int kMaxResolution = 128;

inline int64_t Mod(int64_t a, int64_t b) {
  int64_t r = a - (a / b) * b;
  return r < 0 ? r + b : r;
}

void ExtendedGCD(int64_t a, int64_t b, int64_t *x, int64_t *y) {
  if (b == 0) { *x = 1; *y = 0; return; }
  int64_t d = a / b, xp, yp;
  ExtendedGCD(b, a % b, &xp, &yp);
  *x = yp;
  *y = xp - d * yp;
}
uint64_t MultiplicativeInverse(int64_t a, int64_t n) {
  int64_t x, y;
  ExtendedGCD(a, n, &x, &y);
  return uint64_t(Mod(x, n));
}

// Permutation tables (7 MB when all 1000 are drawn, drawn on demand) are a
// pure function of the seed: share them.
std::shared_ptr<const LazyRadicalInversePermutations> PermutationsForSeed(uint64_t seed) {
  static std::mutex mutex;
  static std::map<uint64_t, std::weak_ptr<const LazyRadicalInversePermutations>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto p = cache[seed].lock()) return p;
  RNG rng;
  if (seed != 0) rng.SetSequence(seed);
  auto p = std::make_shared<const LazyRadicalInversePermutations>(rng);
  cache[seed] = p;
  return p;
}

class HaltonSampler final : public GlobalSampler {
 public:
  HaltonSampler(int64_t spp, const Bounds2i &sampleBounds, bool sampleAtPixelCenter, uint64_t seed)
      : GlobalSampler(spp), sampleAtPixelCenter_(sampleAtPixelCenter), seed_(seed),
        perms_(PermutationsForSeed(seed)) {
    const int res[2] = {sampleBounds.Width(), sampleBounds.Height()};
    for (int i = 0; i < 2; ++i) {
      int base = i == 0 ? 2 : 3;
      int scale = 1, exp = 0;
      while (scale < std::min(res[i], kMaxResolution)) {
        scale *= base;
        ++exp;
      }
      baseScales_[i] = scale;
      baseExponents_[i] = exp;
    }
    sampleStride_ = int64_t(baseScales_[0]) * baseScales_[1];
    multInverse_[0] = MultiplicativeInverse(baseScales_[1], baseScales_[0]);
    multInverse_[1] = MultiplicativeInverse(baseScales_[0], baseScales_[1]);
  }

  std::unique_ptr<Sampler> Clone(uint64_t) const override {
    return std::make_unique<HaltonSampler>(*this);
  }

  int64_t GetIndexForSample(int64_t sampleNum) const override {
    if (!offsetValid_ || currentPixel_.x != pixelForOffset_.x ||
        currentPixel_.y != pixelForOffset_.y) {
      offsetForCurrentPixel_ = 0;
      if (sampleStride_ > 1) {
        const int64_t pm[2] = {Mod(currentPixel_.x, kMaxResolution), Mod(currentPixel_.y, kMaxResolution)};
        for (int i = 0; i < 2; ++i) {
          uint64_t dimOffset = InverseRadicalInverse(uint64_t(pm[i]), i == 0 ? 2 : 3, baseExponents_[i]);
          offsetForCurrentPixel_ +=
              dimOffset * uint64_t(sampleStride_ / baseScales_[i]) * multInverse_[i];
        }
        offsetForCurrentPixel_ %= uint64_t(sampleStride_);
      }
      pixelForOffset_ = currentPixel_;
      offsetValid_ = true;
    }
    return int64_t(offsetForCurrentPixel_) + sampleNum * sampleStride_;
  }

  float SampleDimension(int64_t index, int dim) const override { return Value(index, dim); }
  // GlobalSampler's Get1D / Get2D with this class's SampleDimension inline.
  float Get1D() override { return Value(IntervalSampleIndex(), Next1DDim()); }
  Vec2f Get2D() override {
    const int d = Next2DDim();
    const int64_t index = IntervalSampleIndex();
    return Vec2f(Value(index, d), Value(index, d + 1));
  }

 private:
  float Value(int64_t index, int dim) const {
    if (dim >= 2 && dim < kPrimeTableSize)
      return ScrambledRadicalInverse(perms_->Dim(dim), uint64_t(index));  // the same digits, inline
    if (sampleAtPixelCenter_ && (dim == 0 || dim == 1)) return 0.5f;
    if (dim == 0) return RadicalInverse(0, uint64_t(index) >> baseExponents_[0]);
    if (dim == 1) return RadicalInverse(1, uint64_t(index) / uint64_t(baseScales_[1]));
    return HashedUniformFloat(seed_, uint64_t(index), uint64_t(dim));
  }

  bool sampleAtPixelCenter_;
  uint64_t seed_;
  std::shared_ptr<const LazyRadicalInversePermutations> perms_;
  int baseScales_[2] = {1, 1}, baseExponents_[2] = {0, 0};
  int64_t sampleStride_ = 1;
  uint64_t multInverse_[2] = {0, 0};
  mutable Point2i pixelForOffset_;
  mutable bool offsetValid_ = false;
  mutable uint64_t offsetForCurrentPixel_ = 0;
};

std::unique_ptr<Sampler> CreateHaltonSampler(const ParamSet &params, const SamplerContext &ctx) {
  int ns = SamplerPixelSamples(params, ctx, 16);
  bool center = params.GetBool("samplepixelcenter", false);
  return std::make_unique<HaltonSampler>(ns, ctx.sampleBounds, center, ctx.seed);
}

}  // namespace

LSC_REGISTER_PLUGIN(SamplerRegistry, "halton", CreateHaltonSampler);

}  // namespace lsc
