// The lobes of pbrt-v3's Disney BSDF (Burley 2012/2015 as implemented in
// pbrt-v3's materials/disney.cpp): Fresnel-modified diffuse, the
// Hanrahan-Krueger-like "fake subsurface" lobe for thin surfaces,
// retro-reflection, sheen and the GTR1 clearcoat. The specular reflection
// and transmission lobes are bxdf.h's MicrofacetReflection/Transmission with
// TrowbridgeReitz::separableMasking (G = G1(wo) G1(wi)) and, for
// reflection, Fresnel::Disney (the metallic/dielectric blend).
#pragma once
#include "material/bssrdf.h"
#include "material/bxdf.h"
#include "math/warp.h"

namespace lsc {

// Normal-incidence reflectance of a dielectric (from air).
inline float SchlickR0FromEta(float eta) { return Sqr(eta - 1) / Sqr(eta + 1); }

class DisneyDiffuse : public BxDF {
 public:
  explicit DisneyDiffuse(const Spectrum &R) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
};

class DisneyFakeSS : public BxDF {
 public:
  DisneyFakeSS(const Spectrum &R, float roughness) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R), roughness(roughness) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
  float roughness;
};

class DisneyRetro : public BxDF {
 public:
  DisneyRetro(const Spectrum &R, float roughness) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R), roughness(roughness) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
  float roughness;
};

class DisneySheen : public BxDF {
 public:
  explicit DisneySheen(const Spectrum &R) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
};

class DisneyClearcoat : public BxDF {
 public:
  // alpha = Lerp(clearcoatgloss, 0.1, 0.001), as pbrt-v3 passes it.
  DisneyClearcoat(float weight, float alpha) : BxDF(BSDF_REFLECTION | BSDF_GLOSSY), weight(weight), alpha(alpha) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  float weight, alpha;
};

// Burley's empirical diffusion profile (2015, eq. 5; Christensen and Burley
// 2015) for a non-thin Disney material with a non-zero "scatterdistance":
// Sr(r) = R (e^(-r/d) + e^(-r/(3d))) / (8 pi d r), which integrates to R
// over the plane; sampled as a 1:3 mixture of its two exponentials. As in
// pbrt-v3, the profile's d is 0.2 times the material's scatter distance
// (pbrt-v3 credits Burley and Chiang for the factor); without it the light
// spreads 5x further and a small object loses much of it (a sphere of radius
// 2.5 d came out 8 % dark against pbrt-v3's render).
class DisneyBSSRDF : public SeparableBSSRDF {
 public:
  static constexpr float kDistanceScale = 0.2f;
  DisneyBSSRDF(const Spectrum &R, const Spectrum &scatterDistance, const SurfaceInteraction &po, float eta,
               const Material *material, TransportMode mode)
      : SeparableBSSRDF(po, eta, material, mode), R(R), d(kDistanceScale * scatterDistance) {}
  Spectrum Sr(float r) const override;
  float Sample_Sr(int ch, float u) const override;
  float Pdf_Sr(int ch, float r) const override;
  Spectrum R, d;  // d: the profile's distance (0.2 x scatterdistance)
};

}  // namespace lsc
