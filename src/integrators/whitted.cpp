// pbrt-v3's WhittedIntegrator: one sample of every light (no MIS) plus
// specular reflection/transmission up to maxdepth.
#include "specular.h"

namespace lsc {
namespace {

class WhittedIntegrator : public Integrator {
 public:
  explicit WhittedIntegrator(int maxDepth) : maxDepth(maxDepth) {}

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
    Vec3f n = isect.shading.n, wo = isect.wo;
    ComputeScatteringFunctions(&isect, ray, arena, false);
    if (!isect.bsdf) {
      Trace(RayDifferential(isect.SpawnRay(ray.d)), scene, sampler, arena, L, depth, beta);
      return;
    }
    n = isect.shading.n;  // after bump mapping
    if (isect.areaLight) L->Add(isect.areaLight->group, beta * isect.areaLight->L(isect, wo));
    for (auto &light : scene.lights) {
      Vec3f wi;
      float pdf;
      VisibilityTester vis;
      Vec2f u(0, 0);  // delta lights ignore it (light.h)
      if (IsDeltaLight(light->flags)) sampler.Skip2D();
      else u = sampler.Get2D();
      Spectrum Li = light->Sample_Li(isect, u, &wi, &pdf, &vis);
      BlameSampledLight(light->descIndex);
      if (Li.IsBlack() || pdf == 0) continue;
      Spectrum f = isect.bsdf->f(wo, wi);
      if (!f.IsBlack() && vis.Unoccluded(scene)) L->Add(light->group, beta * f * Li * (AbsDot(wi, n) / pdf));
    }
    if (depth + 1 < maxDepth) {
      auto recurse = [&](const RayDifferential &rd, const Spectrum &b) {
        Trace(rd, scene, sampler, arena, L, depth + 1, b);
      };
      SpecularBounce(ray, isect, sampler, false, beta, recurse);
      SpecularBounce(ray, isect, sampler, true, beta, recurse);
    }
  }
  int maxDepth;
};

std::unique_ptr<Integrator> CreateWhitted(const TextureParams &tp, const Scene &) {
  tp.params.GetInts("pixelbounds");
  return std::make_unique<WhittedIntegrator>(BoundedMaxDepth(tp, tp.GetInt("maxdepth", 5), "whitted"));
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "whitted", CreateWhitted);

}  // namespace
}  // namespace lsc
