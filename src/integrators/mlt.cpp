// pbrt-v3's MLTIntegrator ("mlt"): primary-sample-space Metropolis light
// transport (Kelemen et al. 2002) over BDPT paths. A state is a vector of
// uniform numbers in three streams (camera subpath, light subpath,
// connection); it picks a path depth, one (s, t) strategy of that depth and
// a raster point, and L(state) is that strategy's MIS-weighted BDPT
// contribution times the number of strategies. Parameters (pbrt-v3):
// maxdepth (5), bootstrapsamples (100000), chains (1000), mutationsperpixel
// (100), largestepprobability (0.3), sigma (0.01). RenderOptions::sppOverride
// (--spp), when set, replaces mutationsperpixel: MLT has no pixel samples,
// mutations per pixel is its sample count (pbrt-v3 ignores the Sampler).
//
// Light groups and the estimator. Let f(x) = sum_g f_g(x) be the path
// contribution split by the group g of the path's emitter (bdpt.h), and
// I(x) = luminance(f(x)) the scalar the chains sample by. The stationary
// density of every chain is p(x) = I(x) / b with b = integral of I over
// primary sample space, estimated from the bootstrap samples. pbrt-v3 splats
// for each mutation the proposed state y with weight a and the current
// state x with weight 1 - a (a = acceptance probability), each as f / I, so
// each mutation k contributes, to pixel j,
//     E_k = a h_j(y) f(y) / I(y) + (1 - a) h_j(x) f(x) / I(x),
// whose expectation over the chain equals E_p[h_j f / I] (expected-value
// splatting, Veach's "use of expected values"). The image is
//     pixel_j = b / mutationsperpixel * sum_k E_k,
// and with M = mutationsperpixel * (sampled pixels) mutations in all,
//     E[pixel_j] = b / mpp * M * E_p[h_j f / I] = (M / mpp) * integral h_j f.
// We splat f_g / I instead of f / I into group g's buffer, with the SAME
// scalar I (of the whole path, all groups) and the same global b:
//     E[group_j,g] = b / mpp * M * E_p[h_j f_g / I]
//                  = b / mpp * M * integral (I / b) h_j f_g / I
//                  = (M / mpp) * integral h_j f_g,
// i.e. each group's buffer is an unbiased (given b) estimate of exactly that
// group's share of the image, sum_g group_g == beauty splat by splat, and
// the estimate is linear in each group's emission: I only decides where the
// chains spend their samples, never the value an estimate converges to
// (paths with f_g != 0 but I = 0 cannot occur for non-negative RGB). Scaling
// one light by k therefore scales the expectation of its buffer by k, but a
// re-render samples differently (I changes), so the equality is statistical.
// The chains are started from bootstrap samples drawn in proportion to I,
// which removes start-up bias as in pbrt-v3.
//
// Random numbers. Bootstrap sample i and the chain started from it use the
// same generator, and chain i's acceptance tests another: each one PCG32
// generator on ONE fixed stream (increment) whose starting STATE is a hash
// of (RenderOptions::seed, kind, index). Seeding the stream (increment)
// instead, as pbrt-v3 does with its small sequence numbers, makes the first
// outputs of the ~10^6 bootstrap generators affine functions of one
// variable, the increment, i.e. a rank-1 lattice across generators with
// an arbitrary, undesigned generating vector; with hashed increments the
// int-mlt scene (128x128, 64 mutations per pixel) drew more of its rare
// high-contribution bootstrap paths (caustics seen in the glass or the
// copper: ~1.8 per bootstrap set of 900,000 samples, against ~1.0 with
// seeded states) and so more chains stuck on them: relMSE against an
// independent BDPT reference had median 0.0183 with 7 of 27 seeds above
// 0.05, against median 0.0137 and 3 of 19 with seeded states (pbrt-v3: median
// 0.0158, 1 of 8 renders above 0.05, its camera rotated to make them
// independent). A seeded state is a random point on the one LCG cycle of
// period 2^64, whose lattice is the designed one of the multiplier.
//
// Determinism: chains run in parallel (a TBB pipeline) and their splats are
// replayed in chain order, so the image depends on the seed only. Halves:
// chain i feeds half i mod 2.
//
// The image's scale is the bootstrap estimate b, whose relative standard
// error sqrt(var(I) / n) / mean(I) (n bootstrap samples x depths) the render
// reports (Integrator::ImageScaleRelativeError, RenderStats): the whole
// image is off by about that much, which no per-pixel or half-vs-half noise
// estimate sees (both halves share b).
//
// A part (--sample-range A:B) runs chains [A, B) of `chains` (the split
// unit, Integrator::SplitUnits): every part draws the same bootstrap (same
// seed, so the same b and the same starting states) and its chains are the
// whole render's chains A..B-1, with their mutation counts; its weights are
// its chains' share of all mutations. Merged parts are the whole render up
// to the order of the float sums (chain by chain within a part, part by
// part across them). The bootstrap is every part's fixed cost.
//
// Light tracing (t = 1) splats are scaled by (full-frame pixels) / (sampled
// pixels), see bdpt.cpp: 1 for the usual full frame with a box filter.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <mutex>

#include "integrators/bdpt.h"
#include "integrators/splat_list.h"
#include "render/render.h"
#include "util/recycling_pool.h"
#include "sampler/rng.h"

namespace lsc {
namespace {

using bdpt::Vertex;

// Inverse error function (M. Giles, "Approximating the erfinv function",
// GPU Computing Gems Jade, 2011; single-precision branch).
float ErfInv(float x) {
  x = Clamp(x, -.99999f, .99999f);
  float w = -std::log((1 - x) * (1 + x)), p;
  if (w < 5) {
    w = w - 2.5f;
    p = 2.81022636e-08f;
    p = 3.43273939e-07f + p * w;
    p = -3.5233877e-06f + p * w;
    p = -4.39150654e-06f + p * w;
    p = 0.00021858087f + p * w;
    p = -0.00125372503f + p * w;
    p = -0.00417768164f + p * w;
    p = 0.246640727f + p * w;
    p = 1.50140941f + p * w;
  } else {
    w = std::sqrt(w) - 3;
    p = -0.000200214257f;
    p = 0.000100950558f + p * w;
    p = 0.00134934322f + p * w;
    p = -0.00367342844f + p * w;
    p = 0.00573950773f + p * w;
    p = -0.0076224613f + p * w;
    p = 0.00943887047f + p * w;
    p = 1.00167406f + p * w;
    p = 2.83297682f + p * w;
  }
  return p * x;
}

// Primary sample space sampler (pbrt-v3's MLTSampler): components are
// created lazily, mutated lazily (a component untouched for n iterations
// receives the n small steps at once, as one Gaussian of sigma sqrt(n)),
// and restored on rejection.
class MLTSampler final : public Sampler {
 public:
  static constexpr int kCameraStream = 0, kLightStream = 1, kConnectionStream = 2, kStreams = 3;

  MLTSampler(int mutationsPerPixel, const RNG &rng, float sigma, float largeStepProbability)
      : Sampler(mutationsPerPixel), rng_(rng), sigma_(sigma), largeStepProbability_(largeStepProbability) {}
  std::unique_ptr<Sampler> Clone(uint64_t) const override { return std::make_unique<MLTSampler>(*this); }
  // The state of MLTSampler(mutationsPerPixel, rng, sigma, largeStepProbability),
  // keeping X_'s storage: the bootstrap evaluates a fresh state per sample.
  void Restart(const RNG &rng) {
    rng_ = rng;
    X_.clear();
    currentIteration_ = lastLargeStepIteration_ = 0;
    largeStep_ = true;
    streamIndex_ = sampleIndex_ = 0;
  }

  float Get1D() override {
    int index = streamIndex_ + kStreams * sampleIndex_++;
    EnsureReady(index);
    return X_[size_t(index)].value;
  }
  Vec2f Get2D() override {
    float a = Get1D();
    float b = Get1D();
    return {a, b};
  }
  void StartIteration() {
    ++currentIteration_;
    largeStep_ = rng_.UniformFloat() < largeStepProbability_;
  }
  void Accept() {
    if (largeStep_) lastLargeStepIteration_ = currentIteration_;
  }
  void Reject() {
    for (auto &x : X_)
      if (x.lastModification == currentIteration_) x.Restore();
    --currentIteration_;
  }
  void StartStream(int index) {
    streamIndex_ = index;
    sampleIndex_ = 0;
  }

 private:
  struct PrimarySample {
    float value = 0, valueBackup = 0;
    int64_t lastModification = 0, modifyBackup = 0;
    void Backup() {
      valueBackup = value;
      modifyBackup = lastModification;
    }
    void Restore() {
      value = valueBackup;
      lastModification = modifyBackup;
    }
  };
  void EnsureReady(int index) {
    if (size_t(index) >= X_.size()) X_.resize(size_t(index) + 1);
    PrimarySample &x = X_[size_t(index)];
    // A large step happened since this component was last used: resample it.
    if (x.lastModification < lastLargeStepIteration_) {
      x.value = rng_.UniformFloat();
      x.lastModification = lastLargeStepIteration_;
    }
    x.Backup();
    if (largeStep_) {
      x.value = rng_.UniformFloat();
    } else {
      int64_t nSmall = currentIteration_ - x.lastModification;
      float normal = Sqrt2 * ErfInv(2 * rng_.UniformFloat() - 1);
      // (Most components are used on every iteration: sqrt(1) is 1 exactly.)
      float effSigma = nSmall == 1 ? sigma_ : sigma_ * std::sqrt(float(nSmall));
      x.value += normal * effSigma;
      x.value -= std::floor(x.value);
      if (x.value >= 1) x.value = OneMinusEpsilon;  // floor() of values just below an integer
    }
    x.lastModification = currentIteration_;
  }
  static constexpr float Sqrt2 = 1.41421356237309504880f;

  RNG rng_;
  float sigma_, largeStepProbability_;
  std::vector<PrimarySample> X_;
  int64_t currentIteration_ = 0, lastLargeStepIteration_ = 0;
  bool largeStep_ = true;
  int streamIndex_ = 0, sampleIndex_ = 0;
};

class MLTIntegrator : public Integrator {
 public:
  MLTIntegrator(int maxDepth, int nBootstrap, int nChains, int mutationsPerPixel, float sigma,
                float largeStepProbability)
      : maxDepth(maxDepth), nBootstrap(nBootstrap), nChains(nChains), mutationsPerPixel(mutationsPerPixel),
        sigma(sigma), largeStepProbability(largeStepProbability) {}

  void Li(const RayDifferential &, const Scene &, Sampler &, MemoryArena &, GroupRadiance *, int) const override {}
  bool HasCustomRender() const override { return true; }
  void Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) override;
  RenderPart SplitUnits(const Scene &, const RenderOptions &) const override {
    RenderPart p;
    p.unit = "chains";
    p.total = nChains;
    return p;
  }
  double ImageScaleRelativeError() const override { return scaleRelativeError_; }

  int maxDepth, nBootstrap, nChains, mutationsPerPixel;
  float sigma, largeStepProbability;

 private:
  double scaleRelativeError_ = 0;  // of the bootstrap's b (header comment)
};

// Per-worker buffers for evaluating L.
struct PathContext {
  const Scene *scene;
  const bdpt::LightSampling *ls;
  Bounds2i sampleBounds;
  float raySpread, lightTracingScale;
  MemoryArena arena;
  std::vector<Vertex> cameraVertices, lightVertices;
  GroupRadiance tmp;
};

// The path contribution of the sampler's state at `depth`, by group, into *out.
Spectrum EvaluateL(PathContext &c, MLTSampler &sampler, int depth, Vec2f *pRaster, GroupRadiance *out) {
  out->Clear();
  c.arena.Reset();
  sampler.StartStream(MLTSampler::kCameraStream);
  int s, t, nStrategies;
  if (depth == 0) {
    nStrategies = 1;
    s = 0;
    t = 2;
  } else {
    nStrategies = depth + 2;
    s = std::min(int(sampler.Get1D() * float(nStrategies)), nStrategies - 1);
    t = nStrategies - s;
  }
  const Bounds2i &sb = c.sampleBounds;
  Vec2f u = sampler.Get2D();
  *pRaster = Vec2f(Lerp(u.x, float(sb.pMin.x), float(sb.pMax.x)), Lerp(u.y, float(sb.pMin.y), float(sb.pMax.y)));
  if (c.cameraVertices.size() < size_t(t)) c.cameraVertices.resize(size_t(t));
  if (c.lightVertices.size() < size_t(std::max(s, 1))) c.lightVertices.resize(size_t(std::max(s, 1)));
  const Camera &camera = *c.scene->camera;
  if (bdpt::GenerateCameraSubpath(*c.scene, sampler, c.arena, t, camera, *pRaster, c.raySpread,
                                  c.cameraVertices.data()) != t)
    return Spectrum(0.f);
  sampler.StartStream(MLTSampler::kLightStream);
  if (bdpt::GenerateLightSubpath(*c.scene, sampler, c.arena, s, c.cameraVertices[0].time(), *c.ls,
                                 c.lightVertices.data()) != s)
    return Spectrum(0.f);
  sampler.StartStream(MLTSampler::kConnectionStream);
  c.tmp.Clear();
  Spectrum L = bdpt::ConnectBDPT(*c.scene, c.lightVertices.data(), c.cameraVertices.data(), s, t, *c.ls, camera,
                                 sb, sampler, pRaster, &c.tmp);
  float k = float(nStrategies) * (t == 1 ? c.lightTracingScale : 1.f);
  float y = L.Luminance();
  if (L.HasNaN() || std::isinf(y) || y < 0) return Spectrum(0.f);
  for (auto &e : c.tmp.entries) out->Add(e.group, e.L * k);
  return L * k;
}

// The generator of (seed, kind, index): a seeded state on one fixed stream
// (header comment: seeding the stream correlates the generators).
constexpr uint64_t kBootstrapKind = 0, kChainKind = 1;
RNG SeededRNG(uint64_t seed, uint64_t kind, uint64_t index) {
  RNG rng;
  rng.SetSequence(/*sequence=*/0, HashValues(seed, kind, index));
  return rng;
}

void MLTIntegrator::Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) {
  SceneBuildContext &ctx = *scene.ctx;
  const SourceSpan where = scene.desc ? scene.desc->integrator.span : SourceSpan{};
  if (scene.lights.empty()) return;
  bdpt::LightSampling ls(scene, true);  // pbrt-v3: ComputeLightPowerDistribution
  if (!ls.Valid()) {
    ctx.Warning(where, "mlt: no light emits any power; the image is black");
    return;
  }
  if (!scene.camera->SupportsImportance())
    ctx.Warning(where, "mlt: this camera has no importance function; light-tracing strategies are left out");
  const int mpp = opts.sppOverride > 0 ? opts.sppOverride : mutationsPerPixel;
  film.Image().samplesPerPixel = mpp;  // recorded in the EXR (lsc:spp) for merging renders
  const Bounds2i sampleBounds = film.SampleBounds();
  const Bounds2i &cropped = film.CroppedPixelBounds();
  const double fullArea = double(film.Params().xResolution) * double(film.Params().yResolution);
  const float lightTracingScale = float(fullArea / double(std::max<int64_t>(1, sampleBounds.Area())));
  const int halves = film.NumHalves();
  const float maxLum = film.Params().maxSampleLuminance;
  const uint64_t seed = opts.seed;
  auto makeContext = [&]() {
    auto c = std::make_unique<PathContext>();
    c->scene = &scene;
    c->ls = &ls;
    c->sampleBounds = sampleBounds;
    c->raySpread = 1 / std::sqrt(float(mpp));
    c->lightTracingScale = lightTracingScale;
    return c;
  };

  // Bootstrap: b = E[I] over primary sample space and depth.
  const int nDepths = maxDepth + 1;
  std::vector<float> bootstrapWeights(size_t(nBootstrap) * size_t(nDepths), 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, nBootstrap, 256), [&](const tbb::blocked_range<int> &r) {
    auto c = makeContext();
    GroupRadiance L;
    MLTSampler sampler(mpp, RNG(), sigma, largeStepProbability);
    for (int i = r.begin(); i < r.end(); ++i)
      for (int depth = 0; depth < nDepths; ++depth) {
        size_t index = size_t(i) * size_t(nDepths) + size_t(depth);
        sampler.Restart(SeededRNG(seed, kBootstrapKind, index));
        Vec2f pRaster;
        bootstrapWeights[index] = EvaluateL(*c, sampler, depth, &pRaster, &L).Luminance();
      }
  });
  Distribution1D bootstrap(bootstrapWeights.data(), int(bootstrapWeights.size()));
  const double b = double(bootstrap.funcInt) * nDepths;
  {
    double sum = 0, sum2 = 0;
    for (float w : bootstrapWeights) sum += w, sum2 += double(w) * w;
    const double n = double(bootstrapWeights.size()), mean = sum / n;
    scaleRelativeError_ = mean > 0 ? std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n) / mean : 0;
  }
  if (!(b > 0)) {
    ctx.Warning(where, "mlt: no bootstrap path carries light; the image is black");
    return;
  }

  const int64_t nTotalMutations = int64_t(mpp) * sampleBounds.Area();
  const int concurrency = std::max(1, tbb::this_task_arena::max_concurrency());
  SplatImage splats(halves, film.NumGroups(), cropped.Width() * cropped.Height());
  std::vector<int64_t> halfMutations(size_t(halves), 0);
  int lastPercent = -1;
  const int chain0 = opts.sampleRange.active ? int(opts.sampleRange.range.begin) : 0;
  const int chain1 = opts.sampleRange.active ? int(opts.sampleRange.range.end) : nChains;
  // Chains run in a pipeline (as bdpt's units): in parallel, their splats
  // replayed in chain order as they finish, a bounded number in flight.
  // (Waves of chains with a merge between them left one thread waiting
  // for the wave's longest chain.)
  struct ChainWork {
    int chain = 0;
    SplatList list;
  };
  RecyclingPool<ChainWork> pool;
  int next = chain0;
  auto take = [&](tbb::flow_control &fc) -> ChainWork * {
    if (next >= chain1) {
      fc.stop();
      return nullptr;
    }
    ChainWork *w = pool.Acquire();
    w->chain = next++;
    return w;
  };
  auto render = [&](ChainWork *work) {
    const int i = work->chain;
    SplatList &out = work->list;
    out.Clear();
    const int half = i % halves;
    int64_t nChainMutations = std::min(int64_t(i + 1) * nTotalMutations / nChains, nTotalMutations) -
                              int64_t(i) * nTotalMutations / nChains;
    if (nChainMutations <= 0) return work;
    auto c = makeContext();
    RNG rng = SeededRNG(seed, kChainKind, uint64_t(i));
    int bootstrapIndex = bootstrap.SampleDiscrete(rng.UniformFloat());
    int depth = bootstrapIndex % nDepths;
    MLTSampler sampler(mpp, SeededRNG(seed, kBootstrapKind, uint64_t(bootstrapIndex)), sigma, largeStepProbability);
    GroupRadiance LCurrent, LProposed;
    Vec2f pCurrent, pProposed;
    float ICurrent = EvaluateL(*c, sampler, depth, &pCurrent, &LCurrent).Luminance();
    // Splats L * a / I: its luminance is a, which maxsampleluminance clamps.
    auto splat = [&](Vec2f p, const GroupRadiance &L, float I, float a) {
      uint32_t pix;
      if (a <= 0 || !(I > 0) || !SplatPixel(cropped, p, &pix)) return;
      float k = a / I;
      if (std::isfinite(maxLum) && a > maxLum) k *= maxLum / a;
      for (auto &e : L.entries) out.Add(pix, e.group, half, e.L * k);
    };
    for (int64_t j = 0; j < nChainMutations; ++j) {
      sampler.StartIteration();
      float IProposed = EvaluateL(*c, sampler, depth, &pProposed, &LProposed).Luminance();
      float accept = ICurrent > 0 ? std::min(1.f, IProposed / ICurrent) : (IProposed > 0 ? 1.f : 0.f);
      splat(pProposed, LProposed, IProposed, accept);
      splat(pCurrent, LCurrent, ICurrent, 1 - accept);
      if (rng.UniformFloat() < accept) {
        pCurrent = pProposed;
        std::swap(LCurrent, LProposed);
        ICurrent = IProposed;
        sampler.Accept();
      } else {
        sampler.Reject();
      }
    }
    return work;
  };
  auto merge = [&](ChainWork *w) {
    // chain order: deterministic sums
    splats.Merge(w->list);
    const int i = w->chain;
    halfMutations[size_t(i % halves)] += std::min(int64_t(i + 1) * nTotalMutations / nChains, nTotalMutations) -
                                         int64_t(i) * nTotalMutations / nChains;
    if (!opts.quiet) {
      int percent = int(100 * int64_t(i + 1 - chain0) / std::max(1, chain1 - chain0));
      if (percent != lastPercent) std::fprintf(stderr, "\rRendering (mlt): %3d%%", percent);
      lastPercent = percent;
    }
    pool.Release(w);
  };
  tbb::parallel_pipeline(size_t(std::max(16, 8 * concurrency)),
                         tbb::make_filter<void, ChainWork *>(tbb::filter_mode::serial_in_order, take) &
                             tbb::make_filter<ChainWork *, ChainWork *>(tbb::filter_mode::parallel, render) &
                             tbb::make_filter<ChainWork *, void>(tbb::filter_mode::serial_in_order, merge));
  if (!opts.quiet) std::fprintf(stderr, "\n");

  // Splat-only image: half h holds b/mpp * (its splats) with weight
  // (its share of the mutations), so that half h alone, sum/weight, is an
  // unbiased estimate and the merged halves give b/mpp * (all splats).
  LightGroupImage &img = film.Image();
  std::vector<float> scale(size_t(halves), float(b / mpp * film.Params().scale));
  for (int h = 0; h < halves; ++h) {
    float w = float(double(halfMutations[size_t(h)]) / double(nTotalMutations));
    float *wt = img.Weight(h);
    for (int64_t p = 0; p < img.NumPixels(); ++p) wt[p] = w;
  }
  splats.AddTo(&img, scale, false);
}

std::unique_ptr<Integrator> CreateMLT(const TextureParams &tp, const Scene &) {
  int maxDepth = BoundedMaxDepth(tp, tp.GetInt("maxdepth", 5), "mlt");
  int nBootstrap = tp.GetInt("bootstrapsamples", 100000);
  int nChains = tp.GetInt("chains", 1000);
  int mutationsPerPixel = tp.GetInt("mutationsperpixel", 100);
  float largeStepProbability = tp.GetFloat("largestepprobability", 0.3f);
  float sigma = tp.GetFloat("sigma", .01f);
  if (tp.ctx.options.quick) {
    mutationsPerPixel = std::max(1, mutationsPerPixel / 16);
    nBootstrap = std::max(1, nBootstrap / 16);
  }
  auto clampInt = [&](int *v, int lo, const char *name) {
    if (*v < lo) {
      tp.Warning(std::string("\"") + name + "\" must be >= " + std::to_string(lo) + "; using " + std::to_string(lo));
      *v = lo;
    }
  };
  clampInt(&maxDepth, 0, "maxdepth");
  clampInt(&nBootstrap, 1, "bootstrapsamples");
  clampInt(&nChains, 1, "chains");
  clampInt(&mutationsPerPixel, 1, "mutationsperpixel");
  if (!(largeStepProbability >= 0 && largeStepProbability <= 1)) {
    tp.Warning("\"largestepprobability\" must be in [0, 1]; using 0.3");
    largeStepProbability = 0.3f;
  }
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    tp.Warning("\"sigma\" must be > 0; using 0.01");
    sigma = .01f;
  }
  // Bootstrap weights are one float per (sample, depth): keep that bounded.
  if (int64_t(nBootstrap) * (maxDepth + 1) > (int64_t(1) << 28)) {
    tp.Warning("\"bootstrapsamples\" x (maxdepth + 1) is too large; clamping");
    nBootstrap = int((int64_t(1) << 28) / (maxDepth + 1));
  }
  return std::make_unique<MLTIntegrator>(maxDepth, nBootstrap, nChains, mutationsPerPixel, sigma,
                                         largeStepProbability);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "mlt", CreateMLT);

}  // namespace
}  // namespace lsc
