// pbrt-v3's "translucent" material: diffuse and glossy lobes, each both
// reflected (weight "reflect") and transmitted (weight "transmit"), with a
// fixed interface eta of 1.5. Parameters and defaults: Kd 0.25, Ks 0.25,
// reflect 0.5, transmit 0.5, roughness 0.1, bumpmap, remaproughness true.
#include "material/material.h"

namespace lsc {
namespace {

class TranslucentMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kd, Ks, reflect, transmit;
  std::shared_ptr<FloatTexture> roughness, bump;
  bool remap = true;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool) const override {
    const float eta = 1.5f;
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si, eta);
    Spectrum r = ClampZero(reflect->Evaluate(*si)), t = ClampZero(transmit->Evaluate(*si));
    if (r.IsBlack() && t.IsBlack()) return;
    Spectrum kd = ClampZero(Kd->Evaluate(*si));
    if (!kd.IsBlack()) {
      if (!r.IsBlack()) si->bsdf->Add(arena.New<LambertianReflection>(r * kd));
      if (!t.IsBlack()) si->bsdf->Add(arena.New<LambertianTransmission>(t * kd));
    }
    Spectrum ks = ClampZero(Ks->Evaluate(*si));
    if (!ks.IsBlack()) {
      float rough = roughness->Evaluate(*si);
      if (remap) rough = RoughnessToAlpha(rough);
      TrowbridgeReitz distrib{rough, rough};
      if (!r.IsBlack())
        si->bsdf->Add(arena.New<MicrofacetReflection>(r * ks, distrib, Fresnel::Dielectric(1.f, eta)));
      if (!t.IsBlack()) si->bsdf->Add(arena.New<MicrofacetTransmission>(t * ks, distrib, 1.f, eta, mode));
    }
  }
};

std::shared_ptr<Material> CreateTranslucent(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<TranslucentMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(.25f));
  m->Ks = tp.GetSpectrumTexture("Ks", Spectrum(.25f));
  m->reflect = tp.GetSpectrumTexture("reflect", Spectrum(.5f));
  m->transmit = tp.GetSpectrumTexture("transmit", Spectrum(.5f));
  m->roughness = tp.GetFloatTexture("roughness", .1f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "translucent", CreateTranslucent);

}  // namespace
}  // namespace lsc
