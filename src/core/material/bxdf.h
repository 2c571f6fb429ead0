// BxDFs and the BSDF that combines them, with pbrt-v3's models and sampling
// so that images match pbrt-v3's estimator for estimator.
//
// BxDFs work in the local shading frame (z = shading normal). All are
// allocated from a MemoryArena per camera sample (never destroyed, so keep
// them trivially destructible: no owning members).
//
// Adding a BxDF: derive from BxDF, implement f(); override Sample_f()/Pdf()
// when cosine-hemisphere sampling is not a good match. Specular BxDFs return
// 0 from f() and Pdf() and a delta-weighted value from Sample_f().
#pragma once
#include "geometry/interaction.h"
#include "spectrum/spectrum.h"

namespace lsc {

enum BxDFType : uint8_t {
  BSDF_REFLECTION = 1 << 0,
  BSDF_TRANSMISSION = 1 << 1,
  BSDF_DIFFUSE = 1 << 2,
  BSDF_GLOSSY = 1 << 3,
  BSDF_SPECULAR = 1 << 4,
  BSDF_ALL = BSDF_DIFFUSE | BSDF_GLOSSY | BSDF_SPECULAR | BSDF_REFLECTION | BSDF_TRANSMISSION,
};

enum class TransportMode : uint8_t { Radiance, Importance };

// Shading-frame trigonometry.
inline float CosTheta(const Vec3f &w) { return w.z; }
inline float Cos2Theta(const Vec3f &w) { return w.z * w.z; }
inline float AbsCosTheta(const Vec3f &w) { return std::abs(w.z); }
inline float Sin2Theta(const Vec3f &w) { return std::max(0.f, 1.f - Cos2Theta(w)); }
inline float SinTheta(const Vec3f &w) { return std::sqrt(Sin2Theta(w)); }
inline float TanTheta(const Vec3f &w) { return SinTheta(w) / CosTheta(w); }
inline float Tan2Theta(const Vec3f &w) { return Sin2Theta(w) / Cos2Theta(w); }
inline float CosPhi(const Vec3f &w) {
  float s = SinTheta(w);
  return s == 0 ? 1 : Clamp(w.x / s, -1.f, 1.f);
}
inline float SinPhi(const Vec3f &w) {
  float s = SinTheta(w);
  return s == 0 ? 0 : Clamp(w.y / s, -1.f, 1.f);
}
inline float Cos2Phi(const Vec3f &w) { return CosPhi(w) * CosPhi(w); }
inline float Sin2Phi(const Vec3f &w) { return SinPhi(w) * SinPhi(w); }
inline bool SameHemisphere(const Vec3f &w, const Vec3f &wp) { return w.z * wp.z > 0; }
inline Vec3f Reflect(const Vec3f &wo, const Vec3f &n) { return -wo + 2 * Dot(wo, n) * n; }
// Refracts wi about n (same side as wi) with relative IOR eta = etaI/etaT.
bool Refract(const Vec3f &wi, const Vec3f &n, float eta, Vec3f *wt);

float FrDielectric(float cosThetaI, float etaI, float etaT);
Spectrum FrConductor(float cosThetaI, const Spectrum &etaI, const Spectrum &etaT, const Spectrum &k);

// (1 - cos)^5 clamped to [0, 1]: the weight of Schlick's Fresnel approximation.
inline float SchlickWeight(float cosTheta) {
  float m = Clamp(1 - cosTheta, 0.f, 1.f);
  return (m * m) * (m * m) * m;
}
// Schlick's approximation with normal-incidence reflectance R0.
inline Spectrum FrSchlick(const Spectrum &R0, float cosTheta) {
  return R0 + SchlickWeight(cosTheta) * (Spectrum(1.f) - R0);
}

// Fresnel term as a small value type (no virtual dispatch, arena-friendly).
struct Fresnel {
  enum class Kind : uint8_t { NoOp, Dielectric, Conductor, Disney } kind = Kind::NoOp;
  float etaI = 1, etaT = 1;            // dielectric (Disney: etaT = eta)
  Spectrum cEtaI{1}, cEtaT{1}, cK{0};  // conductor
  Spectrum r0{0};                      // Disney: Schlick's normal-incidence reflectance
  float metallic = 0;                  // Disney: blend dielectric (0) -> Schlick (1)
  static Fresnel NoOp() { return {}; }
  static Fresnel Dielectric(float etaI, float etaT) {
    Fresnel f;
    f.kind = Kind::Dielectric; f.etaI = etaI; f.etaT = etaT;
    return f;
  }
  static Fresnel Conductor(const Spectrum &etaI, const Spectrum &etaT, const Spectrum &k) {
    Fresnel f;
    f.kind = Kind::Conductor; f.cEtaI = etaI; f.cEtaT = etaT; f.cK = k;
    return f;
  }
  // pbrt-v3's DisneyFresnel: the metallic blend of a dielectric interface
  // (1 | eta) and Schlick's approximation with reflectance R0.
  static Fresnel Disney(const Spectrum &R0, float metallic, float eta) {
    Fresnel f;
    f.kind = Kind::Disney; f.etaI = 1; f.etaT = eta; f.r0 = R0; f.metallic = metallic;
    return f;
  }
  Spectrum Evaluate(float cosThetaI) const {
    switch (kind) {
      case Kind::Dielectric: return Spectrum(FrDielectric(cosThetaI, etaI, etaT));
      case Kind::Conductor: return FrConductor(std::abs(cosThetaI), cEtaI, cEtaT, cK);
      case Kind::Disney:
        return (1 - metallic) * Spectrum(FrDielectric(cosThetaI, 1.f, etaT)) + metallic * FrSchlick(r0, cosThetaI);
      default: return Spectrum(1.f);
    }
  }
};

// pbrt-v3's roughness remapping for Trowbridge-Reitz.
float RoughnessToAlpha(float roughness);

// Trowbridge-Reitz (GGX) distribution, sampling visible normals (pbrt-v3 default).
struct TrowbridgeReitz {
  float alphax = 0, alphay = 0;
  bool sampleVisibleArea = true;
  // Masking-shadowing G = G1(wo) G1(wi) instead of the height-correlated
  // Smith form (pbrt-v3's DisneyMicrofacetDistribution). Sampling and Pdf
  // do not depend on it (they use G1 only).
  bool separableMasking = false;
  float D(const Vec3f &wh) const;
  float Lambda(const Vec3f &w) const;
  float G1(const Vec3f &w) const { return 1 / (1 + Lambda(w)); }
  float G(const Vec3f &wo, const Vec3f &wi) const {
    return separableMasking ? G1(wo) * G1(wi) : 1 / (1 + Lambda(wo) + Lambda(wi));
  }
  Vec3f Sample_wh(const Vec3f &wo, Vec2f u) const;
  float Pdf(const Vec3f &wo, const Vec3f &wh) const;
};

class BxDF {
 public:
  explicit BxDF(uint8_t type) : type(type) {}
  bool MatchesFlags(uint8_t t) const { return (type & t) == type; }
  virtual Spectrum f(const Vec3f &wo, const Vec3f &wi) const = 0;
  // Samples wi given wo and u in [0,1)^2; *sampledType may be narrowed by
  // BxDFs with several lobes (FresnelSpecular).
  virtual Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const;
  virtual float Pdf(const Vec3f &wo, const Vec3f &wi) const;
  const uint8_t type;
};

class LambertianReflection : public BxDF {
 public:
  explicit LambertianReflection(const Spectrum &R) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R) {}
  Spectrum f(const Vec3f &, const Vec3f &) const override { return R * InvPi; }
  Spectrum R;
};

class LambertianTransmission : public BxDF {
 public:
  explicit LambertianTransmission(const Spectrum &T) : BxDF(BSDF_TRANSMISSION | BSDF_DIFFUSE), T(T) {}
  Spectrum f(const Vec3f &, const Vec3f &) const override { return T * InvPi; }
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum T;
};

class OrenNayar : public BxDF {
 public:
  OrenNayar(const Spectrum &R, float sigmaDeg);
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
  float A, B;
};

class SpecularReflection : public BxDF {
 public:
  SpecularReflection(const Spectrum &R, const Fresnel &fr)
      : BxDF(BSDF_REFLECTION | BSDF_SPECULAR), R(R), fresnel(fr) {}
  Spectrum f(const Vec3f &, const Vec3f &) const override { return Spectrum(0.f); }
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &, const Vec3f &) const override { return 0; }
  Spectrum R;
  Fresnel fresnel;
};

class SpecularTransmission : public BxDF {
 public:
  SpecularTransmission(const Spectrum &T, float etaA, float etaB, TransportMode mode)
      : BxDF(BSDF_TRANSMISSION | BSDF_SPECULAR), T(T), etaA(etaA), etaB(etaB),
        fresnel(Fresnel::Dielectric(etaA, etaB)), mode(mode) {}
  Spectrum f(const Vec3f &, const Vec3f &) const override { return Spectrum(0.f); }
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &, const Vec3f &) const override { return 0; }
  Spectrum T;
  float etaA, etaB;
  Fresnel fresnel;
  TransportMode mode;
};

// Smooth dielectric: chooses reflection or transmission by the Fresnel term.
class FresnelSpecular : public BxDF {
 public:
  FresnelSpecular(const Spectrum &R, const Spectrum &T, float etaA, float etaB, TransportMode mode)
      : BxDF(BSDF_REFLECTION | BSDF_TRANSMISSION | BSDF_SPECULAR), R(R), T(T), etaA(etaA),
        etaB(etaB), mode(mode) {}
  Spectrum f(const Vec3f &, const Vec3f &) const override { return Spectrum(0.f); }
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &, const Vec3f &) const override { return 0; }
  Spectrum R, T;
  float etaA, etaB;
  TransportMode mode;
};

class MicrofacetReflection : public BxDF {
 public:
  MicrofacetReflection(const Spectrum &R, const TrowbridgeReitz &d, const Fresnel &fr)
      : BxDF(BSDF_REFLECTION | BSDF_GLOSSY), R(R), distribution(d), fresnel(fr) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum R;
  TrowbridgeReitz distribution;
  Fresnel fresnel;
};

class MicrofacetTransmission : public BxDF {
 public:
  MicrofacetTransmission(const Spectrum &T, const TrowbridgeReitz &d, float etaA, float etaB,
                         TransportMode mode)
      : BxDF(BSDF_TRANSMISSION | BSDF_GLOSSY), T(T), distribution(d), etaA(etaA), etaB(etaB),
        fresnel(Fresnel::Dielectric(etaA, etaB)), mode(mode) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum T;
  TrowbridgeReitz distribution;
  float etaA, etaB;
  Fresnel fresnel;
  TransportMode mode;
};

// Ashikhmin-Shirley diffuse/glossy blend (pbrt-v3's substrate material).
class FresnelBlend : public BxDF {
 public:
  FresnelBlend(const Spectrum &Rd, const Spectrum &Rs, const TrowbridgeReitz &d)
      : BxDF(BSDF_REFLECTION | BSDF_GLOSSY), Rd(Rd), Rs(Rs), distribution(d) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Rd, Rs;
  TrowbridgeReitz distribution;
};

// Wraps another BxDF and scales it (mix material, uber opacity).
class ScaledBxDF : public BxDF {
 public:
  ScaledBxDF(const BxDF *bxdf, const Spectrum &scale) : BxDF(bxdf->type), bxdf(bxdf), scale(scale) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override { return scale * bxdf->f(wo, wi); }
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override {
    return scale * bxdf->Sample_f(wo, wi, u, pdf, sampledType);
  }
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override { return bxdf->Pdf(wo, wi); }
  const BxDF *bxdf;
  Spectrum scale;
};

// The BSDF at a surface point: up to MaxBxDFs lobes in the shading frame.
class BSDF {
 public:
  BSDF(const SurfaceInteraction &si, float eta = 1)
      : eta(eta), ns(si.shading.n), ng(si.n), ss(Normalize(si.shading.dpdu)), ts(Cross(ns, ss)) {}
  void Add(const BxDF *b) {
    if (nBxDFs < MaxBxDFs) bxdfs[nBxDFs++] = b;
  }
  int NumComponents(uint8_t flags = BSDF_ALL) const;
  Vec3f WorldToLocal(const Vec3f &v) const { return {Dot(v, ss), Dot(v, ts), Dot(v, ns)}; }
  Vec3f LocalToWorld(const Vec3f &v) const {
    return {ss.x * v.x + ts.x * v.y + ns.x * v.z, ss.y * v.x + ts.y * v.y + ns.y * v.z,
            ss.z * v.x + ts.z * v.y + ns.z * v.z};
  }
  Spectrum f(const Vec3f &woW, const Vec3f &wiW, uint8_t flags = BSDF_ALL) const;
  Spectrum Sample_f(const Vec3f &woW, Vec3f *wiW, Vec2f u, float *pdf, uint8_t type = BSDF_ALL,
                    uint8_t *sampledType = nullptr) const;
  float Pdf(const Vec3f &woW, const Vec3f &wiW, uint8_t flags = BSDF_ALL) const;

  static constexpr int MaxBxDFs = 8;
  const float eta;
  const Vec3f ns, ng, ss, ts;
  int nBxDFs = 0;
  const BxDF *bxdfs[MaxBxDFs] = {};
};

}  // namespace lsc
