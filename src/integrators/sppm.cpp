// pbrt-v3's SPPMIntegrator ("sppm"): stochastic progressive photon mapping
// (Hachisuka and Jensen 2009). Every iteration
//   1. traces one camera path per pixel (pbrt-v3's own Halton sampler with
//      `iterations` samples per pixel; the scene's Sampler is ignored, as in
//      pbrt-v3) through specular bounces to the first diffuse surface (or a
//      glossy one at the last depth): the pixel's visible point. On the way it
//      adds Ld: emission seen at the camera vertex or after a specular
//      bounce, infinite lights seen by escaping rays, and next-event direct
//      lighting (one light chosen uniformly, MIS) at every vertex;
//   2. shoots `photonsperiteration` photons (default: the pixel count) from
//      lights chosen in proportion to their power, sampled by the unscrambled
//      Halton sequence at index iteration * photonsperiteration + photon
//      (pbrt-v3), and records every photon-surface hit after the first;
//   3. every visible point gathers the recorded photons within its pixel's
//      radius r: Phi += photon beta * f(wo, wi), M += 1; then, as pbrt-v3,
//        N' = N + gamma M,  r' = r sqrt(N' / (N + M)),  gamma = 2/3,
//        tau' = (tau + vpBeta Phi) r'^2 / r^2,
//   and the image is L = Ld / iterations + tau / (Np pi r^2), Np = all photons.
// Parameters (pbrt-v3): iterations (or numiterations, 64), maxdepth (5),
// photonsperiteration (-1: pixel count), radius (1), imagewritefrequency
// (accepted; lsc writes the image once at the end). --spp replaces
// iterations (like mutationsperpixel for MLT), --quick divides it by 16.
// Participating media are ignored, as by pbrt-v3's SPPM.
//
// Storage: no tau buffer. Writing u = tau / r^2, the update becomes
// u' = u + vpBeta Phi / r^2 (the radius factor cancels), so
//     tau_final / (Np pi r_final^2) = (1 / iterations) sum_i vpBeta_i Phi_i / (Npi pi r_i^2)
// with r_i the radius during iteration i and Npi the photons per iteration:
// the image is the average over iterations of [Ld_i + vpBeta_i Phi_i /
// (Npi pi r_i^2)], and each iteration's term is added straight into the
// film's per-group sums (weight 1 per iteration and pixel). Memory: about
// 64 bytes per pixel of SPPM state (visible point, radius, N, M) whatever
// the number of light groups; the per-group accumulators are the film's own
// ([half][group][pixel] RGB floats, which the film holds anyway); photon hits
// are recorded in batches of photons that make at most about 2^20 hits (40
// bytes each, plus a sorted copy: <= 80 MB), and a worker's scratch is one
// Spectrum per group.
//
// Light groups: every contribution goes to the group of the light that
// emitted it: Ld's emission term to the emitter's group, its direct term to
// the sampled light's group, and a photon's flux to the group of the light
// that shot it. The beauty is the sum of the groups exactly (it is not
// stored separately).
//
// In what sense the group buffers are linear: the radius sequence depends
// only on photon COUNTS (M, N), never on photon power, and the light choice
// only on the lights' relative powers. So for fixed photons, each group's
// buffer is a linear function of its light's emission: scaling every light
// by k keeps every photon, visible point and radius and scales every buffer
// by exactly k (tested). Scaling ONE light by k changes the light choice, so
// other photons are shot and the counts (hence the radii) change a little;
// its buffer then scales by k in expectation, up to the change of the blur
// bias, and the other buffers keep their expectation.
// Bias: SPPM is consistent, not unbiased. At finite iterations every photon
// is spread over the disk of radius r_i, so each group's buffer carries the
// same kind of kernel-blur bias as the beauty (its own light, blurred with
// the same radii, darker near edges where the disk leaves the surface), and
// the bias vanishes as r -> 0. The beauty, including its bias, is the exact
// sum of the group buffers, so recombining the groups with scales s gives
// the image for those light scales with this render's radii and blur.
//
// Halves (RenderOptions::halves): iterations alternate between the halves
// (even iterations -> half 0, odd -> half 1). Each half is then an average
// of per-iteration estimates whose radii shrink along the same sequence, so
// the two halves are consistent estimates with (to first order) the same
// blur bias; splitting into a first and a second block would give the first
// block the larger radii and so a larger bias, which the half-vs-half noise
// estimate would mistake for noise. The camera sample of iteration i is the
// pixel's Halton sample i / 2 for even i and ceil(n / 2) + i / 2 for odd i,
// so that half 0 uses the first half of the pixel's samples and half 1 the
// second, as the film's halves do for the other integrators (the even and
// the odd samples of a Halton pixel are systematically offset within it). The same mapping is
// used without halves, so the merged image does not depend on `halves`.
//
// A part (--sample-range A:B) runs iterations [A, B) of the split unit
// `iterations` (Integrator::SplitUnits) with the whole render's camera
// samples, photons and halves for those iteration indices, but its own
// radius progression, starting from "radius": a radius depends on the
// photons of every earlier iteration, which another part traced. So a
// merge of parts is NOT the whole render: it is the average of independent
// progressive renders of fewer iterations each, consistent as each part's
// iterations grow, with the blur bias of a B - A iteration render (larger
// radii) instead of that of the whole. Splitting SPPM is a quality trade:
// use few parts with many iterations each.
//
// Determinism: camera paths depend on (seed, pixel, sample index) only;
// photons on (seed, photon index); photon hits are recorded per chunk of
// photons and concatenated in chunk order, sorted into a hashed grid by a
// stable counting sort, and each visible point gathers them in that fixed
// order; every pixel is written by one task. Same seed, same image, for any
// thread count. Seed 0 uses pbrt-v3's sequences; any other seed the camera
// Halton sampler's seeded digit permutations and a seeded Cranley-Patterson
// rotation of the photon Halton points.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>

#include "integrators/bdpt.h"
#include "render/render.h"
#include "sampler/lowdiscrepancy.h"
#include "sampler/rng.h"

namespace lsc {
namespace {

constexpr int kPhotonChunk = 4096;        // photons per task (fixed: determinism)
constexpr int64_t kMaxBatchHits = 1 << 20;  // photon hits recorded before gathering (bound)
constexpr int kMaxInterfaceCrossings = 256;  // material-less surfaces a path may pass

// One recorded photon-surface hit.
struct PhotonHit {
  Vec3f p, wi;  // wi: towards where the photon came from
  Spectrum beta;
  int group;
};

// Per-pixel SPPM state.
struct SPPMPixel {
  Vec3f vpP, vpWo;
  Spectrum vpBeta;
  const BSDF *vpBSDF = nullptr;  // nullptr: no visible point this iteration
  float radius = 0, N = 0;
  int64_t M = 0;
};

// The hashed uniform grid over the visible points' search spheres (pbrt-v3:
// cell size about the largest radius, hash of the integer cell coordinates).
struct Grid {
  Bounds3f bounds;
  int res[3] = {1, 1, 1};
  bool ToCell(const Vec3f &p, int c[3]) const {
    bool inside = true;
    const Vec3f d = bounds.Diagonal();
    const float o[3] = {(p.x - bounds.pMin.x) / d.x, (p.y - bounds.pMin.y) / d.y, (p.z - bounds.pMin.z) / d.z};
    for (int i = 0; i < 3; ++i) {
      float v = float(res[i]) * o[i];
      int ci = v >= float(res[i]) ? res[i] : (v < 0 || std::isnan(v) ? -1 : int(v));
      inside &= ci >= 0 && ci < res[i];
      c[i] = std::clamp(ci, 0, res[i] - 1);
    }
    return inside;
  }
  static uint32_t Hash(int x, int y, int z, uint32_t mask) {
    return ((uint32_t(x) * 73856093u) ^ (uint32_t(y) * 19349663u) ^ (uint32_t(z) * 83492791u)) & mask;
  }
};

class SPPMIntegrator : public Integrator {
 public:
  SPPMIntegrator(int iterations, int maxDepth, int photonsPerIteration, float radius)
      : iterations(iterations), maxDepth(maxDepth), photonsPerIteration(photonsPerIteration),
        initialRadius(radius) {}

  void Li(const RayDifferential &, const Scene &, Sampler &, MemoryArena &, GroupRadiance *, int) const override {}
  bool HasCustomRender() const override { return true; }
  void Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) override;
  RenderPart SplitUnits(const Scene &, const RenderOptions &opts) const override {
    RenderPart p;
    p.unit = "iterations";
    p.total = opts.sppOverride > 0 ? opts.sppOverride : iterations;
    return p;
  }

  int iterations, maxDepth, photonsPerIteration;
  float initialRadius;
};

// Dimension `dim` of photon `index`'s Halton point; seed != 0 rotates every
// dimension by a seeded offset (Cranley-Patterson), seed 0 is pbrt-v3's.
float PhotonSample(uint64_t seed, int dim, uint64_t index) {
  float v = dim < kPrimeTableSize ? RadicalInverse(dim, index) : HashedUniformFloat(seed, index, uint64_t(dim));
  if (seed != 0) {
    v += HashedUniformFloat(seed, 0x5350504dULL, uint64_t(dim));
    if (v >= 1) v -= 1;
    v = std::min(v, OneMinusEpsilon);
  }
  return v;
}

// The camera sample used at iteration `iter` of n (see the header comment).
int64_t CameraSampleIndex(int iter, int n) {
  return (iter & 1) ? int64_t((n + 1) / 2 + iter / 2) : int64_t(iter / 2);
}

// Follows photon `index` and appends its hits inside the grid to *out.
void TracePhoton(const Scene &scene, const bdpt::LightSampling &ls, const Grid &grid, int maxDepth, uint64_t seed,
                 uint64_t index, MemoryArena &arena, std::vector<PhotonHit> *out) {
  int dim = 0;
  float lightPdf = 0;
  const int lightNum = ls.distrib.SampleDiscrete(PhotonSample(seed, dim++, index), &lightPdf);
  if (!(lightPdf > 0)) return;
  const Light &light = *scene.lights[size_t(lightNum)];
  const Vec2f u0(PhotonSample(seed, dim, index), PhotonSample(seed, dim + 1, index));
  const Vec2f u1(PhotonSample(seed, dim + 2, index), PhotonSample(seed, dim + 3, index));
  const float time = Lerp(PhotonSample(seed, dim + 4, index), scene.camera->shutterOpen, scene.camera->shutterClose);
  dim += 5;
  Ray r;
  Vec3f nLight;
  float pdfPos = 0, pdfDir = 0;
  const Spectrum Le = light.Sample_Le(u0, u1, time, &r, &nLight, &pdfPos, &pdfDir);
  BlameEmittedRay(light.descIndex);
  if (pdfPos == 0 || pdfDir == 0 || Le.IsBlack()) return;
  Spectrum beta = Le * (AbsDot(nLight, r.d) / (lightPdf * pdfPos * pdfDir));
  if (beta.IsBlack() || beta.HasNaN()) return;
  RayDifferential ray(r);
  int crossings = 0;
  for (int depth = 0; depth < maxDepth; ++depth) {
    SurfaceInteraction isect;
    if (!scene.Intersect(ray, &isect)) break;
    // The first hit is direct lighting, which the camera pass estimates.
    int cell[3];
    if (depth > 0 && grid.ToCell(isect.p, cell)) out->push_back({isect.p, -ray.d, beta, light.group});
    ComputeScatteringFunctions(&isect, ray, arena, true, TransportMode::Importance);
    if (!isect.bsdf) {  // interface: not a bounce
      if (++crossings > kMaxInterfaceCrossings) break;
      --depth;
      ray = RayDifferential(isect.SpawnRay(ray.d));
      continue;
    }
    const Vec3f wo = -ray.d;
    Vec3f wi;
    float pdf = 0;
    uint8_t flags = 0;
    const Vec2f u(PhotonSample(seed, dim, index), PhotonSample(seed, dim + 1, index));
    dim += 2;
    const Spectrum fr = isect.bsdf->Sample_f(wo, &wi, u, &pdf, BSDF_ALL, &flags);
    if (fr.IsBlack() || pdf == 0.f) break;
    const Spectrum bnew = beta * fr * (AbsDot(wi, isect.shading.n) / pdf);
    // Russian roulette on the luminance ratio (pbrt-v3).
    const float y = beta.Luminance();
    if (!(y > 0)) break;
    const float q = std::max(0.f, 1 - bnew.Luminance() / y);
    if (PhotonSample(seed, dim++, index) < q) break;
    beta = bnew / (1 - q);
    ray = RayDifferential(isect.SpawnRay(wi));
  }
}

void SPPMIntegrator::Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) {
  SceneBuildContext &ctx = *scene.ctx;
  const SourceSpan where = scene.desc ? scene.desc->integrator.span : SourceSpan{};
  const int nIter = opts.sppOverride > 0 ? opts.sppOverride : iterations;
  const Bounds2i pixelBounds = film.CroppedPixelBounds();
  const int width = pixelBounds.Width();
  const int nPixels = int(pixelBounds.Area());
  if (nPixels <= 0 || nIter <= 0) return;
  const int64_t photonsPerIter = photonsPerIteration > 0 ? photonsPerIteration : nPixels;
  const uint64_t seed = opts.seed;
  const int halves = film.NumHalves();
  const int nGroups = film.NumGroups();
  const float filmScale = film.Params().scale;
  LightGroupImage &img = film.Image();
  img.samplesPerPixel = nIter;  // recorded in the EXR (lsc:spp) for merging renders

  // pbrt-v3's HaltonSampler(iterations, pixelBounds) for the camera paths.
  const SamplerFactory *halton = SamplerRegistry::Instance().Find("halton");
  if (!halton) {
    ctx.Error(where, "sppm: the halton sampler is not available");
    return;
  }
  std::vector<std::string> samplerWarnings;
  SamplerContext sctx;
  sctx.sampleBounds = pixelBounds;
  sctx.sppOverride = nIter;
  sctx.seed = seed;
  sctx.warnings = &samplerWarnings;
  std::unique_ptr<Sampler> proto = (*halton)(ParamSet(), sctx);
  for (auto &w : samplerWarnings) ctx.Warning(where, "sppm: " + w);
  const float invSqrtSPP = 1 / std::sqrt(float(nIter));

  bdpt::LightSampling ls(scene, true);  // pbrt-v3: ComputeLightPowerDistribution
  const bool shootPhotons = ls.Valid();
  if (!scene.lights.empty() && !shootPhotons)
    ctx.Warning(where, "sppm: no light emits any power; only directly visible emission is rendered");

  std::vector<SPPMPixel> pixels(static_cast<size_t>(nPixels));
  for (auto &p : pixels) p.radius = initialRadius;

  tbb::enumerable_thread_specific<std::unique_ptr<MemoryArena>> cameraArenas(
      [] { return std::make_unique<MemoryArena>(); });
  struct GatherScratch {
    std::vector<Spectrum> phi;
    std::vector<int> touched;
    std::vector<uint32_t> buckets;
  };
  tbb::enumerable_thread_specific<GatherScratch> scratch([nGroups] {
    GatherScratch s;
    s.phi.assign(size_t(nGroups), Spectrum(0.f));
    return s;
  });

  const int tileSize = 16;
  const int ntx = (width + tileSize - 1) / tileSize, nty = (pixelBounds.Height() + tileSize - 1) / tileSize;
  const int64_t nChunks = (photonsPerIter + kPhotonChunk - 1) / kPhotonChunk;
  // A photon records at most maxDepth - 1 hits: batches of kMaxBatchHits /
  // maxDepth photons bound the hit storage (a function of maxdepth only, so
  // batch boundaries, and hence sums, do not depend on the thread count).
  const int64_t chunksPerBatch = std::max<int64_t>(1, kMaxBatchHits / maxDepth / kPhotonChunk);
  std::vector<std::vector<PhotonHit>> chunkHits(size_t(std::min(nChunks, chunksPerBatch)));
  std::vector<PhotonHit> sortedHits;
  std::vector<uint32_t> hitBucket, bucketStart;

  const int iter0 = opts.sampleRange.active ? int(opts.sampleRange.range.begin) : 0;
  const int iter1 = opts.sampleRange.active ? int(opts.sampleRange.range.end) : nIter;
  for (int iter = iter0; iter < iter1; ++iter) {
    const int half = halves > 1 ? (iter & 1) : 0;
    const int64_t sampleIndex = CameraSampleIndex(iter, nIter);
    float *weight = img.Weight(half);
    for (auto &a : cameraArenas) a->Reset();

    // 1. Camera pass: Ld and visible points.
    tbb::parallel_for(0, ntx * nty, [&](int tile) {
      MemoryArena &arena = *cameraArenas.local();
      std::unique_ptr<Sampler> sampler = proto->Clone(0);
      GroupRadiance L;
      const int x0 = pixelBounds.pMin.x + (tile % ntx) * tileSize, y0 = pixelBounds.pMin.y + (tile / ntx) * tileSize;
      const int x1 = std::min(x0 + tileSize, pixelBounds.pMax.x), y1 = std::min(y0 + tileSize, pixelBounds.pMax.y);
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const size_t pi = size_t(y - pixelBounds.pMin.y) * size_t(width) + size_t(x - pixelBounds.pMin.x);
          SPPMPixel &pixel = pixels[pi];
          weight[pi] += 1;
          sampler->StartPixel(Point2i{x, y});
          sampler->SetSampleNumber(sampleIndex);
          CameraSample cs;
          const Vec2f j = sampler->Get2D();
          cs.pFilm = Vec2f(float(x) + j.x, float(y) + j.y);
          cs.time = sampler->Get1D();
          cs.pLens = sampler->Get2D();
          RayDifferential ray;
          const float w = scene.camera->GenerateRayDifferential(cs, &ray);
          BlameCameraRay();
          if (!(w > 0)) continue;
          ray.medium = scene.cameraMedium;
          ray.ScaleDifferentials(invSqrtSPP);
          Spectrum beta(w);
          L.Clear();
          bool specularBounce = false;
          int crossings = 0;
          for (int depth = 0; depth < maxDepth; ++depth) {
            SurfaceInteraction isect;
            if (!scene.Intersect(ray, &isect)) {
              for (const Light *light : scene.infiniteLights) L.Add(light->group, beta * light->Le(ray));
              break;
            }
            ComputeScatteringFunctions(&isect, ray, arena, true);
            if (!isect.bsdf) {
              if (++crossings > kMaxInterfaceCrossings) break;
              ray = RayDifferential(isect.SpawnRay(ray.d));
              --depth;
              continue;
            }
            const BSDF &bsdf = *isect.bsdf;
            const Vec3f wo = -ray.d;
            if ((depth == 0 || specularBounce) && isect.areaLight)
              L.Add(isect.areaLight->group, beta * SurfaceLe(isect, wo));
            UniformSampleOneLight(isect, scene, *sampler, nullptr, beta, &L);  // uniform choice, as pbrt-v3's SPPM
            const bool isDiffuse = bsdf.NumComponents(BSDF_DIFFUSE | BSDF_REFLECTION | BSDF_TRANSMISSION) > 0;
            const bool isGlossy = bsdf.NumComponents(BSDF_GLOSSY | BSDF_REFLECTION | BSDF_TRANSMISSION) > 0;
            if (isDiffuse || (isGlossy && depth == maxDepth - 1)) {
              pixel.vpP = isect.p;
              pixel.vpWo = wo;
              pixel.vpBSDF = &bsdf;
              pixel.vpBeta = beta;
              break;
            }
            if (depth < maxDepth - 1) {
              float pdf = 0;
              Vec3f wi;
              uint8_t type = 0;
              const Spectrum f = bsdf.Sample_f(wo, &wi, sampler->Get2D(), &pdf, BSDF_ALL, &type);
              if (pdf == 0 || f.IsBlack()) break;
              specularBounce = (type & BSDF_SPECULAR) != 0;
              beta *= f * (AbsDot(wi, isect.shading.n) / pdf);
              const float yb = beta.Luminance();
              if (yb < 0.25f) {
                const float continueProb = std::min(1.f, yb);
                if (sampler->Get1D() > continueProb) break;
                beta = beta / continueProb;
              }
              ray = RayDifferential(isect.SpawnRay(wi));
            }
          }
          for (const auto &e : L.entries) {
            if (e.group < 0 || e.group >= nGroups || e.L.HasNaN() || std::isinf(e.L.Luminance())) continue;
            float *s = img.Sum(half, e.group) + pi * 3;
            s[0] += filmScale * e.L.r;
            s[1] += filmScale * e.L.g;
            s[2] += filmScale * e.L.b;
          }
          if (pixel.vpBSDF && (pixel.vpBeta.IsBlack() || pixel.vpBeta.HasNaN())) pixel.vpBSDF = nullptr;
        }
    });

    // 2. Grid over the visible points' spheres.
    Grid grid;
    float maxRadius = 0;
    for (const SPPMPixel &p : pixels) {
      if (!p.vpBSDF) continue;
      const Vec3f r(p.radius, p.radius, p.radius);
      grid.bounds.Expand(p.vpP - r);
      grid.bounds.Expand(p.vpP + r);
      maxRadius = std::max(maxRadius, p.radius);
    }
    if (shootPhotons && maxRadius > 0 && !grid.bounds.Empty()) {
      const Vec3f diag = grid.bounds.Diagonal();
      const float maxDiag = std::max({diag.x, diag.y, diag.z});
      const int baseRes = int(std::clamp(maxDiag / maxRadius, 1.f, float(1 << 20)));
      const float d[3] = {diag.x, diag.y, diag.z};
      for (int i = 0; i < 3; ++i) grid.res[i] = std::max(int(float(baseRes) * d[i] / maxDiag), 1);

      // 3. Photon batches: trace, sort hits into the hashed grid, gather.
      for (int64_t c0 = 0; c0 < nChunks; c0 += chunksPerBatch) {
        const int64_t nc = std::min(chunksPerBatch, nChunks - c0);
        tbb::parallel_for(int64_t(0), nc, [&](int64_t k) {
          std::vector<PhotonHit> &out = chunkHits[size_t(k)];
          out.clear();
          MemoryArena arena;
          const int64_t p0 = (c0 + k) * kPhotonChunk, p1 = std::min(p0 + kPhotonChunk, photonsPerIter);
          for (int64_t p = p0; p < p1; ++p) {
            TracePhoton(scene, ls, grid, maxDepth, seed, uint64_t(iter) * uint64_t(photonsPerIter) + uint64_t(p),
                        arena, &out);
            arena.Reset();
          }
        });
        size_t nHits = 0;
        for (int64_t k = 0; k < nc; ++k) nHits += chunkHits[size_t(k)].size();
        if (nHits == 0) continue;
        const uint32_t nBuckets = uint32_t(RoundUpPow2(int64_t(std::max<size_t>(nHits, 64))));
        const uint32_t mask = nBuckets - 1;
        // Stable counting sort by bucket, in chunk order: a fixed order.
        hitBucket.resize(nHits);
        bucketStart.assign(size_t(nBuckets) + 1, 0);
        {
          size_t i = 0;
          for (int64_t k = 0; k < nc; ++k)
            for (const PhotonHit &h : chunkHits[size_t(k)]) {
              int c[3];
              grid.ToCell(h.p, c);
              hitBucket[i] = Grid::Hash(c[0], c[1], c[2], mask);
              ++bucketStart[hitBucket[i] + 1];
              ++i;
            }
        }
        for (uint32_t b = 0; b < nBuckets; ++b) bucketStart[b + 1] += bucketStart[b];
        sortedHits.resize(nHits);
        {
          std::vector<uint32_t> next(bucketStart.begin(), bucketStart.end() - 1);
          size_t i = 0;
          for (int64_t k = 0; k < nc; ++k)
            for (const PhotonHit &h : chunkHits[size_t(k)]) sortedHits[next[hitBucket[i++]]++] = h;
        }
        const float invArea = 1.f / (Pi * float(photonsPerIter));
        tbb::parallel_for(tbb::blocked_range<size_t>(0, size_t(nPixels), 256), [&](const tbb::blocked_range<size_t> &r) {
          GatherScratch &s = scratch.local();
          for (size_t pi = r.begin(); pi < r.end(); ++pi) {
            SPPMPixel &pixel = pixels[pi];
            if (!pixel.vpBSDF) continue;
            const float rad = pixel.radius, r2 = rad * rad;
            int lo[3], hi[3];
            grid.ToCell(pixel.vpP - Vec3f(rad, rad, rad), lo);
            grid.ToCell(pixel.vpP + Vec3f(rad, rad, rad), hi);
            s.buckets.clear();
            for (int z = lo[2]; z <= hi[2]; ++z)
              for (int y = lo[1]; y <= hi[1]; ++y)
                for (int x = lo[0]; x <= hi[0]; ++x) s.buckets.push_back(Grid::Hash(x, y, z, mask));
            std::sort(s.buckets.begin(), s.buckets.end());
            s.buckets.erase(std::unique(s.buckets.begin(), s.buckets.end()), s.buckets.end());
            int64_t m = 0;
            for (uint32_t b : s.buckets)
              for (uint32_t k = bucketStart[b]; k < bucketStart[b + 1]; ++k) {
                const PhotonHit &h = sortedHits[k];
                if (DistanceSquared(pixel.vpP, h.p) > r2) continue;
                ++m;
                if (h.group < 0 || h.group >= nGroups) continue;
                const Spectrum phi = h.beta * pixel.vpBSDF->f(pixel.vpWo, h.wi);
                if (phi.IsBlack()) continue;
                Spectrum &acc = s.phi[size_t(h.group)];
                if (acc.IsBlack()) s.touched.push_back(h.group);
                acc += phi;
              }
            pixel.M += m;
            // This batch's share of vpBeta Phi / (Npi pi r^2) (header comment).
            const float k = filmScale * invArea / r2;
            for (int g : s.touched) {
              const Spectrum c = pixel.vpBeta * s.phi[size_t(g)] * k;
              s.phi[size_t(g)] = Spectrum(0.f);
              if (c.HasNaN() || std::isinf(c.Luminance())) continue;
              float *sum = img.Sum(half, g) + pi * 3;
              sum[0] += c.r;
              sum[1] += c.g;
              sum[2] += c.b;
            }
            s.touched.clear();
          }
        });
      }
    }

    // 4. Radius and photon-count update (pbrt-v3), reset the visible points.
    for (SPPMPixel &p : pixels) {
      if (p.M > 0) {
        const float gamma = 2.f / 3.f;
        const float Nnew = p.N + gamma * float(p.M);
        p.radius *= std::sqrt(Nnew / (p.N + float(p.M)));
        p.N = Nnew;
        p.M = 0;
      }
      p.vpBSDF = nullptr;
      p.vpBeta = Spectrum(0.f);
    }
    if (!opts.quiet) std::fprintf(stderr, "\rRendering (sppm): iteration %d/%d", iter + 1, nIter);
  }
  if (!opts.quiet) std::fprintf(stderr, "\n");
}

std::unique_ptr<Integrator> CreateSPPM(const TextureParams &tp, const Scene &) {
  int iterations = tp.GetInt("iterations", tp.GetInt("numiterations", 64));
  int maxDepth = tp.GetInt("maxdepth", 5);
  int photonsPerIteration = tp.GetInt("photonsperiteration", -1);
  tp.GetInt("imagewritefrequency", 1 << 30);  // pbrt-v3 writes intermediate images; lsc writes once
  float radius = tp.GetFloat("radius", 1.f);
  if (tp.ctx.options.quick) iterations = std::max(1, iterations / 16);
  if (iterations < 1) {
    tp.Warning("\"iterations\" must be >= 1; using 1");
    iterations = 1;
  }
  if (maxDepth < 1) {
    tp.Warning("\"maxdepth\" must be >= 1; using 1");
    maxDepth = 1;
  }
  if (!(radius > 0) || !std::isfinite(radius)) {
    tp.Warning("\"radius\" must be > 0; using 1");
    radius = 1;
  }
  return std::make_unique<SPPMIntegrator>(iterations, maxDepth, photonsPerIteration, radius);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "sppm", CreateSPPM);

}  // namespace
}  // namespace lsc
