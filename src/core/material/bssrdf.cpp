#include "material/bssrdf.h"

#include <map>
#include <mutex>

#include "material/catmull_rom.h"
#include "math/warp.h"
#include "medium/medium.h"  // PhaseHG
#include "scene/scene.h"

namespace lsc {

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

float BeamDiffusionMS(float sigma_s, float sigma_a, float g, float eta, float r) {
  // Dipoles at depths zr sampled along the refracted beam with density
  // sigma'_t exp(-sigma'_t z) (deterministic stratified quantiles).
  const int nSamples = 100;
  float sigmap_s = sigma_s * (1 - g), sigmap_t = sigma_a + sigmap_s, rhop = sigmap_s / sigmap_t;
  // Grosjean's non-classical diffusion coefficient and the transport coefficient.
  float D_g = (2 * sigma_a + sigmap_s) / (3 * sigmap_t * sigmap_t);
  float sigma_tr = SafeSqrt(sigma_a / D_g);
  // Extrapolation distance of the partial-current boundary condition.
  float fm1 = FresnelMoment1(eta), fm2 = FresnelMoment2(eta);
  float ze = -2 * D_g * (1 + 3 * fm2) / (1 - 2 * fm1);
  // Fluence and vector-irradiance weights of the exitance.
  float cPhi = .25f * (1 - 2 * fm1), cE = .5f * (1 - 3 * fm2);
  float Ed = 0;
  for (int i = 0; i < nSamples; ++i) {
    float zr = -std::log(1 - (float(i) + .5f) / nSamples) / sigmap_t;
    float zv = -zr + 2 * ze;
    float dr = std::sqrt(r * r + zr * zr), dv = std::sqrt(r * r + zv * zv);
    float phiD = Inv4Pi / D_g * (std::exp(-sigma_tr * dr) / dr - std::exp(-sigma_tr * dv) / dv);
    float EDn = Inv4Pi * (zr * (1 + sigma_tr * dr) * std::exp(-sigma_tr * dr) / (dr * dr * dr) -
                          zv * (1 + sigma_tr * dv) * std::exp(-sigma_tr * dv) / (dv * dv * dv));
    float E = phiD * cPhi + EDn * cE;
    // Empirical correction for sources close to the exit point.
    float kappa = 1 - std::exp(-2 * sigmap_t * (dr + zr));
    Ed += kappa * rhop * rhop * E;
  }
  return Ed / nSamples;
}

float BeamDiffusionSS(float sigma_s, float sigma_a, float g, float eta, float r) {
  // Scattering depths t below the critical-angle depth tCrit (light from
  // shallower points is totally internally reflected).
  float sigma_t = sigma_a + sigma_s, rho = sigma_s / sigma_t;
  float tCrit = r * SafeSqrt(eta * eta - 1);
  const int nSamples = 100;
  float Ess = 0;
  for (int i = 0; i < nSamples; ++i) {
    float ti = tCrit - std::log(1 - (float(i) + .5f) / nSamples) / sigma_t;
    float d = std::sqrt(r * r + ti * ti);
    float cosThetaO = ti / d;
    Ess += rho * std::exp(-sigma_t * (d + tCrit)) / (d * d) * PhaseHG(cosThetaO, g) *
           (1 - FrDielectric(-cosThetaO, 1, eta)) * std::abs(cosThetaO);
  }
  return Ess / nSamples;
}

BSSRDFTable::BSSRDFTable(int nRhoSamples, int nRadiusSamples)
    : nRhoSamples(nRhoSamples),
      nRadiusSamples(nRadiusSamples),
      rhoSamples(size_t(nRhoSamples)),
      radiusSamples(size_t(nRadiusSamples)),
      profile(size_t(nRhoSamples) * size_t(nRadiusSamples)),
      rhoEff(size_t(nRhoSamples)),
      profileCDF(size_t(nRhoSamples) * size_t(nRadiusSamples)) {}

void ComputeBeamDiffusionBSSRDF(float g, float eta, BSSRDFTable *t) {
  t->radiusSamples[0] = 0;
  t->radiusSamples[1] = 2.5e-3f;
  for (int i = 2; i < t->nRadiusSamples; ++i) t->radiusSamples[size_t(i)] = t->radiusSamples[size_t(i - 1)] * 1.2f;
  for (int i = 0; i < t->nRhoSamples; ++i)
    t->rhoSamples[size_t(i)] = (1 - std::exp(-8 * float(i) / float(t->nRhoSamples - 1))) / (1 - std::exp(-8.f));
  for (int i = 0; i < t->nRhoSamples; ++i) {
    float rho = t->rhoSamples[size_t(i)];
    float *prof = &t->profile[size_t(i) * size_t(t->nRadiusSamples)];
    for (int j = 0; j < t->nRadiusSamples; ++j) {
      float r = t->radiusSamples[size_t(j)];
      float v = 2 * Pi * r * (BeamDiffusionSS(rho, 1 - rho, g, eta, r) + BeamDiffusionMS(rho, 1 - rho, g, eta, r));
      prof[j] = std::isfinite(v) ? v : 0.f;  // rho = 0: 0/0 in the albedo terms
    }
    t->rhoEff[size_t(i)] = IntegrateCatmullRom(t->nRadiusSamples, t->radiusSamples.data(), prof,
                                               &t->profileCDF[size_t(i) * size_t(t->nRadiusSamples)]);
  }
}

std::shared_ptr<const BSSRDFTable> SharedBeamDiffusionTable(float g, float eta) {
  static std::mutex mutex;
  static std::map<std::pair<float, float>, std::shared_ptr<const BSSRDFTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto &t = cache[{g, eta}];
  if (!t) {
    auto table = std::make_shared<BSSRDFTable>(100, 64);
    ComputeBeamDiffusionBSSRDF(g, eta, table.get());
    t = table;
  }
  return t;
}

void SubsurfaceFromDiffuse(const BSSRDFTable &t, const Spectrum &rhoEff, const Spectrum &mfp, Spectrum *sigma_a,
                           Spectrum *sigma_s) {
  for (int c = 0; c < 3; ++c) {
    float rho = InvertCatmullRom(t.nRhoSamples, t.rhoSamples.data(), t.rhoEff.data(), rhoEff[c]);
    // A zero mean free path would give infinite coefficients (NaN profiles).
    float m = std::max(mfp[c], 1e-8f);
    (*sigma_s)[c] = rho / m;
    (*sigma_a)[c] = (1 - rho) / m;
  }
}

// ---------------------------------------------------------------- separable BSSRDF

SeparableBSSRDF::SeparableBSSRDF(const SurfaceInteraction &po, float eta, const Material *material, TransportMode mode)
    : BSSRDF(eta),
      pPo(po.p),
      time(po.time),
      ns(po.shading.n),
      ss(Normalize(po.shading.dpdu)),
      ts(Cross(ns, ss)),
      material(material),
      mode(mode) {}

Spectrum SeparableBSSRDF::Sample_S(const Scene &scene, float u1, Vec2f u2, MemoryArena &arena, SurfaceInteraction *pi,
                                   float *pdf) const {
  Spectrum Sp = Sample_Sp(scene, u1, u2, arena, pi, pdf);
  if (!Sp.IsBlack()) {
    pi->bsdf = arena.New<BSDF>(*pi);
    pi->bsdf->Add(arena.New<SeparableBSSRDFAdapter>(this));
    pi->bssrdf = nullptr;
    pi->wo = pi->shading.n;
  }
  return Sp;
}

Spectrum SeparableBSSRDF::Sample_Sp(const Scene &scene, float u1, Vec2f u2, MemoryArena &arena, SurfaceInteraction *pi,
                                    float *pdf) const {
  *pdf = 0;
  // Probe axis: the normal with probability 1/2 (the usual case of a
  // locally flat surface), each tangent with 1/4 (curved surfaces and
  // corners, where the normal probe misses or grazes).
  Vec3f vx, vy, vz;
  if (u1 < .5f) {
    vx = ss; vy = ts; vz = ns;
    u1 *= 2;
  } else if (u1 < .75f) {
    vx = ts; vy = ns; vz = ss;
    u1 = (u1 - .5f) * 4;
  } else {
    vx = ns; vy = ss; vz = ts;
    u1 = (u1 - .75f) * 4;
  }
  // Channel whose profile the radius follows.
  const int nChannels = 3;
  int ch = Clamp(int(u1 * nChannels), 0, nChannels - 1);
  u1 = u1 * float(nChannels) - float(ch);

  float r = Sample_Sr(ch, u2.x);
  if (r < 0) return Spectrum(0.f);
  float phi = 2 * Pi * u2.y;
  // The probe is the chord at radius r of the sphere holding 99.9% of the
  // profile's energy.
  float rMax = Sample_Sr(ch, .999f);
  if (!(r < rMax)) return Spectrum(0.f);
  float l = 2 * std::sqrt(rMax * rMax - r * r);
  Interaction base;
  base.p = pPo + r * (vx * std::cos(phi) + vy * std::sin(phi)) - l * vz * .5f;
  base.time = time;
  Vec3f pTarget = base.p + l * vz;

  // Every intersection with this material along the probe is a candidate.
  struct Hit {
    SurfaceInteraction si;
    Hit *next = nullptr;
  };
  Hit *first = nullptr, **tail = &first;
  int nFound = 0;
  // Bounds the walk on degenerate geometry (coincident surfaces).
  const int kMaxSteps = 256;
  SurfaceInteraction isect;
  for (int step = 0; step < kMaxSteps; ++step) {
    Ray ray = base.SpawnRayTo(pTarget);
    if ((ray.d.x == 0 && ray.d.y == 0 && ray.d.z == 0) || !scene.Intersect(ray, &isect)) break;
    base = isect;
    if (isect.material == material) {
      Hit *h = arena.New<Hit>();
      h->si = isect;
      *tail = h;
      tail = &h->next;
      ++nFound;
    }
  }
  if (nFound == 0) return Spectrum(0.f);
  int selected = Clamp(int(u1 * float(nFound)), 0, nFound - 1);
  Hit *h = first;
  while (selected-- > 0) h = h->next;
  *pi = h->si;
  *pdf = Pdf_Sp(pi->p, pi->n) / float(nFound);
  return Sp(pi->p);
}

float SeparableBSSRDF::Pdf_Sp(const Vec3f &pi, const Vec3f &n) const {
  Vec3f d = pPo - pi;
  Vec3f dLocal(Dot(ss, d), Dot(ts, d), Dot(ns, d));
  Vec3f nLocal(Dot(ss, n), Dot(ts, n), Dot(ns, n));
  // Radius of pi in the plane of each probe axis.
  float rProj[3] = {std::sqrt(dLocal.y * dLocal.y + dLocal.z * dLocal.z),
                    std::sqrt(dLocal.z * dLocal.z + dLocal.x * dLocal.x),
                    std::sqrt(dLocal.x * dLocal.x + dLocal.y * dLocal.y)};
  const float axisProb[3] = {.25f, .25f, .5f}, chProb = 1.f / 3.f;
  float pdf = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int ch = 0; ch < 3; ++ch)
      pdf += Pdf_Sr(ch, rProj[axis]) * std::abs(nLocal[axis]) * chProb * axisProb[axis];
  return pdf;
}

// ---------------------------------------------------------------- tabulated profile

TabulatedBSSRDF::TabulatedBSSRDF(const SurfaceInteraction &po, const Material *material, TransportMode mode, float eta,
                                 const Spectrum &sigma_a, const Spectrum &sigma_s, const BSSRDFTable &table)
    : SeparableBSSRDF(po, eta, material, mode), table(&table) {
  sigma_t = sigma_a + sigma_s;
  for (int c = 0; c < 3; ++c) rho[c] = sigma_t[c] != 0 ? sigma_s[c] / sigma_t[c] : 0.f;
}

bool TabulatedBSSRDF::Lookup(int ch, float rOptical, float *sr, float *rhoEffOut) const {
  int rhoOffset, radiusOffset;
  float rhoWeights[4], radiusWeights[4];
  if (!CatmullRomWeights(table->nRhoSamples, table->rhoSamples.data(), rho[ch], &rhoOffset, rhoWeights) ||
      !CatmullRomWeights(table->nRadiusSamples, table->radiusSamples.data(), rOptical, &radiusOffset, radiusWeights))
    return false;
  float v = 0, rhoEff = 0;
  for (int i = 0; i < 4; ++i) {
    if (rhoWeights[i] == 0) continue;
    rhoEff += table->rhoEff[size_t(rhoOffset + i)] * rhoWeights[i];
    for (int j = 0; j < 4; ++j)
      if (radiusWeights[j] != 0)
        v += table->EvalProfile(rhoOffset + i, radiusOffset + j) * rhoWeights[i] * radiusWeights[j];
  }
  // The table holds 2 pi r Sr (the radial marginal): back to per-area.
  if (rOptical != 0) v /= 2 * Pi * rOptical;
  *sr = v;
  if (rhoEffOut) *rhoEffOut = rhoEff;
  return true;
}

Spectrum TabulatedBSSRDF::Sr(float r) const {
  Spectrum out(0.f);
  for (int ch = 0; ch < 3; ++ch) {
    float sr;
    if (Lookup(ch, r * sigma_t[ch], &sr, nullptr)) out[ch] = sr;
  }
  // Unit-extinction profile -> world units.
  out *= sigma_t * sigma_t;
  return ClampZero(out);
}

float TabulatedBSSRDF::Sample_Sr(int ch, float u) const {
  if (sigma_t[ch] == 0) return -1;
  return SampleCatmullRom2D(table->nRhoSamples, table->nRadiusSamples, table->rhoSamples.data(),
                            table->radiusSamples.data(), table->profile.data(), table->profileCDF.data(), rho[ch], u) /
         sigma_t[ch];
}

float TabulatedBSSRDF::Pdf_Sr(int ch, float r) const {
  float sr, rhoEff;
  if (!Lookup(ch, r * sigma_t[ch], &sr, &rhoEff) || !(rhoEff > 0)) return 0;
  return std::max(0.f, sr * sigma_t[ch] * sigma_t[ch] / rhoEff);
}

}  // namespace lsc
