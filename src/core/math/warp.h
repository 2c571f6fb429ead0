// Sample warps (uniform square -> disk, hemisphere, sphere, cone, triangle)
// and piecewise-constant 1D/2D distributions, with pbrt-v3's conventions so
// that the same uniform samples land on the same directions.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "math/vecmath.h"

namespace lsc {

inline constexpr float OneMinusEpsilon = 0x1.fffffep-1f;

inline float SafeSqrt(float x) { return std::sqrt(std::max(0.f, x)); }
inline float SafeACos(float x) { return std::acos(Clamp(x, -1.f, 1.f)); }
inline float SafeASin(float x) { return std::asin(Clamp(x, -1.f, 1.f)); }
inline float Sqr(float x) { return x * x; }

inline Vec2f ConcentricSampleDisk(Vec2f u) {
  Vec2f o(2 * u.x - 1, 2 * u.y - 1);
  if (o.x == 0 && o.y == 0) return {0, 0};
  float r, theta;
  if (std::abs(o.x) > std::abs(o.y)) {
    r = o.x;
    theta = PiOver4 * (o.y / o.x);
  } else {
    r = o.y;
    theta = PiOver2 - PiOver4 * (o.x / o.y);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}
inline Vec3f CosineSampleHemisphere(Vec2f u) {
  Vec2f d = ConcentricSampleDisk(u);
  float z = SafeSqrt(1 - d.x * d.x - d.y * d.y);
  return {d.x, d.y, z};
}
inline float CosineHemispherePdf(float cosTheta) { return cosTheta * InvPi; }
inline Vec3f UniformSampleHemisphere(Vec2f u) {
  float z = u.x, r = SafeSqrt(1 - z * z), phi = 2 * Pi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float UniformHemispherePdf() { return Inv2Pi; }
inline Vec3f UniformSampleSphere(Vec2f u) {
  float z = 1 - 2 * u.x, r = SafeSqrt(1 - z * z), phi = 2 * Pi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float UniformSpherePdf() { return Inv4Pi; }
inline Vec3f UniformSampleCone(Vec2f u, float cosThetaMax) {
  float cosTheta = (1 - u.x) + u.x * cosThetaMax;
  float sinTheta = SafeSqrt(1 - cosTheta * cosTheta), phi = u.y * 2 * Pi;
  return {std::cos(phi) * sinTheta, std::sin(phi) * sinTheta, cosTheta};
}
inline float UniformConePdf(float cosThetaMax) { return 1 / (2 * Pi * (1 - cosThetaMax)); }
// Barycentrics (b0, b1) of a uniformly distributed point on a triangle.
inline Vec2f UniformSampleTriangle(Vec2f u) {
  float su0 = std::sqrt(u.x);
  return {1 - su0, u.y * su0};
}
inline Vec3f SphericalDirection(float sinTheta, float cosTheta, float phi) {
  return {Clamp(sinTheta, -1.f, 1.f) * std::cos(phi), Clamp(sinTheta, -1.f, 1.f) * std::sin(phi),
          Clamp(cosTheta, -1.f, 1.f)};
}
inline Vec3f SphericalDirection(float sinTheta, float cosTheta, float phi, const Vec3f &x,
                                const Vec3f &y, const Vec3f &z) {
  return sinTheta * std::cos(phi) * x + sinTheta * std::sin(phi) * y + cosTheta * z;
}
inline float SphericalTheta(const Vec3f &v) { return SafeACos(v.z); }
inline float SphericalPhi(const Vec3f &v) {
  float p = std::atan2(v.y, v.x);
  return p < 0 ? p + 2 * Pi : p;
}
inline float PowerHeuristic(int nf, float fPdf, int ng, float gPdf) {
  float f = nf * fPdf, g = ng * gPdf;
  if (std::isinf(f * f)) return 1.f;
  return (f * f) / (f * f + g * g);
}

// The first index in [first, first + len) whose value exceeds u (first + len
// when none does), for values that never decrease (binary search). The
// steps are selected arithmetically, not branched on: each comparison is a
// coin toss for the branch predictor (the light choice of a 33-light scene
// spent most of its time in those mispredictions). The same comparisons in
// the same order as the branching search, so the same index for any input.
inline int FirstCdfAbove(const float *c, int first, int len, float u) {
  while (len > 0) {
    const int half = len >> 1;
    const int take = -int(c[first + half] <= u);  // all ones: go right
    first += (half + 1) & take;
    len = half + ((len - 2 * half - 1) & take);  // right: len - half - 1
  }
  return first;
}

// Index of the last of the n + 1 = `size` cdf entries that is <= u, clamped
// to [0, n - 1]: Distribution1D's, and that of tables that keep their CDF
// elsewhere (the spatial light strategy's voxels).
inline int FindCdfInterval(const float *cdf, int size, float u) {
  return Clamp(FirstCdfAbove(cdf, 0, size, u) - 1, 0, size - 2);
}

// Piecewise-constant 1D distribution (pbrt-v3's Distribution1D).
struct Distribution1D {
  std::vector<float> func, cdf;
  float funcInt = 0;
  Distribution1D() = default;
  Distribution1D(const float *f, int n) : func(f, f + n), cdf(size_t(n) + 1) {
    cdf[0] = 0;
    for (int i = 1; i < n + 1; ++i) cdf[size_t(i)] = cdf[size_t(i) - 1] + func[size_t(i) - 1] / float(n);
    funcInt = cdf[size_t(n)];
    if (funcInt == 0) {
      for (int i = 1; i < n + 1; ++i) cdf[size_t(i)] = float(i) / float(n);
    } else {
      for (int i = 1; i < n + 1; ++i) cdf[size_t(i)] /= funcInt;
    }
  }
  int Count() const { return int(func.size()); }
  // Index of the last cdf entry <= u, clamped to [0, n-1].
  int FindInterval(float u) const { return FindCdfInterval(cdf.data(), int(cdf.size()), u); }
  float SampleContinuous(float u, float *pdf, int *off = nullptr) const {
    return SampleInInterval(FindInterval(u), u, pdf, off);
  }
  // SampleContinuous once u's interval (FindInterval(u)) is known.
  float SampleInInterval(int offset, float u, float *pdf, int *off = nullptr) const {
    if (off) *off = offset;
    float du = u - cdf[size_t(offset)];
    if (cdf[size_t(offset) + 1] - cdf[size_t(offset)] > 0) du /= cdf[size_t(offset) + 1] - cdf[size_t(offset)];
    if (pdf) *pdf = funcInt > 0 ? func[size_t(offset)] / funcInt : 0;
    return (float(offset) + du) / float(Count());
  }
  int SampleDiscrete(float u, float *pdf = nullptr, float *uRemapped = nullptr) const {
    int offset = FindInterval(u);
    if (pdf) *pdf = funcInt > 0 ? func[size_t(offset)] / (funcInt * float(Count())) : 0;
    if (uRemapped && cdf[size_t(offset) + 1] > cdf[size_t(offset)])
      *uRemapped = (u - cdf[size_t(offset)]) / (cdf[size_t(offset) + 1] - cdf[size_t(offset)]);
    return offset;
  }
  float DiscretePDF(int index) const {
    return funcInt > 0 ? func[size_t(index)] / (funcInt * float(Count())) : 0;
  }
};

// Piecewise-constant 2D distribution over [0,1]^2 (rows = v), sampling and
// pdfs as pbrt-v3's Distribution2D, to the bit.
//
// Environment maps make large ones (pbrt-v3 builds the distribution at twice
// the map's resolution: a 2048x1024 map gives 2048 rows of 4097 CDF values,
// 64 MB with the function values), and there a row's binary search is a
// chain of a dozen dependent cache misses. So every row also keeps each
// kStride-th CDF value in a small table: the search runs there first, then
// within one block of kStride values, both prefetched line by line. As the
// CDF never decreases, that finds the interval the plain search finds; a
// row that does decrease (negative texels) or has NaNs disables the table.
//
// The function values are only read for the pdf of one cell. An owner that
// can recompute them bit for bit (the environment light: a bilinear lookup
// of its map, whose texels it reads at the sample anyway) drops them
// (DropFunc) and passes a funcAt(iu, iv) to the sampling and pdf calls:
// half the memory, and no miss on a second table.
struct Distribution2D {
  Distribution2D() = default;
  Distribution2D(const float *f, int nu, int nv) : nu_(nu), nv_(nv) {
    cdf_.resize(size_t(nv) * size_t(nu + 1));
    rowInt_.resize(size_t(nv));
    for (int v = 0; v < nv; ++v) {
      // Distribution1D's arithmetic, so that every value is pbrt-v3's.
      Distribution1D row(&f[size_t(v) * size_t(nu)], nu);
      std::copy(row.cdf.begin(), row.cdf.end(), cdf_.begin() + std::ptrdiff_t(size_t(v) * size_t(nu + 1)));
      rowInt_[size_t(v)] = row.funcInt;
    }
    func_.assign(f, f + size_t(nu) * size_t(nv));
    marginal = Distribution1D(rowInt_.data(), nv);
    BuildCoarse();
  }
  Distribution1D marginal;

  int CountU() const { return nu_; }
  int CountV() const { return nv_; }
  bool HasFunc() const { return !func_.empty(); }
  // Frees the function values; from then on only the calls that take a
  // funcAt may be used.
  void DropFunc() { std::vector<float>().swap(func_); }
  float Func(int iu, int iv) const { return func_[size_t(iv) * size_t(nu_) + size_t(iu)]; }

  Vec2f SampleContinuous(Vec2f u, float *pdf) const {
    return SampleContinuous(
        u, pdf, [](float, float, float) {}, [this](int iu, int iv) { return Func(iu, iv); });
  }
  // The same, with the cell's function value from funcAt(iu, iv); and once
  // the sample's row and a range of u that holds its interval are known
  // (before the row's block of CDF values is read), calls willSample(v, u0,
  // u1): the sample is (u', v) with u' in [u0, u1], so the caller can
  // prefetch what it will read there, and those misses overlap the block's.
  template <typename F, typename G>
  Vec2f SampleContinuous(Vec2f u, float *pdf, F &&willSample, G &&funcAt) const {
    float pdfV;
    int v;
    const float d1 = marginal.SampleContinuous(u.y, &pdfV, &v);
    const float *cdf = &cdf_[size_t(v) * size_t(nu_ + 1)];
    int offset;
    if (coarseCount_) {
      offset = RowInterval(v, u.x, [&](int first, int last) {
        willSample(d1, float(first) / float(nu_), float(last + 1) / float(nu_));
      });
    } else {
      offset = FindCdfInterval(cdf, nu_ + 1, u.x);
    }
    // Distribution1D::SampleInInterval.
    float du = u.x - cdf[offset];
    if (cdf[offset + 1] - cdf[offset] > 0) du /= cdf[offset + 1] - cdf[offset];
    const float rowInt = rowInt_[size_t(v)];
    const float pdfU = rowInt > 0 ? funcAt(offset, v) / rowInt : 0;
    *pdf = pdfU * pdfV;
    return {(float(offset) + du) / float(nu_), d1};
  }
  // The cell p lies in.
  void Cell(Vec2f p, int *iu, int *iv) const {
    *iu = Clamp(int(p.x * float(nu_)), 0, nu_ - 1);
    *iv = Clamp(int(p.y * float(nv_)), 0, nv_ - 1);
  }
  // The density of a cell whose function value is f.
  float PdfOfFunc(float f) const { return marginal.funcInt == 0 ? 0 : f / marginal.funcInt; }
  float Pdf(Vec2f p) const {
    int iu, iv;
    Cell(p, &iu, &iv);
    return PdfOfFunc(Func(iu, iv));
  }

 private:
  static constexpr int kStride = 32;     // CDF values per block (128 bytes)
  static constexpr int kMinCount = 512;  // rows with fewer CDF values search directly
  int nu_ = 0, nv_ = 0;
  std::vector<float> cdf_;     // row v: its nu + 1 normalised CDF values
  std::vector<float> rowInt_;  // row v's integral (Distribution1D::funcInt)
  std::vector<float> func_;    // row-major function values, unless dropped
  std::vector<float> coarse_;  // row v: cdf[0], cdf[kStride], ... (coarseCount_ each)
  int coarseCount_ = 0;        // 0: no table

  void BuildCoarse() {
    const int size = nu_ + 1;
    if (size < kMinCount) return;
    for (size_t i = 1; i < cdf_.size(); ++i)
      if (i % size_t(size) != 0 && !(cdf_[i] >= cdf_[i - 1])) return;
    const int count = (size + kStride - 1) / kStride;
    coarse_.resize(size_t(nv_) * size_t(count));
    for (int v = 0; v < nv_; ++v)
      for (int k = 0; k < count; ++k)
        coarse_[size_t(v) * size_t(count) + size_t(k)] = cdf_[size_t(v) * size_t(size) + size_t(k) * kStride];
    coarseCount_ = count;
  }
  static void PrefetchLines(const float *p, int n) {
    for (int i = 0; i < n; i += 16) __builtin_prefetch(p + i);
    __builtin_prefetch(p + n - 1);
  }
  // Row v's interval for u (FindCdfInterval) through the table. Before the
  // block is read, the intervals it can return, [first, last], are known:
  // willRead(first, last) is called then.
  template <typename F>
  int RowInterval(int v, float u, F &&willRead) const {
    const float *coarse = &coarse_[size_t(v) * size_t(coarseCount_)];
    const int size = nu_ + 1;
    const float *cdf = &cdf_[size_t(v) * size_t(size)];
    PrefetchLines(coarse, coarseCount_);
    // k table values are <= u: cdf[(k - 1) kStride] <= u < cdf[k kStride],
    // so the first CDF value above u is in ((k - 1) kStride, k kStride].
    const int k = FirstCdfAbove(coarse, 0, coarseCount_, u);
    if (k == 0) {
      willRead(0, 0);
      return 0;
    }
    const int lo = (k - 1) * kStride + 1, hi = std::min(k * kStride, size);
    // The interval is (first value above u) - 1, in [lo - 1, hi - 1] (and
    // then clamped to [0, size - 2]).
    PrefetchLines(cdf + lo, hi - lo);
    willRead(std::min(lo - 1, size - 2), std::min(hi - 1, size - 2));
    const int above = FirstCdfAbove(cdf, lo, hi - lo, u);
    return Clamp(above - 1, 0, size - 2);
  }
};

}  // namespace lsc
