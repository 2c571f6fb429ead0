#include "lsc/equal_quality_time.h"

#include <algorithm>
#include <cmath>

#include "lsc/box_mean.h"
#include "lsc/group_basis.h"

namespace lsc {

RenderVariance VarianceFromHalves(const LightGroupImage &render, const std::vector<float> &reference) {
  RenderVariance v;
  if (render.NumHalves() < 2 || render.NumPixels() <= 0) return v;
  const std::vector<float> a = GroupImageView(render, 0).Beauty(), b = GroupImageView(render, 1).Beauty();
  const size_t n = a.size() / 3;
  if (reference.size() != a.size() || n == 0) return v;
  double sum = 0, sum2 = 0;
  for (size_t p = 0; p < n; ++p) {
    double x = 0;
    for (int c = 0; c < 3; ++c) {
      const size_t i = 3 * p + size_t(c);
      const double d = double(a[i]) - b[i], r = reference[i];
      x += d * d / 4 / (r * r + 0.01);
    }
    x /= 3;
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / double(n), var = std::max(0.0, sum2 / double(n) - mean * mean);
  const double spp = double(std::max<int64_t>(1, render.samplesPerPixel));
  v.perSample = mean * spp;
  v.se = std::sqrt(var / double(n)) * spp;
  return v;
}

namespace {
constexpr double kZ95 = 1.959964;  // the two-sided 95 % normal quantile
}  // namespace

double StudentT95(int dof) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228};
  if (dof < 1) return kTable[0];
  if (dof <= 10) return kTable[dof - 1];
  // Cornish-Fisher to 1 / dof^2: within 0.002 of the exact quantile from 11 on.
  const double z = kZ95, z3 = z * z * z, z5 = z3 * z * z, n = dof;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n);
}

RenderVariance VarianceOverSeeds(const std::vector<std::vector<float>> &renders, const std::vector<float> &reference,
                                 double spp) {
  RenderVariance v;
  const size_t K = renders.size(), n = reference.size() / 3;
  if (K < 2 || n == 0) return v;
  for (const std::vector<float> &r : renders)
    if (r.size() != reference.size()) return v;
  // Per pixel x = the seeds' sample variance (normalised, mean of the
  // channels); for the jackknife also x with each seed left out, from the
  // same sums: var without s = (S2 - y_s^2 - (S1 - y_s)^2 / (K - 1)) / (K - 2).
  double sum = 0, sum2 = 0;
  std::vector<double> leftOut(K, 0.0);
  for (size_t p = 0; p < n; ++p) {
    double x = 0;
    for (int c = 0; c < 3; ++c) {
      const size_t i = 3 * p + size_t(c);
      double s1 = 0, s2 = 0;
      for (const std::vector<float> &r : renders) {
        s1 += r[i];
        s2 += double(r[i]) * r[i];
      }
      const double m = s1 / double(K), ref = reference[i], w = 1 / (ref * ref + 0.01);
      double m2 = 0;
      for (const std::vector<float> &r : renders) m2 += (r[i] - m) * (r[i] - m);
      x += m2 / double(K - 1) * w;
      if (K >= 3)
        for (size_t s = 0; s < K; ++s) {
          const double y = renders[s][i], a = s1 - y;
          leftOut[s] += std::max(0.0, s2 - y * y - a * a / double(K - 1)) / double(K - 2) * w / 3;
        }
    }
    x /= 3;
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / double(n), var = std::max(0.0, sum2 / double(n) - mean * mean);
  double se = std::sqrt(var / double(n));
  if (K >= 3) {
    // On log v, the scale the intervals are built on (a variance's estimate
    // is skewed; its log much less so).
    double jm = 0, jv = 0;
    for (double &l : leftOut) jm += (l = std::log(std::max(l / double(n), 1e-300)));
    jm /= double(K);
    for (double l : leftOut) jv += (l - jm) * (l - jm);
    const double jackknifeLog = std::sqrt(double(K - 1) / double(K) * jv) * StudentT95(int(K) - 1) / kZ95;
    se = std::max(se, jackknifeLog * mean);
  }
  v.perSample = mean * spp;
  v.se = se * spp;
  v.seeds = int(K);
  return v;
}

std::vector<float> NormalisationReference(const std::vector<float> &image, int width, int height, int radius) {
  if (radius <= 0 || width <= 0 || height <= 0 || image.size() != size_t(width) * size_t(height) * 3) return image;
  std::vector<float> out = image, tmp(image.size());
  BoxMean(out.data(), tmp.data(), width, height, 3, radius);
  return out;
}

Speedup EqualQualitySpeedup(const RenderVariance &o, double cO, const RenderVariance &r, double cR, double bias2,
                            double bias2Se, double N, double timingSd, double z) {
  Speedup s;
  if (!(o.perSample > 0) || !(r.perSample > 0) || !(cO > 0) || !(cR > 0)) return s;
  const double reach = 1 - std::max(0.0, bias2) * N / o.perSample;
  if (!(reach > 0)) return s;  // the reduced scene never reaches the original's quality
  s.value = (o.perSample * cO) / (r.perSample * cR) * reach;
  const double dReach = (N / o.perSample) / reach;  // d log(reach) / d b^2 (in magnitude)
  const double var = std::pow(o.se / o.perSample, 2) + std::pow(r.se / r.perSample, 2) + 2 * timingSd * timingSd +
                     std::pow(dReach * bias2Se, 2);
  const double sd = std::sqrt(var);
  s.low = s.value * std::exp(-z * sd);
  s.high = s.value * std::exp(z * sd);
  return s;
}

}  // namespace lsc
