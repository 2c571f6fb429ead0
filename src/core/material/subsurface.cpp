// pbrt-v3's "subsurface" and "kdsubsurface" materials: a smooth or rough
// dielectric boundary (Kr, Kt, eta, u/vroughness) over a homogeneous
// scattering medium, whose light transport is the tabulated photon beam
// diffusion BSSRDF of material/bssrdf.h. The path tracers ("path",
// "volpath") follow light into the medium through BSSRDF::Sample_S; other
// integrators see only the boundary (as pbrt-v3, with a warning).
//
// Parameters (pbrt-v3): subsurface: "name" (measured media of Jensen et al.
// 2001 / Narasimhan et al. 2006; forces g = 0, the data are reduced
// coefficients), sigma_a, sigma_s (mm^-1, default whole milk), scale
// (multiplies both: scene units per mm), eta 1.33, g 0, Kr 1, Kt 1,
// uroughness 0, vroughness 0, remaproughness true, bumpmap.
// kdsubsurface: Kd 0.5 (the total diffuse reflectance rho_eff; the albedo
// comes from inverting the table), mfp 0.5 (mean free path), scale, eta,
// g, Kr, Kt, uroughness, vroughness, remaproughness, bumpmap.
#include "material/bssrdf.h"
#include "material/material.h"
#include "material/measured_media.h"
#include "scene/build_context.h"

namespace lsc {
namespace {

class SubsurfaceMaterialBase : public Material {
 public:
  std::shared_ptr<SpectrumTexture> Kr, Kt;
  std::shared_ptr<FloatTexture> uRoughness, vRoughness, bump;
  bool remap = true;
  float eta = 1.33f, scale = 1;
  std::shared_ptr<const BSSRDFTable> table;
  // Absorption and scattering coefficients (world units) at the point.
  virtual void Coefficients(const SurfaceInteraction &si, Spectrum *sigma_a, Spectrum *sigma_s) const = 0;

  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode,
                                  bool allowMultipleLobes) const override {
    if (bump) Bump(*bump, si);
    Spectrum R = ClampZero(Kr->Evaluate(*si)), T = ClampZero(Kt->Evaluate(*si));
    si->bsdf = arena.New<BSDF>(*si, eta);
    if (R.IsBlack() && T.IsBlack()) return;
    AddDielectricInterface(si->bsdf, arena, R, T, eta, uRoughness->Evaluate(*si), vRoughness->Evaluate(*si), remap,
                           mode, allowMultipleLobes);
    Spectrum sa, ss;
    Coefficients(*si, &sa, &ss);
    si->bssrdf = arena.New<TabulatedBSSRDF>(*si, this, mode, eta, sa, ss, *table);
  }
};

class SubsurfaceMaterial : public SubsurfaceMaterialBase {
 public:
  std::shared_ptr<SpectrumTexture> sigma_a, sigma_s;
  void Coefficients(const SurfaceInteraction &si, Spectrum *sa, Spectrum *ss) const override {
    *sa = scale * ClampZero(sigma_a->Evaluate(si));
    *ss = scale * ClampZero(sigma_s->Evaluate(si));
  }
};

class KdSubsurfaceMaterial : public SubsurfaceMaterialBase {
 public:
  std::shared_ptr<SpectrumTexture> Kd, mfp;
  void Coefficients(const SurfaceInteraction &si, Spectrum *sa, Spectrum *ss) const override {
    Spectrum mfree = scale * ClampZero(mfp->Evaluate(si));
    SubsurfaceFromDiffuse(*table, ClampZero(Kd->Evaluate(si)), mfree, sa, ss);
  }
};

// The integrator the scene renders with ("lsc" wraps another one).
std::string SceneIntegrator(const TextureParams &tp) {
  const Entity &e = tp.ctx.desc.integrator;
  std::string name = e.type.empty() ? "path" : e.type;
  if (name == "lsc") name = e.params.GetString("integrator", "path");
  return name;
}

void ReadCommon(SubsurfaceMaterialBase *m, const std::string &materialName, float g, const TextureParams &tp) {
  m->Kr = tp.GetSpectrumTexture("Kr", Spectrum(1.f));
  m->Kt = tp.GetSpectrumTexture("Kt", Spectrum(1.f));
  m->uRoughness = tp.GetFloatTexture("uroughness", 0.f);
  m->vRoughness = tp.GetFloatTexture("vroughness", 0.f);
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  m->remap = tp.GetBool("remaproughness", true);
  m->scale = tp.GetFloat("scale", 1.f);
  m->eta = tp.GetFloat("eta", 1.33f);
  // The diffusion model needs a denser medium than its surroundings (the
  // Fresnel moments' fit and the critical angle assume eta > 1).
  if (!(m->eta > 1.f) || !std::isfinite(m->eta) || m->eta > 10.f) {
    tp.Warning(materialName + ": \"eta\" must be in (1, 10] for the diffusion model; using 1.33");
    m->eta = 1.33f;
  }
  if (!(std::abs(g) < 1.f)) {
    tp.Warning(materialName + ": \"g\" must be in (-1, 1); clamped");
    g = std::isfinite(g) ? Clamp(g, -.99f, .99f) : 0.f;
  }
  m->table = SharedBeamDiffusionTable(g, m->eta);
  std::string integrator = SceneIntegrator(tp);
  if (integrator != "path" && integrator != "volpath")
    tp.Warning("subsurface scattering material \"" + materialName + "\" used, but the \"" + integrator +
               "\" integrator does not support subsurface scattering (only the dielectric boundary is rendered); "
               "use \"path\" or \"volpath\"");
}

std::shared_ptr<Material> CreateSubsurface(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<SubsurfaceMaterial>();
  Spectrum sa(.0011f, .0024f, .014f), ss(2.55f, 3.21f, 3.77f);  // whole milk, mm^-1
  std::string name = tp.GetString("name", "");
  float g = tp.GetFloat("g", 0.f);
  if (!name.empty()) {
    if (!GetMediumScatteringProperties(name, &sa, &ss))
      tp.Warning("subsurface: named medium \"" + name + "\" not found; using the defaults (whole milk)");
    else
      g = 0;  // the database holds reduced scattering coefficients
  }
  m->sigma_a = tp.GetSpectrumTexture("sigma_a", sa);
  m->sigma_s = tp.GetSpectrumTexture("sigma_s", ss);
  ReadCommon(m.get(), "subsurface", g, tp);
  return m;
}

std::shared_ptr<Material> CreateKdSubsurface(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<KdSubsurfaceMaterial>();
  m->Kd = tp.GetSpectrumTexture("Kd", Spectrum(.5f));
  m->mfp = tp.GetSpectrumTexture("mfp", Spectrum(.5f));
  ReadCommon(m.get(), "kdsubsurface", tp.GetFloat("g", 0.f), tp);
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "subsurface", CreateSubsurface);
LSC_REGISTER_PLUGIN(MaterialRegistry, "kdsubsurface", CreateKdSubsurface);

}  // namespace
}  // namespace lsc
