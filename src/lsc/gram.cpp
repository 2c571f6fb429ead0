#include "lsc/gram.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "lsc/metrics.h"

namespace lsc {

double LabLightnessWeight(double targetLuminance, float exposure) {
  double Y = std::max(0.0, double(exposure) * targetLuminance);
  double slope;
  if (Y <= 1.0) slope = 116.0 / 3.0 * std::pow(std::max(Y, 0.008856), -2.0 / 3.0);
  else slope = 0.25 * 116.0 / 3.0;  // clipped by the display: only partly visible
  slope *= exposure;
  return slope * slope;
}

namespace {

// Dot product with 4 x 8-wide independent accumulators (GCC/Clang vector
// extensions), so it vectorises without -ffast-math.
typedef float V8 __attribute__((vector_size(32)));
inline double Dot(const float *a, const float *b, size_t n) {
  V8 acc0 = {}, acc1 = {}, acc2 = {}, acc3 = {};
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    V8 a0, a1, a2, a3, b0, b1, b2, b3;
    std::memcpy(&a0, a + i, 32); std::memcpy(&b0, b + i, 32);
    std::memcpy(&a1, a + i + 8, 32); std::memcpy(&b1, b + i + 8, 32);
    std::memcpy(&a2, a + i + 16, 32); std::memcpy(&b2, b + i + 16, 32);
    std::memcpy(&a3, a + i + 24, 32); std::memcpy(&b3, b + i + 24, 32);
    acc0 += a0 * b0; acc1 += a1 * b1; acc2 += a2 * b2; acc3 += a3 * b3;
  }
  V8 acc = (acc0 + acc1) + (acc2 + acc3);
  double s = 0;
  for (int k = 0; k < 8; ++k) s += acc[k];
  for (; i < n; ++i) s += double(a[i]) * b[i];
  return s;
}

}  // namespace

GramSystem BuildLabWeightedGram(const DownsampledBasis &basis, const std::vector<int> &freeGroups,
                                const std::vector<bool> &fixedGroups, float exposure) {
  return BuildLabWeightedGram(basis, nullptr, freeGroups, fixedGroups, exposure);
}

GramSystem BuildLabWeightedGram(const DownsampledBasis &basisA, const DownsampledBasis *basisB,
                                const std::vector<int> &freeGroups, const std::vector<bool> &fixedGroups,
                                float exposure) {
  const int n = int(freeGroups.size());
  const int C = basisA.NumChannels();
  const size_t S = basisA.Stride();
  const size_t pixels = S / size_t(C);
  const int Gall = basisA.NumGroups();
  const bool cross = basisB != nullptr;
  const int nb = cross ? 2 : 1;
  GramSystem sys;
  sys.n = n;
  // Block of pixels whose weighted slices of all free groups fit in L2.
  size_t blockPixels =
      std::max<size_t>(32, (size_t(192) << 10) / (sizeof(float) * size_t(C) * size_t(n + 1) * size_t(nb)));
  const size_t blocks = (pixels + blockPixels - 1) / blockPixels;
  const size_t m = size_t(n) * size_t(n) + size_t(n) + 1;
  const size_t slice = blockPixels * size_t(C);
  // A fixed partition into super-blocks, each with its own accumulator,
  // summed in order: the result does not depend on thread scheduling.
  const size_t supers = std::min<size_t>(blocks, 16);
  std::vector<std::vector<double>> partial(supers, std::vector<double>(m, 0.0));
  tbb::parallel_for(size_t(0), supers, [&](size_t sb) {
    std::vector<double> &acc = partial[sb];
    // X[k]: n weighted group slices then the weighted residual, per basis k.
    std::vector<float> X(size_t(nb) * size_t(n + 1) * slice);
    std::vector<float> sw(blockPixels);
    auto slot = [&](int k, int i) { return X.data() + (size_t(k) * size_t(n + 1) + size_t(i)) * slice; };
    const size_t b0 = blocks * sb / supers, b1 = blocks * (sb + 1) / supers;
    for (size_t blk = b0; blk < b1; ++blk) {
      size_t p0 = blk * blockPixels, p1 = std::min(pixels, p0 + blockPixels);
      size_t len = (p1 - p0) * size_t(C);
      // Weights from the target (the mean of both bases when crossing, so the
      // weights do not correlate with either half's noise).
      for (size_t p = p0; p < p1; ++p) {
        double t[3] = {0, 0, 0};
        for (int k = 0; k < nb; ++k) {
          const DownsampledBasis &B = k == 0 ? basisA : *basisB;
          for (int g = 0; g < Gall; ++g) {
            const float *v = B.Group(g) + p * size_t(C);
            for (int c = 0; c < C; ++c) t[c] += v[c] / nb;
          }
        }
        double lum = C == 3 ? Rec709Luminance(float(t[0]), float(t[1]), float(t[2])) : t[0];
        sw[p - p0] = float(std::sqrt(LabLightnessWeight(lum, exposure)));
      }
      for (int k = 0; k < nb; ++k) {
        const DownsampledBasis &B = k == 0 ? basisA : *basisB;
        float *r = slot(k, n);
        for (size_t p = p0; p < p1; ++p) {
          double res[3] = {0, 0, 0};
          for (int g = 0; g < Gall; ++g) {
            if (!fixedGroups.empty() && fixedGroups[size_t(g)]) continue;
            const float *v = B.Group(g) + p * size_t(C);
            for (int c = 0; c < C; ++c) res[c] += v[c];
          }
          for (int c = 0; c < C; ++c) r[(p - p0) * size_t(C) + size_t(c)] = float(res[c] * sw[p - p0]);
        }
        for (int i = 0; i < n; ++i) {
          const float *src = B.Group(freeGroups[size_t(i)]) + p0 * size_t(C);
          float *dst = slot(k, i);
          for (size_t p = 0; p < p1 - p0; ++p)
            for (int c = 0; c < C; ++c) dst[p * size_t(C) + size_t(c)] = src[p * size_t(C) + size_t(c)] * sw[p];
        }
      }
      const int kb = cross ? 1 : 0;
      for (int i = 0; i < n; ++i) {
        const float *ai = slot(0, i), *bi = slot(kb, i);
        for (int j = i; j < n; ++j) {
          double v = Dot(ai, slot(kb, j), len);
          if (cross) v = 0.5 * (v + Dot(bi, slot(0, j), len));
          acc[size_t(i) * size_t(n) + size_t(j)] += v;
        }
        double v = Dot(ai, slot(kb, n), len);
        if (cross) v = 0.5 * (v + Dot(bi, slot(0, n), len));
        acc[size_t(n) * size_t(n) + size_t(i)] += v;
      }
      acc[m - 1] += Dot(slot(0, n), slot(kb, n), len);
    }
  });
  std::vector<double> total(m, 0.0);
  for (const std::vector<double> &v : partial)
    for (size_t i = 0; i < m; ++i) total[i] += v[i];
  sys.G.assign(size_t(n) * size_t(n), 0.0);
  sys.b.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      double v = total[size_t(i) * size_t(n) + size_t(j)];
      sys.G[size_t(i) * size_t(n) + size_t(j)] = v;
      sys.G[size_t(j) * size_t(n) + size_t(i)] = v;
    }
  for (int i = 0; i < n; ++i) sys.b[size_t(i)] = total[size_t(n) * size_t(n) + size_t(i)];
  sys.c = total[m - 1];
  return sys;
}

}  // namespace lsc
