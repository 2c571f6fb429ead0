#include "integrator/subsurface_step.h"

#include "material/bssrdf.h"
#include "scene/scene.h"

namespace lsc {

const SurfaceInteraction *SampleSubsurfaceExit(const SurfaceInteraction &isect, const Scene &scene, Sampler &sampler,
                                               MemoryArena &arena, Spectrum *beta) {
  if (!isect.bssrdf) return nullptr;
  SurfaceInteraction *pi = arena.New<SurfaceInteraction>();
  float pdf = 0;
  float u1 = sampler.Get1D();
  Vec2f u2 = sampler.Get2D();
  Spectrum S = isect.bssrdf->Sample_S(scene, u1, u2, arena, pi, &pdf);
  if (S.IsBlack() || !(pdf > 0) || !std::isfinite(pdf)) return nullptr;
  *beta *= S / pdf;
  return pi;
}

bool SampleSubsurfaceDirection(const SurfaceInteraction &pi, Sampler &sampler, Spectrum *beta, RayDifferential *ray,
                               bool *specularBounce, float *pdfOut) {
  Vec3f wi;
  float pdf = 0;
  uint8_t flags = 0;
  Spectrum f = pi.bsdf->Sample_f(pi.wo, &wi, sampler.Get2D(), &pdf, BSDF_ALL, &flags);
  if (f.IsBlack() || pdf == 0) return false;
  *beta *= f * AbsDot(wi, pi.shading.n) / pdf;
  *specularBounce = (flags & BSDF_SPECULAR) != 0;
  if (pdfOut) *pdfOut = pdf;
  *ray = RayDifferential(pi.SpawnRay(wi));
  return true;
}

}  // namespace lsc
