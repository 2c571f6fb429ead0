#include "material/disney_bxdf.h"

#include "math/warp.h"

namespace lsc {

namespace {
inline bool HalfVector(const Vec3f &wo, const Vec3f &wi, Vec3f *wh) {
  Vec3f h = wi + wo;
  if (h.x == 0 && h.y == 0 && h.z == 0) return false;
  *wh = Normalize(h);
  return true;
}

// Generalised Trowbridge-Reitz with gamma = 1 (clearcoat's distribution).
inline float GTR1(float cosTheta, float alpha) {
  float alpha2 = alpha * alpha;
  return (alpha2 - 1) / (Pi * std::log(alpha2) * (1 + (alpha2 - 1) * cosTheta * cosTheta));
}

// Smith G1 for GGX in Walter's form (clearcoat's fixed alpha = 0.25).
inline float SmithGGGX(float cosTheta, float alpha) {
  float alpha2 = alpha * alpha, cosTheta2 = cosTheta * cosTheta;
  return 1 / (cosTheta + std::sqrt(alpha2 + cosTheta2 - alpha2 * cosTheta2));
}
}  // namespace

Spectrum DisneyDiffuse::f(const Vec3f &wo, const Vec3f &wi) const {
  float Fo = SchlickWeight(AbsCosTheta(wo)), Fi = SchlickWeight(AbsCosTheta(wi));
  // Diffuse Fresnel: 1 at normal incidence, 0.5 at grazing (Burley 2015, eq. 4).
  return R * InvPi * (1 - Fo / 2) * (1 - Fi / 2);
}

Spectrum DisneyFakeSS::f(const Vec3f &wo, const Vec3f &wi) const {
  Vec3f wh;
  if (!HalfVector(wo, wi, &wh)) return Spectrum(0.f);
  float cosThetaD = Dot(wi, wh);
  float Fss90 = cosThetaD * cosThetaD * roughness;  // flattens retro-reflection with roughness
  float Fo = SchlickWeight(AbsCosTheta(wo)), Fi = SchlickWeight(AbsCosTheta(wi));
  float Fss = Lerp(Fo, 1.f, Fss90) * Lerp(Fi, 1.f, Fss90);
  // 1.25 roughly preserves albedo.
  float ss = 1.25f * (Fss * (1 / (AbsCosTheta(wo) + AbsCosTheta(wi)) - .5f) + .5f);
  return R * InvPi * ss;
}

Spectrum DisneyRetro::f(const Vec3f &wo, const Vec3f &wi) const {
  Vec3f wh;
  if (!HalfVector(wo, wi, &wh)) return Spectrum(0.f);
  float cosThetaD = Dot(wi, wh);
  float Fo = SchlickWeight(AbsCosTheta(wo)), Fi = SchlickWeight(AbsCosTheta(wi));
  float Rr = 2 * roughness * cosThetaD * cosThetaD;
  return R * InvPi * Rr * (Fo + Fi + Fo * Fi * (Rr - 1));
}

Spectrum DisneySheen::f(const Vec3f &wo, const Vec3f &wi) const {
  Vec3f wh;
  if (!HalfVector(wo, wi, &wh)) return Spectrum(0.f);
  return R * SchlickWeight(Dot(wi, wh));
}

Spectrum DisneyClearcoat::f(const Vec3f &wo, const Vec3f &wi) const {
  Vec3f wh;
  if (!HalfVector(wo, wi, &wh)) return Spectrum(0.f);
  // Fixed ior 1.5 (F0 = 0.04), GTR1 distribution, masking with alpha 0.25
  // (pbrt-v3's final version: alpha is the remapped gloss, factor 1/4).
  float Dr = GTR1(AbsCosTheta(wh), alpha);
  float Fr = Lerp(SchlickWeight(Dot(wo, wh)), .04f, 1.f);
  float Gr = SmithGGGX(AbsCosTheta(wo), .25f) * SmithGGGX(AbsCosTheta(wi), .25f);
  return Spectrum(weight * Gr * Fr * Dr / 4);
}

Spectrum DisneyClearcoat::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  if (wo.z == 0) return Spectrum(0.f);
  // Samples wh exactly from GTR1(alpha) (times cos theta_h).
  float alpha2 = alpha * alpha;
  float cosTheta = std::sqrt(std::max(0.f, (1 - std::pow(alpha2, 1 - u.x)) / (1 - alpha2)));
  float sinTheta = SafeSqrt(1 - cosTheta * cosTheta);
  float phi = 2 * Pi * u.y;
  Vec3f wh = SphericalDirection(sinTheta, cosTheta, phi);
  if (!SameHemisphere(wo, wh)) wh = -wh;
  *wi = Reflect(wo, wh);
  if (!SameHemisphere(wo, *wi)) return Spectrum(0.f);
  *pdf = Pdf(wo, *wi);
  return f(wo, *wi);
}

float DisneyClearcoat::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  if (!SameHemisphere(wo, wi)) return 0;
  Vec3f wh;
  if (!HalfVector(wo, wi, &wh)) return 0;
  float Dr = GTR1(AbsCosTheta(wh), alpha);
  return Dr * AbsCosTheta(wh) / (4 * Dot(wo, wh));
}

Spectrum DisneyBSSRDF::Sr(float r) const {
  r = std::max(r, 1e-6f);  // the profile is singular (integrably) at r = 0
  Spectrum out;
  for (int c = 0; c < 3; ++c)
    out[c] = d[c] > 0 ? R[c] * (std::exp(-r / d[c]) + std::exp(-r / (3 * d[c]))) / (8 * Pi * d[c] * r) : 0.f;
  return out;
}

float DisneyBSSRDF::Sample_Sr(int ch, float u) const {
  // The two exponentials carry 1/4 and 3/4 of the profile; each has the
  // per-area density e^(-r/s) / (2 pi s r) with the radial CDF 1 - e^(-r/s).
  if (u < .25f) {
    u = std::min(u * 4, OneMinusEpsilon);
    return d[ch] * std::log(1 / (1 - u));
  }
  u = std::min((u - .25f) / .75f, OneMinusEpsilon);
  return 3 * d[ch] * std::log(1 / (1 - u));
}

float DisneyBSSRDF::Pdf_Sr(int ch, float r) const {
  if (!(d[ch] > 0)) return 0;
  r = std::max(r, 1e-6f);
  return .25f * std::exp(-r / d[ch]) / (2 * Pi * d[ch] * r) + .75f * std::exp(-r / (3 * d[ch])) / (6 * Pi * d[ch] * r);
}

}  // namespace lsc
