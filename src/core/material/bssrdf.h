// Subsurface scattering: pbrt-v3's separable BSSRDF with the tabulated
// photon-beam-diffusion profile (Habel et al. 2013), sampled by probe rays.
//
// Model (pbrt-v3, section 11.4 / 15.5 of the book):
//   S(po, wo, pi, wi) ~ (1 - Fr(cos theta_o)) Sp(|po - pi|) Sw(wi),
//   Sw(w) = (1 - Fr(cos theta)) / (c pi),  c = 1 - 2 FM1(1/eta),
// where the (1 - Fr) at po is the material's dielectric BSDF transmitting
// into the medium, and Sp(r) = Sr(r) is a radial profile tabulated for unit
// extinction as a function of the single-scattering albedo rho and the
// optical radius r sigma_t.
//
// Usage (the path tracers, see integrator/subsurface_step.h): a material
// sets SurfaceInteraction::bssrdf beside a dielectric BSDF; when the BSDF
// samples a transmission, BSSRDF::Sample_S finds an exit point pi on the
// same material (one of the intersections of a probe segment, sampled around
// po along one of three axes) and gives pi a BSDF with the directional
// lobe Sw.
//
// BSSRDFs live in the per-sample MemoryArena (never destroyed: they hold no
// owning members; the table is owned by the material).
#pragma once
#include <memory>
#include <vector>

#include "material/bxdf.h"
#include "util/memory_arena.h"

namespace lsc {

class Material;
class Scene;

// Fresnel moments of a dielectric interface (polynomial fits, d'Eon and
// Irving 2011): FM_i(eta) = int_0^1 Fr(eta, mu) mu^i dmu (times 2 / (i+1)).
float FresnelMoment1(float eta);
float FresnelMoment2(float eta);

// Radial profile of a beam entering a semi-infinite medium, per unit area
// at distance r from the entry point: multiple scattering (PBD dipoles along
// the refracted beam) and single scattering. sigma_s, sigma_a in the units
// of 1/r.
float BeamDiffusionMS(float sigma_s, float sigma_a, float g, float eta, float r);
float BeamDiffusionSS(float sigma_s, float sigma_a, float g, float eta, float r);

// The profile 2 pi r (SS + MS)(rho, 1 - rho; r) for unit extinction, on
// nRho albedo nodes x nRadius optical-radius nodes, with each albedo's
// integral rho_eff (the medium's total diffuse reflectance) and running
// CDF over the radius.
struct BSSRDFTable {
  BSSRDFTable(int nRhoSamples, int nRadiusSamples);
  int nRhoSamples, nRadiusSamples;
  std::vector<float> rhoSamples, radiusSamples;
  std::vector<float> profile;     // [rho][radius]
  std::vector<float> rhoEff;      // [rho]
  std::vector<float> profileCDF;  // [rho][radius]
  float EvalProfile(int rhoIndex, int radiusIndex) const {
    return profile[size_t(rhoIndex) * size_t(nRadiusSamples) + size_t(radiusIndex)];
  }
};

// Fills t (pbrt-v3's nodes: rho in [0,1] packed towards 1, radius 0, 2.5e-3,
// then x1.2 steps) for the phase asymmetry g and relative IOR eta.
void ComputeBeamDiffusionBSSRDF(float g, float eta, BSSRDFTable *t);
// The 100 x 64 table for (g, eta), computed once per process and shared.
std::shared_ptr<const BSSRDFTable> SharedBeamDiffusionTable(float g, float eta);

// Coefficients of a medium with total diffuse reflectance rhoEff and mean
// free path mfp (per channel): inverts the table's rho -> rho_eff spline,
// sigma_s = rho / mfp, sigma_a = (1 - rho) / mfp (pbrt-v3's
// SubsurfaceFromDiffuse, used by "kdsubsurface").
void SubsurfaceFromDiffuse(const BSSRDFTable &t, const Spectrum &rhoEff, const Spectrum &mfp, Spectrum *sigma_a,
                           Spectrum *sigma_s);

// A BSSRDF at the entry point po.
class BSSRDF {
 public:
  explicit BSSRDF(float eta) : eta(eta) {}
  // Samples an exit point *pi (with its BSDF set and pi->wo its shading
  // normal) for the light that entered at po. Returns the spatial term
  // Sp(pi) and *pdf, the area density of pi; black when none was found.
  // u1 chooses the probe axis, channel and intersection, u2 the radius/angle.
  virtual Spectrum Sample_S(const Scene &scene, float u1, Vec2f u2, MemoryArena &arena, SurfaceInteraction *pi,
                            float *pdf) const = 0;
  const float eta;
};

class SeparableBSSRDF : public BSSRDF {
 public:
  SeparableBSSRDF(const SurfaceInteraction &po, float eta, const Material *material, TransportMode mode);
  // Directional term at the exit point (w in pi's shading frame).
  Spectrum Sw(const Vec3f &w) const {
    float c = 1 - 2 * FresnelMoment1(1 / eta);
    return Spectrum((1 - FrDielectric(CosTheta(w), 1, eta)) / (c * Pi));
  }
  Spectrum Sp(const Vec3f &pi) const { return Sr(Distance(pPo, pi)); }
  Spectrum Sample_S(const Scene &scene, float u1, Vec2f u2, MemoryArena &arena, SurfaceInteraction *pi,
                    float *pdf) const override;
  Spectrum Sample_Sp(const Scene &scene, float u1, Vec2f u2, MemoryArena &arena, SurfaceInteraction *pi,
                     float *pdf) const;
  // Area density of Sample_Sp choosing the point pi with geometric normal
  // n, summed over the three axes and the channels (one intersection).
  float Pdf_Sp(const Vec3f &pi, const Vec3f &n) const;

  // Radial profile (per unit area) and its sampling: Sample_Sr returns a
  // radius (< 0: channel cannot be sampled), Pdf_Sr the density of r per
  // unit area (so that int Pdf_Sr 2 pi r dr = 1).
  virtual Spectrum Sr(float r) const = 0;
  virtual float Sample_Sr(int ch, float u) const = 0;
  virtual float Pdf_Sr(int ch, float r) const = 0;

  Vec3f pPo;               // entry point
  float time;
  Vec3f ns, ss, ts;        // shading frame at po
  const Material *material;
  TransportMode mode;
};

class TabulatedBSSRDF : public SeparableBSSRDF {
 public:
  TabulatedBSSRDF(const SurfaceInteraction &po, const Material *material, TransportMode mode, float eta,
                  const Spectrum &sigma_a, const Spectrum &sigma_s, const BSSRDFTable &table);
  Spectrum Sr(float r) const override;
  float Sample_Sr(int ch, float u) const override;
  float Pdf_Sr(int ch, float r) const override;
  // Tensor-spline lookup at (rho[ch], rOptical): the per-area profile for
  // unit extinction and the albedo's rho_eff. False outside the table.
  bool Lookup(int ch, float rOptical, float *sr, float *rhoEff) const;

  const BSSRDFTable *table;
  Spectrum sigma_t, rho;
};

// The BSDF at an exit point: Sw, with pbrt-v3's eta^2 for radiance (the
// transmission into the medium at po divided by it).
class SeparableBSSRDFAdapter : public BxDF {
 public:
  explicit SeparableBSSRDFAdapter(const SeparableBSSRDF *bssrdf)
      : BxDF(BSDF_REFLECTION | BSDF_DIFFUSE), bssrdf(bssrdf) {}
  Spectrum f(const Vec3f &, const Vec3f &wi) const override {
    Spectrum f = bssrdf->Sw(wi);
    if (bssrdf->mode == TransportMode::Radiance) f *= bssrdf->eta * bssrdf->eta;
    return f;
  }
  const SeparableBSSRDF *bssrdf;
};

}  // namespace lsc
