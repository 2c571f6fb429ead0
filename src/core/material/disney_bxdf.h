// The lobes of pbrt-v3's Disney BSDF (Burley 2012/2015 as implemented in
// pbrt-v3's materials/disney.cpp): Fresnel-modified diffuse, the
// Hanrahan-Krueger-like "fake subsurface" lobe for thin surfaces,
// retro-reflection, sheen, GTR1 clearcoat, and the Trowbridge-Reitz
// specular reflection/transmission with the separable Smith masking term
// G = G1(wo) G1(wi) and the metallic/dielectric blended Fresnel.
#pragma once
#include "material/bxdf.h"
#include "math/warp.h"

namespace lsc {

// (1 - cos)^5 clamped: the Schlick Fresnel weight.
inline float SchlickWeight(float cosTheta) {
  float m = Clamp(1 - cosTheta, 0.f, 1.f);
  return (m * m) * (m * m) * m;
}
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

// Metallic blend of a dielectric Fresnel (eta) and Schlick's approximation
// with normal-incidence reflectance R0.
struct DisneyFresnel {
  Spectrum R0;
  float metallic, eta;
  Spectrum Evaluate(float cosI) const;
};

// Microfacet reflection with Disney's Fresnel and separable masking.
class DisneySpecularReflection : public BxDF {
 public:
  DisneySpecularReflection(const Spectrum &R, const TrowbridgeReitz &d, const DisneyFresnel &fr)
      : BxDF(BSDF_REFLECTION | BSDF_GLOSSY), R(R), distribution(d), fresnel(fr) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
  TrowbridgeReitz distribution;
  DisneyFresnel fresnel;
};

// Walter et al. microfacet transmission with separable masking (pbrt-v3
// uses Disney's distribution for the non-thin BTDF).
class DisneySpecularTransmission : public BxDF {
 public:
  DisneySpecularTransmission(const Spectrum &T, const TrowbridgeReitz &d, float etaA, float etaB, TransportMode mode)
      : BxDF(BSDF_TRANSMISSION | BSDF_GLOSSY), T(T), distribution(d), etaA(etaA), etaB(etaB), mode(mode) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum T;
  TrowbridgeReitz distribution;
  float etaA, etaB;
  TransportMode mode;
};

// Separable Smith masking-shadowing used by the two lobes above.
inline float DisneyG(const TrowbridgeReitz &d, const Vec3f &wo, const Vec3f &wi) { return d.G1(wo) * d.G1(wi); }

}  // namespace lsc
