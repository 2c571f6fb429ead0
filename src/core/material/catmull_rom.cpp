#include "material/catmull_rom.h"

#include <algorithm>
#include <cmath>

namespace lsc {

namespace {
// Derivative estimates (times the segment width) at both ends of segment
// [x[i], x[i+1]] of the spline through value(0..n-1).
template <typename Value>
void SegmentDerivatives(int n, const float *x, int i, const Value &value, float *d0, float *d1) {
  float f0 = value(i), f1 = value(i + 1), width = x[i + 1] - x[i];
  *d0 = i > 0 ? width * (f1 - value(i - 1)) / (x[i + 1] - x[i - 1]) : f1 - f0;
  *d1 = i + 2 < n ? width * (value(i + 2) - f0) / (x[i + 2] - x[i]) : f1 - f0;
}
}  // namespace

bool CatmullRomWeights(int size, const float *nodes, float x, int *offset, float *weights) {
  if (!(x >= nodes[0] && x <= nodes[size - 1])) return false;
  int idx = FindInterval(size, [&](int i) { return nodes[i] <= x; });
  *offset = idx - 1;
  float x0 = nodes[idx], x1 = nodes[idx + 1];
  float t = (x - x0) / (x1 - x0), t2 = t * t, t3 = t2 * t;
  weights[1] = 2 * t3 - 3 * t2 + 1;
  weights[2] = -2 * t3 + 3 * t2;
  if (idx > 0) {
    float w0 = (t3 - 2 * t2 + t) * (x1 - x0) / (x1 - nodes[idx - 1]);
    weights[0] = -w0;
    weights[2] += w0;
  } else {
    float w0 = t3 - 2 * t2 + t;
    weights[0] = 0;
    weights[1] -= w0;
    weights[2] += w0;
  }
  if (idx + 2 < size) {
    float w3 = (t3 - t2) * (x1 - x0) / (nodes[idx + 2] - x0);
    weights[1] -= w3;
    weights[3] = w3;
  } else {
    float w3 = t3 - t2;
    weights[1] -= w3;
    weights[2] += w3;
    weights[3] = 0;
  }
  return true;
}

float SampleCatmullRom2D(int size1, int size2, const float *nodes1, const float *nodes2, const float *values,
                         const float *cdf, float alpha, float u, float *fval, float *pdf) {
  int offset;
  float weights[4];
  if (!CatmullRomWeights(size1, nodes1, alpha, &offset, weights)) {
    if (pdf) *pdf = 0;
    return 0;
  }
  auto interpolate = [&](const float *array, int idx) {
    float value = 0;
    for (int i = 0; i < 4; ++i)
      if (weights[i] != 0) value += array[(offset + i) * size2 + idx] * weights[i];
    return value;
  };
  float maximum = interpolate(cdf, size2 - 1);
  u *= maximum;
  int idx = FindInterval(size2, [&](int i) { return interpolate(cdf, i) <= u; });
  float f0 = interpolate(values, idx), f1 = interpolate(values, idx + 1);
  float x0 = nodes2[idx], x1 = nodes2[idx + 1];
  float width = x1 - x0;
  float d0, d1;
  u = (u - interpolate(cdf, idx)) / width;
  SegmentDerivatives(size2, nodes2, idx, [&](int i) { return interpolate(values, i); }, &d0, &d1);
  // Invert the segment's integral: start from the linear interpolant's
  // inverse, then Newton steps safeguarded by bisection.
  float t;
  if (f0 != f1) t = (f0 - std::sqrt(std::max(0.f, f0 * f0 + 2 * u * (f1 - f0)))) / (f0 - f1);
  else t = u / f0;
  float a = 0, b = 1, Fhat = 0, fhat = 0;
  for (int iter = 0; iter < 100; ++iter) {
    if (!(t >= a && t <= b)) t = 0.5f * (a + b);
    Fhat = t * (f0 + t * (.5f * d0 + t * ((1.f / 3.f) * (-2 * d0 - d1) + f1 - f0 + t * (.25f * (d0 + d1) + .5f * (f0 - f1)))));
    fhat = f0 + t * (d0 + t * (-2 * d0 - d1 + 3 * (f1 - f0) + t * (d0 + d1 + 2 * (f0 - f1))));
    if (std::abs(Fhat - u) < 1e-6f || b - a < 1e-6f) break;
    if (Fhat - u < 0) a = t;
    else b = t;
    t -= (Fhat - u) / fhat;
  }
  if (fval) *fval = fhat;
  if (pdf) *pdf = fhat / maximum;
  return x0 + width * t;
}

float IntegrateCatmullRom(int n, const float *x, const float *values, float *cdf) {
  float sum = 0;
  cdf[0] = 0;
  auto value = [&](int i) { return values[i]; };
  for (int i = 0; i < n - 1; ++i) {
    float d0, d1;
    SegmentDerivatives(n, x, i, value, &d0, &d1);
    // Integral of the Hermite cubic over the segment.
    sum += ((d0 - d1) * (1.f / 12.f) + (values[i] + values[i + 1]) * .5f) * (x[i + 1] - x[i]);
    cdf[i + 1] = sum;
  }
  return sum;
}

float InvertCatmullRom(int n, const float *x, const float *values, float u) {
  if (!(u > values[0])) return x[0];
  if (!(u < values[n - 1])) return x[n - 1];
  int i = FindInterval(n, [&](int k) { return values[k] <= u; });
  float f0 = values[i], f1 = values[i + 1], d0, d1;
  SegmentDerivatives(n, x, i, [&](int k) { return values[k]; }, &d0, &d1);
  // Newton's method on the segment's cubic, safeguarded by bisection.
  float a = 0, b = 1, t = .5f;
  for (int iter = 0; iter < 100; ++iter) {
    if (!(t >= a && t <= b)) t = .5f * (a + b);
    float t2 = t * t, t3 = t2 * t;
    float Fhat = (2 * t3 - 3 * t2 + 1) * f0 + (-2 * t3 + 3 * t2) * f1 + (t3 - 2 * t2 + t) * d0 + (t3 - t2) * d1;
    float fhat = (6 * t2 - 6 * t) * f0 + (-6 * t2 + 6 * t) * f1 + (3 * t2 - 4 * t + 1) * d0 + (3 * t2 - 2 * t) * d1;
    if (std::abs(Fhat - u) < 1e-6f || b - a < 1e-6f) break;
    if (Fhat - u < 0) a = t;
    else b = t;
    t -= (Fhat - u) / fhat;
  }
  return x[i] + t * (x[i + 1] - x[i]);
}

}  // namespace lsc
