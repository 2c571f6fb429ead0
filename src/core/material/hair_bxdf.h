// pbrt-v3's HairBSDF (Chiang et al. 2016 hair model as in pbrt-v3 chapter
// 9.9 of the 3rd edition): longitudinal scattering Mp, attenuation Ap and
// azimuthal scattering Np for R, TT, TRT and a residual term, with scale tilt
// alpha. The local frame is the curve's: x along the fibre (dpdu), y/z
// around it; h in [-1, 1] is the offset across the fibre width.
#pragma once
#include <array>

#include "material/bxdf.h"

namespace lsc {

class HairBSDF : public BxDF {
 public:
  static constexpr int pMax = 3;
  // h: offset across the fibre in [-1, 1]; beta_m, beta_n: longitudinal and
  // azimuthal roughness in [0, 1]; alpha: scale tilt in RADIANS.
  HairBSDF(float h, float eta, const Spectrum &sigma_a, float beta_m, float beta_n, float alpha);
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;

  // Absorption coefficient from melanin concentrations (pbrt-v3's constants).
  static Spectrum SigmaAFromConcentration(float ce, float cp);
  // Absorption coefficient giving roughly the reflectance c for beta_n.
  static Spectrum SigmaAFromReflectance(const Spectrum &c, float beta_n);

 private:
  std::array<float, pMax + 1> ComputeApPdf(float cosThetaO) const;
  float h, gammaO, eta;
  Spectrum sigma_a;
  float beta_m, beta_n;
  float v[pMax + 1];
  float s;
  float sin2kAlpha[3], cos2kAlpha[3];
};

}  // namespace lsc
