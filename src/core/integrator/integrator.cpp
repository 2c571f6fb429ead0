#include "integrator/integrator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>

#include "math/warp.h"
#include "sampler/lowdiscrepancy.h"

namespace lsc {

RenderPart Integrator::SplitUnits(const Scene &scene, const RenderOptions &) const {
  RenderPart p;
  p.unit = "samples";
  p.total = scene.sampler ? scene.sampler->samplesPerPixel : 0;
  return p;
}

Spectrum SurfaceLe(const SurfaceInteraction &si, const Vec3f &w) {
  return si.areaLight ? si.areaLight->L(si, w) : Spectrum(0.f);
}

void ComputeScatteringFunctions(SurfaceInteraction *si, const RayDifferential &ray, MemoryArena &arena,
                                bool allowMultipleLobes, TransportMode mode) {
  si->ComputeDifferentials(ray);
  si->bsdf = nullptr;
  if (si->material) si->material->ComputeScatteringFunctions(si, arena, mode, allowMultipleLobes);
}

bool FindLightSampleStrategy(const std::string &name, LightSampleStrategy *out) {
  static const struct {
    const char *name;
    LightSampleStrategy strategy;
  } kStrategies[] = {{"uniform", LightSampleStrategy::Uniform},
                     {"power", LightSampleStrategy::Power},
                     {"spatial", LightSampleStrategy::Spatial},
                     {"bvh", LightSampleStrategy::BVH}};
  for (const auto &s : kStrategies)
    if (name == s.name) {
      *out = s.strategy;
      return true;
    }
  return false;
}

// Header, then cdf[0..n] and pmf[0..n-1] (n = count) in the same block.
// The pmfs are Distribution1D::DiscretePDF's, computed once.
struct LightDistribution::VoxelDistribution {
  int count;
  const float *Cdf() const { return reinterpret_cast<const float *>(this + 1); }
  const float *Pmf() const { return Cdf() + count + 1; }
  static void Fill(const Distribution1D &d, float *cdf, float *pmf) {
    std::copy(d.cdf.begin(), d.cdf.end(), cdf);
    for (int i = 0; i < d.Count(); ++i) pmf[i] = d.DiscretePDF(i);
  }
  static VoxelDistribution *Create(const Distribution1D &d) {
    const int n = d.Count();
    void *mem = ::operator new(sizeof(VoxelDistribution) + sizeof(float) * size_t(2 * n + 1));
    auto *v = new (mem) VoxelDistribution{n};
    float *cdf = reinterpret_cast<float *>(v + 1);
    Fill(d, cdf, cdf + n + 1);
    return v;
  }
};

void LightDistribution::VoxelDistributionDelete::operator()(const VoxelDistribution *d) const {
  ::operator delete(const_cast<VoxelDistribution *>(d));
}

namespace {
// The points pbrt-v3's spatial strategy samples in every voxel: Halton
// point i in the voxel (bases 2, 3, 5) and u for Sample_Li (bases 7, 11).
// The same for every voxel, so computed once.
struct VoxelSamplePoints {
  static constexpr int kCount = 128;
  Vec3f t[kCount];
  Vec2f u[kCount];
  VoxelSamplePoints() {
    for (int i = 0; i < kCount; ++i) {
      t[i] = Vec3f(RadicalInverse(0, uint64_t(i)), RadicalInverse(1, uint64_t(i)), RadicalInverse(2, uint64_t(i)));
      u[i] = Vec2f(RadicalInverse(3, uint64_t(i)), RadicalInverse(4, uint64_t(i)));
    }
  }
  static const VoxelSamplePoints &Get() {
    static const VoxelSamplePoints points;
    return points;
  }
};

// The share of a light sample's contribution that next-event estimation
// keeps when the continuation ray is the BSDF half (SampleOneLightMis):
// the power heuristic of its density pdf against a diffuse lobe's,
// cos(theta) / pi, averaged over the lobe's orientations weighted by what
// the direction brings it (cos theta uniform in [0, 1], weight cos theta):
//   2 int_0^1 c a / (a + c^2) dc = a ln(1 + 1 / a),  a = (pi pdf)^2,
// (the light's pmf taken as 1). A uniform sky keeps 0.16 of its Li / pdf
// (0.18 if it were sampled uniformly over the sphere, pdf 1 / (4 pi); its
// map's sampling is uniform in (u, v)); a map's hot spot (pdf >> 1 / pi)
// about all of it.
float NeeShare(float pdf) {
  const double a = double(Pi) * double(Pi) * double(pdf) * double(pdf);
  if (!(a > 0)) return 0;
  if (a > 1e6) return 1;  // 1 - 1 / (2a) + ...: 1 to float precision
  return float(a * std::log1p(1 / a));
}

// Sample i's term of light j's sum in a voxel: Li's luminance / pdf at
// the voxel point with u[i] (0 when Sample_Li gives no density). For an
// infinite light that is not a delta light it is weighted by NeeShare:
// path and volpath pair its next-event estimation with the continuation
// ray, which brings the BSDF-sampled part of the light whichever light is
// chosen, so a choice of it is worth only its light-sampled part. Area
// lights keep their whole Li / pdf (pbrt-v3's spatial terms).
float VoxelSampleTerm(const Light &light, const Interaction &intr, Vec2f u) {
  float pdf = 0;
  Vec3f wi;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(intr, u, &wi, &pdf, &vis);
  if (!(pdf > 0)) return 0.f;
  const float term = Li.Luminance() / pdf;
  if ((light.flags & LIGHT_INFINITE) && !IsDeltaLight(light.flags)) return term * NeeShare(pdf);
  return term;
}
}  // namespace

// A flat voxel entry: a state word publishing the values that follow it,
// cdf[0..n] and pmf[0..n-1] (kEmpty -> kWriting by the one thread that
// stores them -> kReady); a thread that finds them not ready computes its
// own copy, which is identical.
namespace {
constexpr uint32_t kVoxelEmpty = 0, kVoxelWriting = 1, kVoxelReady = 2;
}

namespace {
uint64_t NextDistributionId() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void LightDistribution::FreeFlat::operator()(void *p) const { std::free(p); }

const float *LightDistribution::FlatEntry(size_t index) const {
  char *e = flat_ + index * flatStride_;
  std::atomic_ref<uint32_t> state(*reinterpret_cast<uint32_t *>(e));
  float *values = reinterpret_cast<float *>(e + sizeof(uint32_t));
  if (state.load(std::memory_order_acquire) == kVoxelReady) return values;
  std::unique_ptr<const VoxelDistribution, VoxelDistributionDelete> d(ComputeVoxel(index));
  const float *first = d->Cdf(), *last = d->Cdf() + 2 * d->count + 1;
  uint32_t expected = kVoxelEmpty;
  if (state.compare_exchange_strong(expected, kVoxelWriting, std::memory_order_acquire)) {
    std::copy(first, last, values);
    state.store(kVoxelReady, std::memory_order_release);
    return values;
  }
  // Another thread is storing (or has stored) the same values: this call
  // uses its own, from a per-thread copy.
  thread_local std::vector<float> mine;
  mine.assign(first, last);
  return mine.data();
}

LightDistribution::LightDistribution(const Scene &scene, const std::string &strategy, SceneBuildContext &ctx,
                                     const SourceSpan &where)
    : id_(NextDistributionId()), scene_(scene) {
  if (!FindLightSampleStrategy(strategy, &strategy_)) {
    ctx.Error(where, "light sample distribution type \"" + strategy + "\" unknown. Using \"spatial\".");
    strategy_ = LightSampleStrategy::Spatial;
  }
  std::vector<float> w(scene.lights.size(), 1.f);
  if (strategy_ != LightSampleStrategy::Uniform)
    for (size_t i = 0; i < scene.lights.size(); ++i) w[i] = scene.lights[i]->Power().Luminance();
  if (!w.empty()) distrib_ = Distribution1D(w.data(), int(w.size()));
  switch (strategy_) {
    case LightSampleStrategy::Uniform:
    case LightSampleStrategy::Power: break;
    case LightSampleStrategy::Spatial:
      if (scene.lights.size() > 1 && !scene.bounds.Empty()) {
        spatial_ = true;
        bounds_ = scene.bounds;
        Vec3f diag = bounds_.Diagonal();
        float bmax = std::max(diag.x, std::max(diag.y, diag.z));
        const int maxVoxels = 64;
        for (int i = 0; i < 3; ++i) nVoxels_[i] = std::max(1, int(std::round(diag[i] / bmax * maxVoxels)));
        const size_t count = size_t(nVoxels_[0]) * nVoxels_[1] * nVoxels_[2];
        const size_t nLights = scene.lights.size();
        const size_t entryBytes = sizeof(uint32_t) + sizeof(float) * (2 * nLights + 1);
        flatStride_ = entryBytes <= 32 ? 32 : (entryBytes + 63) / 64 * 64;
        if (nLights <= kMaxFlatLights && count * flatStride_ <= kMaxFlatBytes)
          flatMemory_.reset(std::calloc(count * flatStride_ + 64, 1));
        if (flatMemory_) {
          flat_ = reinterpret_cast<char *>((reinterpret_cast<uintptr_t>(flatMemory_.get()) + 63) & ~uintptr_t(63));
        } else {
          voxels_ = std::vector<std::atomic<const VoxelDistribution *>>(count);
          for (auto &v : voxels_) v.store(nullptr, std::memory_order_relaxed);
        }
        // A light that ignores the reference point (distant, infinite) has
        // the same terms in every voxel: computed here, once. In a medium the
        // vertices reach most voxels, and these lights' sin/cos and map
        // lookups were a third of the voxel work (refs int-volpath-homog).
        refFreeTerms_.assign(scene.lights.size() * VoxelSamplePoints::kCount, 0.f);
        for (size_t j = 0; j < scene.lights.size(); ++j)
          if (scene.lights[j]->Sample_LiIgnoresRef())
            for (int i = 0; i < VoxelSamplePoints::kCount; ++i) {
              Interaction intr;
              intr.p = bounds_.pMin;
              intr.wo = Vec3f(1, 0, 0);
              refFreeTerms_[j * VoxelSamplePoints::kCount + size_t(i)] = VoxelSampleTerm(*scene.lights[j], intr,
                                                                                         VoxelSamplePoints::Get().u[i]);
            }
        // Scenes of up to 4096 lights (3.5 KB per area light).
        areaSampled_.assign(scene.lights.size(), nullptr);
        if (scene.lights.size() <= 4096) {
          for (size_t j = 0; j < scene.lights.size(); ++j) {
            const Light &light = *scene.lights[j];
            const auto *area = (light.flags & LIGHT_AREA) ? dynamic_cast<const AreaLight *>(&light) : nullptr;
            const Shape *shape = area ? area->SampledShape() : nullptr;
            if (!shape || !shape->SamplesByArea() || light.Sample_LiIgnoresRef()) continue;
            areaSampled_[j] = area;
            if (areaSamples_.empty()) areaSamples_.resize(scene.lights.size());
            AreaSamples &a = areaSamples_[j];
            for (int i = 0; i < VoxelSamplePoints::kCount; ++i) {
              Interaction it = shape->Sample(VoxelSamplePoints::Get().u[i], &a.pdfArea[i]);
              a.px[i] = it.p.x;
              a.py[i] = it.p.y;
              a.pz[i] = it.p.z;
              a.nx[i] = it.n.x;
              a.ny[i] = it.n.y;
              a.nz[i] = it.n.z;
            }
            Spectrum L;
            a.uniform = area->UniformRadiance(&L, &a.twoSided);
            a.luminance = L.Luminance();
          }
        }
      }
      break;
    case LightSampleStrategy::BVH: bvh_ = std::make_unique<LightBVH>(scene.lights); break;
  }
}

SampledLight LightDistribution::Sample(const Vec3f &p, const Vec3f &n, float u, const Vec3f &horizon) const {
  SampledLight s;
  if (bvh_) {
    s = bvh_->Sample(p, n, u, horizon);
    if (!(s.pmf > 0)) s = SampledLight();  // (a product of many small factors)
    return s;
  }
  if (spatial_) {
    const float *cdf, *pmf;
    VoxelTables(p, &cdf, &pmf);
    // Distribution1D::SampleDiscrete's choice and pmf, to the bit.
    const int i = FindCdfInterval(cdf, int(scene_.lights.size()) + 1, u);
    s.pmf = pmf[i];
    if (s.pmf > 0) {
      s.light = scene_.lights[size_t(i)].get();
      s.index = i;
    }
  } else {
    s.light = ChooseLight(scene_, u, &distrib_, &s.pmf);
  }
  if (!s.light) s.pmf = 0;
  return s;
}

float LightDistribution::Pmf(const Vec3f &p, const Vec3f &n, const Light &light, const Vec3f &horizon) const {
  const size_t count = scene_.lights.size();
  size_t i = size_t(light.sceneIndex);
  if (light.sceneIndex < 0 || i >= count || scene_.lights[i].get() != &light) {
    i = 0;
    while (i < count && scene_.lights[i].get() != &light) ++i;
    if (i == count) return 0;
  }
  if (bvh_) return bvh_->Pmf(p, n, light, horizon);
  if (spatial_) {
    const float *cdf, *pmf;
    VoxelTables(p, &cdf, &pmf);
    return pmf[i];
  }
  return distrib_.Count() == int(count) ? distrib_.DiscretePDF(int(i)) : 1.f / float(count);  // as ChooseLight
}

void LightDistribution::Prefetch(const Vec3f &p) const {
  if (!spatial_) return;
  const size_t index = VoxelIndex(p);
  if (flat_) {
    const char *e = flat_ + index * flatStride_;
    for (size_t o = 0; o < flatStride_; o += 64) __builtin_prefetch(e + o);
  } else {
    __builtin_prefetch(&voxels_[index]);
  }
}

void LightDistribution::VoxelTables(const Vec3f &p, const float **cdf, const float **pmf) const {
  const size_t n = scene_.lights.size();
  if (flat_) {
    *cdf = FlatEntry(VoxelIndex(p));
  } else {
    const VoxelDistribution &d = Voxel(p);
    *cdf = d.Cdf();
  }
  *pmf = *cdf + n + 1;
}

LightDistribution::~LightDistribution() {
  for (auto &v : voxels_) VoxelDistributionDelete()(v.load());
}

size_t LightDistribution::VoxelIndex(const Vec3f &p) const {
  struct Last {
    uint64_t owner = 0;  // ids start at 1
    Vec3f p;
    size_t index = 0;
  };
  thread_local Last last;
  if (last.owner == id_ && last.p.x == p.x && last.p.y == p.y && last.p.z == p.z) return last.index;
  const size_t index = ComputeVoxelIndex(p);
  last.owner = id_;
  last.p = p;
  last.index = index;
  return index;
}

size_t LightDistribution::ComputeVoxelIndex(const Vec3f &p) const {
  int pi[3];
  for (int i = 0; i < 3; ++i) {
    float ext = bounds_.pMax[i] - bounds_.pMin[i];
    float o = ext > 0 ? (p[i] - bounds_.pMin[i]) / ext : 0;
    pi[i] = Clamp(int(o * float(nVoxels_[i])), 0, nVoxels_[i] - 1);
  }
  return (size_t(pi[2]) * size_t(nVoxels_[1]) + size_t(pi[1])) * size_t(nVoxels_[0]) + size_t(pi[0]);
}

const LightDistribution::VoxelDistribution &LightDistribution::Voxel(const Vec3f &p) const {
  const size_t index = VoxelIndex(p);
  auto &slot = voxels_[index];
  const VoxelDistribution *d = slot.load(std::memory_order_acquire);
  if (d) return *d;
  const VoxelDistribution *mine = ComputeVoxel(index);
  if (slot.compare_exchange_strong(d, mine, std::memory_order_acq_rel)) return *mine;
  VoxelDistributionDelete()(mine);  // another thread won; its result is identical
  return *d;
}

const LightDistribution::VoxelDistribution *LightDistribution::ComputeVoxel(size_t index) const {
  const int x = int(index % size_t(nVoxels_[0])), y = int(index / size_t(nVoxels_[0]) % size_t(nVoxels_[1])),
            z = int(index / (size_t(nVoxels_[0]) * size_t(nVoxels_[1])));
  Vec3f p0(float(x) / float(nVoxels_[0]), float(y) / float(nVoxels_[1]), float(z) / float(nVoxels_[2]));
  Vec3f p1(float(x + 1) / float(nVoxels_[0]), float(y + 1) / float(nVoxels_[1]), float(z + 1) / float(nVoxels_[2]));
  auto lerp = [&](const Vec3f &t) {
    return Vec3f(Lerp(t.x, bounds_.pMin.x, bounds_.pMax.x), Lerp(t.y, bounds_.pMin.y, bounds_.pMax.y),
                 Lerp(t.z, bounds_.pMin.z, bounds_.pMax.z));
  };
  Vec3f v0 = lerp(p0), v1 = lerp(p1);
  const VoxelSamplePoints &pts = VoxelSamplePoints::Get();
  const size_t nLights = scene_.lights.size();
  constexpr int kCount = VoxelSamplePoints::kCount;
  static_assert(kCount == AreaSamples::kCount);
  // The voxel's sample points, by coordinate.
  float rx[kCount], ry[kCount], rz[kCount];
  for (int i = 0; i < kCount; ++i) {
    const Vec3f &t = pts.t[i];
    rx[i] = Lerp(t.x, v0.x, v1.x);
    ry[i] = Lerp(t.y, v0.y, v1.y);
    rz[i] = Lerp(t.z, v0.z, v1.z);
  }
  // Light by light, each sum over the points in their order (as the sums
  // pbrt-v3 adds up point by point, light by light within a point).
  std::vector<float> contrib(nLights, 0.f);
  float terms[kCount];
  for (size_t j = 0; j < nLights; ++j) {
    const Light &light = *scene_.lights[j];
    float c = 0;
    if (light.Sample_LiIgnoresRef()) {
      for (int i = 0; i < kCount; ++i) c += refFreeTerms_[j * kCount + size_t(i)];
    } else if (areaSampled_[j] && areaSamples_[j].uniform) {
      AreaSampleTerms(areaSamples_[j], rx, ry, rz, terms);
      for (int i = 0; i < kCount; ++i) c += terms[i];
    } else {
      for (int i = 0; i < kCount; ++i) {
        Interaction intr;
        intr.p = Vec3f(rx[i], ry[i], rz[i]);
        intr.wo = Vec3f(1, 0, 0);
        c += areaSampled_[j] ? AreaSampleTerm(j, i, intr) : VoxelSampleTerm(light, intr, pts.u[i]);
      }
    }
    contrib[j] = c;
  }
  double sum = 0;
  for (float c : contrib) sum += c;
  float avg = float(sum / (double(VoxelSamplePoints::kCount) * double(contrib.size())));
  float minContrib = avg > 0 ? .001f * avg : 1.f;
  for (float &c : contrib) c = std::max(c, minContrib);
  return VoxelDistribution::Create(Distribution1D(contrib.data(), int(contrib.size())));
}

// VoxelSampleTerm for an area light with drawn points: the rest of
// Shape::Sample(ref, u) and of the light's Sample_Li (AreaLight::SampledShape
// says what that is), the same operations on the same values.
float LightDistribution::AreaSampleTerm(size_t light, int sample, const Interaction &ref) const {
  const AreaSamples &a = areaSamples_[light];
  const size_t i = size_t(sample);
  Interaction pShape;
  pShape.p = Vec3f(a.px[i], a.py[i], a.pz[i]);
  pShape.n = Vec3f(a.nx[i], a.ny[i], a.nz[i]);
  float pdf = a.pdfArea[i];
  Vec3f wi;
  // Sample_Li's own Normalize(pShape.p - ref.p) is the one computed here;
  // its test for pShape at ref, ToSolidAngle's (which then gives pdf 0).
  Shape::ToSolidAngle(ref, pShape, &pdf, &wi);
  if (pdf == 0) return 0;
  Spectrum Li = areaSampled_[light]->L(pShape, -wi);
  return pdf > 0 ? Li.Luminance() / pdf : 0.f;
}

Spectrum EstimateDirect(const SurfaceInteraction &it, Vec2f uScattering, const Light &light, Vec2f uLight,
                        const Scene &scene, bool specular) {
  uint8_t bsdfFlags = specular ? uint8_t(BSDF_ALL) : uint8_t(BSDF_ALL & ~BSDF_SPECULAR);
  Spectrum Ld(0.f);
  Vec3f wi;
  float lightPdf = 0, scatteringPdf = 0;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(it, uLight, &wi, &lightPdf, &vis);
  BlameSampledLight(light.descIndex);
  if (lightPdf > 0 && !Li.IsBlack()) {
    Spectrum f = it.bsdf->f(it.wo, wi, bsdfFlags) * AbsDot(wi, it.shading.n);
    scatteringPdf = it.bsdf->Pdf(it.wo, wi, bsdfFlags);
    if (!f.IsBlack() && vis.Unoccluded(scene)) {
      if (IsDeltaLight(light.flags)) Ld += f * Li / lightPdf;
      else Ld += f * Li * (PowerHeuristic(1, lightPdf, 1, scatteringPdf) / lightPdf);
    }
  }
  if (!IsDeltaLight(light.flags)) {
    uint8_t sampledType = 0;
    Spectrum f = it.bsdf->Sample_f(it.wo, &wi, uScattering, &scatteringPdf, bsdfFlags, &sampledType);
    f *= AbsDot(wi, it.shading.n);
    bool sampledSpecular = (sampledType & BSDF_SPECULAR) != 0;
    if (!f.IsBlack() && scatteringPdf > 0) {
      bool infinite = (light.flags & LIGHT_INFINITE) != 0;
      float weight = 1;
      if (!sampledSpecular && infinite) {
        lightPdf = light.Pdf_Li(it, wi, nullptr);
        if (lightPdf == 0) return Ld;
        weight = PowerHeuristic(1, scatteringPdf, 1, lightPdf);
      }
      Ray ray = it.SpawnRay(wi);
      // An area light counts only where the ray ends on it: no scene ray
      // when the ray misses its shape (pbrt-v3's Pdf_Li tests the shape
      // first as well).
      if (!infinite && !light.MayBeHitBy(ray)) return Ld;
      SurfaceInteraction lightIsect;
      bool found = scene.IntersectEmitter(ray, light, &lightIsect);  // lightIsect only if on `light`
      Spectrum Le(0.f);
      if (found) {
        if (lightIsect.areaLight == &light) {
          if (!sampledSpecular) {
            lightPdf = light.Pdf_Li(it, wi, &lightIsect);
            if (lightPdf == 0) return Ld;
            weight = PowerHeuristic(1, scatteringPdf, 1, lightPdf);
          }
          Le = lightIsect.areaLight->L(lightIsect, -wi);
        }
      } else if (infinite) {
        Le = light.Le(RayDifferential(ray));
      }
      if (!Le.IsBlack()) Ld += f * Le * (weight / scatteringPdf);
    }
  }
  return Ld;
}

const Light *ChooseLight(const Scene &scene, float u, const Distribution1D *distrib, float *pdf) {
  int nLights = int(scene.lights.size());
  if (nLights == 0) return nullptr;
  int lightNum;
  if (distrib && distrib->Count() == nLights) {
    lightNum = distrib->SampleDiscrete(u, pdf);
    if (*pdf == 0) return nullptr;
  } else {
    lightNum = std::min(int(u * float(nLights)), nLights - 1);
    *pdf = 1.f / float(nLights);
  }
  return scene.lights[size_t(lightNum)].get();
}

namespace {
// Next-event estimation with a chosen light: the sampler dimensions as
// pbrt-v3's UniformSampleOneLight consumes them after its light choice.
void EstimateChosenLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler, const Light &light,
                         float lightPdf, const Spectrum &beta, GroupRadiance *L) {
  Vec2f uLight(0, 0), uScattering(0, 0);
  if (IsDeltaLight(light.flags)) {
    // A delta light's Sample_Li ignores u and EstimateDirect samples no
    // BSDF for it: the dimensions are consumed, not computed.
    sampler.Skip2D();
    sampler.Skip2D();
  } else {
    uLight = sampler.Get2D();
    uScattering = sampler.Get2D();
  }
  Spectrum Ld = EstimateDirect(it, uScattering, light, uLight, scene);
  L->Add(light.group, beta * Ld / lightPdf);
}
}  // namespace

void UniformSampleOneLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                           const Distribution1D *distrib, const Spectrum &beta, GroupRadiance *L) {
  if (scene.lights.empty()) return;
  float lightPdf;
  const Light *light = ChooseLight(scene, sampler.Get1D(), distrib, &lightPdf);
  if (!light) return;
  EstimateChosenLight(it, scene, sampler, *light, lightPdf, beta, L);
}

Vec3f LightHorizon(const BSDF &bsdf, const Vec3f &wo) {
  for (int i = 0; i < bsdf.nBxDFs; ++i) {
    uint8_t t = bsdf.bxdfs[i]->type;
    if ((t & BSDF_TRANSMISSION) && !(t & BSDF_SPECULAR)) return Vec3f(0, 0, 0);  // light from below counts
  }
  // BSDF::f's reflect test is on the geometric normal, on wo's side.
  return FaceForward(bsdf.ng, wo);
}

Vec3f LightHorizon(const SurfaceInteraction &it) { return it.bsdf ? LightHorizon(*it.bsdf, it.wo) : Vec3f(0, 0, 0); }

namespace {
// The u of LightDistribution::Sample: its dimension only when the choice
// does not depend on it (ChoiceIgnoresU; ChooseLight returns light 0 for
// every u in [0, 1)).
float LightChoiceU(const LightDistribution &lights, Sampler &sampler) {
  if (!lights.ChoiceIgnoresU()) return sampler.Get1D();
  sampler.Skip1D();
  return .5f;
}
}  // namespace

void SampleOneLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler, const LightDistribution &lights,
                    const Spectrum &beta, GroupRadiance *L) {
  if (scene.lights.empty()) return;
  SampledLight s = lights.Sample(it.p, it.shading.n, LightChoiceU(lights, sampler), LightHorizon(it));
  if (!s.light || !(s.pmf > 0)) return;
  EstimateChosenLight(it, scene, sampler, *s.light, s.pmf, beta, L);
}

void SampleOneLightMis(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                       const LightDistribution &lights, const Spectrum &beta, GroupRadiance *L) {
  if (scene.lights.empty()) return;
  SampledLight s = lights.Sample(it.p, it.shading.n, LightChoiceU(lights, sampler), LightHorizon(it));
  if (!s.light || !(s.pmf > 0)) return;
  const Light &light = *s.light;
  const bool delta = IsDeltaLight(light.flags);
  Vec2f uLight(0, 0);
  if (delta) sampler.Skip2D();  // Sample_Li ignores u
  else uLight = sampler.Get2D();
  sampler.Skip2D();  // EstimateDirect's BSDF sample: the continuation is that half here
  Vec3f wi;
  float lightPdf = 0;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(it, uLight, &wi, &lightPdf, &vis);
  BlameSampledLight(light.descIndex);
  if (!(lightPdf > 0) || Li.IsBlack()) return;
  Spectrum f = it.bsdf->f(it.wo, wi, BSDF_ALL) * AbsDot(wi, it.shading.n);
  if (f.IsBlack() || !vis.Unoccluded(scene)) return;
  const float pLight = s.pmf * lightPdf;
  const float weight = delta ? 1.f : PowerHeuristic(1, pLight, 1, it.bsdf->Pdf(it.wo, wi, BSDF_ALL));
  L->Add(light.group, beta * f * Li * (weight / pLight));
}

float EmissionMisWeight(const PathState &path, const Light &light, const Vec3f &wi, const Interaction *hit) {
  const Vec3f horizon = path.prevBsdf ? LightHorizon(*path.prevBsdf, path.prev.wo) : Vec3f(0, 0, 0);
  const float pmf = path.misLights->Pmf(path.prev.p, path.prevShadingN, light, horizon);
  if (!(pmf > 0)) return 1;  // next-event estimation never picks this light here
  const float pLight = pmf * light.Pdf_Li(path.prev, wi, hit);
  return PowerHeuristic(1, path.sampledPdf, 1, pLight);
}

void UniformSampleAllLights(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                            const std::vector<int> &nLightSamples, const Spectrum &beta, GroupRadiance *L) {
  for (size_t j = 0; j < scene.lights.size(); ++j) {
    const Light &light = *scene.lights[j];
    int nSamples = nLightSamples[j];
    const Vec2f *uLightArray = sampler.Get2DArray(nSamples);
    const Vec2f *uScatteringArray = sampler.Get2DArray(nSamples);
    if (!uLightArray || !uScatteringArray) {
      Vec2f uLight(0, 0), uScattering(0, 0);
      if (IsDeltaLight(light.flags)) {  // u unused (UniformSampleOneLight)
        sampler.Skip2D();
        sampler.Skip2D();
      } else {
        uLight = sampler.Get2D();
        uScattering = sampler.Get2D();
      }
      L->Add(light.group, beta * EstimateDirect(it, uScattering, light, uLight, scene));
    } else {
      Spectrum Ld(0.f);
      for (int k = 0; k < nSamples; ++k) Ld += EstimateDirect(it, uScatteringArray[k], light, uLightArray[k], scene);
      L->Add(light.group, beta * Ld / float(nSamples));
    }
  }
}

int BoundedMaxDepth(const TextureParams &tp, int value, const char *integrator) {
  if (value <= kMaxBoundedDepth) return value;
  tp.Warning(std::string(integrator) + ": \"maxdepth\" " + std::to_string(value) + " is over its limit of " +
             std::to_string(kMaxBoundedDepth) + " (its memory and time per path grow with maxdepth); using " +
             std::to_string(kMaxBoundedDepth));
  return kMaxBoundedDepth;
}

PathTracerParams GetPathTracerParams(const TextureParams &tp) {
  PathTracerParams p;
  p.maxDepth = tp.GetInt("maxdepth", p.maxDepth);
  p.rrThreshold = tp.GetFloat("rrthreshold", p.rrThreshold);
  p.lightSampleStrategy = tp.GetString("lightsamplestrategy", p.lightSampleStrategy);
  tp.params.GetInts("pixelbounds");  // pbrt-v3 reads it (sub-window rendering); lsc uses --crop instead
  return p;
}

SurfaceStep BeginSurfaceVertex(const Scene &scene, MemoryArena &arena, bool found, SurfaceInteraction &isect,
                               int bounces, int maxDepth, PathState *path, GroupRadiance *L) {
  const RayDifferential &ray = path->ray;
  if (bounces == 0 || path->specularBounce) {
    if (found) {
      if (isect.areaLight) L->Add(isect.areaLight->group, path->beta * isect.areaLight->L(isect, -ray.d));
    } else {
      for (const Light *light : scene.infiniteLights) L->Add(light->group, path->beta * light->Le(ray));
    }
  } else if (path->misEmission) {
    if (found) {
      if (isect.areaLight) {
        Spectrum Le = isect.areaLight->L(isect, -ray.d);
        if (!Le.IsBlack())
          L->Add(isect.areaLight->group, path->beta * Le * EmissionMisWeight(*path, *isect.areaLight, ray.d, &isect));
      }
    } else if (path->misInfiniteLights) {
      for (const Light *light : scene.infiniteLights) {
        Spectrum Le = light->Le(ray);
        if (!Le.IsBlack()) L->Add(light->group, path->beta * Le * EmissionMisWeight(*path, *light, ray.d, nullptr));
      }
    }
  }
  if (!found) return SurfaceStep::Terminated;
  // At maxdepth the path ends, but a continuation that is the BSDF half of
  // the last vertex's next-event estimation goes on through interfaces to
  // the emitter that estimate pairs it with (its emission is counted above,
  // then it stops at the first surface with a material).
  const bool pastMaxDepth = bounces >= maxDepth;
  if (pastMaxDepth && !(path->misEmission && path->misCrossesInterfaces && !isect.material))
    return SurfaceStep::Terminated;
  ComputeScatteringFunctions(&isect, ray, arena, true);  // past maxdepth: an interface, so no BSDF
  if (!isect.bsdf) {  // interface: the ray continues (in the medium behind it)
    if (++path->interfaceCrossings > 1024) return SurfaceStep::Terminated;
    if (!path->misCrossesInterfaces) path->misEmission = false;
    path->ray = RayDifferential(isect.SpawnRay(ray.d));
    return SurfaceStep::Crossed;
  }
  return SurfaceStep::Scattered;
}

bool SampleSurfaceBsdf(const SurfaceInteraction &isect, Sampler &sampler, PathState *path) {
  Vec3f wo = -path->ray.d, wi;
  float pdf;
  uint8_t &flags = path->sampledFlags;
  flags = 0;
  Spectrum f = isect.bsdf->Sample_f(wo, &wi, sampler.Get2D(), &pdf, BSDF_ALL, &flags);
  if (f.IsBlack() || pdf == 0.f) return false;
  path->beta *= f * AbsDot(wi, isect.shading.n) / pdf;
  path->sampledPdf = pdf;
  path->specularBounce = (flags & BSDF_SPECULAR) != 0;
  if ((flags & BSDF_SPECULAR) && (flags & BSDF_TRANSMISSION)) {
    float eta = isect.bsdf->eta;
    path->etaScale *= (Dot(wo, isect.n) > 0) ? (eta * eta) : 1 / (eta * eta);
  }
  path->ray = RayDifferential(isect.SpawnRay(wi));
  return true;
}

bool SurvivesRussianRoulette(PathState *path, int bounces, float rrThreshold, Sampler &sampler) {
  Spectrum rrBeta = path->beta * path->etaScale;
  if (rrBeta.MaxComponent() < rrThreshold && bounces > 3) {
    float q = std::max(.05f, 1 - rrBeta.MaxComponent());
    if (sampler.Get1D() < q) return false;
    path->beta = path->beta / (1 - q);
  }
  return true;
}

}  // namespace lsc
