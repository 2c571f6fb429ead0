// Surface and light-sample interactions, and pbrt-v3's conservative ray
// spawning (origins offset by the floating-point error bound pError along the
// geometric normal, so that a spawned ray never re-hits its own surface).
#pragma once
#include <cstring>
#include <limits>

#include "math/vecmath.h"

namespace lsc {

class Material;
class AreaLight;
class BSDF;
class BSSRDF;

inline constexpr float MachineEpsilon = std::numeric_limits<float>::epsilon() * 0.5f;
inline constexpr float Gamma(int n) { return (float(n) * MachineEpsilon) / (1 - float(n) * MachineEpsilon); }
inline constexpr float ShadowEpsilon = 0.0001f;

inline float NextFloatUp(float v) {
  if (std::isinf(v) && v > 0.f) return v;
  if (v == -0.f) v = 0.f;
  uint32_t ui;
  std::memcpy(&ui, &v, 4);
  if (v >= 0) ++ui; else --ui;
  std::memcpy(&v, &ui, 4);
  return v;
}
inline float NextFloatDown(float v) {
  if (std::isinf(v) && v < 0.f) return v;
  if (v == 0.f) v = -0.f;
  uint32_t ui;
  std::memcpy(&ui, &v, 4);
  if (v > 0) --ui; else ++ui;
  std::memcpy(&v, &ui, 4);
  return v;
}

inline Vec3f OffsetRayOrigin(const Vec3f &p, const Vec3f &pError, const Vec3f &n, const Vec3f &w) {
  float d = Dot(Abs(n), pError);
  Vec3f offset = d * n;
  if (Dot(w, n) < 0) offset = -offset;
  Vec3f po = p + offset;
  for (int i = 0; i < 3; ++i) {
    if (offset[i] > 0) po[i] = NextFloatUp(po[i]);
    else if (offset[i] < 0) po[i] = NextFloatDown(po[i]);
  }
  return po;
}

// A point with its error bound and geometric normal (n = 0 for points in
// space / on point lights).
struct Interaction {
  Vec3f p, pError, n, wo;
  float time = 0;
  // Media on the two sides of the surface (n points to the outside; both
  // equal for points in a medium and for surfaces that are no medium
  // boundary; nullptr = vacuum). Spawned rays carry the one on their side.
  const Medium *mediumInside = nullptr, *mediumOutside = nullptr;

  const Medium *GetMedium(const Vec3f &w) const { return Dot(w, n) > 0 ? mediumOutside : mediumInside; }
  Ray SpawnRay(const Vec3f &d) const {
    return Ray(OffsetRayOrigin(p, pError, n, d), d, INFINITY, time, GetMedium(d));
  }
  Ray SpawnRayTo(const Vec3f &p2) const {
    Vec3f o = OffsetRayOrigin(p, pError, n, p2 - p);
    return Ray(o, p2 - o, 1 - ShadowEpsilon, time, GetMedium(p2 - p));
  }
  Ray SpawnRayTo(const Interaction &it) const {
    Vec3f o = OffsetRayOrigin(p, pError, n, it.p - p);
    Vec3f t = OffsetRayOrigin(it.p, it.pError, it.n, o - it.p);
    return Ray(o, t - o, 1 - ShadowEpsilon, time, GetMedium(t - o));
  }
};

// A ray with optional offset rays one pixel over in x and y (for texture
// filtering, as pbrt-v3's RayDifferential).
struct RayDifferential : Ray {
  bool hasDifferentials = false;
  Vec3f rxOrigin, ryOrigin, rxDirection, ryDirection;
  RayDifferential() = default;
  RayDifferential(const Ray &r) : Ray(r) {}
  void ScaleDifferentials(float s) {
    rxOrigin = o + (rxOrigin - o) * s;
    ryOrigin = o + (ryOrigin - o) * s;
    rxDirection = d + (rxDirection - d) * s;
    ryDirection = d + (ryDirection - d) * s;
  }
};

struct ShadingFrame {
  Vec3f n, dpdu, dpdv, dndu, dndv;
};

struct SurfaceInteraction : Interaction {
  Vec2f uv;
  Vec3f dpdu, dpdv, dndu, dndv;
  ShadingFrame shading;
  // Screen-space derivatives for texture filtering (zero when unknown).
  Vec3f dpdx, dpdy;
  float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
  const Material *material = nullptr;   // nullptr = interface (no BSDF)
  const AreaLight *areaLight = nullptr; // emitter at this point, if any
  BSDF *bsdf = nullptr;
  // Subsurface scattering below the surface (material/bssrdf.h), set by
  // subsurface materials beside their dielectric BSDF; nullptr otherwise.
  const BSSRDF *bssrdf = nullptr;
  int faceIndex = 0;

  // Fills the geometric frame as pbrt-v3's SurfaceInteraction constructor:
  // n = normalize(cross(dpdu, dpdv)), flipped when flipNormal
  // (ReverseOrientation XOR transform swaps handedness).
  void Set(const Vec3f &p_, const Vec3f &pError_, Vec2f uv_, const Vec3f &wo_, const Vec3f &dpdu_,
           const Vec3f &dpdv_, const Vec3f &dndu_, const Vec3f &dndv_, float time_, bool flipNormal) {
    p = p_; pError = pError_; uv = uv_; wo = wo_; time = time_;
    dpdu = dpdu_; dpdv = dpdv_; dndu = dndu_; dndv = dndv_;
    n = Normalize(Cross(dpdu, dpdv));
    if (flipNormal) n = -n;
    shading = {n, dpdu, dpdv, dndu, dndv};
  }
  void SetShadingGeometry(const Vec3f &dpdus, const Vec3f &dpdvs, const Vec3f &dndus,
                          const Vec3f &dndvs, bool orientationIsAuthoritative) {
    shading.n = Normalize(Cross(dpdus, dpdvs));
    if (orientationIsAuthoritative) n = FaceForward(n, shading.n);
    else shading.n = FaceForward(shading.n, n);
    shading.dpdu = dpdus; shading.dpdv = dpdvs; shading.dndu = dndus; shading.dndv = dndvs;
  }
  // Screen-space derivatives of p and uv from the ray's differentials.
  void ComputeDifferentials(const RayDifferential &ray) {
    dudx = dvdx = dudy = dvdy = 0;
    dpdx = dpdy = Vec3f(0, 0, 0);
    if (!ray.hasDifferentials) return;
    float d = Dot(n, p);
    float tx = -(Dot(n, ray.rxOrigin) - d) / Dot(n, ray.rxDirection);
    float ty = -(Dot(n, ray.ryOrigin) - d) / Dot(n, ray.ryDirection);
    if (!std::isfinite(tx) || !std::isfinite(ty)) return;
    Vec3f px = ray.rxOrigin + tx * ray.rxDirection, py = ray.ryOrigin + ty * ray.ryDirection;
    dpdx = px - p;
    dpdy = py - p;
    int dim0, dim1;
    if (std::abs(n.x) > std::abs(n.y) && std::abs(n.x) > std::abs(n.z)) { dim0 = 1; dim1 = 2; }
    else if (std::abs(n.y) > std::abs(n.z)) { dim0 = 0; dim1 = 2; }
    else { dim0 = 0; dim1 = 1; }
    float a00 = dpdu[dim0], a01 = dpdv[dim0], a10 = dpdu[dim1], a11 = dpdv[dim1];
    float det = a00 * a11 - a01 * a10;
    if (std::abs(det) < 1e-10f) return;
    auto solve = [&](float b0, float b1, float *x0, float *x1) {
      *x0 = (a11 * b0 - a01 * b1) / det;
      *x1 = (a00 * b1 - a10 * b0) / det;
      if (!std::isfinite(*x0)) *x0 = 0;
      if (!std::isfinite(*x1)) *x1 = 0;
    };
    solve(px[dim0] - p[dim0], px[dim1] - p[dim1], &dudx, &dvdx);
    solve(py[dim0] - p[dim0], py[dim1] - p[dim1], &dudy, &dvdy);
  }
};

}  // namespace lsc
