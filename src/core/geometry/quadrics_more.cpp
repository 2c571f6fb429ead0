// pbrt-v3's cone, paraboloid and hyperboloid as Embree user geometry
// (double-precision roots, pbrt-v3's parameterisation and error bounds).
// pbrt-v3 cannot sample these shapes (area lights on them abort there); lsc
// warns once and gives them zero sampling density, so they do not emit.
#include <cstdio>
#include <mutex>

#include "geometry/shape.h"
#include "math/warp.h"

namespace lsc {
namespace {

bool SolveQuadratic(double a, double b, double c, double *t0, double *t1) {
  double disc = b * b - 4 * a * c;
  if (disc < 0 || a == 0) return false;
  double root = std::sqrt(disc);
  double q = b < 0 ? -.5 * (b - root) : -.5 * (b + root);
  *t0 = q / a;
  *t1 = q != 0 ? c / q : *t0;
  if (*t0 > *t1) std::swap(*t0, *t1);
  return true;
}
void Weingarten(const Vec3f &dpdu, const Vec3f &dpdv, const Vec3f &d2Pduu, const Vec3f &d2Pduv,
                const Vec3f &d2Pdvv, Vec3f *dndu, Vec3f *dndv) {
  float E = Dot(dpdu, dpdu), F = Dot(dpdu, dpdv), G = Dot(dpdv, dpdv);
  Vec3f N = Normalize(Cross(dpdu, dpdv));
  float e = Dot(N, d2Pduu), f = Dot(N, d2Pduv), g = Dot(N, d2Pdvv);
  float denom = E * G - F * F, inv = denom != 0 ? 1 / denom : 0;
  *dndu = ((f * F - e * G) * inv) * dpdu + ((e * F - f * E) * inv) * dpdv;
  *dndv = ((g * F - f * G) * inv) * dpdu + ((f * F - g * E) * inv) * dpdv;
}
double Phi(double x, double y) {
  double p = std::atan2(y, x);
  return p < 0 ? p + 2 * M_PI : p;
}

// Common frame: solve in object space, validate hits, fill interactions.
class Quadric : public AnalyticShape {
 public:
  using AnalyticShape::AnalyticShape;
  // Coefficients of the quadratic in t for object-space ray (o, d).
  virtual void Coefficients(const double o[3], const double d[3], double *a, double *b, double *c) const = 0;
  virtual bool Valid(const double p[3]) const = 0;
  // Fills si (object space) for hit point p.
  virtual void Fill(Vec3f p, const Vec3f &wo, float time, SurfaceInteraction *si) const = 0;

  bool Intersect(const Ray &wr, float *tHit) const override {
    Vec3f of = worldToObject.ApplyPoint(wr.o), df = worldToObject.ApplyVector(wr.d);
    double o[3] = {of.x, of.y, of.z}, d[3] = {df.x, df.y, df.z};
    double a, b, c, t0, t1;
    Coefficients(o, d, &a, &b, &c);
    if (!SolveQuadratic(a, b, c, &t0, &t1)) return false;
    for (double t : {t0, t1}) {
      if (t <= 0 || t > double(wr.tMax)) continue;
      double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
      if (Valid(p)) {
        *tHit = float(t);
        return true;
      }
    }
    return false;
  }
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    Vec3f o = worldToObject.ApplyPoint(wr.o), d = worldToObject.ApplyVector(wr.d);
    Fill(o + d * tHit, -d, wr.time, si);
    TransformInteraction(objectToWorld, si);
  }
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

class Cone : public Quadric {
 public:
  Cone(const Transform &o2w, bool ro, float height, float radius, float phiMax)
      : Quadric(o2w, ro), height(height), radius(radius), phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {}
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-radius, -radius, 0));
    b.Expand(Vec3f(radius, radius, height));
    return b;
  }
  float Area() const override { return radius * std::sqrt(height * height + radius * radius) * phiMax / 2; }
  void Coefficients(const double o[3], const double d[3], double *a, double *b, double *c) const override {
    double k = double(radius) / height;
    k = k * k;
    *a = d[0] * d[0] + d[1] * d[1] - k * d[2] * d[2];
    *b = 2 * (d[0] * o[0] + d[1] * o[1] - k * d[2] * (o[2] - height));
    *c = o[0] * o[0] + o[1] * o[1] - k * (o[2] - height) * (o[2] - height);
  }
  bool Valid(const double p[3]) const override {
    return !(p[2] < 0 || p[2] > height || Phi(p[0], p[1]) > phiMax);
  }
  void Fill(Vec3f p, const Vec3f &wo, float time, SurfaceInteraction *si) const override {
    float phi = float(Phi(p.x, p.y));
    float u = phi / phiMax, v = p.z / height;
    Vec3f dpdu(-phiMax * p.y, phiMax * p.x, 0), dpdv(-p.x / (1 - v), -p.y / (1 - v), height);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = phiMax / (1 - v) * Vec3f(p.y, -p.x, 0);
    Vec3f dndu, dndv;
    Weingarten(dpdu, dpdv, d2Pduu, d2Pduv, Vec3f(), &dndu, &dndv);
    si->Set(p, Gamma(7) * Abs(p), Vec2f(u, v), wo, dpdu, dpdv, dndu, dndv, time,
            reverseOrientation ^ transformSwapsHandedness);
  }
  const float height, radius, phiMax;
};

class Paraboloid : public Quadric {
 public:
  Paraboloid(const Transform &o2w, bool ro, float radius, float z0, float z1, float phiMax)
      : Quadric(o2w, ro), radius(radius), zMin(std::min(z0, z1)), zMax(std::max(z0, z1)),
        phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {}
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-radius, -radius, zMin));
    b.Expand(Vec3f(radius, radius, zMax));
    return b;
  }
  float Area() const override {
    float r2 = radius * radius, k = 4 * zMax / r2;
    return (r2 * r2 * phiMax / (12 * zMax * zMax)) * (std::pow(k * zMax + 1, 1.5f) - std::pow(k * zMin + 1, 1.5f));
  }
  void Coefficients(const double o[3], const double d[3], double *a, double *b, double *c) const override {
    double k = double(zMax) / (double(radius) * radius);
    *a = k * (d[0] * d[0] + d[1] * d[1]);
    *b = 2 * k * (d[0] * o[0] + d[1] * o[1]) - d[2];
    *c = k * (o[0] * o[0] + o[1] * o[1]) - o[2];
  }
  bool Valid(const double p[3]) const override {
    return !(p[2] < zMin || p[2] > zMax || Phi(p[0], p[1]) > phiMax);
  }
  void Fill(Vec3f p, const Vec3f &wo, float time, SurfaceInteraction *si) const override {
    float phi = float(Phi(p.x, p.y));
    float u = phi / phiMax, v = (p.z - zMin) / (zMax - zMin);
    float z = std::max(p.z, 1e-7f);
    Vec3f dpdu(-phiMax * p.y, phiMax * p.x, 0), dpdv = (zMax - zMin) * Vec3f(p.x / (2 * z), p.y / (2 * z), 1);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = (zMax - zMin) * phiMax * Vec3f(-p.y / (2 * z), p.x / (2 * z), 0);
    Vec3f d2Pdvv = -(zMax - zMin) * (zMax - zMin) * Vec3f(p.x / (4 * z * z), p.y / (4 * z * z), 0);
    Vec3f dndu, dndv;
    Weingarten(dpdu, dpdv, d2Pduu, d2Pduv, d2Pdvv, &dndu, &dndv);
    si->Set(p, Gamma(5) * Abs(p), Vec2f(u, v), wo, dpdu, dpdv, dndu, dndv, time,
            reverseOrientation ^ transformSwapsHandedness);
  }
  const float radius, zMin, zMax, phiMax;
};

class Hyperboloid : public Quadric {
 public:
  Hyperboloid(const Transform &o2w, bool ro, Vec3f point1, Vec3f point2, float phiMax)
      : Quadric(o2w, ro), p1(point1), p2(point2), phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {
    float r1 = std::sqrt(p1.x * p1.x + p1.y * p1.y), r2 = std::sqrt(p2.x * p2.x + p2.y * p2.y);
    rMax = std::max(r1, r2);
    zMin = std::min(p1.z, p2.z);
    zMax = std::max(p1.z, p2.z);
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
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-rMax, -rMax, zMin));
    b.Expand(Vec3f(rMax, rMax, zMax));
    return b;
  }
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
  void Coefficients(const double o[3], const double d[3], double *a, double *b, double *c) const override {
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
  bool Valid(const double p[3]) const override {
    return !(p[2] < zMin || p[2] > zMax || PhiAt(p) > phiMax);
  }
  void Fill(Vec3f p, const Vec3f &wo, float time, SurfaceInteraction *si) const override {
    double pd[3] = {p.x, p.y, p.z};
    float phi = float(PhiAt(pd));
    float u = phi / phiMax, v = (p.z - p1.z) / (p2.z - p1.z);
    float cosPhi = std::cos(phi), sinPhi = std::sin(phi);
    Vec3f dpdu(-phiMax * p.y, phiMax * p.x, 0);
    Vec3f dpdv((p2.x - p1.x) * cosPhi - (p2.y - p1.y) * sinPhi, (p2.x - p1.x) * sinPhi + (p2.y - p1.y) * cosPhi,
               p2.z - p1.z);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(p.x, p.y, 0);
    Vec3f d2Pduv = phiMax * Vec3f(-dpdv.y, dpdv.x, 0);
    Vec3f dndu, dndv;
    Weingarten(dpdu, dpdv, d2Pduu, d2Pduv, Vec3f(), &dndu, &dndv);
    si->Set(p, Gamma(10) * Abs(p), Vec2f(u, v), wo, dpdu, dpdv, dndu, dndv, time,
            reverseOrientation ^ transformSwapsHandedness);
  }
  Vec3f p1, p2;
  float phiMax, rMax, zMin, zMax;
  double ah = 0, ch = 0;
};

ShapeBuildResult CreateCone(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Cone>(o2w, ro, tp.GetFloat("height", 1.f), tp.GetFloat("radius", 1.f),
                                      tp.GetFloat("phimax", 360.f));
  return r;
}
ShapeBuildResult CreateParaboloid(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Paraboloid>(o2w, ro, tp.GetFloat("radius", 1.f), tp.GetFloat("zmin", 0.f),
                                            tp.GetFloat("zmax", 1.f), tp.GetFloat("phimax", 360.f));
  return r;
}
ShapeBuildResult CreateHyperboloid(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Hyperboloid>(o2w, ro, tp.params.GetPoint3("p1", Vec3f(0, 0, 0)),
                                             tp.params.GetPoint3("p2", Vec3f(1, 1, 1)), tp.GetFloat("phimax", 360.f));
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "cone", CreateCone);
LSC_REGISTER_PLUGIN(ShapeRegistry, "paraboloid", CreateParaboloid);
LSC_REGISTER_PLUGIN(ShapeRegistry, "hyperboloid", CreateHyperboloid);

}  // namespace
}  // namespace lsc
