// pbrt-v3's DirectLightingIntegrator ("all": every light with its nsamples
// from sample arrays; "one": one uniformly chosen light) plus specular
// reflection/transmission up to maxdepth.
#include "specular.h"

namespace lsc {
namespace {

class DirectLightingIntegrator : public Integrator {
 public:
  DirectLightingIntegrator(bool all, int maxDepth) : sampleAll(all), maxDepth(maxDepth) {}

  void Preprocess(const Scene &scene, Sampler &sampler) override {
    if (!sampleAll) return;
    for (auto &l : scene.lights) nLightSamples.push_back(sampler.RoundCount(l->nSamples));
    // Arrays for the first bounces only: deeper ones draw single samples
    // (UniformSampleAllLights does when the arrays run out, as pbrt-v3),
    // so a large maxdepth does not multiply every pixel's sample storage.
    for (int i = 0; i < std::min(maxDepth, kArrayDepths); ++i)
      for (size_t j = 0; j < scene.lights.size(); ++j) {
        sampler.Request2DArray(nLightSamples[j]);
        sampler.Request2DArray(nLightSamples[j]);
      }
  }

  void Li(const RayDifferential &ray, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
          int depth) const override {
    Trace(ray, scene, sampler, arena, L, depth, Spectrum(1.f));
  }

  void Trace(const RayDifferential &ray, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
             int depth, const Spectrum &beta) const {
    SurfaceInteraction isect;
    if (!scene.Intersect(ray, &isect)) {
      for (const Light *l : scene.infiniteLights) L->Add(l->group, beta * l->Le(ray));
      return;
    }
    ComputeScatteringFunctions(&isect, ray, arena, false);
    if (!isect.bsdf) {
      Trace(RayDifferential(isect.SpawnRay(ray.d)), scene, sampler, arena, L, depth, beta);
      return;
    }
    if (isect.areaLight) L->Add(isect.areaLight->group, beta * isect.areaLight->L(isect, isect.wo));
    if (!scene.lights.empty()) {
      if (sampleAll) UniformSampleAllLights(isect, scene, sampler, nLightSamples, beta, L);
      else UniformSampleOneLight(isect, scene, sampler, nullptr, beta, L);
    }
    if (depth + 1 < maxDepth) {
      auto recurse = [&](const RayDifferential &rd, const Spectrum &b) {
        Trace(rd, scene, sampler, arena, L, depth + 1, b);
      };
      SpecularBounce(ray, isect, sampler, false, beta, recurse);
      SpecularBounce(ray, isect, sampler, true, beta, recurse);
    }
  }

  static constexpr int kArrayDepths = 16;
  bool sampleAll;
  int maxDepth;
  std::vector<int> nLightSamples;
};

std::unique_ptr<Integrator> CreateDirectLighting(const TextureParams &tp, const Scene &) {
  int maxDepth = BoundedMaxDepth(tp, tp.GetInt("maxdepth", 5), "directlighting");
  std::string st = tp.GetString("strategy", "all");
  bool all = true;
  if (st == "one") all = false;
  else if (st != "all") tp.Warning("Strategy \"" + st + "\" for direct lighting unknown. Using \"all\".");
  tp.params.GetInts("pixelbounds");
  return std::make_unique<DirectLightingIntegrator>(all, maxDepth);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "directlighting", CreateDirectLighting);

}  // namespace
}  // namespace lsc
