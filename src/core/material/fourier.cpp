// pbrt-v3's "fourier" material: a tabulated FourierBSDF read from
// "string bsdffile" (plus "bumpmap"). A file that cannot be read gives an
// error and, as in pbrt-v3, a surface without scattering (black).
// Tables are shared between materials naming the same file.
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>

#include "material/catmull_rom.h"
#include "material/fourier_bxdf.h"
#include "material/material.h"
#include "math/warp.h"
#include "util/input_files.h"

namespace lsc {

// ---------------------------------------------------------------- helpers

namespace {
inline float CosDPhi(const Vec3f &wa, const Vec3f &wb) {
  float waxy = wa.x * wa.x + wa.y * wa.y, wbxy = wb.x * wb.x + wb.y * wb.y;
  if (waxy == 0 || wbxy == 0) return 1;
  return Clamp((wa.x * wb.x + wa.y * wb.y) / std::sqrt(waxy * wbxy), -1.f, 1.f);
}
}  // namespace

float Fourier(const float *a, int m, double cosPhi) {
  double value = 0.0, cosKMinusOnePhi = cosPhi, cosKPhi = 1;
  for (int k = 0; k < m; ++k) {
    value += double(a[k]) * cosKPhi;
    double cosKPlusOnePhi = 2 * cosPhi * cosKPhi - cosKMinusOnePhi;
    cosKMinusOnePhi = cosKPhi;
    cosKPhi = cosKPlusOnePhi;
  }
  return float(value);
}

float SampleFourier(const float *ak, const float *recip, int m, float u, float *pdf, float *phiPtr) {
  // Sample one half [0, pi] (the series is even in phi), then mirror.
  bool flip = (u >= 0.5f);
  if (flip) u = 1 - 2 * (u - .5f);
  else u *= 2;
  double a = 0, b = Pi, phi = 0.5 * Pi, F = 0, f = ak[0];
  for (int iter = 0; iter < 100; ++iter) {
    double cosPhi = std::cos(phi), sinPhi = std::sqrt(std::max(0., 1 - cosPhi * cosPhi));
    double cosPhiPrev = cosPhi, cosPhiCur = 1, sinPhiPrev = -sinPhi, sinPhiCur = 0;
    F = ak[0] * phi;
    f = ak[0];
    for (int k = 1; k < m; ++k) {
      double sinPhiNext = 2 * cosPhi * sinPhiCur - sinPhiPrev;
      double cosPhiNext = 2 * cosPhi * cosPhiCur - cosPhiPrev;
      sinPhiPrev = sinPhiCur;
      sinPhiCur = sinPhiNext;
      cosPhiPrev = cosPhiCur;
      cosPhiCur = cosPhiNext;
      F += double(ak[k]) * double(recip[k]) * sinPhiNext;
      f += double(ak[k]) * cosPhiNext;
    }
    F -= double(u) * ak[0] * Pi;
    if (F > 0) b = phi;
    else a = phi;
    if (std::abs(F) < 1e-6f || b - a < 1e-6f) break;
    phi -= F / f;
    if (!(phi > a && phi < b)) phi = 0.5f * (a + b);
  }
  if (flip) phi = 2 * Pi - phi;
  *pdf = ak[0] != 0 ? float(Inv2Pi * f / ak[0]) : 0.f;
  *phiPtr = float(phi);
  return float(f);
}

// ---------------------------------------------------------------- table

bool FourierBSDFTable::GetWeightsAndOffset(float cosTheta, int *offset, float weights[4]) const {
  return CatmullRomWeights(nMu, mu.data(), cosTheta, offset, weights);
}

namespace {
struct Reader {
  const std::vector<unsigned char> &b;
  size_t pos = 0;
  bool ok = true;
  uint32_t U32() {
    if (pos + 4 > b.size()) {
      ok = false;
      return 0;
    }
    uint32_t v = uint32_t(b[pos]) | uint32_t(b[pos + 1]) << 8 | uint32_t(b[pos + 2]) << 16 | uint32_t(b[pos + 3]) << 24;
    pos += 4;
    return v;
  }
  int32_t I32() { return int32_t(U32()); }
  float F32() {
    uint32_t u = U32();
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
};
}  // namespace

bool FourierBSDFTable::Parse(const std::vector<unsigned char> &bytes, const std::string &name, FourierBSDFTable *t,
                             std::string *error) {
  auto fail = [&](const std::string &why) {
    *error = "tabulated BSDF file \"" + name + "\": " + why;
    return false;
  };
  static const unsigned char magic[8] = {'S', 'C', 'A', 'T', 'F', 'U', 'N', 0x01};
  if (bytes.size() < 64) return fail("too short for the 64-byte header (not a SCATFUN file?)");
  if (std::memcmp(bytes.data(), magic, 8) != 0)
    return fail("bad header: expected \"SCATFUN\" version 1 (incompatible file format or version)");
  Reader r{bytes, 8};
  int flags = r.I32();
  t->nMu = r.I32();
  int nCoeffs = r.I32();
  t->mMax = r.I32();
  t->nChannels = r.I32();
  int nBases = r.I32();
  r.pos += 12;  // metadata bytes, parameter count, parameter value count
  t->eta = r.F32();
  r.pos += 16;  // alpha[2], padding
  if (flags != 1) return fail("unsupported flags " + std::to_string(flags) + " (only plain BSDFs, flags == 1)");
  if (t->nChannels != 1 && t->nChannels != 3)
    return fail("unsupported channel count " + std::to_string(t->nChannels) + " (1 or 3)");
  if (nBases != 1) return fail("textured BSDFs (" + std::to_string(nBases) + " bases) are not supported");
  if (t->nMu < 2 || t->nMu > 4096) return fail("invalid zenith resolution nMu = " + std::to_string(t->nMu));
  if (t->mMax < 1 || t->mMax > 1 << 20) return fail("invalid mMax = " + std::to_string(t->mMax));
  if (nCoeffs < 0) return fail("invalid coefficient count");
  if (!(t->eta > 0) || !std::isfinite(t->eta)) return fail("invalid eta");
  size_t n2 = size_t(t->nMu) * size_t(t->nMu);
  size_t need = 64 + 4 * (size_t(t->nMu) + n2 + 2 * n2 + size_t(nCoeffs));
  if (bytes.size() < need)
    return fail("truncated: " + std::to_string(bytes.size()) + " bytes, the header announces " + std::to_string(need));
  t->mu.resize(size_t(t->nMu));
  for (float &v : t->mu) v = r.F32();
  // Non-decreasing (layerlab stores mu = 0 twice, once per hemisphere).
  for (int i = 1; i < t->nMu; ++i)
    if (!(t->mu[size_t(i)] >= t->mu[size_t(i - 1)])) return fail("zenith nodes are not sorted");
  if (!(t->mu[0] < t->mu[size_t(t->nMu - 1)])) return fail("zenith nodes span an empty range");
  t->cdf.resize(n2);
  for (float &v : t->cdf) v = r.F32();
  t->aOffset.resize(n2);
  t->m.resize(n2);
  for (size_t i = 0; i < n2; ++i) {
    t->aOffset[i] = r.I32();
    t->m[i] = r.I32();
  }
  t->a.resize(size_t(nCoeffs));
  for (float &v : t->a) v = r.F32();
  if (!r.ok) return fail("truncated");
  t->a0.resize(n2);
  for (size_t i = 0; i < n2; ++i) {
    int off = t->aOffset[i], len = t->m[i];
    if (off < 0 || len < 0 || len > t->mMax || size_t(off) + size_t(len) * size_t(t->nChannels) > size_t(nCoeffs))
      return fail("coefficient block " + std::to_string(i) + " lies outside the coefficient array");
    t->a0[i] = len > 0 ? t->a[size_t(off)] : 0.f;
  }
  t->recip.resize(size_t(t->mMax));
  for (int i = 0; i < t->mMax; ++i) t->recip[size_t(i)] = i == 0 ? 0.f : 1 / float(i);
  return true;
}

bool FourierBSDFTable::Read(const std::string &filename, FourierBSDFTable *table, std::string *error) {
  if (std::string why; !CheckInputFile(filename, &why)) {
    *error = "tabulated BSDF file \"" + filename + "\": " + why;
    return false;
  }
  std::ifstream in(filename, std::ios::binary);
  if (!in) {
    *error = "unable to open tabulated BSDF file \"" + filename + "\"";
    return false;
  }
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return Parse(bytes, filename, table, error);
}

// ---------------------------------------------------------------- BxDF

int FourierBSDF::Coefficients(float muI, float muO, float *ak, int channels) const {
  int offsetI, offsetO;
  float weightsI[4], weightsO[4];
  if (!table.GetWeightsAndOffset(muI, &offsetI, weightsI) || !table.GetWeightsAndOffset(muO, &offsetO, weightsO))
    return -1;
  std::fill(ak, ak + size_t(table.mMax) * size_t(channels), 0.f);
  int mMax = 0;
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      float weight = weightsI[a] * weightsO[b];
      if (weight == 0) continue;
      int m;
      const float *ap = table.GetAk(offsetI + a, offsetO + b, &m);
      mMax = std::max(mMax, m);
      for (int c = 0; c < channels; ++c)
        for (int k = 0; k < m; ++k) ak[c * table.mMax + k] += weight * ap[c * m + k];
    }
  return mMax;
}

Spectrum FourierBSDF::Colour(const float *ak, int mMaxUsed, float Y, float cosPhi, float muI, float muO) const {
  float scale = muI != 0 ? (1 / std::abs(muI)) : 0.f;
  // Non-symmetric scattering for radiance through the interface.
  if (mode == TransportMode::Radiance && muI * muO > 0) {
    float eta = muI > 0 ? 1 / table.eta : table.eta;
    scale *= eta * eta;
  }
  if (table.nChannels == 1) return Spectrum(Y * scale);
  float R = Fourier(ak + 1 * table.mMax, mMaxUsed, cosPhi);
  float B = Fourier(ak + 2 * table.mMax, mMaxUsed, cosPhi);
  float G = 1.39829f * Y - 0.100913f * B - 0.297375f * R;  // from luminance Y
  return ClampZero(Spectrum(R * scale, G * scale, B * scale));
}

// Scratch space for the coefficients (tables have mMax of a few hundred).
namespace {
struct Scratch {
  std::vector<float> buf;
  float *Get(size_t n) {
    if (buf.size() < n) buf.resize(n);
    return buf.data();
  }
};
thread_local Scratch tScratch;
}  // namespace

Spectrum FourierBSDF::f(const Vec3f &wo, const Vec3f &wi) const {
  float muI = CosTheta(-wi), muO = CosTheta(wo);
  float cosPhi = CosDPhi(-wi, wo);
  float *ak = tScratch.Get(size_t(table.mMax) * size_t(table.nChannels));
  int mMax = Coefficients(muI, muO, ak, table.nChannels);
  if (mMax < 0) return Spectrum(0.f);
  float Y = std::max(0.f, Fourier(ak, mMax, cosPhi));
  return Colour(ak, mMax, Y, cosPhi, muI, muO);
}

Spectrum FourierBSDF::Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *) const {
  float muO = CosTheta(wo), pdfMu;
  float muI = SampleCatmullRom2D(table.nMu, table.nMu, table.mu.data(), table.mu.data(), table.a0.data(),
                                 table.cdf.data(), muO, u.y, nullptr, &pdfMu);
  float *ak = tScratch.Get(size_t(table.mMax) * size_t(table.nChannels));
  int mMax = Coefficients(muI, muO, ak, table.nChannels);
  if (mMax < 0) return Spectrum(0.f);
  float phi, pdfPhi;
  float Y = SampleFourier(ak, table.recip.data(), mMax, u.x, &pdfPhi, &phi);
  *pdf = std::max(0.f, pdfPhi * pdfMu);
  float sin2ThetaI = std::max(0.f, 1 - muI * muI);
  float norm = std::sqrt(sin2ThetaI / Sin2Theta(wo));
  if (!std::isfinite(norm)) norm = 0;
  float sinPhi = std::sin(phi), cosPhi = std::cos(phi);
  Vec3f w = -Vec3f(norm * (cosPhi * wo.x - sinPhi * wo.y), norm * (sinPhi * wo.x + cosPhi * wo.y), muI);
  // Renormalise: rounding here compounds over bounces (pbrt-v3's comment).
  *wi = Normalize(w);
  return Colour(ak, mMax, Y, cosPhi, muI, muO);
}

float FourierBSDF::Pdf(const Vec3f &wo, const Vec3f &wi) const {
  float muI = CosTheta(-wi), muO = CosTheta(wo);
  float cosPhi = CosDPhi(-wi, wo);
  float *ak = tScratch.Get(size_t(table.mMax));
  int offsetI, offsetO;
  float weightsI[4], weightsO[4];
  if (!table.GetWeightsAndOffset(muI, &offsetI, weightsI) || !table.GetWeightsAndOffset(muO, &offsetO, weightsO))
    return 0;
  int mMax = Coefficients(muI, muO, ak, 1);
  float rho = 0;
  for (int o = 0; o < 4; ++o) {
    if (weightsO[o] == 0) continue;
    rho += weightsO[o] * table.cdf[size_t(offsetO + o) * size_t(table.nMu) + size_t(table.nMu - 1)] * (2 * Pi);
  }
  float Y = Fourier(ak, mMax, cosPhi);
  return (rho > 0 && Y > 0) ? (Y / rho) : 0;
}

// ---------------------------------------------------------------- material

namespace {

class FourierMaterial : public Material {
 public:
  std::shared_ptr<const FourierBSDFTable> table;  // nullptr: unreadable file
  std::shared_ptr<FloatTexture> bump;
  void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena, TransportMode mode, bool) const override {
    if (bump) Bump(*bump, si);
    si->bsdf = arena.New<BSDF>(*si);
    if (table) si->bsdf->Add(arena.New<FourierBSDF>(*table, mode));
  }
};

std::shared_ptr<const FourierBSDFTable> LoadShared(const std::string &filename, std::string *error) {
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const FourierBSDFTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto t = cache[filename].lock()) return t;
  auto t = std::make_shared<FourierBSDFTable>();
  if (!FourierBSDFTable::Read(filename, t.get(), error)) return nullptr;
  cache[filename] = t;
  return t;
}

std::shared_ptr<Material> CreateFourier(const MaterialEntity &, const TextureParams &tp) {
  auto m = std::make_shared<FourierMaterial>();
  m->bump = tp.GetFloatTextureOrNull("bumpmap");
  std::string file = tp.GetFilename("bsdffile", "");
  std::string error;
  if (file.empty()) {
    tp.Error("fourier: no \"string bsdffile\" given; the surface will not scatter (black), as in pbrt-v3");
  } else {
    m->table = LoadShared(file, &error);
    if (!m->table) tp.Error(error + "; the surface will not scatter (black), as in pbrt-v3");
  }
  return m;
}

LSC_REGISTER_PLUGIN(MaterialRegistry, "fourier", CreateFourier);

}  // namespace
}  // namespace lsc
