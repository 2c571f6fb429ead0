// pbrt-v3's cone, paraboloid and hyperboloid as Embree user geometry, on the
// shared quadric frame (geometry/quadric.h; pbrt-v3's parameterisation and
// error bounds, no refinement of the hit point, as in pbrt-v3).
#include <cmath>
#include <cstdio>
#include <string>
#include <mutex>

#include "geometry/quadric.h"
#include "math/warp.h"

namespace lsc {
namespace {

// pbrt-v3 cannot sample these shapes (area lights on them abort there); lsc
// warns once and gives them zero sampling density, so they do not emit.
template <class Derived>
class UnsampledQuadric : public Quadric<Derived> {
 public:
  using Quadric<Derived>::Quadric;
  Interaction Sample(Vec2f, float *pdf) const override {
    static std::once_flag warned;
    std::call_once(warned, [] {
      std::fprintf(stderr, "warning: area lights on cones, paraboloids and hyperboloids cannot be sampled "
                           "(pbrt-v3 aborts); they do not emit\n");
    });
    *pdf = 0;
    return Interaction();
  }
  Interaction Sample(const Interaction &, Vec2f u, float *pdf) const override { return Sample(u, pdf); }
  float Pdf(const Interaction &, const Vec3f &, const Interaction &) const override { return 0; }
};

class Cone : public UnsampledQuadric<Cone> {
 public:
  static constexpr bool kRayEquationError = true;  // pbrt-v3's EFloat bound (quadric.h)
  Cone(const Transform &o2w, bool ro, float height, float radius, float phiMax)
      : UnsampledQuadric(o2w, ro, phiMax, 0, height), height(height), radius(radius) {}
  Bounds3f ObjectBound() const override { return BoundOfRadius(radius); }
  float Area() const override { return radius * std::sqrt(height * height + radius * radius) * phiMax / 2; }
  void Coefficients(const DRay &r, double *a, double *b, double *c) const {
    const double *o = r.o, *d = r.d;
    double k = double(radius) / height;
    k = k * k;
    *a = d[0] * d[0] + d[1] * d[1] - k * d[2] * d[2];
    *b = 2 * (d[0] * o[0] + d[1] * o[1] - k * d[2] * (o[2] - height));
    *c = o[0] * o[0] + o[1] * o[1] - k * (o[2] - height) * (o[2] - height);
  }
  QuadricGeometry Geometry(const Vec3f &p, float phi) const {
    QuadricGeometry g;
    float v = p.z / height;
    g.uv = Vec2f(phi / phiMax, v);
    g.dpdu = Vec3f(-phiMax * p.y, phiMax * p.x, 0);
    g.dpdv = Vec3f(-p.x / (1 - v), -p.y / (1 - v), height);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = phiMax / (1 - v) * Vec3f(p.y, -p.x, 0);
    Weingarten(g.dpdu, g.dpdv, d2Pduu, d2Pduv, Vec3f(), &g.dndu, &g.dndv);
    // g.pError: the ray equation's (quadric.h, RayEquationError)
    return g;
  }
  const float height, radius;
};

class Paraboloid : public UnsampledQuadric<Paraboloid> {
 public:
  static constexpr bool kRayEquationError = true;  // pbrt-v3's EFloat bound (quadric.h)
  Paraboloid(const Transform &o2w, bool ro, float radius, float z0, float z1, float phiMax)
      : UnsampledQuadric(o2w, ro, phiMax, std::min(z0, z1), std::max(z0, z1)), radius(radius) {}
  Bounds3f ObjectBound() const override { return BoundOfRadius(radius); }
  float Area() const override {
    float r2 = radius * radius, k = 4 * zMax / r2;
    return (r2 * r2 * phiMax / (12 * zMax * zMax)) * (std::pow(k * zMax + 1, 1.5f) - std::pow(k * zMin + 1, 1.5f));
  }
  void Coefficients(const DRay &r, double *a, double *b, double *c) const {
    const double *o = r.o, *d = r.d;
    double k = double(zMax) / (double(radius) * radius);
    *a = k * (d[0] * d[0] + d[1] * d[1]);
    *b = 2 * k * (d[0] * o[0] + d[1] * o[1]) - d[2];
    *c = k * (o[0] * o[0] + o[1] * o[1]) - o[2];
  }
  QuadricGeometry Geometry(const Vec3f &p, float phi) const {
    QuadricGeometry g;
    g.uv = Vec2f(phi / phiMax, (p.z - zMin) / (zMax - zMin));
    float z = std::max(p.z, 1e-7f);
    g.dpdu = Vec3f(-phiMax * p.y, phiMax * p.x, 0);
    g.dpdv = (zMax - zMin) * Vec3f(p.x / (2 * z), p.y / (2 * z), 1);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = (zMax - zMin) * phiMax * Vec3f(-p.y / (2 * z), p.x / (2 * z), 0);
    Vec3f d2Pdvv = -(zMax - zMin) * (zMax - zMin) * Vec3f(p.x / (4 * z * z), p.y / (4 * z * z), 0);
    Weingarten(g.dpdu, g.dpdv, d2Pduu, d2Pduv, d2Pdvv, &g.dndu, &g.dndv);
    // g.pError: the ray equation's (quadric.h, RayEquationError)
    return g;
  }
  const float radius;
};

class Hyperboloid : public UnsampledQuadric<Hyperboloid> {
 public:
  static constexpr bool kRayEquationError = true;  // pbrt-v3's EFloat bound (quadric.h)
  Hyperboloid(const Transform &o2w, bool ro, Vec3f point1, Vec3f point2, float phiMax)
      : UnsampledQuadric(o2w, ro, phiMax, std::min(point1.z, point2.z), std::max(point1.z, point2.z)), p1(point1),
        p2(point2) {
    float r1 = std::sqrt(p1.x * p1.x + p1.y * p1.y), r2 = std::sqrt(p2.x * p2.x + p2.y * p2.y);
    rMax = std::max(r1, r2);
    if (p2.z == 0) std::swap(p1, p2);
    Vec3f pp = p1;
    double xy1, xy2;
    int guard = 0;
    do {
      pp += 2.f * (p2 - p1);
      xy1 = double(pp.x) * pp.x + double(pp.y) * pp.y;
      xy2 = double(p2.x) * p2.x + double(p2.y) * p2.y;
      ah = (1 / xy1 - (double(pp.z) * pp.z) / (xy1 * p2.z * p2.z)) / (1 - (xy2 * pp.z * pp.z) / (xy1 * p2.z * p2.z));
      ch = (ah * xy2 - 1) / (double(p2.z) * p2.z);
    } while ((std::isinf(ah) || std::isnan(ah)) && ++guard < 64);
    if (std::isinf(ah) || std::isnan(ah)) ah = ch = 0;
  }
  Bounds3f ObjectBound() const override { return BoundOfRadius(rMax); }
  float Area() const override {
    // Surface of revolution of the p1-p2 line, by quadrature (only used for
    // light power, and these shapes cannot emit).
    double a = 0;
    const int n = 256;
    for (int i = 0; i < n; ++i) {
      float v0 = float(i) / n, v1 = float(i + 1) / n;
      Vec3f q0 = (1 - v0) * p1 + v0 * p2, q1 = (1 - v1) * p1 + v1 * p2;
      double r0 = std::hypot(q0.x, q0.y), rr1 = std::hypot(q1.x, q1.y);
      double slant = std::hypot(rr1 - r0, double(q1.z - q0.z));
      a += phiMax * 0.5 * (r0 + rr1) * slant;
    }
    return float(a);
  }
  void Coefficients(const DRay &r, double *a, double *b, double *c) const {
    const double *o = r.o, *d = r.d;
    *a = ah * d[0] * d[0] + ah * d[1] * d[1] - ch * d[2] * d[2];
    *b = 2 * (ah * d[0] * o[0] + ah * d[1] * o[1] - ch * d[2] * o[2]);
    *c = ah * o[0] * o[0] + ah * o[1] * o[1] - ch * o[2] * o[2] - 1;
  }
  double PhiAt(const double p[3]) const {
    double v = (p[2] - p1.z) / (double(p2.z) - p1.z);
    double prx = (1 - v) * p1.x + v * p2.x, pry = (1 - v) * p1.y + v * p2.y;
    double phi = std::atan2(prx * p[1] - p[0] * pry, p[0] * prx + p[1] * pry);
    return phi < 0 ? phi + 2 * M_PI : phi;
  }
  QuadricGeometry Geometry(const Vec3f &p, float phi) const {
    QuadricGeometry g;
    g.uv = Vec2f(phi / phiMax, (p.z - p1.z) / (p2.z - p1.z));
    float cosPhi = std::cos(phi), sinPhi = std::sin(phi);
    g.dpdu = Vec3f(-phiMax * p.y, phiMax * p.x, 0);
    g.dpdv = Vec3f((p2.x - p1.x) * cosPhi - (p2.y - p1.y) * sinPhi, (p2.x - p1.x) * sinPhi + (p2.y - p1.y) * cosPhi,
                   p2.z - p1.z);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = phiMax * Vec3f(-g.dpdv.y, g.dpdv.x, 0);
    Weingarten(g.dpdu, g.dpdv, d2Pduu, d2Pduv, Vec3f(), &g.dndu, &g.dndv);
    // g.pError: the ray equation's (quadric.h, RayEquationError)
    return g;
  }
  Vec3f p1, p2;
  float rMax;
  double ah = 0, ch = 0;
};

// A quadric whose parameters leave no surface divides by zero in its
// intersection (a cone of height 0: k = (r / h)^2 = inf) and hands NaN
// points and normals to the integrator: it is skipped with a warning.
bool Degenerate(const TextureParams &tp, const char *shape, const char *what, bool degenerate) {
  if (degenerate) tp.Warning(std::string(shape) + " with " + what + " has no surface; skipping it");
  return degenerate;
}

ShapeBuildResult CreateCone(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  const float height = tp.GetFloat("height", 1.f), radius = tp.GetFloat("radius", 1.f);
  if (Degenerate(tp, "cone", "height 0", !(height != 0) || !std::isfinite(height)) ||
      Degenerate(tp, "cone", "radius 0", !(radius != 0) || !std::isfinite(radius)))
    return r;
  r.analytic = std::make_shared<Cone>(o2w, ro, height, radius, tp.GetFloat("phimax", 360.f));
  return r;
}
ShapeBuildResult CreateParaboloid(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  const float radius = tp.GetFloat("radius", 1.f);
  if (Degenerate(tp, "paraboloid", "radius 0", !(radius != 0) || !std::isfinite(radius))) return r;
  r.analytic = std::make_shared<Paraboloid>(o2w, ro, radius, tp.GetFloat("zmin", 0.f), tp.GetFloat("zmax", 1.f),
                                            tp.GetFloat("phimax", 360.f));
  return r;
}
ShapeBuildResult CreateHyperboloid(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  const Vec3f p1 = tp.params.GetPoint3("p1", Vec3f(0, 0, 0)), p2 = tp.params.GetPoint3("p2", Vec3f(1, 1, 1));
  if (Degenerate(tp, "hyperboloid", "p1 == p2", p1.x == p2.x && p1.y == p2.y && p1.z == p2.z)) return r;
  r.analytic = std::make_shared<Hyperboloid>(o2w, ro, p1, p2, tp.GetFloat("phimax", 360.f));
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "cone", CreateCone);
LSC_REGISTER_PLUGIN(ShapeRegistry, "paraboloid", CreateParaboloid);
LSC_REGISTER_PLUGIN(ShapeRegistry, "hyperboloid", CreateHyperboloid);

}  // namespace
}  // namespace lsc
