// pbrt-v3's "subsurface" and "kdsubsurface" materials, WITHOUT a BSSRDF.
//
// lsc has no BSSRDF sampling in its integrators yet. These materials keep
// pbrt-v3's parameters, defaults and interface (specular or Trowbridge-Reitz
// dielectric reflection, Kr) and replace the light that pbrt-v3 sends into
// the medium (Kt) by a *local* diffuse lobe: the BSSRDF collapsed to its
// entry point,
//   f(wo, wi) = Kt (1 - Fr(wo)) Rd (1 - Fr(wi)) / (c pi),  c = 1 - 2 FM1(1/eta),
// which is pbrt-v3's SeparableBSSRDF (transmission chosen with probability
// 1 - Fr, spatial profile integrated to its total Rd, directional term Sw)
// without the spatial spread. Rd is the total diffuse reflectance of pbrt-v3's
// photon-beam-diffusion table (single + multiple scattering) for the
// medium's albedo, so a surface lit evenly over a few mean free paths looks
// as in pbrt-v3; translucency, light bleeding and the blur of detail are
// missing (visible when the mean free path is not small against the
// object). A warning says so once per material.
//
// Parameters (pbrt-v3): subsurface: "name" (measured media of Jensen et al.
// 2001 / Narasimhan et al. 2006), sigma_a, sigma_s (mm^-1, default whole
// milk), scale, eta 1.33, g 0, Kr 1, Kt 1, uroughness 0, vroughness 0,
// remaproughness, bumpmap. kdsubsurface: Kd 0.5, mfp 0.5, scale, eta 1.33,
// g 0, Kr, Kt, roughness, bumpmap.
#include <map>
#include <mutex>

#include "material/fourier_bxdf.h"  // CatmullRomWeights
#include "material/material.h"
#include "material/measured_media.h"
#include "math/warp.h"

namespace lsc {
namespace {

// ---------------------------------------------------------------- photon beam diffusion

float FresnelMoment1(float eta) {
  float eta2 = eta * eta, eta3 = eta2 * eta, eta4 = eta3 * eta, eta5 = eta4 * eta;
  if (eta < 1) return 0.45966f - 1.73965f * eta + 3.37668f * eta2 - 3.904945f * eta3 + 2.49277f * eta4 - 0.68441f * eta5;
  return -4.61686f + 11.1136f * eta - 10.4646f * eta2 + 5.11455f * eta3 - 1.27198f * eta4 + 0.12746f * eta5;
}

float FresnelMoment2(float eta) {
  float eta2 = eta * eta, eta3 = eta2 * eta, eta4 = eta3 * eta, eta5 = eta4 * eta;
  if (eta < 1) return 0.27614f - 0.87350f * eta + 1.12077f * eta2 - 0.65095f * eta3 + 0.07883f * eta4 + 0.04860f * eta5;
  float r = 1 / eta, r2 = r * r, r3 = r2 * r;
  return -547.033f + 45.3087f * r3 - 218.725f * r2 + 458.843f * r + 404.557f * eta - 189.519f * eta2 +
         54.9327f * eta3 - 9.00603f * eta4 + 0.63942f * eta5;
}

inline float PhaseHG(float cosTheta, float g) {
  float denom = 1 + g * g + 2 * g * cosTheta;
  return Inv4Pi * (1 - g * g) / (denom * std::sqrt(denom));
}

// Multiple scattering: dipole sources along the refracted beam (pbrt-v3's
// BeamDiffusionMS, Habel et al. 2013).
float BeamDiffusionMS(float sigma_s, float sigma_a, float g, float eta, float r) {
  const int nSamples = 100;
  float Ed = 0;
  float sigmap_s = sigma_s * (1 - g), sigmap_t = sigma_a + sigmap_s, rhop = sigmap_s / sigmap_t;
  float D_g = (2 * sigma_a + sigmap_s) / (3 * sigmap_t * sigmap_t);
  float sigma_tr = SafeSqrt(sigma_a / D_g);
  float fm1 = FresnelMoment1(eta), fm2 = FresnelMoment2(eta);
  float ze = -2 * D_g * (1 + 3 * fm2) / (1 - 2 * fm1);
  float cPhi = .25f * (1 - 2 * fm1), cE = .5f * (1 - 3 * fm2);
  for (int i = 0; i < nSamples; ++i) {
    float zr = -std::log(1 - (float(i) + .5f) / nSamples) / sigmap_t;
    float zv = -zr + 2 * ze;
    float dr = std::sqrt(r * r + zr * zr), dv = std::sqrt(r * r + zv * zv);
    float phiD = Inv4Pi / D_g * (std::exp(-sigma_tr * dr) / dr - std::exp(-sigma_tr * dv) / dv);
    float EDn = Inv4Pi * (zr * (1 + sigma_tr * dr) * std::exp(-sigma_tr * dr) / (dr * dr * dr) -
                          zv * (1 + sigma_tr * dv) * std::exp(-sigma_tr * dv) / (dv * dv * dv));
    float E = phiD * cPhi + EDn * cE;
    float kappa = 1 - std::exp(-2 * sigmap_t * (dr + zr));
    Ed += kappa * rhop * rhop * E;
  }
  return Ed / nSamples;
}

// Single scattering along the refracted beam (pbrt-v3's BeamDiffusionSS).
float BeamDiffusionSS(float sigma_s, float sigma_a, float g, float eta, float r) {
  float sigma_t = sigma_a + sigma_s, rho = sigma_s / sigma_t;
  float tCrit = r * SafeSqrt(eta * eta - 1);
  float Ess = 0;
  const int nSamples = 100;
  for (int i = 0; i < nSamples; ++i) {
    float ti = tCrit - std::log(1 - (float(i) + .5f) / nSamples) / sigma_t;
    float d = std::sqrt(r * r + ti * ti);
    float cosThetaO = ti / d;
    Ess += rho * std::exp(-sigma_t * (d + tCrit)) / (d * d) * PhaseHG(cosThetaO, g) *
           (1 - FrDielectric(-cosThetaO, 1, eta)) * std::abs(cosThetaO);
  }
  return Ess / nSamples;
}

// Total diffuse reflectance rho_eff(rho) of pbrt-v3's BSSRDFTable(100, 64)
// for (g, eta): the radial profile 2 pi r (SS + MS) integrated with the
// Catmull-Rom rule over pbrt-v3's radius samples.
struct EffectiveAlbedoTable {
  std::vector<float> rho, rhoEff;
  EffectiveAlbedoTable(float g, float eta) {
    const int nRho = 100, nRadius = 64;
    std::vector<float> radius(nRadius);
    radius[0] = 0;
    radius[1] = 2.5e-3f;
    for (int i = 2; i < nRadius; ++i) radius[size_t(i)] = radius[size_t(i - 1)] * 1.2f;
    rho.resize(nRho);
    rhoEff.resize(nRho);
    std::vector<float> profile(nRadius);
    for (int i = 0; i < nRho; ++i) {
      rho[size_t(i)] = (1 - std::exp(-8 * float(i) / float(nRho - 1))) / (1 - std::exp(-8.f));
      for (int j = 0; j < nRadius; ++j) {
        float p = rho[size_t(i)], r = radius[size_t(j)];
        profile[size_t(j)] = 2 * Pi * r * (BeamDiffusionSS(p, 1 - p, g, eta, r) + BeamDiffusionMS(p, 1 - p, g, eta, r));
      }
      // IntegrateCatmullRom
      float sum = 0;
      for (int k = 0; k < nRadius - 1; ++k) {
        float x0 = radius[size_t(k)], x1 = radius[size_t(k + 1)], f0 = profile[size_t(k)], f1 = profile[size_t(k + 1)];
        float width = x1 - x0;
        float d0 = k > 0 ? width * (f1 - profile[size_t(k - 1)]) / (x1 - radius[size_t(k - 1)]) : f1 - f0;
        float d1 = k + 2 < nRadius ? width * (profile[size_t(k + 2)] - f0) / (radius[size_t(k + 2)] - x0) : f1 - f0;
        sum += ((d0 - d1) * (1.f / 12.f) + (f0 + f1) * .5f) * width;
      }
      rhoEff[size_t(i)] = std::isfinite(sum) ? sum : 0.f;
    }
  }
  float Eval(float r) const {
    int offset;
    float w[4];
    r = Clamp(r, rho.front(), rho.back());
    if (!CatmullRomWeights(int(rho.size()), rho.data(), r, &offset, w)) return 0;
    float v = 0;
    for (int i = 0; i < 4; ++i)
      if (w[i] != 0) v += w[i] * rhoEff[size_t(offset + i)];
    return std::max(v, 0.f);
  }
  // Albedo whose rho_eff is Rd (pbrt-v3's SubsurfaceFromDiffuse inversion,
  // here by bisection on the monotone spline); clamped to the table range.
  float Invert(float Rd) const {
    float lo = 0, hi = 1;
    if (Rd <= Eval(lo)) return lo;
    if (Rd >= Eval(hi)) return hi;
    for (int i = 0; i < 40; ++i) {
      float mid = .5f * (lo + hi);
      (Eval(mid) < Rd ? lo : hi) = mid;
    }
    return .5f * (lo + hi);
  }
};

std::shared_ptr<const EffectiveAlbedoTable> GetTable(float g, float eta) {
  static std::mutex mutex;
  static std::map<std::pair<float, float>, std::shared_ptr<const EffectiveAlbedoTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto &t = cache[{g, eta}];
  if (!t) t = std::make_shared<EffectiveAlbedoTable>(g, eta);
  return t;
}

// ---------------------------------------------------------------- local lobe

class LocalSubsurface : public BxDF {
 public:
  LocalSubsurface(const Spectrum &weight, float eta)
      : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), weight(weight), eta(eta), c(1 - 2 * FresnelMoment1(1 / eta)) {}
  // Only light leaving on the outside (wo.z > 0): nothing ever enters the
  // medium in this model, so the inside of the interface sees only its
  // (totally internally) reflecting coat.
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override {
    if (wo.z <= 0 || !SameHemisphere(wo, wi)) return Spectrum(0.f);
    float to = 1 - FrDielectric(AbsCosTheta(wo), 1, eta), ti = 1 - FrDielectric(AbsCosTheta(wi), 1, eta);
    return weight * (to * ti / (c * Pi));
  }
  Spectrum weight;  // Kt * Rd
  float eta, c;
};

// ---------------------------------------------------------------- materials

class SubsurfaceFallbackMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kr, Kt;
  std::shared_ptr<FloatTexture> uRoughness, vRoughness, bump;
  bool remap = true;
  float eta = 1.33f;
  // Total diffuse reflectance at the shading point.
  virtual Spectrum Rd(const SurfaceInteraction &si) const = 0;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    Spectrum R = ClampZero(Kr->Evaluate(*si)), T = ClampZero(Kt->Evaluate(*si));
    float urough = uRoughness->Evaluate(*si), vrough = vRoughness->Evaluate(*si);
    si->bsdf = arena.New<BSDF>(*si, eta);
    if (R.IsBlack() && T.IsBlack()) return;
    bool isSpecular = urough == 0 && vrough == 0;
    if (!R.IsBlack()) {
      Fresnel fr = Fresnel::Dielectric(1.f, eta);
      if (isSpecular) {
        si->bsdf->Add(arena.New<SpecularReflection>(R, fr));
      } else {
        if (remap) {
          urough = RoughnessToAlpha(urough);
          vrough = RoughnessToAlpha(vrough);
        }
        si->bsdf->Add(arena.New<MicrofacetReflection>(R, TrowbridgeReitz{urough, vrough}, fr));
      }
    }
    Spectrum w = T * Rd(*si);
    if (!w.IsBlack()) si->bsdf->Add(arena.New<LocalSubsurface>(w, eta));
  }
};

class SubsurfaceMaterial : public SubsurfaceFallbackMaterial {
 public:
  std::shared_ptr<SpectrumTexture> sigma_a, sigma_s;
  float scale = 1;
  std::shared_ptr<const EffectiveAlbedoTable> table;
  Spectrum Rd(const SurfaceInteraction &si) const override {
    // scale only sets the spatial extent, which the local lobe ignores.
    Spectrum sa = ClampZero(sigma_a->Evaluate(si)), ss = ClampZero(sigma_s->Evaluate(si)), out;
    for (int c = 0; c < 3; ++c) {
      float st = sa[c] + ss[c];
      out[c] = st > 0 ? table->Eval(ss[c] / st) : 0.f;
    }
    return out;
  }
};

class KdSubsurfaceMaterial : public SubsurfaceFallbackMaterial {
 public:
  std::shared_ptr<SpectrumTexture> Kd, mfp;
  std::shared_ptr<const EffectiveAlbedoTable> table;
  Spectrum Rd(const SurfaceInteraction &si) const override {
    // pbrt-v3 inverts the table so that rho_eff = Kd (within its range).
    Spectrum kd = ClampZero(Kd->Evaluate(si)), out;
    for (int c = 0; c < 3; ++c) out[c] = table->Eval(table->Invert(kd[c]));
    return out;
  }
};

void ReadInterface(SubsurfaceFallbackMaterial *m, const TextureParams &tp) {
  m->Kr = tp.GetSpectrumTexture("Kr", Spectrum(1.f));
  m->Kt = tp.GetSpectrumTexture("Kt", Spectrum(1.f));
  m->uRoughness = tp.GetFloatTexture("uroughness", 0.f);
  m->vRoughness = tp.GetFloatTexture("vroughness", 0.f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  m->eta = tp.GetFloat("eta", 1.33f);
  if (!(m->eta > 1.f) || !std::isfinite(m->eta)) {
    tp.Warning("subsurface: \"eta\" must be > 1 for the diffusion model; using 1.33");
    m->eta = 1.33f;
  }
}

std::shared_ptr<Material> CreateSubsurface(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<SubsurfaceMaterial>();
  Spectrum sa(.0011f, .0024f, .014f), ss(2.55f, 3.21f, 3.77f);  // whole milk, mm^-1
  std::string name = tp.GetString("name", "");
  float g = tp.GetFloat("g", 0.f);
  if (!name.empty()) {
    if (!GetMediumScatteringProperties(name, &sa, &ss))
      tp.Warning("subsurface: named medium \"" + name + "\" not found; using the defaults");
    else
      g = 0;  // the database holds reduced scattering coefficients
  }
  m->scale = tp.GetFloat("scale", 1.f);
  m->sigma_a = tp.GetSpectrumTexture("sigma_a", sa);
  m->sigma_s = tp.GetSpectrumTexture("sigma_s", ss);
  ReadInterface(m.get(), tp);
  m->table = GetTable(Clamp(g, -0.99f, 0.99f), m->eta);
  tp.Warning("subsurface scattering is not supported yet: \"subsurface\" is rendered as a dielectric coat over a "
             "diffuse base with the medium's total diffuse reflectance (no translucency or light bleeding)");
  return m;
}

std::shared_ptr<Material> CreateKdSubsurface(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<KdSubsurfaceMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(.5f));
  m->mfp = tp.GetSpectrumTexture("mfp", Spectrum(.5f));
  tp.GetFloat("scale", 1.f);
  float g = tp.GetFloat("g", 0.f);
  ReadInterface(m.get(), tp);
  m->table = GetTable(Clamp(g, -0.99f, 0.99f), m->eta);
  tp.Warning("subsurface scattering is not supported yet: \"kdsubsurface\" is rendered as a dielectric coat over a "
             "diffuse base of reflectance Kd (no translucency or light bleeding)");
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "subsurface", CreateSubsurface);
LSC_REGISTER_PLUGIN(MaterialRegistry, "kdsubsurface", CreateKdSubsurface);

}  // namespace
}  // namespace lsc
