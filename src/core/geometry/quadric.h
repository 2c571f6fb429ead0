// The frame shared by the six analytic quadrics (quadrics.cpp: sphere, disk,
// cylinder; quadrics_more.cpp: cone, paraboloid, hyperboloid), written once:
//  * the ray goes to object space in double precision (instead of pbrt-v3's
//    EFloat intervals);
//  * the shape gives the candidate distances (Roots: the roots of its
//    quadratic by default, one root for the disk's plane);
//  * each candidate point is refined onto the surface where pbrt-v3 does it
//    (Refine), gets its phi (PhiAt) and is clipped by phiMax, by zMin/zMax and
//    by the shape's own limits (ClippedBy);
//  * the nearest candidate that survives is the hit, and the interaction is
//    filled at the same refined point (Geometry, object space) and moved to
//    world space with pbrt-v3's error bounds, so spawned rays are offset the
//    same way.
//
// Static polymorphism (CRTP): a shape derives from Quadric<itself> and hides
// the hooks it needs; Intersect and ComputeInteraction are `final`, so an
// Embree user-geometry callback costs one virtual call per ray-shape test
// (as for any AnalyticShape) and the hooks inline into it.
#pragma once
#include <cmath>
#include <limits>
#include <utility>

#include "geometry/shape.h"
#include "math/quadratic.h"  // SolveQuadratic

namespace lsc {

// A ray in object space, double precision.
struct DRay {
  double o[3], d[3], tMax;
  void At(double t, double p[3]) const {
    for (int i = 0; i < 3; ++i) p[i] = o[i] + t * d[i];
  }
};

inline DRay ToObjectSpace(const Transform &worldToObject, const Ray &r) {
  Vec3f o = worldToObject.ApplyPoint(r.o), d = worldToObject.ApplyVector(r.d);
  return {{o.x, o.y, o.z}, {d.x, d.y, d.z}, double(r.tMax)};
}

// Weingarten equations: normal derivatives from the second fundamental form.
inline void Weingarten(const Vec3f &dpdu, const Vec3f &dpdv, const Vec3f &d2Pduu, const Vec3f &d2Pduv,
                       const Vec3f &d2Pdvv, Vec3f *dndu, Vec3f *dndv) {
  float E = Dot(dpdu, dpdu), F = Dot(dpdu, dpdv), G = Dot(dpdv, dpdv);
  Vec3f N = Normalize(Cross(dpdu, dpdv));
  float e = Dot(N, d2Pduu), f = Dot(N, d2Pduv), g = Dot(N, d2Pdvv);
  float denom = E * G - F * F;
  float invEGF2 = denom != 0 ? 1 / denom : 0;
  *dndu = ((f * F - e * G) * invEGF2) * dpdu + ((e * F - f * E) * invEGF2) * dpdv;
  *dndv = ((g * F - f * G) * invEGF2) * dpdu + ((f * F - g * E) * invEGF2) * dpdv;
}

// Azimuth of (x, y) in [0, 2 pi).
inline double AzimuthOf(double x, double y) {
  double p = std::atan2(y, x);
  return p < 0 ? p + 2 * M_PI : p;
}

// What a shape computes at a refined hit point (object space).
struct QuadricGeometry {
  Vec3f pError;
  Vec2f uv;
  Vec3f dpdu, dpdv, dndu, dndv;
};

template <class Derived>
class Quadric : public AnalyticShape {
 public:
  // phiMaxDegrees is clamped to [0, 360]. Hits are clipped to [zMin, zMax];
  // a limit at the shape's own extent (a sphere's +-radius, passed as
  // zExtent) clips nothing, so that a full sphere keeps its poles whatever
  // the rounding of the refined point.
  Quadric(const Transform &o2w, bool ro, float phiMaxDegrees, float zMin, float zMax,
          float zExtent = std::numeric_limits<float>::infinity())
      : AnalyticShape(o2w, ro), phiMax(Radians(Clamp(phiMaxDegrees, 0.f, 360.f))), zMin(zMin), zMax(zMax),
        zClipMin_(zMin > -zExtent ? double(zMin) : -std::numeric_limits<double>::infinity()),
        zClipMax_(zMax < zExtent ? double(zMax) : std::numeric_limits<double>::infinity()) {}

  bool Intersect(const Ray &wr, float *tHit) const final {
    DRay r = ToObjectSpace(worldToObject, wr);
    double t[2];
    int n = self().Roots(r, t);
    for (int i = 0; i < n; ++i) {
      if (t[i] <= 0 || t[i] > r.tMax) continue;
      double p[3];
      r.At(t[i], p);
      self().Refine(p);
      if (!Clipped(p)) {
        *tHit = float(t[i]);
        return true;
      }
    }
    return false;
  }

  // tHit comes from Intersect; a point that rounding now clips is kept.
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const final {
    DRay r = ToObjectSpace(worldToObject, wr);
    double pd[3];
    float phi = float(RefinedHit(r, tHit, pd));
    const Vec3f p{float(pd[0]), float(pd[1]), float(pd[2])};
    QuadricGeometry g = self().Geometry(p, phi);
    si->Set(p, g.pError, g.uv, -worldToObject.ApplyVector(wr.d), g.dpdu, g.dpdv, g.dndu, g.dndv, wr.time,
            reverseOrientation ^ transformSwapsHandedness);
    TransformInteraction(objectToWorld, si);
  }

  const float phiMax, zMin, zMax;

  // Object-space bound of a surface of revolution of radius at most r about z.
  Bounds3f BoundOfRadius(float r) const {
    Bounds3f b;
    b.Expand(Vec3f(-r, -r, zMin));
    b.Expand(Vec3f(r, r, zMax));
    return b;
  }

  // ---- hooks (public so that a shape's own versions, which hide these, are
  // reachable from here); every shape defines Geometry, the quadratics also
  // Coefficients(r, &a, &b, &c).
  // Candidate distances in ascending order; returns how many (0 to 2).
  int Roots(const DRay &r, double t[2]) const {
    double a, b, c;
    self().Coefficients(r, &a, &b, &c);
    return SolveQuadratic(a, b, c, &t[0], &t[1]) ? 2 : 0;
  }
  // Moves p onto the surface (pbrt-v3 reprojects sphere and cylinder hits).
  void Refine(double[3]) const {}
  double PhiAt(const double p[3]) const { return AzimuthOf(p[0], p[1]); }
  // Limits beyond phi and z (the disk's radii).
  bool ClippedBy(const double[3]) const { return false; }

 private:
  const Derived &self() const { return static_cast<const Derived &>(*this); }
  double RefinedHit(const DRay &r, double t, double p[3]) const {
    r.At(t, p);
    self().Refine(p);
    return self().PhiAt(p);
  }
  // The azimuth (an atan2) is only needed when phiMax can clip: every PhiAt
  // is in [0, 2 pi], so a phiMax of at least 2 pi clips nothing.
  bool Clipped(const double p[3]) const {
    return p[2] < zClipMin_ || p[2] > zClipMax_ || (!fullPhi_ && self().PhiAt(p) > phiMax) || self().ClippedBy(p);
  }

  double zClipMin_, zClipMax_;
  bool fullPhi_ = double(phiMax) >= 2 * M_PI;
};

}  // namespace lsc
