#include "material/bxdf.h"

#include "math/warp.h"

namespace lsc {

bool Refract(const Vec3f &wi, const Vec3f &n, float eta, Vec3f *wt) {
  float cosThetaI = Dot(n, wi);
  float sin2ThetaI = std::max(0.f, 1.f - cosThetaI * cosThetaI);
  float sin2ThetaT = eta * eta * sin2ThetaI;
  if (sin2ThetaT >= 1) return false;  // total internal reflection
  float cosThetaT = std::sqrt(1 - sin2ThetaT);
  *wt = eta * -wi + (eta * cosThetaI - cosThetaT) * n;
  return true;
}

float FrDielectric(float cosThetaI, float etaI, float etaT) {
  cosThetaI = Clamp(cosThetaI, -1.f, 1.f);
  if (cosThetaI <= 0) {  // leaving the medium: swap indices
    std::swap(etaI, etaT);
    cosThetaI = std::abs(cosThetaI);
  }
  float sinThetaI = std::sqrt(std::max(0.f, 1 - cosThetaI * cosThetaI));
  float sinThetaT = etaI / etaT * sinThetaI;
  if (sinThetaT >= 1) return 1;
  float cosThetaT = std::sqrt(std::max(0.f, 1 - sinThetaT * sinThetaT));
  float rParl = ((etaT * cosThetaI) - (etaI * cosThetaT)) / ((etaT * cosThetaI) + (etaI * cosThetaT));
  float rPerp = ((etaI * cosThetaI) - (etaT * cosThetaT)) / ((etaI * cosThetaI) + (etaT * cosThetaT));
  return (rParl * rParl + rPerp * rPerp) / 2;
}

Spectrum FrConductor(float cosThetaI, const Spectrum &etai, const Spectrum &etat, const Spectrum &k) {
  cosThetaI = Clamp(cosThetaI, -1.f, 1.f);
  Spectrum eta = etat / etai, etak = k / etai;
  float cos2 = cosThetaI * cosThetaI, sin2 = 1 - cos2;
  Spectrum eta2 = eta * eta, etak2 = etak * etak;
  Spectrum t0 = eta2 - etak2 - Spectrum(sin2);
  Spectrum a2plusb2 = Sqrt(t0 * t0 + 4.f * eta2 * etak2);
  Spectrum t1 = a2plusb2 + Spectrum(cos2);
  Spectrum a = Sqrt(0.5f * (a2plusb2 + t0));
  Spectrum t2 = 2.f * cosThetaI * a;
  Spectrum Rs = (t1 - t2) / (t1 + t2);
  Spectrum t3 = cos2 * a2plusb2 + Spectrum(sin2 * sin2);
  Spectrum t4 = t2 * sin2;
  Spectrum Rp = Rs * (t3 - t4) / (t3 + t4);
  return 0.5f * (Rp + Rs);
}

float RoughnessToAlpha(float roughness) {
  roughness = std::max(roughness, 1e-3f);
  float x = std::log(roughness);
  return 1.62142f + 0.819955f * x + 0.1734f * x * x + 0.0171201f * x * x * x +
         0.000640711f * x * x * x * x;
}

// ---------------------------------------------------------------- Trowbridge-Reitz

float TrowbridgeReitz::D(const Vec3f &wh) const {
  float tan2Theta = Tan2Theta(wh);
  if (std::isinf(tan2Theta)) return 0.f;
  float cos4Theta = Cos2Theta(wh) * Cos2Theta(wh);
  float e = (Cos2Phi(wh) / (alphax * alphax) + Sin2Phi(wh) / (alphay * alphay)) * tan2Theta;
  return 1 / (Pi * alphax * alphay * cos4Theta * (1 + e) * (1 + e));
}

float TrowbridgeReitz::Lambda(const Vec3f &w) const {
  float absTanTheta = std::abs(TanTheta(w));
  if (std::isinf(absTanTheta)) return 0.f;
  float alpha = std::sqrt(Cos2Phi(w) * alphax * alphax + Sin2Phi(w) * alphay * alphay);
  float alpha2Tan2Theta = (alpha * absTanTheta) * (alpha * absTanTheta);
  return (-1 + std::sqrt(1.f + alpha2Tan2Theta)) / 2;
}

static void TrowbridgeReitzSample11(float cosTheta, float U1, float U2, float *slopeX, float *slopeY) {
  if (cosTheta > .9999f) {  // normal incidence
    float r = std::sqrt(U1 / (1 - U1)), phi = 6.28318530718f * U2;
    *slopeX = r * std::cos(phi);
    *slopeY = r * std::sin(phi);
    return;
  }
  float sinTheta = SafeSqrt(1 - cosTheta * cosTheta);
  float tanTheta = sinTheta / cosTheta;
  float a = 1 / tanTheta;
  float G1 = 2 / (1 + std::sqrt(1.f + 1.f / (a * a)));
  float A = 2 * U1 / G1 - 1;
  float tmp = 1.f / (A * A - 1.f);
  if (tmp > 1e10f) tmp = 1e10f;
  float B = tanTheta;
  float D = SafeSqrt(B * B * tmp * tmp - (A * A - B * B) * tmp);
  float slopeX1 = B * tmp - D, slopeX2 = B * tmp + D;
  *slopeX = (A < 0 || slopeX2 > 1.f / tanTheta) ? slopeX1 : slopeX2;
  float S;
  if (U2 > 0.5f) {
    S = 1.f;
    U2 = 2.f * (U2 - .5f);
  } else {
    S = -1.f;
    U2 = 2.f * (.5f - U2);
  }
  float z = (U2 * (U2 * (U2 * 0.27385f - 0.73369f) + 0.46341f)) /
            (U2 * (U2 * (U2 * 0.093073f + 0.309420f) - 1.000000f) + 0.597999f);
  *slopeY = S * z * std::sqrt(1.f + *slopeX * *slopeX);
}

static Vec3f TrowbridgeReitzSample(const Vec3f &wi, float alphaX, float alphaY, float U1, float U2) {
  Vec3f wiStretched = Normalize(Vec3f(alphaX * wi.x, alphaY * wi.y, wi.z));
  float slopeX, slopeY;
  TrowbridgeReitzSample11(CosTheta(wiStretched), U1, U2, &slopeX, &slopeY);
  float tmp = CosPhi(wiStretched) * slopeX - SinPhi(wiStretched) * slopeY;
  slopeY = SinPhi(wiStretched) * slopeX + CosPhi(wiStretched) * slopeY;
  slopeX = tmp;
  slopeX = alphaX * slopeX;
  slopeY = alphaY * slopeY;
  return Normalize(Vec3f(-slopeX, -slopeY, 1.f));
}

Vec3f TrowbridgeReitz::Sample_wh(const Vec3f &wo, Vec2f u) const {
  if (!sampleVisibleArea) {
    float cosTheta = 0, phi = (2 * Pi) * u.y;
    if (alphax == alphay) {
      float tanTheta2 = alphax * alphax * u.x / (1.0f - u.x);
      cosTheta = 1 / std::sqrt(1 + tanTheta2);
    } else {
      phi = std::atan(alphay / alphax * std::tan(2 * Pi * u.y + .5f * Pi));
      if (u.y > .5f) phi += Pi;
      float sinPhi = std::sin(phi), cosPhi = std::cos(phi);
      float alphax2 = alphax * alphax, alphay2 = alphay * alphay;
      float alpha2 = 1 / (cosPhi * cosPhi / alphax2 + sinPhi * sinPhi / alphay2);
      float tanTheta2 = alpha2 * u.x / (1 - u.x);
      cosTheta = 1 / std::sqrt(1 + tanTheta2);
    }
    float sinTheta = SafeSqrt(1 - cosTheta * cosTheta);
    Vec3f wh = SphericalDirection(sinTheta, cosTheta, phi);
    if (!SameHemisphere(wo, wh)) wh = -wh;
    return wh;
  }
  bool flip = wo.z < 0;
  Vec3f wh = TrowbridgeReitzSample(flip ? -wo : wo, alphax, alphay, u.x, u.y);
  return flip ? -wh : wh;
}

float TrowbridgeReitz::Pdf(const Vec3f &wo, const Vec3f &wh) const {
  if (sampleVisibleArea) return D(wh) * G1(wo) * AbsDot(wo, wh) / AbsCosTheta(wo);
  return D(wh) * AbsCosTheta(wh);
}

// ---------------------------------------------------------------- BxDFs

Spectrum BxDF::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  *wi = CosineSampleHemisphere(u);
  if (wo.z < 0) wi->z *= -1;
  *pdf = Pdf(wo, *wi);
  return f(wo, *wi);
}

float BxDF::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  return SameHemisphere(wo, wi) ? AbsCosTheta(wi) * InvPi : 0;
}

Spectrum LambertianTransmission::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  *wi = CosineSampleHemisphere(u);
  if (wo.z > 0) wi->z *= -1;
  *pdf = Pdf(wo, *wi);
  return f(wo, *wi);
}
float LambertianTransmission::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  return !SameHemisphere(wo, wi) ? AbsCosTheta(wi) * InvPi : 0;
}

OrenNayar::OrenNayar(const Spectrum &R, float sigmaDeg) : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), R(R) {
  float sigma = Radians(sigmaDeg), sigma2 = sigma * sigma;
  A = 1.f - (sigma2 / (2.f * (sigma2 + 0.33f)));
  B = 0.45f * sigma2 / (sigma2 + 0.09f);
}

Spectrum OrenNayar::f(const Vec3f &wo, const Vec3f &wi) const {
  float sinThetaI = SinTheta(wi), sinThetaO = SinTheta(wo);
  float maxCos = 0;
  if (sinThetaI > 1e-4f && sinThetaO > 1e-4f) {
    float sinPhiI = SinPhi(wi), cosPhiI = CosPhi(wi), sinPhiO = SinPhi(wo), cosPhiO = CosPhi(wo);
    maxCos = std::max(0.f, cosPhiI * cosPhiO + sinPhiI * sinPhiO);
  }
  float sinAlpha, tanBeta;
  if (AbsCosTheta(wi) > AbsCosTheta(wo)) {
    sinAlpha = sinThetaO;
    tanBeta = sinThetaI / AbsCosTheta(wi);
  } else {
    sinAlpha = sinThetaI;
    tanBeta = sinThetaO / AbsCosTheta(wo);
  }
  return R * InvPi * (A + B * maxCos * sinAlpha * tanBeta);
}

Spectrum SpecularReflection::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f, float *pdf, uint8_t *) const {
  *wi = Vec3f(-wo.x, -wo.y, wo.z);
  *pdf = 1;
  return fresnel.Evaluate(CosTheta(*wi)) * R / AbsCosTheta(*wi);
}

Spectrum SpecularTransmission::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f, float *pdf, uint8_t *) const {
  bool entering = CosTheta(wo) > 0;
  float etaI = entering ? etaA : etaB, etaT = entering ? etaB : etaA;
  if (!Refract(wo, FaceForward(Vec3f(0, 0, 1), wo), etaI / etaT, wi)) return Spectrum(0.f);
  *pdf = 1;
  Spectrum ft = T * (Spectrum(1.f) - fresnel.Evaluate(CosTheta(*wi)));
  if (mode == TransportMode::Radiance) ft *= (etaI * etaI) / (etaT * etaT);
  return ft / AbsCosTheta(*wi);
}

Spectrum FresnelSpecular::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const {
  float F = FrDielectric(CosTheta(wo), etaA, etaB);
  if (u.x < F) {
    *wi = Vec3f(-wo.x, -wo.y, wo.z);
    if (sampledType) *sampledType = BSDF_SPECULAR | BSDF_REFLECTION;
    *pdf = F;
    return F * R / AbsCosTheta(*wi);
  }
  bool entering = CosTheta(wo) > 0;
  float etaI = entering ? etaA : etaB, etaT = entering ? etaB : etaA;
  if (!Refract(wo, FaceForward(Vec3f(0, 0, 1), wo), etaI / etaT, wi)) return Spectrum(0.f);
  Spectrum ft = T * (1 - F);
  if (mode == TransportMode::Radiance) ft *= (etaI * etaI) / (etaT * etaT);
  if (sampledType) *sampledType = BSDF_SPECULAR | BSDF_TRANSMISSION;
  *pdf = 1 - F;
  return ft / AbsCosTheta(*wi);
}

Spectrum MicrofacetReflection::f(const Vec3f &wo, const Vec3f &wi) const {
  float cosThetaO = AbsCosTheta(wo), cosThetaI = AbsCosTheta(wi);
  Vec3f wh = wi + wo;
  if (cosThetaI == 0 || cosThetaO == 0) return Spectrum(0.f);
  if (wh.x == 0 && wh.y == 0 && wh.z == 0) return Spectrum(0.f);
  wh = Normalize(wh);
  Spectrum F = fresnel.Evaluate(Dot(wi, FaceForward(wh, Vec3f(0, 0, 1))));
  return R * distribution.D(wh) * distribution.G(wo, wi) * F / (4 * cosThetaI * cosThetaO);
}

Spectrum MicrofacetReflection::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  if (wo.z == 0) return Spectrum(0.f);
  Vec3f wh = distribution.Sample_wh(wo, u);
  if (Dot(wo, wh) < 0) return Spectrum(0.f);  // rare, numerical
  *wi = Reflect(wo, wh);
  if (!SameHemisphere(wo, *wi)) return Spectrum(0.f);
  *pdf = distribution.Pdf(wo, wh) / (4 * Dot(wo, wh));
  return f(wo, *wi);
}

float MicrofacetReflection::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  if (!SameHemisphere(wo, wi)) return 0;
  Vec3f wh = Normalize(wo + wi);
  return distribution.Pdf(wo, wh) / (4 * Dot(wo, wh));
}

Spectrum MicrofacetTransmission::f(const Vec3f &wo, const Vec3f &wi) const {
  if (SameHemisphere(wo, wi)) return Spectrum(0.f);
  float cosThetaO = CosTheta(wo), cosThetaI = CosTheta(wi);
  if (cosThetaI == 0 || cosThetaO == 0) return Spectrum(0.f);
  float eta = CosTheta(wo) > 0 ? (etaB / etaA) : (etaA / etaB);
  Vec3f wh = Normalize(wo + wi * eta);
  if (wh.z < 0) wh = -wh;
  if (Dot(wo, wh) * Dot(wi, wh) > 0) return Spectrum(0.f);
  Spectrum F = fresnel.Evaluate(Dot(wo, wh));
  float sqrtDenom = Dot(wo, wh) + eta * Dot(wi, wh);
  float factor = (mode == TransportMode::Radiance) ? (1 / eta) : 1;
  return (Spectrum(1.f) - F) * T *
         std::abs(distribution.D(wh) * distribution.G(wo, wi) * eta * eta * AbsDot(wi, wh) *
                  AbsDot(wo, wh) * factor * factor / (cosThetaI * cosThetaO * sqrtDenom * sqrtDenom));
}

Spectrum MicrofacetTransmission::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  if (wo.z == 0) return Spectrum(0.f);
  Vec3f wh = distribution.Sample_wh(wo, u);
  if (Dot(wo, wh) < 0) return Spectrum(0.f);
  float eta = CosTheta(wo) > 0 ? (etaA / etaB) : (etaB / etaA);
  if (!Refract(wo, wh, eta, wi)) return Spectrum(0.f);
  *pdf = Pdf(wo, *wi);
  return f(wo, *wi);
}

float MicrofacetTransmission::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  if (SameHemisphere(wo, wi)) return 0;
  float eta = CosTheta(wo) > 0 ? (etaB / etaA) : (etaA / etaB);
  Vec3f wh = Normalize(wo + wi * eta);
  if (Dot(wo, wh) * Dot(wi, wh) > 0) return 0;
  float sqrtDenom = Dot(wo, wh) + eta * Dot(wi, wh);
  float dwhDwi = std::abs((eta * eta * Dot(wi, wh)) / (sqrtDenom * sqrtDenom));
  return distribution.Pdf(wo, wh) * dwhDwi;
}

static inline float Pow5(float v) { return (v * v) * (v * v) * v; }

Spectrum FresnelBlend::f(const Vec3f &wo, const Vec3f &wi) const {
  Spectrum diffuse = (28.f / (23.f * Pi)) * Rd * (Spectrum(1.f) - Rs) *
                     (1 - Pow5(1 - .5f * AbsCosTheta(wi))) * (1 - Pow5(1 - .5f * AbsCosTheta(wo)));
  Vec3f wh = wi + wo;
  if (wh.x == 0 && wh.y == 0 && wh.z == 0) return Spectrum(0.f);
  wh = Normalize(wh);
  float cosD = Dot(wi, wh);
  Spectrum schlick = Rs + Pow5(1 - cosD) * (Spectrum(1.f) - Rs);
  Spectrum specular = distribution.D(wh) /
                      (4 * AbsDot(wi, wh) * std::max(AbsCosTheta(wi), AbsCosTheta(wo))) * schlick;
  return diffuse + specular;
}

Spectrum FresnelBlend::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f uOrig, float *pdf, uint8_t *) const {
  Vec2f u = uOrig;
  if (u.x < .5f) {
    u.x = std::min(2 * u.x, OneMinusEpsilon);
    *wi = CosineSampleHemisphere(u);
    if (wo.z < 0) wi->z *= -1;
  } else {
    u.x = std::min(2 * (u.x - .5f), OneMinusEpsilon);
    Vec3f wh = distribution.Sample_wh(wo, u);
    *wi = Reflect(wo, wh);
    if (!SameHemisphere(wo, *wi)) return Spectrum(0.f);
  }
  *pdf = Pdf(wo, *wi);
  return f(wo, *wi);
}

float FresnelBlend::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  if (!SameHemisphere(wo, wi)) return 0;
  Vec3f wh = Normalize(wo + wi);
  float whPdf = distribution.Pdf(wo, wh);
  return .5f * (AbsCosTheta(wi) * InvPi + whPdf / (4 * Dot(wo, wh)));
}

// ---------------------------------------------------------------- BSDF

int BSDF::NumComponents(uint8_t flags) const {
  int n = 0;
  for (int i = 0; i < nBxDFs; ++i)
    if (bxdfs[i]->MatchesFlags(flags)) ++n;
  return n;
}

Spectrum BSDF::f(const Vec3f &woW, const Vec3f &wiW, uint8_t flags) const {
  Vec3f wi = WorldToLocal(wiW), wo = WorldToLocal(woW);
  if (wo.z == 0) return Spectrum(0.f);
  bool reflect = Dot(wiW, ng) * Dot(woW, ng) > 0;
  Spectrum f(0.f);
  for (int i = 0; i < nBxDFs; ++i)
    if (bxdfs[i]->MatchesFlags(flags) &&
        ((reflect && (bxdfs[i]->type & BSDF_REFLECTION)) ||
         (!reflect && (bxdfs[i]->type & BSDF_TRANSMISSION))))
      f += bxdfs[i]->f(wo, wi);
  return f;
}

Spectrum BSDF::Sample_f(const Vec3f &woW, Vec3f *wiW, Vec2f u, float *pdf, uint8_t type,
                        uint8_t *sampledType) const {
  int matching = NumComponents(type);
  if (matching == 0) {
    *pdf = 0;
    if (sampledType) *sampledType = 0;
    return Spectrum(0.f);
  }
  int comp = std::min(int(std::floor(u.x * float(matching))), matching - 1);
  const BxDF *bxdf = nullptr;
  int count = comp;
  for (int i = 0; i < nBxDFs; ++i)
    if (bxdfs[i]->MatchesFlags(type) && count-- == 0) {
      bxdf = bxdfs[i];
      break;
    }
  Vec2f uRemapped(std::min(u.x * float(matching) - float(comp), OneMinusEpsilon), u.y);
  Vec3f wi, wo = WorldToLocal(woW);
  if (wo.z == 0) return Spectrum(0.f);
  *pdf = 0;
  uint8_t st = bxdf->type;
  Spectrum f = bxdf->Sample_f(wo, &wi, uRemapped, pdf, &st);
  if (sampledType) *sampledType = st;
  if (*pdf == 0) {
    if (sampledType) *sampledType = 0;
    return Spectrum(0.f);
  }
  *wiW = LocalToWorld(wi);
  bool specular = (bxdf->type & BSDF_SPECULAR) != 0;
  if (!specular && matching > 1)
    for (int i = 0; i < nBxDFs; ++i)
      if (bxdfs[i] != bxdf && bxdfs[i]->MatchesFlags(type)) *pdf += bxdfs[i]->Pdf(wo, wi);
  if (matching > 1) *pdf /= float(matching);
  if (!specular) {
    bool reflect = Dot(*wiW, ng) * Dot(woW, ng) > 0;
    f = Spectrum(0.f);
    for (int i = 0; i < nBxDFs; ++i)
      if (bxdfs[i]->MatchesFlags(type) &&
          ((reflect && (bxdfs[i]->type & BSDF_REFLECTION)) ||
           (!reflect && (bxdfs[i]->type & BSDF_TRANSMISSION))))
        f += bxdfs[i]->f(wo, wi);
  }
  return f;
}

float BSDF::Pdf(const Vec3f &woW, const Vec3f &wiW, uint8_t flags) const {
  if (nBxDFs == 0) return 0;
  Vec3f wo = WorldToLocal(woW), wi = WorldToLocal(wiW);
  if (wo.z == 0) return 0;
  float pdf = 0;
  int matching = 0;
  for (int i = 0; i < nBxDFs; ++i)
    if (bxdfs[i]->MatchesFlags(flags)) {
      ++matching;
      pdf += bxdfs[i]->Pdf(wo, wi);
    }
  return matching > 0 ? pdf / float(matching) : 0;
}

}  // namespace lsc
