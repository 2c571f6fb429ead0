// Integrators. Most are "sampler integrators" (pbrt-v3's SamplerIntegrator):
// Li() returns the radiance along one camera ray, split by light group
// (GroupRadiance), and the render driver (render/render.cpp) owns the tile
// loop, sampler clones and film.
//
// Every contribution must be attributed to the group of the light that
// emitted it: next-event estimation -> the sampled light's group; a
// BSDF-sampled ray that hits an area light or escapes to an infinite light
// -> that light's group. Contributions not caused by any light (AO) go to
// group 0 of a film whose groups the integrator chose (see
// Integrator::FilmGroups).
//
// Integrators that do not fit the one-camera-ray model (BDPT, MLT, SPPM)
// override HasCustomRender()/Render(): they receive the film and may use
// LightGroupFilm::InitTile/MergeTile for camera-side samples and
// LightGroupFilm::AddSplat(pFilm, group, value) + FinishSplats(scale) for
// light-tracing contributions, which land on arbitrary pixels.
//
// Adding an integrator: a class deriving from Integrator and a factory
//   LSC_REGISTER_PLUGIN(IntegratorRegistry, "path", CreatePathIntegrator);
#pragma once
#include <atomic>
#include <memory>
#include <vector>

#include "film/group_radiance.h"
#include "film/light_group_film.h"
#include "integrator/light_bvh.h"
#include "math/warp.h"
#include "scene/scene.h"
#include "util/memory_arena.h"

namespace lsc {

struct RenderOptions;

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Once, before any sampler is cloned: request sample arrays, build light
  // distributions.
  virtual void Preprocess(const Scene &, Sampler &) {}
  // Radiance along `ray` added to *L by light group.
  virtual void Li(const RayDifferential &ray, const Scene &scene, Sampler &sampler, MemoryArena &arena,
                  GroupRadiance *L, int depth = 0) const = 0;
  // Film light groups: the scene's by default; integrators whose output is
  // not light transport (AO) return their own (one group).
  virtual std::vector<LightGroup> FilmGroups(const Scene &scene) const { return scene.lightGroups; }
  virtual bool HasCustomRender() const { return false; }
  // Renders units [opts.sampleRange.range) only when opts.sampleRange.active
  // (resolved by the driver from SplitUnits: explicit units, never i/n).
  virtual void Render(const Scene &, LightGroupFilm &, const RenderOptions &) {}
  // The unit a render is split in for --sample-range and how many the
  // whole render has (RenderPart without ranges): by default the sampler's
  // samples per pixel; mlt: chains; sppm: iterations.
  virtual RenderPart SplitUnits(const Scene &scene, const RenderOptions &opts) const;
  // After Render(): the relative standard error of a factor the whole image
  // was scaled by (MLT's bootstrap normalisation b), 0 when there is none.
  // Per-pixel noise estimates (the two halves) do not see it.
  virtual double ImageScaleRelativeError() const { return 0; }
};

using IntegratorFactory = std::unique_ptr<Integrator> (*)(const TextureParams &tp, const Scene &scene);
using IntegratorRegistry = Registry<IntegratorFactory, struct IntegratorTag>;

// ---------------------------------------------------------------- shared helpers

struct PathState;

// Le at a surface hit (area light emission towards w).
Spectrum SurfaceLe(const SurfaceInteraction &si, const Vec3f &w);

// Material -> BSDF, computing ray differentials first (pbrt-v3's
// SurfaceInteraction::ComputeScatteringFunctions).
void ComputeScatteringFunctions(SurfaceInteraction *si, const RayDifferential &ray, MemoryArena &arena,
                                bool allowMultipleLobes, TransportMode mode = TransportMode::Radiance);

// Light selection for next-event estimation ("string lightsamplestrategy"):
// pbrt-v3's "uniform", "power" (by emitted power) and "spatial" (default): a
// voxel grid over the scene (64 voxels along the longest axis), each voxel's
// distribution estimated lazily from 128 low-discrepancy points and every
// light's Sample_Li there, with a floor of 0.1% of the average (voxel results
// do not depend on which thread computes them, so renders stay
// deterministic); and lsc's "bvh", the light BVH of integrator/light_bvh.h,
// which weighs lights by power, distance and orientation at the shading
// point and its normal.
//
// "spatial" differs from pbrt-v3's in one place: a non-delta infinite
// light's term for sample i, Li / pdf, is weighted by NeeShare(pdf) =
// a ln(1 + 1 / a), a = (pi pdf)^2, the share of it that next-event
// estimation keeps when it is paired with the continuation ray (the power
// heuristic against a diffuse lobe's cos / pi, averaged over the lobe's
// orientations; the light's pmf taken as 1). path and volpath pair it so,
// and the continuation brings the sky's BSDF-sampled part whichever light
// was chosen: pbrt-v3's terms (the sky's whole Li / pdf) gave a uniform sky
// 74 % of the choices on a floor under a sun, where its next-event
// estimate delivers little, and 12.9x power's per-pixel variance at equal
// spp (pbrt-v3's own estimate, EstimateDirect with a BSDF ray per light
// choice: 7.4x). A uniform sky keeps 0.16 of its term, a map's hot spot
// (pdf >> 1 / pi) all of it, so an HDR sun is still chosen. Not iterated
// with the voxel's own pmf (pmf x pdf inside the heuristic): that drives a
// uniform sky's pmf to the 0.1 % floor, and the estimates that divide a
// light half by the pmf with weights that do not fall with it (directions
// where the BSDF's pdf is 0 but f is not, shading normals; volpath's sky
// through a medium's last stretch; EstimateDirect at BSSRDF entry points)
// then give fireflies (refs int-volpath-homog relMSE 4.5x, shapes-meshes
// one seed 3x). Area lights keep pbrt-v3's terms. Figures: bench/README.md
// "Session 10: the spatial strategy under a sun + sky".
enum class LightSampleStrategy { Uniform, Power, Spatial, BVH };
// The strategy named `name`; false when there is none of that name.
bool FindLightSampleStrategy(const std::string &name, LightSampleStrategy *out);

class LightDistribution {
 public:
  LightDistribution(const Scene &scene, const std::string &strategy, SceneBuildContext &ctx,
                    const SourceSpan &where);
  ~LightDistribution();
  // One light for a point p with (shading) normal n (zero in a medium) and
  // horizon (LightBVH::Sample; zero: none); pmf is the probability of that
  // choice.
  //
  // "bvh" is the BVH alone. It used to mix in a 10 % share chosen by power:
  // pbrt-v3's per-light MIS (EstimateDirect) divided the BSDF-sampled half
  // by this pmf too, and a light the BVH undervalued gave fireflies. path
  // and volpath now weigh that half against pmf x Pdf_Li (SampleOneLightMis,
  // EmissionMisWeight), and the share only took samples from the BVH
  // (bench_light_sampler, 80x60, 16 spp, 4 seeds, share 0 against 0.1:
  // relMSE fish100 -12 %, dragon_extra -7 %, dragon50 -4 %, corridor_extra,
  // luxballs33 -1 %, watch_extra +1 %, balls_extra +5 %, cherry_extra 0).
  // EstimateDirect remains only at surface vertices with a BSSRDF (where a
  // path enters a subsurface material; its exit points are paired).
  SampledLight Sample(const Vec3f &p, const Vec3f &n, float u, const Vec3f &horizon = Vec3f(0, 0, 0)) const;
  // The probability that Sample(p, n, ., horizon) returns `light`.
  float Pmf(const Vec3f &p, const Vec3f &n, const Light &light, const Vec3f &horizon = Vec3f(0, 0, 0)) const;
  // Starts fetching what Sample(p, ...) will read first (the spatial
  // voxel's slot: a cache miss per vertex, hidden behind the BSDF setup
  // that follows). Reads nothing itself.
  void Prefetch(const Vec3f &p) const;
  LightSampleStrategy Strategy() const { return strategy_; }
  // True when Sample's choice does not depend on u (one light, not the BVH):
  // next-event estimation then consumes u's dimension without computing it.
  bool ChoiceIgnoresU() const { return !bvh_ && scene_.lights.size() == 1; }

 private:
  // One voxel's distribution over the lights in a single allocation: the
  // CDF and each light's pmf follow the header. Next-event estimation
  // reads it at every path vertex; a Distribution1D there cost two more
  // dependent cache misses (its two vectors), and light selection was 17 %
  // of the refs cornell box's profile. Samples exactly as Distribution1D.
  struct VoxelDistribution;
  struct VoxelDistributionDelete {
    void operator()(const VoxelDistribution *d) const;
  };
  // Up to kMaxFlatLights lights a voxel's distribution is kept in the
  // voxel's own entry of a flat table (a state word, then cdf and pmfs):
  // a vertex then costs the entry's cache line, which Prefetch starts
  // early, instead of the slot's miss and then the distribution's (56 % of
  // light selection's time on the refs cornell box was that second,
  // dependent miss). Entries take 32 bytes up to 3 lights, 64 up to 7.
  // The table is zeroed lazily by the system (calloc of fresh pages): only
  // the pages of voxels that vertices reach are backed by memory. With more
  // lights (whole cache lines per entry, spread over the table) the flat
  // table was no faster on luxballs33 (33 lights: LightDistribution::Sample
  // 3087 / 2526 perf samples flat against 2691 / 2383 with a pointer per
  // voxel, two alternating pairs): the distributions, allocated as they are
  // reached, lie closer together than their voxels.
  static constexpr size_t kMaxFlatLights = 7;
  static constexpr size_t kMaxFlatBytes = size_t(512) << 20;
  struct FreeFlat {
    void operator()(void *p) const;
  };
  std::unique_ptr<void, FreeFlat> flatMemory_;
  char *flat_ = nullptr;  // 64-byte aligned in flatMemory_
  size_t flatStride_ = 0;
  // The voxel's cdf (count + 1 values) followed by its pmfs (count).
  const float *FlatEntry(size_t index) const;
  // The CDF (count + 1 values) and the pmfs (count) of the voxel holding p,
  // wherever they are kept.
  void VoxelTables(const Vec3f &p, const float **cdf, const float **pmf) const;
  // The voxel of p. Prefetch(p), then Sample(p) (and Pmf(p) at the next
  // vertex) ask for the same point: the last answer is kept per thread.
  size_t VoxelIndex(const Vec3f &p) const;
  size_t ComputeVoxelIndex(const Vec3f &p) const;
  const uint64_t id_;  // unique per distribution: the per-thread answer's owner
  const VoxelDistribution &Voxel(const Vec3f &p) const;
  const VoxelDistribution *ComputeVoxel(size_t index) const;
  const Scene &scene_;
  LightSampleStrategy strategy_ = LightSampleStrategy::Spatial;
  bool spatial_ = false;
  Distribution1D distrib_;
  Bounds3f bounds_;
  int nVoxels_[3] = {1, 1, 1};
  // The spatial voxels are in flat_ when the lights fit in its entries
  // (and the table in kMaxFlatBytes), else lazily allocated distributions.
  mutable std::vector<std::atomic<const VoxelDistribution *>> voxels_;
  // Per light and voxel sample point: the sample's term when the light
  // ignores the reference point (the same in every voxel), else unused.
  std::vector<float> refFreeTerms_;
  // Per light and voxel sample point, for area lights whose shape samples
  // by area (AreaLight::SampledShape, Shape::SamplesByArea: triangles): the
  // point Sample(u) gives, the same in every voxel, drawn once. A voxel
  // then only converts it to its own point of view; drawing it (a square
  // root, the vertex normals) was most of a voxel's work.
  // Stored by coordinate (x of every point, then y, ...), so that a voxel
  // computes a light's 128 terms in one loop the compiler vectorises.
  struct AreaSamples {
    static constexpr int kCount = 128;  // VoxelSamplePoints::kCount
    float px[kCount], py[kCount], pz[kCount], nx[kCount], ny[kCount], nz[kCount], pdfArea[kCount];
    // UniformRadiance's: the terms are then AreaSampleTerms'.
    bool uniform = false, twoSided = false;
    float luminance = 0;  // of the uniform radiance
  };
  std::vector<const AreaLight *> areaSampled_;  // null: no drawn points
  std::vector<AreaSamples> areaSamples_;
  float AreaSampleTerm(size_t light, int sample, const Interaction &ref) const;
  // AreaSampleTerm for all sample points at once, the voxel's points given
  // by coordinate: the same operations on the same values.
  static void AreaSampleTerms(const AreaSamples &a, const float *rx, const float *ry, const float *rz, float *terms);
  std::unique_ptr<LightBVH> bvh_;
};

// pbrt-v3's EstimateDirect: MIS of light sampling and BSDF sampling for one
// light. Returns the unweighted-by-selection contribution (of light.group).
Spectrum EstimateDirect(const SurfaceInteraction &it, Vec2f uScattering, const Light &light, Vec2f uLight,
                        const Scene &scene, bool specular = false);
// One light chosen by `distrib` (uniform when null); adds beta * Ld / pdf to
// the chosen light's group.
void UniformSampleOneLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                           const Distribution1D *distrib, const Spectrum &beta, GroupRadiance *L);
// The direction next-event estimation at `it` gets nothing from below of
// (LightBVH's horizon): the geometric normal on wo's side when the BSDF has
// no non-specular transmission (EstimateDirect skips specular lobes), else
// zero.
Vec3f LightHorizon(const SurfaceInteraction &it);
Vec3f LightHorizon(const BSDF &bsdf, const Vec3f &wo);
// The same with the light chosen by `lights` at the vertex's point, shading
// normal and horizon.
void SampleOneLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler, const LightDistribution &lights,
                    const Spectrum &beta, GroupRadiance *L);
// Next-event estimation whose BSDF-sampling half is the path's own
// continuation ray (pbrt-v4's PathIntegrator; PathState::misEmission): one
// light chosen by `lights`, one shadow ray, weighted by the power heuristic
// of pmf x Pdf_Li against the density the continuation samples wi with
// (bsdf->Pdf over BSDF_ALL: Sample_f over BSDF_ALL divides by every
// component, specular ones included); delta lights weight 1. Consumes the
// sampler dimensions SampleOneLight does (the BSDF sample's 2D unused), so
// sample patterns stay as they were.
void SampleOneLightMis(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                       const LightDistribution &lights, const Spectrum &beta, GroupRadiance *L);
// The MIS weight of emission from `light` that path->ray (the BSDF sample
// at path->prev, density path->sampledPdf) found in direction wi at `hit`
// (nullptr: escaped, infinite lights): the power heuristic against the
// light-sampling density at path->prev.
float EmissionMisWeight(const PathState &path, const Light &light, const Vec3f &wi, const Interaction *hit);
// Every light with nLightSamples[j] samples each (arrays requested in
// Preprocess); adds beta * Ld to each light's group.
void UniformSampleAllLights(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                            const std::vector<int> &nLightSamples, const Spectrum &beta, GroupRadiance *L);
// The light next-event estimation uses: one chosen by `distrib` (uniform
// when null or when its size is not the number of lights) from u; *pdf is
// the probability of that choice. Null when there are no lights or the
// chosen light has probability 0.
const Light *ChooseLight(const Scene &scene, float u, const Distribution1D *distrib, float *pdf);

// ---------------------------------------------------------------- unidirectional path vertices
// The steps pbrt-v3's PathIntegrator takes at a surface, shared by "path"
// and by "volpath" (whose surface vertices are the path tracer's; only its
// next-event estimation differs, adding media transmittance).

// Their parameters, pbrt-v3's names and defaults: "integer maxdepth" (5),
// "float rrthreshold" (1), "string lightsamplestrategy" ("spatial"); pbrt-v3's
// "integer pixelbounds" is read and left to --crop.
struct PathTracerParams {
  int maxDepth = 5;
  float rrThreshold = 1;
  std::string lightSampleStrategy = "spatial";
};
PathTracerParams GetPathTracerParams(const TextureParams &tp);

// "maxdepth" for integrators whose cost grows with it whatever the scene:
// directlighting and whitted recurse once per specular bounce (a deep
// recursion overflows the stack) and request sample arrays per depth
// (maxdepth 1e9 took 3.4 GB); bdpt and mlt keep maxdepth + 2 vertices and
// try O(maxdepth^2) connections per path (2^31 overflowed into bad_alloc).
// pbrt-v3 takes any int; above kMaxBoundedDepth this warns at the
// parameter and returns the limit (paths that long carry no light worth
// seeing).
constexpr int kMaxBoundedDepth = 256;
int BoundedMaxDepth(const TextureParams &tp, int value, const char *integrator);

// What a path tracer carries from vertex to vertex.
struct PathState {
  RayDifferential ray;              // the next ray to trace
  Spectrum beta = Spectrum(1.f);    // path throughput
  bool specularBounce = false;      // the last scattering was specular
  float etaScale = 1;               // refraction's radiance scaling, undone for Russian roulette
  uint8_t sampledFlags = 0;         // BxDF flags of the last BSDF sample
  int interfaceCrossings = 0;       // bounds a path that keeps meeting interfaces (coincident surfaces)
  float sampledPdf = 0;             // density of the last BSDF sample's direction (SampleSurfaceBsdf)

  // Next-event estimation paired with the continuation (pbrt-v4's path
  // tracer): when `misEmission` is set, `ray` is the BSDF-sampling half of
  // the MIS estimate of direct lighting at vertex `prev` (whose
  // SampleOneLightMis sampled the lights only), and emission it finds is
  // weighted against the light-sampling density there, evaluated with
  // `misLights` (LightDistribution::Pmf x Light::Pdf_Li). Unset: emission
  // after a non-specular bounce is not counted (pbrt-v3's EstimateDirect
  // traced its own BSDF ray for it).
  const LightDistribution *misLights = nullptr;
  bool misEmission = false;
  bool misInfiniteLights = true;  // off: escaped rays count no MIS-weighted emission (volpath)
  // The shadow rays pass interfaces (volpath's VisibilityTester::Tr), so the
  // continuation keeps misEmission across them, also past maxdepth (pbrt-v3's
  // BSDF-sampled MIS ray went through interfaces to the emitter); off (path):
  // emission behind an interface is not counted after a non-specular bounce.
  bool misCrossesInterfaces = false;
  Interaction prev;                // the vertex the ray left: point, error bound, normal, wo
  Vec3f prevShadingN;              // its shading normal (light selection's n)
  const BSDF *prevBsdf = nullptr;  // its BSDF (light selection's horizon, LightHorizon)

  // After a BSDF sample at `it` that SampleOneLightMis's estimate pairs
  // with: the next ray's emission is MIS-weighted (unless the sample was
  // specular: then it counts whole, as pbrt-v3's).
  void PairWithLightSample(const SurfaceInteraction &it) { PairWithLightSample(it, it.shading.n, it.bsdf); }
  // The same at any vertex (in a medium: shadingN zero, no BSDF).
  void PairWithLightSample(const Interaction &it, const Vec3f &shadingN, const BSDF *bsdf) {
    misEmission = misLights && !specularBounce;
    if (!misEmission) return;
    prev = it;
    prevShadingN = shadingN;
    prevBsdf = bsdf;
  }
};

enum class SurfaceStep {
  Scattered,   // path->ray is the next ray
  Crossed,     // a surface without material (medium interface): the ray went on, not a bounce
  Terminated,  // nothing hit, maxdepth reached, or the BSDF sample carries nothing
};

// The parts of one surface vertex around next-event estimation, after
// `found = scene.Intersect(path->ray, isect)`:
// BeginSurfaceVertex counts emission seen directly (camera ray, after a
// specular bounce) for the emitter's group, and MIS-weighted when the ray
// is the BSDF half of the last vertex's SampleOneLightMis
// (PathState::misEmission), stops at a miss or at maxDepth,
// computes the BSDF and crosses interfaces; SampleSurfaceBsdf samples the
// BSDF and updates beta, specularBounce, etaScale, sampledFlags and the ray.
SurfaceStep BeginSurfaceVertex(const Scene &scene, MemoryArena &arena, bool found, SurfaceInteraction &isect,
                               int bounces, int maxDepth, PathState *path, GroupRadiance *L);
bool SampleSurfaceBsdf(const SurfaceInteraction &isect, Sampler &sampler, PathState *path);

// One surface vertex: the above with `directLighting(isect)` (adding
// path->beta times the sampled light's contribution to L) where the BSDF has
// a non-specular lobe, then the BSDF sample paired with it
// (PathState::PairWithLightSample), except at a vertex with a BSSRDF: its
// directLighting is pbrt-v3's EstimateDirect, with its own BSDF ray, so
// emission the continuation finds after a non-specular sample is not
// counted. The caller undoes its bounce count on Crossed.
template <typename DirectLighting>
SurfaceStep SurfaceVertex(const Scene &scene, Sampler &sampler, MemoryArena &arena, bool found,
                          SurfaceInteraction &isect, int bounces, int maxDepth, PathState *path, GroupRadiance *L,
                          DirectLighting &&directLighting) {
  SurfaceStep step = BeginSurfaceVertex(scene, arena, found, isect, bounces, maxDepth, path, L);
  if (step != SurfaceStep::Scattered) return step;
  if (isect.bsdf->NumComponents(uint8_t(BSDF_ALL & ~BSDF_SPECULAR)) > 0) directLighting(isect);
  if (!SampleSurfaceBsdf(isect, sampler, path)) return SurfaceStep::Terminated;
  if (isect.bssrdf) path->misEmission = false;
  else path->PairWithLightSample(isect);
  return SurfaceStep::Scattered;
}

// pbrt-v3's Russian roulette after 3 bounces, on beta * etaScale below
// rrThreshold; false = terminated (beta is reweighted when it survives).
bool SurvivesRussianRoulette(PathState *path, int bounces, float rrThreshold, Sampler &sampler);

}  // namespace lsc
