// Real roots of a quadratic, shared by the analytic quadrics
// (geometry/quadric.h) and the realistic camera's spherical lens elements.
#pragma once
#include <cmath>
#include <utility>

namespace lsc {

// Roots of a t^2 + b t + c in ascending order. q = -(b + sign(b) sqrt(disc)) / 2
// never subtracts nearly equal numbers, so the small root keeps its precision
// (the textbook (-b +- sqrt(disc)) / 2a loses it when b^2 >> 4ac).
inline bool SolveQuadratic(double a, double b, double c, double *t0, double *t1) {
  double disc = b * b - 4 * a * c;
  if (disc < 0 || a == 0) return false;
  double root = std::sqrt(disc);
  double q = b < 0 ? -.5 * (b - root) : -.5 * (b + root);
  *t0 = q / a;
  *t1 = q != 0 ? c / q : *t0;
  if (*t0 > *t1) std::swap(*t0, *t1);
  return true;
}

}  // namespace lsc
