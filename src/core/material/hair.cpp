// pbrt-v3's "hair" material and HairBSDF. Parameters and defaults: sigma_a,
// or color, or eumelanin/pheomelanin (in that order of precedence; default
// eumelanin 1.3: brown hair), eta 1.55, beta_m 0.3, beta_n 0.3, alpha 2
// (degrees). The offset across the fibre is h = -1 + 2 v (curve shapes give
// v across their width).
#include <numeric>

#include "material/hair_bxdf.h"
#include "material/material.h"
#include "math/warp.h"

namespace lsc {

namespace {

constexpr float SqrtPiOver8 = 0.626657069f;

inline float I0(float x) {
  // Series sum_i x^(2i) / (4^i (i!)^2), 10 terms.
  float val = 0, x2i = 1;
  int64_t ifact = 1, i4 = 1;
  for (int i = 0; i < 10; ++i) {
    if (i > 1) ifact *= i;
    val += x2i / (float(i4) * Sqr(float(ifact)));
    x2i *= x * x;
    i4 *= 4;
  }
  return val;
}

inline float LogI0(float x) {
  if (x > 12) return x + 0.5f * (-std::log(2 * Pi) + std::log(1 / x) + 1 / (8 * x));
  return std::log(I0(x));
}

// Longitudinal scattering (d'Eon et al.), in log space for small variance.
float Mp(float cosThetaI, float cosThetaO, float sinThetaI, float sinThetaO, float v) {
  float a = cosThetaI * cosThetaO / v, b = sinThetaI * sinThetaO / v;
  return (v <= .1f) ? std::exp(LogI0(a) - b - 1 / v + 0.6931f + std::log(1 / (2 * v)))
                    : (std::exp(-b) * I0(a)) / (std::sinh(1 / v) * 2 * v);
}

std::array<Spectrum, HairBSDF::pMax + 1> Ap(float cosThetaO, float eta, float h, const Spectrum &T) {
  constexpr int pMax = HairBSDF::pMax;
  std::array<Spectrum, pMax + 1> ap;
  float cosGammaO = SafeSqrt(1 - h * h);
  float cosTheta = cosThetaO * cosGammaO;
  float f = FrDielectric(cosTheta, 1.f, eta);
  ap[0] = Spectrum(f);
  ap[1] = Sqr(1 - f) * T;
  for (int p = 2; p < pMax; ++p) ap[size_t(p)] = ap[size_t(p - 1)] * T * f;
  // Remaining orders as a geometric series.
  Spectrum denom = Spectrum(1.f) - T * f;
  ap[pMax] = ap[pMax - 1] * f * T / denom;
  return ap;
}

inline float Phi(int p, float gammaO, float gammaT) { return 2 * float(p) * gammaT - 2 * gammaO + float(p) * Pi; }

inline float Logistic(float x, float s) {
  x = std::abs(x);
  return std::exp(-x / s) / (s * Sqr(1 + std::exp(-x / s)));
}
inline float LogisticCDF(float x, float s) { return 1 / (1 + std::exp(-x / s)); }
inline float TrimmedLogistic(float x, float s, float a, float b) {
  return Logistic(x, s) / (LogisticCDF(b, s) - LogisticCDF(a, s));
}

inline float Np(float phi, int p, float s, float gammaO, float gammaT) {
  float dphi = phi - Phi(p, gammaO, gammaT);
  if (!std::isfinite(dphi)) return 0;
  dphi = std::remainder(dphi, 2 * Pi);  // to [-pi, pi]
  return TrimmedLogistic(dphi, s, -Pi, Pi);
}

float SampleTrimmedLogistic(float u, float s, float a, float b) {
  float k = LogisticCDF(b, s) - LogisticCDF(a, s);
  float x = -s * std::log(1 / (u * k + LogisticCDF(a, s)) - 1);
  return Clamp(x, a, b);
}

// Two samples from one by de-interleaving the bits of its 32-bit fixed
// point representation (pbrt-v3's DemuxFloat).
inline uint32_t Compact1By1(uint32_t x) {
  x &= 0x55555555;
  x = (x ^ (x >> 1)) & 0x33333333;
  x = (x ^ (x >> 2)) & 0x0f0f0f0f;
  x = (x ^ (x >> 4)) & 0x00ff00ff;
  x = (x ^ (x >> 8)) & 0x0000ffff;
  return x;
}
inline Vec2f DemuxFloat(float f) {
  uint64_t v = uint64_t(double(f) * double(1ull << 32));
  uint32_t bits0 = Compact1By1(uint32_t(v)), bits1 = Compact1By1(uint32_t(v >> 1));
  return {float(bits0) / float(1 << 16), float(bits1) / float(1 << 16)};
}

template <int n>
inline float Pow(float v) {
  float r = 1;
  for (int i = 0; i < n; ++i) r *= v;
  return r;
}

}  // namespace

HairBSDF::HairBSDF(float h, float eta, const Spectrum &sigma_a, float beta_m, float beta_n, float alpha)
    : BxDF(BSDF_GLOSSY | BSDF_REFLECTION | BSDF_TRANSMISSION),
      h(Clamp(h, -1.f, 1.f)),
      gammaO(SafeASin(h)),
      eta(eta),
      sigma_a(sigma_a),
      beta_m(Clamp(beta_m, 0.f, 1.f)),
      beta_n(Clamp(beta_n, 0.f, 1.f)) {
  v[0] = Sqr(0.726f * this->beta_m + 0.812f * Sqr(this->beta_m) + 3.7f * Pow<20>(this->beta_m));
  v[1] = .25f * v[0];
  v[2] = 4 * v[0];
  for (int p = 3; p <= pMax; ++p) v[p] = v[2];
  s = SqrtPiOver8 * (0.265f * this->beta_n + 1.194f * Sqr(this->beta_n) + 5.372f * Pow<22>(this->beta_n));
  sin2kAlpha[0] = std::sin(alpha);
  cos2kAlpha[0] = SafeSqrt(1 - Sqr(sin2kAlpha[0]));
  for (int i = 1; i < 3; ++i) {
    sin2kAlpha[i] = 2 * cos2kAlpha[i - 1] * sin2kAlpha[i - 1];
    cos2kAlpha[i] = Sqr(cos2kAlpha[i - 1]) - Sqr(sin2kAlpha[i - 1]);
  }
}

namespace {
// sin/cos of theta_i rotated by the scale tilt for lobe p (R: -2 alpha,
// TT: +alpha, TRT: +4 alpha; in f()/Pdf() direction).
inline void TiltForLobe(int p, float sinThetaI, float cosThetaI, const float *s2k, const float *c2k, float *sinOut,
                        float *cosOut) {
  if (p == 0) {
    *sinOut = sinThetaI * c2k[1] + cosThetaI * s2k[1];
    *cosOut = cosThetaI * c2k[1] - sinThetaI * s2k[1];
  } else if (p == 1) {
    *sinOut = sinThetaI * c2k[0] - cosThetaI * s2k[0];
    *cosOut = cosThetaI * c2k[0] + sinThetaI * s2k[0];
  } else if (p == 2) {
    *sinOut = sinThetaI * c2k[2] - cosThetaI * s2k[2];
    *cosOut = cosThetaI * c2k[2] + sinThetaI * s2k[2];
  } else {
    *sinOut = sinThetaI;
    *cosOut = cosThetaI;
  }
  *cosOut = std::abs(*cosOut);  // out-of-range cos after the tilt
}
}  // namespace

Spectrum HairBSDF::f(const Vec3f &wo, const Vec3f &wi) const {
  float sinThetaO = wo.x, cosThetaO = SafeSqrt(1 - Sqr(sinThetaO));
  float phiO = std::atan2(wo.z, wo.y);
  float sinThetaI = wi.x, cosThetaI = SafeSqrt(1 - Sqr(sinThetaI));
  float phiI = std::atan2(wi.z, wi.y);
  float sinThetaT = sinThetaO / eta, cosThetaT = SafeSqrt(1 - Sqr(sinThetaT));
  float etap = std::sqrt(eta * eta - Sqr(sinThetaO)) / cosThetaO;
  float sinGammaT = h / etap, cosGammaT = SafeSqrt(1 - Sqr(sinGammaT));
  float gammaT = SafeASin(sinGammaT);
  Spectrum T = Exp(-sigma_a * (2 * cosGammaT / cosThetaT));
  float phi = phiI - phiO;
  auto ap = Ap(cosThetaO, eta, h, T);
  Spectrum fsum(0.f);
  for (int p = 0; p < pMax; ++p) {
    float sinThetaIp, cosThetaIp;
    TiltForLobe(p, sinThetaI, cosThetaI, sin2kAlpha, cos2kAlpha, &sinThetaIp, &cosThetaIp);
    fsum += Mp(cosThetaIp, cosThetaO, sinThetaIp, sinThetaO, v[p]) * ap[size_t(p)] * Np(phi, p, s, gammaO, gammaT);
  }
  fsum += Mp(cosThetaI, cosThetaO, sinThetaI, sinThetaO, v[pMax]) * ap[pMax] / (2.f * Pi);
  if (AbsCosTheta(wi) > 0) fsum = fsum / AbsCosTheta(wi);
  if (fsum.HasNaN() || !std::isfinite(fsum.r + fsum.g + fsum.b)) return Spectrum(0.f);
  return fsum;
}

std::array<float, HairBSDF::pMax + 1> HairBSDF::ComputeApPdf(float cosThetaO) const {
  float sinThetaO = SafeSqrt(1 - cosThetaO * cosThetaO);
  float sinThetaT = sinThetaO / eta, cosThetaT = SafeSqrt(1 - Sqr(sinThetaT));
  float etap = std::sqrt(eta * eta - Sqr(sinThetaO)) / cosThetaO;
  float sinGammaT = h / etap, cosGammaT = SafeSqrt(1 - Sqr(sinGammaT));
  Spectrum T = Exp(-sigma_a * (2 * cosGammaT / cosThetaT));
  auto ap = Ap(cosThetaO, eta, h, T);
  std::array<float, pMax + 1> apPdf;
  float sumY = 0;
  for (const Spectrum &a : ap) sumY += a.Luminance();
  for (int i = 0; i <= pMax; ++i) apPdf[size_t(i)] = sumY > 0 ? ap[size_t(i)].Luminance() / sumY : 0.f;
  return apPdf;
}

Spectrum HairBSDF::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u2, float *pdf, uint8_t *) const {
  float sinThetaO = wo.x, cosThetaO = SafeSqrt(1 - Sqr(sinThetaO));
  float phiO = std::atan2(wo.z, wo.y);
  Vec2f u[2] = {DemuxFloat(u2.x), DemuxFloat(u2.y)};
  auto apPdf = ComputeApPdf(cosThetaO);
  int p;
  for (p = 0; p < pMax; ++p) {
    if (u[0].x < apPdf[size_t(p)]) break;
    u[0].x -= apPdf[size_t(p)];
  }
  // Sample Mp for theta_i.
  u[1].x = std::max(u[1].x, 1e-5f);
  float cosTheta = 1 + v[p] * std::log(u[1].x + (1 - u[1].x) * std::exp(-2 / v[p]));
  float sinTheta = SafeSqrt(1 - Sqr(cosTheta));
  float cosPhi = std::cos(2 * Pi * u[1].y);
  float sinThetaI = -cosTheta * sinThetaO + sinTheta * cosPhi * cosThetaO;
  float cosThetaI = SafeSqrt(1 - Sqr(sinThetaI));
  // Undo the scale tilt of lobe p (opposite rotation to TiltForLobe).
  float sinThetaIp = sinThetaI, cosThetaIp = cosThetaI;
  if (p == 0) {
    sinThetaIp = sinThetaI * cos2kAlpha[1] - cosThetaI * sin2kAlpha[1];
    cosThetaIp = cosThetaI * cos2kAlpha[1] + sinThetaI * sin2kAlpha[1];
  } else if (p == 1) {
    sinThetaIp = sinThetaI * cos2kAlpha[0] + cosThetaI * sin2kAlpha[0];
    cosThetaIp = cosThetaI * cos2kAlpha[0] - sinThetaI * sin2kAlpha[0];
  } else if (p == 2) {
    sinThetaIp = sinThetaI * cos2kAlpha[2] + cosThetaI * sin2kAlpha[2];
    cosThetaIp = cosThetaI * cos2kAlpha[2] - sinThetaI * sin2kAlpha[2];
  }
  sinThetaI = sinThetaIp;
  cosThetaI = cosThetaIp;
  // Sample Np for the azimuth difference.
  float etap = std::sqrt(eta * eta - Sqr(sinThetaO)) / cosThetaO;
  float gammaT = SafeASin(h / etap);
  float dphi = (p < pMax) ? Phi(p, gammaO, gammaT) + SampleTrimmedLogistic(u[0].y, s, -Pi, Pi) : 2 * Pi * u[0].y;
  float phiI = phiO + dphi;
  *wi = Vec3f(sinThetaI, cosThetaI * std::cos(phiI), cosThetaI * std::sin(phiI));
  // The pdf of the sampled direction (sum over lobes, as Pdf()).
  float pd = 0;
  for (int q = 0; q < pMax; ++q) {
    float sIp, cIp;
    TiltForLobe(q, sinThetaI, cosThetaI, sin2kAlpha, cos2kAlpha, &sIp, &cIp);
    pd += Mp(cIp, cosThetaO, sIp, sinThetaO, v[q]) * apPdf[size_t(q)] * Np(dphi, q, s, gammaO, gammaT);
  }
  pd += Mp(cosThetaI, cosThetaO, sinThetaI, sinThetaO, v[pMax]) * apPdf[pMax] * (1 / (2 * Pi));
  *pdf = std::isfinite(pd) ? pd : 0.f;
  return f(wo, *wi);
}

float HairBSDF::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  float sinThetaO = wo.x, cosThetaO = SafeSqrt(1 - Sqr(sinThetaO));
  float phiO = std::atan2(wo.z, wo.y);
  float sinThetaI = wi.x, cosThetaI = SafeSqrt(1 - Sqr(sinThetaI));
  float phiI = std::atan2(wi.z, wi.y);
  float etap = std::sqrt(eta * eta - Sqr(sinThetaO)) / cosThetaO;
  float gammaT = SafeASin(h / etap);
  auto apPdf = ComputeApPdf(cosThetaO);
  float phi = phiI - phiO, pd = 0;
  for (int p = 0; p < pMax; ++p) {
    float sIp, cIp;
    TiltForLobe(p, sinThetaI, cosThetaI, sin2kAlpha, cos2kAlpha, &sIp, &cIp);
    pd += Mp(cIp, cosThetaO, sIp, sinThetaO, v[p]) * apPdf[size_t(p)] * Np(phi, p, s, gammaO, gammaT);
  }
  pd += Mp(cosThetaI, cosThetaO, sinThetaI, sinThetaO, v[pMax]) * apPdf[pMax] * (1 / (2 * Pi));
  return std::isfinite(pd) ? pd : 0.f;
}

Spectrum HairBSDF::SigmaAFromConcentration(float ce, float cp) {
  const float eumelaninSigmaA[3] = {0.419f, 0.697f, 1.37f};
  const float pheomelaninSigmaA[3] = {0.187f, 0.4f, 1.05f};
  return {ce * eumelaninSigmaA[0] + cp * pheomelaninSigmaA[0], ce * eumelaninSigmaA[1] + cp * pheomelaninSigmaA[1],
          ce * eumelaninSigmaA[2] + cp * pheomelaninSigmaA[2]};
}

Spectrum HairBSDF::SigmaAFromReflectance(const Spectrum &c, float beta_n) {
  float d = 5.969f - 0.215f * beta_n + 2.532f * Sqr(beta_n) - 10.73f * Pow<3>(beta_n) + 5.574f * Pow<4>(beta_n) +
            0.245f * Pow<5>(beta_n);
  Spectrum sa;
  for (int i = 0; i < 3; ++i) sa[i] = Sqr(std::log(std::max(c[i], 1e-6f)) / d);
  return sa;
}

// ---------------------------------------------------------------- material

namespace {

class HairMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> sigma_a, color;
  std::shared_ptr<FloatTexture> eumelanin, pheomelanin, eta, beta_m, beta_n, alpha;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    float bm = beta_m->Evaluate(*si), bn = beta_n->Evaluate(*si);
    float a = Radians(alpha->Evaluate(*si));
    float e = eta->Evaluate(*si);
    si->bsdf = arena.New<BSDF>(*si, e);
    Spectrum sig;
    if (sigma_a) sig = ClampZero(sigma_a->Evaluate(*si));
    else if (color) sig = HairBSDF::SigmaAFromReflectance(ClampZero(color->Evaluate(*si)), bn);
    else
      sig = HairBSDF::SigmaAFromConcentration(std::max(0.f, eumelanin ? eumelanin->Evaluate(*si) : 0.f),
                                              std::max(0.f, pheomelanin ? pheomelanin->Evaluate(*si) : 0.f));
    float h = -1 + 2 * si->uv.y;
    si->bsdf->Add(arena.New<HairBSDF>(h, e, sig, bm, bn, a));
  }
};

std::shared_ptr<Material> CreateHair(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<HairMaterial>();
  m->sigma_a = tp.GetSpectrumTextureOrNull("sigma_a");
  m->color = tp.GetSpectrumTextureOrNull("color");
  m->eumelanin = tp.GetFloatTextureOrNull("eumelanin");
  m->pheomelanin = tp.GetFloatTextureOrNull("pheomelanin");
  if (m->sigma_a) {
    if (m->color) tp.Warning("hair: ignoring \"color\" since \"sigma_a\" was provided");
    if (m->eumelanin) tp.Warning("hair: ignoring \"eumelanin\" since \"sigma_a\" was provided");
    if (m->pheomelanin) tp.Warning("hair: ignoring \"pheomelanin\" since \"sigma_a\" was provided");
    m->color = nullptr;
  } else if (m->color) {
    if (m->eumelanin) tp.Warning("hair: ignoring \"eumelanin\" since \"color\" was provided");
    if (m->pheomelanin) tp.Warning("hair: ignoring \"pheomelanin\" since \"color\" was provided");
  } else if (!m->eumelanin && !m->pheomelanin) {
    // Default: brown hair.
    m->sigma_a = std::make_shared<ConstantTexture<Spectrum>>(HairBSDF::SigmaAFromConcentration(1.3f, 0.f));
  }
  m->eta = tp.GetFloatTexture("eta", 1.55f);
  m->beta_m = tp.GetFloatTexture("beta_m", 0.3f);
  m->beta_n = tp.GetFloatTexture("beta_n", 0.3f);
  m->alpha = tp.GetFloatTexture("alpha", 2.f);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "hair", CreateHair);

}  // namespace
}  // namespace lsc
