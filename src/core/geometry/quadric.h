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
//    same way;
//  * a root closer than its own error bound is no hit (RootErrorBound): as
//    pbrt-v3 rejects a root whose EFloat interval reaches 0. A ray spawned
//    from the surface at a grazing angle, or from a badly conditioned one
//    (the refs hyperboloid, whose implicit coefficients are ~3000 while the
//    offset normal is pbrt-v3's parametric one), otherwise finds the surface
//    again within 1e-8 to 1e-4: 9 % of that hyperboloid's shadow rays did;
//  * the cone, paraboloid and hyperboloid give their hit points pbrt-v3's
//    error bound, that of the EFloat ray equation o + t d (RayEquationError),
//    not gamma(n) |p|: it decides how far spawned rays are offset, and so
//    which nearby surface they see. With gamma(10) |p| the refs hyperboloid
//    (a two-sheet one whose parametric normal is far from its true normal)
//    was lit through its own wall: +2 % (+20 % in places) against pbrt-v3,
//    the refs cone +0.4 %.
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

  // Most calls are misses (Embree calls it for every ray through the
  // shape's box, shadow rays leaving the surface): those return here, in a
  // small frame; the candidates' tests are out of line.
  bool Intersect(const Ray &wr, float *tHit) const final {
    DRay r = ToObjectSpace(worldToObject, wr);
    double t[2];
    int n = self().Roots(r, t);
    // Roots ascend: none in (0, tMax] when the last is <= 0 or the first > tMax.
    if (n == 0 || t[n - 1] <= 0 || t[0] > r.tMax) return false;
    return FirstHit(wr, r, t, n, tHit);
  }

  __attribute__((noinline)) bool FirstHit(const Ray &wr, const DRay &r, const double t[2], int n, float *tHit) const {
    for (int i = 0; i < n; ++i) {
      if (t[i] <= 0 || t[i] > r.tMax) continue;
      if constexpr (Derived::kQuadratic)
        if (t[i] < kSmallRoot * SmallRootScale(r) && t[i] <= RootErrorBound(wr, r, t[i])) continue;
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
    if constexpr (Derived::kRayEquationError) g.pError = RayEquationError(wr, r, tHit);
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
  // Roots come from Coefficients (the disk's plane does not: pbrt-v3 has no
  // error bound there either).
  static constexpr bool kQuadratic = true;
  // The hit's error bound: Geometry's (the sphere's, cylinder's and disk's
  // reprojected points), or pbrt-v3's EFloat ray equation (cone, paraboloid,
  // hyperboloid: RayEquationError).
  static constexpr bool kRayEquationError = false;

 private:
  const Derived &self() const { return static_cast<const Derived &>(*this); }
  double RefinedHit(const DRay &r, double t, double p[3]) const {
    r.At(t, p);
    self().Refine(p);
    return self().PhiAt(p);
  }
  // Roots below kSmallRoot times the ray's object-space scale get the error
  // bound (it costs six more Coefficients); the others are far beyond it.
  static constexpr double kSmallRoot = 1e-2;
  static double SmallRootScale(const DRay &r) {
    double o = std::abs(r.o[0]) + std::abs(r.o[1]) + std::abs(r.o[2]) + 1;
    double d = std::abs(r.d[0]) + std::abs(r.d[1]) + std::abs(r.d[2]);
    return d > 0 ? o / d : 0;
  }
  // pbrt-v3's EFloat error model, to first order. pbrt-v3 moves the ray to
  // object space in float, with the error bounds oErr = gamma(3) (|M| |o| +
  // |M translation|) and dErr = gamma(3) |M| |d| per component, advances
  // the origin along d by |d| . oErr / |d|^2, and carries intervals
  // through the coefficients a = Q(d), b = grad F(o) . d, c = F(o) (F the
  // implicit function) and its Quadratic(): q = -(b + sign(b) sqrt(disc)) / 2
  // with sqrt(disc) computed in double (so with no interval of its own but
  // an ulp), roots q / a and c / q. Their half-widths here: da, db, dc from
  // oErr and dErr (derivatives by central differences, exact for a
  // quadratic) plus about the ulps EFloat adds, then
  //   d(q / a) = dq / |a| + |q| da / a^2,  d(c / q) = dc / |q| + |c| dq / q^2,
  // dq = (db + eps sqrt(disc)) / 2. (The true sensitivity of a root to c,
  // dc / |2 a t + b|, is far larger for close roots; pbrt-v3's intervals do
  // not carry it, and matching pbrt-v3 is the point.)
  struct RayErrors {
    double oErr[3], dErr[3], advance;
  };
  RayErrors ErrorsOf(const Ray &wr, const DRay &r) const {
    const float(&M)[4][4] = worldToObject.Matrix().m;
    const double g3 = 3 * double(MachineEpsilon) / (1 - 3 * double(MachineEpsilon));
    RayErrors e;
    double d2 = 0, advance = 0;
    for (int i = 0; i < 3; ++i) {
      e.oErr[i] = g3 * (std::abs(double(M[i][0]) * wr.o.x) + std::abs(double(M[i][1]) * wr.o.y) +
                        std::abs(double(M[i][2]) * wr.o.z) + std::abs(double(M[i][3])));
      e.dErr[i] = g3 * (std::abs(double(M[i][0]) * wr.d.x) + std::abs(double(M[i][1]) * wr.d.y) +
                        std::abs(double(M[i][2]) * wr.d.z));
      d2 += r.d[i] * r.d[i];
      advance += std::abs(r.d[i]) * e.oErr[i];
    }
    e.advance = d2 > 0 ? advance / d2 : 0;
    return e;
  }
  double RootHalfWidth(const DRay &r, const RayErrors &e, double t) const {
    double a, b, c;
    self().Coefficients(r, &a, &b, &c);
    double da = 0, db = 0, dc = 0, magA = 0, magB = 0, magC = 1;
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-3 * (std::abs(r.o[i]) + 1), k = 1e-3 * (std::abs(r.d[i]) + 1e-3);
      DRay op = r, om = r, dp = r, dm = r;
      op.o[i] += h, om.o[i] -= h, dp.d[i] += k, dm.d[i] -= k;
      double a1, b1, c1, a2, b2, c2, a3, b3, c3, a4, b4, c4;
      self().Coefficients(op, &a1, &b1, &c1);
      self().Coefficients(om, &a2, &b2, &c2);
      self().Coefficients(dp, &a3, &b3, &c3);
      self().Coefficients(dm, &a4, &b4, &c4);
      const double dcdo = (c1 - c2) / (2 * h), dbdo = (b1 - b2) / (2 * h), dbdd = (b3 - b4) / (2 * k),
                   dadd = (a3 - a4) / (2 * k);
      dc += std::abs(dcdo) * e.oErr[i];
      db += std::abs(dbdo) * e.oErr[i] + std::abs(dbdd) * e.dErr[i];
      da += std::abs(dadd) * e.dErr[i];
      magC += std::abs(dcdo * r.o[i]);
      magB += std::abs(dbdd * r.d[i]);
      magA += std::abs(dadd * r.d[i]);
    }
    // Rounding: every EFloat operation widens its interval by a float ulp
    // (2 eps |value|); a coefficient takes ~10 operations on terms whose
    // sizes add up to about half of sum |x_i d(coefficient)/dx_i|.
    const double eps = double(MachineEpsilon);
    da += 10 * eps * magA, db += 10 * eps * magB, dc += 10 * eps * magC;
    const double disc = b * b - 4 * a * c;
    if (!(disc >= 0)) return std::numeric_limits<double>::infinity();
    const double rd = std::sqrt(disc);
    const double q = b < 0 ? -0.5 * (b - rd) : -0.5 * (b + rd), dq = 0.5 * (db + eps * rd);
    if (q == 0 || a == 0) return std::numeric_limits<double>::infinity();
    const double tqa = q / a, tcq = c / q;
    const double wqa = dq / std::abs(a) + std::abs(q) * da / (a * a) + 2 * eps * std::abs(tqa);
    const double wcq = dc / std::abs(q) + std::abs(c) * dq / (q * q) + 2 * eps * std::abs(tcq);
    return std::abs(t - tqa) <= std::abs(t - tcq) ? wqa : wcq;
  }
  // pbrt-v3 rejects a root whose interval reaches 0 (origin advance included).
  double RootErrorBound(const Ray &wr, const DRay &r, double t) const {
    const RayErrors e = ErrorsOf(wr, r);
    return e.advance + RootHalfWidth(r, e, t);
  }
  // The error bound of the hit point o + t d as pbrt-v3's cone, paraboloid
  // and hyperboloid give it (the EFloat ray equation, t with its interval):
  // much larger than gamma(n) |p| for a badly conditioned quadric, and it is
  // what offsets the rays spawned there.
  Vec3f RayEquationError(const Ray &wr, const DRay &r, double t) const {
    const RayErrors e = ErrorsOf(wr, r);
    const double dt = RootHalfWidth(r, e, t);
    const double g2 = 2 * double(MachineEpsilon);
    double err[3];
    for (int i = 0; i < 3; ++i)
      err[i] = e.oErr[i] + std::abs(t) * e.dErr[i] + dt * std::abs(r.d[i]) +
               g2 * (std::abs(r.o[i]) + std::abs(t * r.d[i]));
    return Vec3f(float(err[0]), float(err[1]), float(err[2]));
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
