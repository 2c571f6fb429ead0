// pbrt-v3's "disney" material (Burley 2015's BSDF as implemented in
// pbrt-v3), all of its parameters and defaults: color 0.5, metallic 0,
// eta 1.5, roughness 0.5, speculartint 0, anisotropic 0, sheen 0,
// sheentint 0.5, clearcoat 0, clearcoatgloss 1, spectrans 0,
// scatterdistance 0, thin false, flatness 0, difftrans 1, bumpmap.
//
// A non-zero "scatterdistance" on a non-thin surface replaces the diffuse
// lobe by a smooth transmission into Burley's BSSRDF (DisneyBSSRDF), which
// the path tracers follow (as the subsurface materials).
#include "material/disney_bxdf.h"
#include "material/material.h"

namespace lsc {
namespace {

class DisneyMaterial : public Material {
 public:
  std::shared_ptr<SpectrumTexture> color, scatterDistance;
  std::shared_ptr<FloatTexture> metallic, eta, roughness, specularTint, anisotropic, sheen, sheenTint, clearcoat,
      clearcoatGloss, specTrans, flatness, diffTrans, bump;
  bool thin = false;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    BSDF *bsdf = si->bsdf;
    Spectrum c = ClampZero(color->Evaluate(*si));
    float metallicWeight = metallic->Evaluate(*si);
    float e = eta->Evaluate(*si);
    float strans = specTrans->Evaluate(*si);
    float diffuseWeight = (1 - metallicWeight) * (1 - strans);
    float dt = diffTrans->Evaluate(*si) / 2;  // 0: all diffuse reflected, 1: all transmitted
    float rough = roughness->Evaluate(*si);
    float lum = c.Luminance();
    Spectrum Ctint = lum > 0 ? c / lum : Spectrum(1.f);  // hue and saturation only

    float sheenWeight = sheen->Evaluate(*si);
    Spectrum Csheen(0.f);
    if (sheenWeight > 0) {
      float stint = sheenTint->Evaluate(*si);
      Csheen = (1 - stint) * Spectrum(1.f) + stint * Ctint;
    }

    if (diffuseWeight > 0) {
      if (thin) {
        float flat = flatness->Evaluate(*si);
        bsdf->Add(arena.New<DisneyDiffuse>(diffuseWeight * (1 - flat) * (1 - dt) * c));
        bsdf->Add(arena.New<DisneyFakeSS>(diffuseWeight * flat * (1 - dt) * c, rough));
      } else {
        Spectrum sd = ClampZero(scatterDistance->Evaluate(*si));
        if (sd.IsBlack()) {
          bsdf->Add(arena.New<DisneyDiffuse>(diffuseWeight * c));
        } else {
          // The diffuse light enters the surface (smooth interface, no
          // Fresnel weight: white) and leaves through Burley's profile.
          bsdf->Add(arena.New<SpecularTransmission>(Spectrum(1.f), 1.f, e, mode));
          si->bssrdf = arena.New<DisneyBSSRDF>(c * diffuseWeight, sd, *si, e, this, mode);
        }
      }
      bsdf->Add(arena.New<DisneyRetro>(diffuseWeight * c, rough));
      if (sheenWeight > 0) bsdf->Add(arena.New<DisneySheen>(diffuseWeight * sheenWeight * Csheen));
    }

    float aspect = std::sqrt(1 - anisotropic->Evaluate(*si) * .9f);
    float ax = std::max(.001f, Sqr(rough) / aspect), ay = std::max(.001f, Sqr(rough) * aspect);
    TrowbridgeReitz distrib{ax, ay, true, /*separableMasking=*/true};

    // The specular colour is all in the Fresnel term (Cspec0 blends to the
    // base colour with metallic), so the lobe itself is weighted by 1:
    // weighting it by the colour as well (an early pbrt-v3 revision) darkens
    // every non-white Disney surface's highlights.
    float specTint = specularTint->Evaluate(*si);
    Spectrum tinted = (1 - specTint) * Spectrum(1.f) + specTint * Ctint;
    Spectrum Cspec0 = (1 - metallicWeight) * (SchlickR0FromEta(e) * tinted) + metallicWeight * c;
    bsdf->Add(arena.New<MicrofacetReflection>(Spectrum(1.f), distrib, Fresnel::Disney(Cspec0, metallicWeight, e)));

    float cc = clearcoat->Evaluate(*si);
    if (cc > 0) bsdf->Add(arena.New<DisneyClearcoat>(cc, Lerp(clearcoatGloss->Evaluate(*si), .1f, .001f)));

    if (strans > 0) {
      // sqrt(color): two refractions give back the colour.
      Spectrum T = strans * Sqrt(c);
      if (thin) {
        // Roughness scaled by the IOR (Burley 2015, figure 15); plain
        // Trowbridge-Reitz masking here, as pbrt-v3.
        float rscaled = (0.65f * e - 0.35f) * rough;
        TrowbridgeReitz scaled{std::max(.001f, Sqr(rscaled) / aspect), std::max(.001f, Sqr(rscaled) * aspect)};
        bsdf->Add(arena.New<MicrofacetTransmission>(T, scaled, 1.f, e, mode));
      } else {
        bsdf->Add(arena.New<MicrofacetTransmission>(T, distrib, 1.f, e, mode));
      }
    }
    if (thin) bsdf->Add(arena.New<LambertianTransmission>(dt * c));
  }
};

std::shared_ptr<Material> CreateDisney(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<DisneyMaterial>();
  m->color = tp.GetSpectrumTexture("color", Spectrum(0.5f));
  m->metallic = tp.GetFloatTexture("metallic", 0.f);
  m->eta = tp.GetFloatTexture("eta", 1.5f);
  m->roughness = tp.GetFloatTexture("roughness", .5f);
  m->specularTint = tp.GetFloatTexture("speculartint", 0.f);
  m->anisotropic = tp.GetFloatTexture("anisotropic", 0.f);
  m->sheen = tp.GetFloatTexture("sheen", 0.f);
  m->sheenTint = tp.GetFloatTexture("sheentint", .5f);
  m->clearcoat = tp.GetFloatTexture("clearcoat", 0.f);
  m->clearcoatGloss = tp.GetFloatTexture("clearcoatgloss", 1.f);
  m->specTrans = tp.GetFloatTexture("spectrans", 0.f);
  m->scatterDistance = tp.GetSpectrumTexture("scatterdistance", Spectrum(0.f));
  m->thin = tp.GetBool("thin", false);
  m->flatness = tp.GetFloatTexture("flatness", 0.f);
  m->diffTrans = tp.GetFloatTexture("difftrans", 1.f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "disney", CreateDisney);

}  // namespace
}  // namespace lsc
