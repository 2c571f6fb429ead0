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

RenderVariance VarianceOverSeeds(const std::vector<std::vector<float>> &renders, const std::vector<float> &reference,
                                 double spp) {
  RenderVariance v;
  const size_t K = renders.size(), n = reference.size() / 3;
  if (K < 2 || n == 0) return v;
  for (const std::vector<float> &r : renders)
    if (r.size() != reference.size()) return v;
  double sum = 0, sum2 = 0;
  for (size_t p = 0; p < n; ++p) {
    double x = 0;
    for (int c = 0; c < 3; ++c) {
      const size_t i = 3 * p + size_t(c);
      double m = 0, m2 = 0;
      for (const std::vector<float> &r : renders) m += r[i];
      m /= double(K);
      for (const std::vector<float> &r : renders) m2 += (r[i] - m) * (r[i] - m);
      const double ref = reference[i];
      x += m2 / double(K - 1) / (ref * ref + 0.01);
    }
    x /= 3;
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / double(n), var = std::max(0.0, sum2 / double(n) - mean * mean);
  v.perSample = mean * spp;
  v.se = std::sqrt(var / double(n)) * spp;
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
