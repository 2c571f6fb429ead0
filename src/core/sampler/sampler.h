// Sampler interface with pbrt-v3's semantics: per-pixel sample vectors of 1D
// and 2D dimensions consumed in order, plus arrays requested up front.
// Every sampler is deterministic given (seed, pixel, sample index).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "math/vecmath.h"
#include "parser/paramset.h"
#include "util/registry.h"

namespace lsc {

struct Point2i { int x = 0, y = 0; };
struct Bounds2i {
  Point2i pMin, pMax;  // pMax exclusive
  int Width() const { return pMax.x - pMin.x; }
  int Height() const { return pMax.y - pMin.y; }
  int64_t Area() const { return int64_t(Width()) * Height(); }
};

class Sampler {
 public:
  explicit Sampler(int64_t samplesPerPixel) : samplesPerPixel(samplesPerPixel) {}
  virtual ~Sampler() = default;

  // A copy for one tile / thread; `seed` decorrelates random samplers.
  virtual std::unique_ptr<Sampler> Clone(uint64_t seed) const = 0;

  virtual void StartPixel(const Point2i &p);
  virtual bool StartNextSample();
  virtual bool SetSampleNumber(int64_t sampleNum);
  virtual float Get1D() = 0;
  virtual Vec2f Get2D() = 0;
  // Consumes the dimensions Get2D would, without computing them, for a
  // value the caller would not use (keeps every later dimension where it
  // was, so the image is the same). Samplers whose values cost nothing
  // extra, or whose state must advance, keep this default.
  virtual void Skip2D() { Get2D(); }
  // The same for one dimension (Get1D's).
  virtual void Skip1D() { Get1D(); }

  // Arrays must be requested before the first StartPixel; counts may be
  // rounded (RoundCount) as pbrt-v3's samplers do.
  void Request1DArray(int n);
  void Request2DArray(int n);
  virtual int RoundCount(int n) const { return n; }
  // The current sample's array (n values), or nullptr when every requested
  // array has been consumed or n is not the requested size. Virtual so that
  // a sampler may fill it on demand (GlobalSampler).
  virtual const float *Get1DArray(int n);
  virtual const Vec2f *Get2DArray(int n);

  int64_t CurrentSampleNumber() const { return currentPixelSampleIndex_; }
  const Point2i &CurrentPixel() const { return currentPixel_; }

  const int64_t samplesPerPixel;

 protected:
  Point2i currentPixel_;
  int64_t currentPixelSampleIndex_ = 0;
  std::vector<int> samples1DArraySizes_, samples2DArraySizes_;
  std::vector<std::vector<float>> sampleArray1D_;
  std::vector<std::vector<Vec2f>> sampleArray2D_;
  size_t array1DOffset_ = 0, array2DOffset_ = 0;
};

struct SamplerContext {
  Bounds2i sampleBounds;     // pixels the film will ask for (halton/sobol need it)
  int sppOverride = -1;      // --spp (or --quick) replaces "pixelsamples" when > 0
  uint64_t seed = 0;         // --seed
  // Factories append pbrt-v3-style warnings here ("Pixel samples being
  // rounded up ..."); when null they are printed to stderr as "Warning: ...".
  std::vector<std::string> *warnings = nullptr;
};
// Reports a warning from a sampler factory through ctx.warnings.
void SamplerWarning(const SamplerContext &ctx, const std::string &message);
// The requested samples per pixel: ctx.sppOverride when > 0, otherwise the
// "integer pixelsamples" parameter, otherwise `def` (pbrt-v3's default).
// Counts above kMaxSamplesPerPixel are clamped with a warning.
inline constexpr int kMaxSamplesPerPixel = 1 << 22;
int SamplerPixelSamples(const ParamSet &params, const SamplerContext &ctx, int def);
// Clone(seed) semantics shared by all samplers: seed 0 keeps the parent's
// streams (so tiles cloned with 0 render exactly as one sampler would),
// any other value derives new, decorrelated streams from (parent seed, seed).
inline uint64_t CloneSeed(uint64_t parentSeed, uint64_t seed) {
  return seed == 0 ? parentSeed
                   : ((parentSeed + 1) * 0xff51afd7ed558ccdULL) ^
                         (seed * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL);
}
using SamplerFactory =
    std::unique_ptr<Sampler> (*)(const ParamSet &params, const SamplerContext &ctx);
using SamplerRegistry = Registry<SamplerFactory, struct SamplerTag>;

}  // namespace lsc
