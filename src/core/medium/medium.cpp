// Henyey-Greenstein phase function and the media-aware visibility queries
// (shadow-ray transmittance, intersection through interface surfaces).
#include "medium/medium.h"

#include "light/light.h"
#include "material/measured_media.h"
#include "math/warp.h"
#include "sampler/sampler.h"
#include "scene/scene.h"

namespace lsc {

float PhaseHG(float cosTheta, float g) {
  // wo points back along the incoming ray, so forward scattering is
  // cosTheta = -1: hence the "+ 2 g cos" in the denominator.
  float denom = 1 + g * g + 2 * g * cosTheta;
  return Inv4Pi * (1 - g * g) / (denom * std::sqrt(std::max(denom, 0.f)));
}

float HenyeyGreenstein::Sample_p(const Vec3f &wo, Vec3f *wi, Vec2f u) const {
  // Invert the HG CDF for the cosine c of the angle between wi and the
  // propagation direction -wo: p(c) ~ (1 - g^2) / (1 + g^2 - 2 g c)^(3/2).
  float c;
  if (std::abs(g) < 1e-3f) {
    c = 1 - 2 * u.x;
  } else {
    float s = (1 - g * g) / (1 - g + 2 * g * u.x);
    c = (1 + g * g - s * s) / (2 * g);
  }
  c = Clamp(c, -1.f, 1.f);
  float sinTheta = std::sqrt(std::max(0.f, 1 - c * c));
  float phi = 2 * Pi * u.y;
  Vec3f fwd = -wo, v1, v2;
  CoordinateSystem(fwd, &v1, &v2);
  *wi = SphericalDirection(sinTheta, c, phi, v1, v2, fwd);
  return PhaseHG(-c, g);
}

// Hit distance in the ray's parameter (Scene::Intersect leaves tMax alone).
static float HitT(const Ray &ray, const SurfaceInteraction &isect) {
  return Length(isect.p - ray.o) / Length(ray.d);
}

bool IntersectTr(const Scene &scene, Ray ray, Sampler &sampler, SurfaceInteraction *isect, Spectrum *Tr) {
  *Tr = Spectrum(1.f);
  // Interfaces are passed at most this many times (guards against a ray
  // trapped between coincident interface surfaces).
  for (int crossings = 0; crossings < 256; ++crossings) {
    bool hit = scene.Intersect(ray, isect);
    if (ray.medium) {
      Ray seg = ray;
      if (hit) seg.tMax = HitT(ray, *isect);
      *Tr *= ray.medium->Tr(seg, sampler);
    }
    if (!hit) return false;
    if (isect->material) return true;
    ray = isect->SpawnRay(ray.d);
  }
  *Tr = Spectrum(0.f);
  return false;
}

Spectrum Transmittance(const Scene &scene, const Interaction &p0, const Interaction &p1, Sampler &sampler,
                       const Medium **lastMedium) {
  Ray ray = p0.SpawnRayTo(p1);
  Spectrum Tr(1.f);
  for (int crossings = 0; crossings < 256; ++crossings) {
    SurfaceInteraction isect;
    bool hit = scene.Intersect(ray, &isect);
    if (hit && isect.material) return Spectrum(0.f);
    if (ray.medium) {
      Ray seg = ray;
      if (hit) seg.tMax = HitT(ray, isect);
      Tr *= ray.medium->Tr(seg, sampler);
    }
    if (lastMedium) *lastMedium = ray.medium;
    if (!hit || Tr.IsBlack()) return Tr;
    ray = isect.SpawnRayTo(p1);
  }
  return Spectrum(0.f);
}

Spectrum VisibilityTester::Tr(const Scene &scene, Sampler &sampler) const {
  return Transmittance(scene, p0, p1, sampler);
}

bool ReadMediumCoefficients(const MediumEntity &m, const TextureParams &tp, Spectrum *sig_a, Spectrum *sig_s,
                            float *g) {
  // pbrt-v3's MakeMedium: defaults are a skin-like medium (mm^-1); a preset
  // replaces them; explicit sigma_a / sigma_s override either; scale
  // multiplies both.
  *sig_a = Spectrum(.0011f, .0024f, .014f);
  *sig_s = Spectrum(2.55f, 3.21f, 3.77f);
  std::string preset = tp.GetString("preset", "");
  if (!preset.empty() && !GetMediumScatteringProperties(preset, sig_a, sig_s)) {
    const Param *p = m.params.FindAnyType("preset");
    tp.ctx.Warning(p ? p->span : m.span, "medium preset \"" + preset + "\" not found; using the defaults");
  }
  float scale = tp.GetFloat("scale", 1.f);
  *g = tp.GetFloat("g", 0.f);
  tp.GetSpectrum("sigma_a", sig_a);
  tp.GetSpectrum("sigma_s", sig_s);
  *sig_a *= scale;
  *sig_s *= scale;
  auto bad = [](const Spectrum &s) { return s.HasNaN() || std::min(s.r, std::min(s.g, s.b)) < 0; };
  if (bad(*sig_a) || bad(*sig_s)) {
    tp.ctx.Error(m.span, "medium \"" + m.name + "\": sigma_a and sigma_s (times scale) must be non-negative; "
                 "the medium is vacuum");
    return false;
  }
  if (!(*g > -1 && *g < 1)) {
    tp.ctx.Warning(m.span, "medium \"" + m.name + "\": \"g\" must lie in (-1, 1); clamping it");
    *g = std::isnan(*g) ? 0.f : Clamp(*g, -0.99f, 0.99f);
  }
  return true;
}

}  // namespace lsc
