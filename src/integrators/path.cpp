// pbrt-v3's PathIntegrator: next-event estimation with MIS at every
// non-specular vertex (EstimateDirect), emission counted directly only at
// the camera vertex and after specular bounces, Russian roulette after 3
// bounces with pbrt-v3's rrthreshold and eta scaling; subsurface materials
// continue from a BSSRDF-sampled exit point (integrator/subsurface_step.h).
#include "integrator/integrator.h"
#include "integrator/subsurface_step.h"

namespace lsc {
namespace {

class PathIntegrator : public Integrator {
 public:
  PathIntegrator(int maxDepth, float rrThreshold, std::string strategy, const Scene &scene, SceneBuildContext &ctx,
                 const SourceSpan &where)
      : maxDepth(maxDepth), rrThreshold(rrThreshold), lightDistribution(scene, strategy, ctx, where) {}

  void Li(const RayDifferential &r, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
          int) const override {
    Spectrum beta(1.f);
    RayDifferential ray(r);
    bool specularBounce = false;
    float etaScale = 1;
    for (int bounces = 0;; ++bounces) {
      SurfaceInteraction isect;
      bool found = scene.Intersect(ray, &isect);
      if (bounces == 0 || specularBounce) {
        if (found) {
          if (isect.areaLight) L->Add(isect.areaLight->group, beta * isect.areaLight->L(isect, -ray.d));
        } else {
          for (const Light *light : scene.infiniteLights) L->Add(light->group, beta * light->Le(ray));
        }
      }
      if (!found || bounces >= maxDepth) break;
      ComputeScatteringFunctions(&isect, ray, arena, true);
      if (!isect.bsdf) {  // interface: continue through it, not a bounce
        ray = RayDifferential(isect.SpawnRay(ray.d));
        bounces--;
        continue;
      }
      const Distribution1D &distrib = lightDistribution.Lookup(isect.p);
      if (isect.bsdf->NumComponents(uint8_t(BSDF_ALL & ~BSDF_SPECULAR)) > 0)
        UniformSampleOneLight(isect, scene, sampler, &distrib, beta, L);
      Vec3f wo = -ray.d, wi;
      float pdf;
      uint8_t flags = 0;
      Spectrum f = isect.bsdf->Sample_f(wo, &wi, sampler.Get2D(), &pdf, BSDF_ALL, &flags);
      if (f.IsBlack() || pdf == 0.f) break;
      beta *= f * AbsDot(wi, isect.shading.n) / pdf;
      specularBounce = (flags & BSDF_SPECULAR) != 0;
      if ((flags & BSDF_SPECULAR) && (flags & BSDF_TRANSMISSION)) {
        float eta = isect.bsdf->eta;
        etaScale *= (Dot(wo, isect.n) > 0) ? (eta * eta) : 1 / (eta * eta);
      }
      ray = RayDifferential(isect.SpawnRay(wi));
      if (isect.bssrdf && (flags & BSDF_TRANSMISSION)) {  // into a subsurface medium: continue from its exit point
        const SurfaceInteraction *pi = SampleSubsurfaceExit(isect, scene, sampler, arena, &beta);
        if (!pi) break;
        UniformSampleOneLight(*pi, scene, sampler, &lightDistribution.Lookup(pi->p), beta, L);
        if (!SampleSubsurfaceDirection(*pi, sampler, &beta, &ray, &specularBounce)) break;
      }
      Spectrum rrBeta = beta * etaScale;
      if (rrBeta.MaxComponent() < rrThreshold && bounces > 3) {
        float q = std::max(.05f, 1 - rrBeta.MaxComponent());
        if (sampler.Get1D() < q) break;
        beta = beta / (1 - q);
      }
    }
  }

  int maxDepth;
  float rrThreshold;
  LightDistribution lightDistribution;
};

std::unique_ptr<Integrator> CreatePath(const TextureParams &tp, const Scene &scene) {
  int maxDepth = tp.GetInt("maxdepth", 5);
  float rr = tp.GetFloat("rrthreshold", 1.f);
  std::string strategy = tp.GetString("lightsamplestrategy", "spatial");
  tp.params.GetInts("pixelbounds");  // pbrt-v3 reads it (sub-window rendering); lsc uses --crop instead
  return std::make_unique<PathIntegrator>(maxDepth, rr, strategy, scene, tp.ctx, tp.where);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "path", CreatePath);

}  // namespace
}  // namespace lsc
