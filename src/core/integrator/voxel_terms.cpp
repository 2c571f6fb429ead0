// The spatial light distribution's voxel terms for area lights with drawn
// points (LightDistribution::AreaSampleTerms). A file of its own because it
// is compiled with -fno-math-errno (CMakeLists.txt): otherwise std::sqrt
// keeps a branch to the library call that sets errno for negative inputs,
// which keeps the loop scalar. Its argument is a sum of squares, never
// negative, and the instruction's result is the same either way.
#include <cmath>

#include "integrator/integrator.h"

namespace lsc {

// Shape::ToSolidAngle and DiffuseAreaLight::L written out on coordinates:
// wi = pShape - ref (no term when zero), its squared length (also
// ToSolidAngle's DistanceSquared: the same differences negated), wi
// normalised as Normalize does (times 1 / length), pdf = pdfArea x (d^2 /
// |n . -wi|), infinite -> 0, and the radiance's luminance where the light
// faces -wi (n . -wi > 0) or is two-sided, divided by pdf when pdf > 0.
void LightDistribution::AreaSampleTerms(const AreaSamples &a, const float *rx, const float *ry, const float *rz,
                                        float *terms) {
  const float lum = a.luminance;
  const bool twoSided = a.twoSided;
  for (int i = 0; i < AreaSamples::kCount; ++i) {
    const float dx = a.px[i] - rx[i], dy = a.py[i] - ry[i], dz = a.pz[i] - rz[i];
    const float d2 = dx * dx + dy * dy + dz * dz;
    const float inv = 1 / std::sqrt(d2);
    const float wx = -(dx * inv), wy = -(dy * inv), wz = -(dz * inv);  // -wi
    const float cosLight = a.nx[i] * wx + a.ny[i] * wy + a.nz[i] * wz;
    const float pdf0 = a.pdfArea[i] * (d2 / std::abs(cosLight));
    const float pdf = std::abs(pdf0) == INFINITY ? 0.f : pdf0;
    const float L = (twoSided || cosLight > 0) ? lum : 0.f;
    const float term = L / pdf;  // for every point (no branch: vectorised), used where pdf > 0
    terms[i] = (d2 != 0 && pdf > 0) ? term : 0.f;
  }
}

}  // namespace lsc
