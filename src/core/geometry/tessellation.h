// Tessellations behind pbrt-v3's "loopsubdiv", "heightfield" and "nurbs"
// shapes, exposed (object space, no transform) for tests and tools.
#pragma once
#include <string>
#include <vector>

#include "math/vecmath.h"

namespace lsc {

// pbrt-v3's Loop subdivision: nLevels refinements, then vertices moved to the
// limit surface. nOut: unnormalised limit normals (pbrt-v3's cross(S, T)).
// Returns false with *error set on topology it cannot handle.
bool LoopSubdivide(const std::vector<Vec3f> &P, const std::vector<int> &indices, int nLevels,
                   std::vector<Vec3f> *pOut, std::vector<Vec3f> *nOut, std::vector<int> *indicesOut,
                   std::string *error);

// pbrt-v3's heightfield: nu x nv samples z over [0,1]^2, two triangles per
// cell, uv = (x, y). Returns false with *error on bad sizes.
bool TessellateHeightfield(int nu, int nv, const std::vector<float> &Pz, std::vector<Vec3f> *pOut,
                           std::vector<Vec2f> *uvOut, std::vector<int> *indicesOut, std::string *error);

}  // namespace lsc

namespace lsc {

// A NURBS patch as pbrt-v3's "nurbs" takes it; Pw holds nu*nv homogeneous
// control points (x, y, z, w), u varying fastest.
struct NurbsPatch {
  int nu = 0, nv = 0, uorder = 0, vorder = 0;
  std::vector<float> uknots, vknots;
  float u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  std::vector<float> Pw;
};
// pbrt-v3's tessellation: a dice x dice grid of surface points (dice = 30)
// over [u0,u1] x [v0,v1], normals normalize(dp/du x dp/dv) (zero where
// degenerate), uv = the parameters, two triangles per cell. Returns false
// with *error when the patch is inconsistent (knot counts, orders,
// decreasing knots, ...).
bool TessellateNurbs(const NurbsPatch &patch, int dice, std::vector<Vec3f> *pOut, std::vector<Vec3f> *nOut,
                     std::vector<Vec2f> *uvOut, std::vector<int> *indicesOut, std::string *error);

}  // namespace lsc
