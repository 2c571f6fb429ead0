// pbrt-v3's "mix" material: NOT a stochastic choice. Both named materials
// build their BSDFs at the shading point and the result holds every lobe of
// the first scaled by "amount" and every lobe of the second scaled by
// (1 - amount) (pbrt-v3's MixMaterial with ScaledBxDF). The shading frame,
// eta and bump mapping are the first material's, as in pbrt-v3.
// Parameters: "string namedmaterial1", "string namedmaterial2" (resolved by
// the parser into MaterialEntity::namedMaterial1/2) and the spectrum
// texture "amount" (default 0.5).
#include "material/material.h"
#include "scene/build_context.h"

namespace lsc {
namespace {

class MixMaterial : public Material {
 public:
  // nullptr = "none" (contributes no lobes); also what a cyclic reference
  // resolves to (the scene builder guards against recursion).
  std::shared_ptr<Material> m1, m2;
  std::shared_ptr<SpectrumTexture> amount;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool allowMultipleLobes) const override {
    Spectrum s1 = ClampZero(amount->Evaluate(*si));
    Spectrum s2 = ClampZero(Spectrum(1.f) - s1);
    SurfaceInteraction si2 = *si;
    si->bsdf = nullptr;
    si2.bsdf = nullptr;
    if (m1) m1->ComputeScatteringFunctions(si, arena, mode, allowMultipleLobes);
    if (m2) m2->ComputeScatteringFunctions(&si2, arena, mode, allowMultipleLobes);
    if (!si->bsdf) si->bsdf = arena.New<BSDF>(*si);
    BSDF *b = si->bsdf;
    int n1 = b->nBxDFs;
    for (int i = 0; i < n1; ++i) b->bxdfs[i] = arena.New<ScaledBxDF>(b->bxdfs[i], s1);
    if (si2.bsdf)
      for (int i = 0; i < si2.bsdf->nBxDFs; ++i) b->Add(arena.New<ScaledBxDF>(si2.bsdf->bxdfs[i], s2));
  }
};

std::shared_ptr<Material> ResolveNamed(const MaterialEntity &entity, int index, const char *param,
                                       const TextureParams &tp) {
  std::string name = tp.GetString(param, "");
  if (index < 0) {
    tp.Error(std::string("mix: named material \"") + name + "\" for \"" + param +
             "\" is not defined; using the default \"matte\"");
    const MaterialFactory *f = MaterialRegistry::Instance().Find("matte");
    ParamSet empty;
    TextureParams tpe(empty, tp.ctx, tp.where);
    return f ? (*f)(entity, tpe) : nullptr;
  }
  return tp.ctx.GetMaterial(index);
}

std::shared_ptr<Material> CreateMix(const MaterialEntity &entity, const TextureParams &tp) {
  auto m = std::make_shared<MixMaterial>();
  m->amount = tp.GetSpectrumTexture("amount", Spectrum(0.5f));
  m->m1 = ResolveNamed(entity, entity.namedMaterial1, "namedmaterial1", tp);
  m->m2 = ResolveNamed(entity, entity.namedMaterial2, "namedmaterial2", tp);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "mix", CreateMix);

}  // namespace
}  // namespace lsc
