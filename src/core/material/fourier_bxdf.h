// pbrt-v3's tabulated FourierBSDF (Jakob et al. 2014, layerlab's ".bsdf"
// "SCATFUN" v1 files): an isotropic BSDF stored as Fourier series in the
// azimuth difference, with Catmull-Rom spline interpolation over the
// incident/outgoing zenith cosines, and pbrt-v3's sampling (2D spline
// inversion for mu_i, Newton-bisection for phi).
//
// Only what pbrt-v3 supports is read: flags == 1 (a BSDF, no harmonic
// extrapolation), 1 or 3 channels, one basis (untextured). Malformed,
// truncated or inconsistent files are rejected with an error message
// (never read out of bounds).
#pragma once
#include <string>
#include <vector>

#include "material/bxdf.h"

namespace lsc {

struct FourierBSDFTable {
  float eta = 1;            // relative IOR (bottom / top)
  int mMax = 0;             // longest series
  int nChannels = 0;        // 1 (luminance) or 3 (Y, R, B)
  int nMu = 0;              // zenith discretisation
  std::vector<float> mu;    // nMu nodes in [-1, 1]
  std::vector<int> m;       // nMu*nMu series lengths
  std::vector<int> aOffset; // nMu*nMu offsets into a
  std::vector<float> a;     // all coefficients
  std::vector<float> a0;    // nMu*nMu: a[aOffset] (the mean of each series)
  std::vector<float> cdf;   // nMu*nMu: per mu_o, CDF over mu_i
  std::vector<float> recip; // 1/k

  // Reads a file; false with *error set when it cannot be used.
  static bool Read(const std::string &filename, FourierBSDFTable *table, std::string *error);
  // Same from bytes in memory (name is only used in messages).
  static bool Parse(const std::vector<unsigned char> &bytes, const std::string &name, FourierBSDFTable *table,
                    std::string *error);

  const float *GetAk(int offsetI, int offsetO, int *mptr) const {
    size_t idx = size_t(offsetO) * size_t(nMu) + size_t(offsetI);
    *mptr = m[idx];
    return a.data() + aOffset[idx];
  }
  bool GetWeightsAndOffset(float cosTheta, int *offset, float weights[4]) const;
};

class FourierBSDF : public BxDF {
 public:
  FourierBSDF(const FourierBSDFTable &table, TransportMode mode)
      : BxDF(BSDF_REFLECTION | BSDF_TRANSMISSION | BSDF_GLOSSY), table(table), mode(mode) {}
  Spectrum f(const Vec3f &wo, const Vec3f &wi) const override;
  Spectrum Sample_f(const Vec3f &wo, Vec3f *wi, Vec2f u, float *pdf, uint8_t *sampledType) const override;
  float Pdf(const Vec3f &wo, const Vec3f &wi) const override;

 private:
  // Sums the weighted series around (muI, muO) into ak (nChannels x mMax);
  // returns the longest series length, or -1 outside the table.
  int Coefficients(float muI, float muO, float *ak, int channels) const;
  Spectrum Colour(const float *ak, int mMaxUsed, float Y, float cosPhi, float muI, float muO) const;
  const FourierBSDFTable &table;
  TransportMode mode;
};

// Fourier helpers (pbrt-v3's interpolation.h), exposed for tests. The
// Catmull-Rom spline helpers are in material/catmull_rom.h.
float Fourier(const float *a, int m, double cosPhi);
float SampleFourier(const float *ak, const float *recip, int m, float u, float *pdf, float *phiPtr);

}  // namespace lsc
