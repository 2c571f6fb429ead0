// pbrt-v3's "uber" material: diffuse + glossy (Trowbridge-Reitz, dielectric
// Fresnel) + specular reflection + specular transmission, all scaled by
// "opacity"; the rest (1 - opacity) passes straight through (a specular
// transmission with eta 1), as pbrt-v3's UberMaterial.
// Parameters and defaults: Kd 0.25, Ks 0.25, Kr 0, Kt 0, roughness 0.1,
// uroughness (overrides roughness), vroughness (default: the u value), eta (or index) 1.5,
// opacity 1, bumpmap, remaproughness true.
#include "material/material.h"

namespace lsc {
namespace {

class UberMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kd, Ks, Kr, Kt, opacity;
  std::shared_ptr<FloatTexture> roughness, uRoughness, vRoughness, eta, bump;
  bool remap = true;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool) const override {
    if (bump) Bump(*bump, si);
    float e = eta->Evaluate(*si);
    Spectrum op = ClampZero(opacity->Evaluate(*si));
    Spectrum t = ClampZero(Spectrum(1.f) - op);
    if (!t.IsBlack()) {
      si->bsdf = arena.New<BSDF>(*si, 1.f);
      si->bsdf->Add(arena.New<SpecularTransmission>(t, 1.f, 1.f, mode));
    } else {
      si->bsdf = arena.New<BSDF>(*si, e);
    }
    Spectrum kd = op * ClampZero(Kd->Evaluate(*si));
    if (!kd.IsBlack()) si->bsdf->Add(arena.New<LambertianReflection>(kd));
    Spectrum ks = op * ClampZero(Ks->Evaluate(*si));
    if (!ks.IsBlack()) {
      float ru = uRoughness ? uRoughness->Evaluate(*si) : roughness->Evaluate(*si);
      float rv = vRoughness ? vRoughness->Evaluate(*si) : ru;  // pbrt-v3: v defaults to u
      if (remap) {
        ru = RoughnessToAlpha(ru);
        rv = RoughnessToAlpha(rv);
      }
      si->bsdf->Add(arena.New<MicrofacetReflection>(ks, TrowbridgeReitz{ru, rv}, Fresnel::Dielectric(1.f, e)));
    }
    Spectrum kr = op * ClampZero(Kr->Evaluate(*si));
    if (!kr.IsBlack()) si->bsdf->Add(arena.New<SpecularReflection>(kr, Fresnel::Dielectric(1.f, e)));
    Spectrum kt = op * ClampZero(Kt->Evaluate(*si));
    if (!kt.IsBlack()) si->bsdf->Add(arena.New<SpecularTransmission>(kt, 1.f, e, mode));
  }
};

std::shared_ptr<Material> CreateUber(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<UberMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(0.25f));
  m->Ks = tp.GetSpectrumTexture("Ks", Spectrum(0.25f));
  m->Kr = tp.GetSpectrumTexture("Kr", Spectrum(0.f));
  m->Kt = tp.GetSpectrumTexture("Kt", Spectrum(0.f));
  m->roughness = tp.GetFloatTexture("roughness", .1f);
  m->uRoughness = tp.GetFloatTextureOrNull("uroughness");
  m->vRoughness = tp.GetFloatTextureOrNull("vroughness");
  m->eta = tp.GetFloatTextureOrNull("eta");
  if (!m->eta) m->eta = tp.GetFloatTexture("index", 1.5f);
  m->opacity = tp.GetSpectrumTexture("opacity", Spectrum(1.f));
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "uber", CreateUber);

}  // namespace
}  // namespace lsc
