// Catmull-Rom splines on non-uniform nodes (pbrt-v3's interpolation.h):
// evaluation weights, integration with a running CDF, inversion of a
// monotone spline, and sampling of a 2D table along its second axis. Used by
// the tabulated Fourier BSDF and the tabulated BSSRDF profile.
//
// The spline through (x_i, f_i) is the cubic Hermite interpolant with
// derivatives from central differences (one-sided at the ends), so all
// functions here agree on the same curve.
#pragma once
#include "math/vecmath.h"

namespace lsc {

// Largest index i in [0, size - 2] with pred(i) true (pred monotone:
// true..true false..false); 0 when pred(0) is false.
template <typename Predicate>
int FindInterval(int size, const Predicate &pred) {
  int first = 0, len = size;
  while (len > 0) {
    int half = len >> 1, middle = first + half;
    if (pred(middle)) {
      first = middle + 1;
      len -= half + 1;
    } else {
      len = half;
    }
  }
  return Clamp(first - 1, 0, size - 2);
}

// Weights of the four nodes offset..offset+3 whose values interpolate x
// (weights of nodes outside the table are 0). False when x is outside
// [nodes[0], nodes[size-1]].
bool CatmullRomWeights(int size, const float *nodes, float x, int *offset, float *weights);

// Samples the second axis of values[size1][size2] (interpolated at alpha on
// the first axis) proportionally to the spline, given cdf = the running
// integrals from IntegrateCatmullRom. Optionally returns the spline value
// and the density (value / total integral) at the sample.
float SampleCatmullRom2D(int size1, int size2, const float *nodes1, const float *nodes2, const float *values,
                         const float *cdf, float alpha, float u, float *fval = nullptr, float *pdf = nullptr);

// Integral of the spline over [x[0], x[n-1]]; cdf[i] receives the integral
// over [x[0], x[i]] (n entries).
float IntegrateCatmullRom(int n, const float *x, const float *values, float *cdf);

// x with spline(x) = u for a monotonically increasing spline; x[0] or
// x[n-1] when u is outside the range of values.
float InvertCatmullRom(int n, const float *x, const float *values, float u);

}  // namespace lsc
