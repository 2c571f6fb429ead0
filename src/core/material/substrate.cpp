// pbrt-v3's "substrate" material: Ashikhmin-Shirley FresnelBlend of a
// diffuse base under a glossy coat. Parameters and defaults: Kd 0.5, Ks 0.5,
// uroughness 0.1, vroughness 0.1, bumpmap, remaproughness true.
#include "material/material.h"

namespace lsc {
namespace {

class SubstrateMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kd, Ks;
  std::shared_ptr<FloatTexture> uRoughness, vRoughness, bump;
  bool remap = true;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    Spectrum d = ClampZero(Kd->Evaluate(*si)), s = ClampZero(Ks->Evaluate(*si));
    float ru = uRoughness->Evaluate(*si), rv = vRoughness->Evaluate(*si);
    if (d.IsBlack() && s.IsBlack()) return;
    if (remap) {
      ru = RoughnessToAlpha(ru);
      rv = RoughnessToAlpha(rv);
    }
    si->bsdf->Add(arena.New<FresnelBlend>(d, s, TrowbridgeReitz{ru, rv}));
  }
};

std::shared_ptr<Material> CreateSubstrate(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<SubstrateMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(.5f));
  m->Ks = tp.GetSpectrumTexture("Ks", Spectrum(.5f));
  m->uRoughness = tp.GetFloatTexture("uroughness", .1f);
  m->vRoughness = tp.GetFloatTexture("vroughness", .1f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "substrate", CreateSubstrate);

}  // namespace
}  // namespace lsc
