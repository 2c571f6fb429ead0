// pbrt-v3's basic materials: matte, plastic, mirror, glass, metal, and the
// "none"/"" interface. Parameter names and defaults follow pbrt-v3.
#include "material/material.h"

namespace lsc {

void Material::Bump(const FloatTexture &d, SurfaceInteraction *si) {
  SurfaceInteraction siEval = *si;
  float du = .5f * (std::abs(si->dudx) + std::abs(si->dudy));
  if (du == 0) du = .0005f;
  siEval.p = si->p + du * si->shading.dpdu;
  siEval.uv = si->uv + Vec2f(du, 0.f);
  siEval.n = Normalize(Cross(si->shading.dpdu, si->shading.dpdv) + du * si->dndu);
  float uDisplace = d.Evaluate(siEval);
  float dv = .5f * (std::abs(si->dvdx) + std::abs(si->dvdy));
  if (dv == 0) dv = .0005f;
  siEval.p = si->p + dv * si->shading.dpdv;
  siEval.uv = si->uv + Vec2f(0.f, dv);
  siEval.n = Normalize(Cross(si->shading.dpdu, si->shading.dpdv) + dv * si->dndv);
  float vDisplace = d.Evaluate(siEval);
  float displace = d.Evaluate(*si);
  Vec3f dpdu = si->shading.dpdu + (uDisplace - displace) / du * si->shading.n + displace * si->shading.dndu;
  Vec3f dpdv = si->shading.dpdv + (vDisplace - displace) / dv * si->shading.n + displace * si->shading.dndv;
  si->SetShadingGeometry(dpdu, dpdv, si->shading.dndu, si->shading.dndv, false);
}

namespace {

inline Spectrum ClampSpectrum(const Spectrum &s) { return ClampZero(s); }

class MatteMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kd;
  std::shared_ptr<FloatTexture> sigma, bump;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    Spectrum r = ClampSpectrum(Kd->Evaluate(*si));
    float sig = Clamp(sigma->Evaluate(*si), 0.f, 90.f);
    if (!r.IsBlack()) {
      if (sig == 0) si->bsdf->Add(arena.New<LambertianReflection>(r));
      else si->bsdf->Add(arena.New<OrenNayar>(r, sig));
    }
  }
};
std::shared_ptr<Material> CreateMatte(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<MatteMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(0.5f));
  m->sigma = tp.GetFloatTexture("sigma", 0.f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  return m;
}

class PlasticMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kd, Ks;
  std::shared_ptr<FloatTexture> roughness, bump;
  bool remap = true;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    Spectrum kd = ClampSpectrum(Kd->Evaluate(*si));
    if (!kd.IsBlack()) si->bsdf->Add(arena.New<LambertianReflection>(kd));
    Spectrum ks = ClampSpectrum(Ks->Evaluate(*si));
    if (!ks.IsBlack()) {
      float rough = roughness->Evaluate(*si);
      if (remap) rough = RoughnessToAlpha(rough);
      si->bsdf->Add(arena.New<MicrofacetReflection>(ks, TrowbridgeReitz{rough, rough}, Fresnel::Dielectric(1.5f, 1.f)));
    }
  }
};
std::shared_ptr<Material> CreatePlastic(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<PlasticMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(0.25f));
  m->Ks = tp.GetSpectrumTexture("Ks", Spectrum(0.25f));
  m->roughness = tp.GetFloatTexture("roughness", .1f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

class MirrorMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kr;
  std::shared_ptr<FloatTexture> bump;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    Spectrum R = ClampSpectrum(Kr->Evaluate(*si));
    if (!R.IsBlack()) si->bsdf->Add(arena.New<SpecularReflection>(R, Fresnel::NoOp()));
  }
};
std::shared_ptr<Material> CreateMirror(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<MirrorMaterial>();
  m->Kr = tp.GetSpectrumTexture("Kr", Spectrum(0.9f));
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  return m;
}

}  // namespace

void AddDielectricInterface(BSDF *bsdf, MemoryArena &arena, const Spectrum &R, const Spectrum &T, float eta,
                            float urough, float vrough, bool remapRoughness, TransportMode mode,
                            bool allowMultipleLobes) {
  if (R.IsBlack() && T.IsBlack()) return;
  bool isSpecular = urough == 0 && vrough == 0;
  if (isSpecular && allowMultipleLobes) {
    bsdf->Add(arena.New<FresnelSpecular>(R, T, 1.f, eta, mode));
    return;
  }
  if (remapRoughness) {
    urough = RoughnessToAlpha(urough);
    vrough = RoughnessToAlpha(vrough);
  }
  TrowbridgeReitz distrib{urough, vrough};
  if (!R.IsBlack()) {
    Fresnel fr = Fresnel::Dielectric(1.f, eta);
    if (isSpecular) bsdf->Add(arena.New<SpecularReflection>(R, fr));
    else bsdf->Add(arena.New<MicrofacetReflection>(R, distrib, fr));
  }
  if (!T.IsBlack()) {
    if (isSpecular) bsdf->Add(arena.New<SpecularTransmission>(T, 1.f, eta, mode));
    else bsdf->Add(arena.New<MicrofacetTransmission>(T, distrib, 1.f, eta, mode));
  }
}

namespace {

class GlassMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kr, Kt;
  std::shared_ptr<FloatTexture> uRoughness, vRoughness, index, bump;
  bool remap = true;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool allowMultipleLobes) const override {
    if (bump) Bump(*bump, si);
    float eta = index->Evaluate(*si);
    float urough = uRoughness->Evaluate(*si), vrough = vRoughness->Evaluate(*si);
    Spectrum R = ClampSpectrum(Kr->Evaluate(*si)), T = ClampSpectrum(Kt->Evaluate(*si));
    si->bsdf = arena.New<BSDF>(*si, eta);
    AddDielectricInterface(si->bsdf, arena, R, T, eta, urough, vrough, remap, mode, allowMultipleLobes);
  }
};
std::shared_ptr<Material> CreateGlass(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<GlassMaterial>();
  m->Kr = tp.GetSpectrumTexture("Kr", Spectrum(1.f));
  m->Kt = tp.GetSpectrumTexture("Kt", Spectrum(1.f));
  m->index = tp.GetFloatTextureOrNull("eta");
  if (!m->index) m->index = tp.GetFloatTexture("index", 1.5f);
  m->uRoughness = tp.GetFloatTexture("uroughness", 0.f);
  m->vRoughness = tp.GetFloatTexture("vroughness", 0.f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

// pbrt-v3's default metal is copper; these are its CopperN / CopperK sampled
// spectra converted to RGB the way pbrt-v3's RGBSpectrum build does.
constexpr Spectrum CopperEta(0.200438f, 0.924033f, 1.10221f);
constexpr Spectrum CopperK(3.91295f, 2.45285f, 2.14219f);

class MetalMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> eta, k;
  std::shared_ptr<FloatTexture> roughness, uRoughness, vRoughness, bump;
  bool remap = true;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    float uRough = uRoughness ? uRoughness->Evaluate(*si) : roughness->Evaluate(*si);
    float vRough = vRoughness ? vRoughness->Evaluate(*si) : roughness->Evaluate(*si);
    if (remap) {
      uRough = RoughnessToAlpha(uRough);
      vRough = RoughnessToAlpha(vRough);
    }
    Fresnel fr = Fresnel::Conductor(Spectrum(1.f), eta->Evaluate(*si), k->Evaluate(*si));
    si->bsdf->Add(arena.New<MicrofacetReflection>(Spectrum(1.f), TrowbridgeReitz{uRough, vRough}, fr));
  }
};
std::shared_ptr<Material> CreateMetal(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<MetalMaterial>();
  m->eta = tp.GetSpectrumTexture("eta", CopperEta);
  m->k = tp.GetSpectrumTexture("k", CopperK);
  m->roughness = tp.GetFloatTexture("roughness", .01f);
  m->uRoughness = tp.GetFloatTextureOrNull("uroughness");
  m->vRoughness = tp.GetFloatTextureOrNull("vroughness");
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

std::shared_ptr<Material> CreateNone(const MaterialEntity &, const TextureParams &) { return nullptr; }

LSC_REGISTER_PLUGIN(MaterialRegistry, "matte", CreateMatte);
LSC_REGISTER_PLUGIN(MaterialRegistry, "plastic", CreatePlastic);
LSC_REGISTER_PLUGIN(MaterialRegistry, "mirror", CreateMirror);
LSC_REGISTER_PLUGIN(MaterialRegistry, "glass", CreateGlass);
LSC_REGISTER_PLUGIN(MaterialRegistry, "metal", CreateMetal);
LSC_REGISTER_PLUGIN(MaterialRegistry, "none", CreateNone);
LSC_REGISTER_PLUGIN(MaterialRegistry, "", CreateNone);

}  // namespace
}  // namespace lsc
