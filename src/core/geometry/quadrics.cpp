// pbrt-v3's sphere, disk and cylinder as Embree user geometry, on the
// shared quadric frame (geometry/quadric.h: double-precision roots, hits
// refined onto the surface, phi/z clipping, pbrt-v3's error bounds). These
// three can be sampled, so they can be area lights.
#include <cmath>

#include "geometry/quadric.h"
#include "math/warp.h"

namespace lsc {
namespace {

// ---------------------------------------------------------------- sphere

class Sphere : public Quadric<Sphere> {
 public:
  Sphere(const Transform &o2w, bool ro, float radius, float z0, float z1, float phiMax)
      : Quadric(o2w, ro, phiMax, Clamp(std::min(z0, z1), -radius, radius), Clamp(std::max(z0, z1), -radius, radius),
                radius),
        radius(radius), thetaZMin(std::acos(Clamp(std::min(z0, z1) / radius, -1.f, 1.f))),
        thetaZMax(std::acos(Clamp(std::max(z0, z1) / radius, -1.f, 1.f))) {}
  Bounds3f ObjectBound() const override { return BoundOfRadius(radius); }
  float Area() const override { return phiMax * radius * (zMax - zMin); }

  void Coefficients(const DRay &r, double *a, double *b, double *c) const {
    *a = r.d[0] * r.d[0] + r.d[1] * r.d[1] + r.d[2] * r.d[2];
    *b = 2 * (r.d[0] * r.o[0] + r.d[1] * r.o[1] + r.d[2] * r.o[2]);
    *c = r.o[0] * r.o[0] + r.o[1] * r.o[1] + r.o[2] * r.o[2] - double(radius) * radius;
  }
  void Refine(double p[3]) const {
    double s = radius / std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int i = 0; i < 3; ++i) p[i] *= s;
    if (p[0] == 0 && p[1] == 0) p[0] = 1e-5 * radius;  // phi stays defined at the poles
  }
  QuadricGeometry Geometry(const Vec3f &pHit, float phi) const {
    QuadricGeometry g;
    float cosTheta = pHit.z / radius, theta = SafeACos(cosTheta);
    g.uv = Vec2f(phi / phiMax, (theta - thetaZMin) / (thetaZMax - thetaZMin));
    float zRadius = std::sqrt(pHit.x * pHit.x + pHit.y * pHit.y);
    float cosPhi = pHit.x / zRadius, sinPhi = pHit.y / zRadius;
    g.dpdu = Vec3f(-phiMax * pHit.y, phiMax * pHit.x, 0);
    float sinTheta = SafeSqrt(1 - cosTheta * cosTheta);
    g.dpdv = (thetaZMax - thetaZMin) * Vec3f(pHit.z * cosPhi, pHit.z * sinPhi, -radius * sinTheta);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(pHit.x, pHit.y, 0);
    Vec3f d2Pduv = (thetaZMax - thetaZMin) * pHit.z * phiMax * Vec3f(-sinPhi, cosPhi, 0.f);
    Vec3f d2Pdvv = -(thetaZMax - thetaZMin) * (thetaZMax - thetaZMin) * pHit;
    Weingarten(g.dpdu, g.dpdv, d2Pduu, d2Pduv, d2Pdvv, &g.dndu, &g.dndv);
    g.pError = Gamma(5) * Abs(pHit);
    return g;
  }
  Interaction Sample(Vec2f u, float *pdf) const override {
    Vec3f pObj = radius * UniformSampleSphere(u);
    Interaction it;
    it.n = Normalize(objectToWorld.ApplyNormal(pObj));
    if (reverseOrientation) it.n = -it.n;
    pObj = pObj * (radius / Length(pObj));
    it.p = TransformPoint(objectToWorld, pObj, Gamma(5) * Abs(pObj), &it.pError);
    *pdf = 1 / Area();
    return it;
  }
  Interaction Sample(const Interaction &ref, Vec2f u, float *pdf) const override {
    Vec3f pCenter = objectToWorld.ApplyPoint(Vec3f(0, 0, 0));
    Vec3f pOrigin = OffsetRayOrigin(ref.p, ref.pError, ref.n, pCenter - ref.p);
    if (DistanceSquared(pOrigin, pCenter) <= radius * radius) return Shape::Sample(ref, u, pdf);
    Vec3f wc = Normalize(pCenter - ref.p), wcX, wcY;
    CoordinateSystem(wc, &wcX, &wcY);
    float sinThetaMax2 = radius * radius / DistanceSquared(ref.p, pCenter);
    float cosThetaMax = std::sqrt(std::max(0.f, 1 - sinThetaMax2));
    float cosTheta = (1 - u.x) + u.x * cosThetaMax;
    float sinTheta = std::sqrt(std::max(0.f, 1 - cosTheta * cosTheta));
    float phi = u.y * 2 * Pi;
    float dc = Distance(ref.p, pCenter);
    float ds = dc * cosTheta - std::sqrt(std::max(0.f, radius * radius - dc * dc * sinTheta * sinTheta));
    float cosAlpha = (dc * dc + radius * radius - ds * ds) / (2 * dc * radius);
    float sinAlpha = std::sqrt(std::max(0.f, 1 - cosAlpha * cosAlpha));
    Vec3f nObj = SphericalDirection(sinAlpha, cosAlpha, phi, -wcX, -wcY, -wc);
    // nObj is in world orientation around the (world) centre, as in pbrt-v3.
    Vec3f pObj = radius * nObj;
    pObj = pObj * (radius / Length(pObj));
    Interaction it;
    it.p = TransformPoint(objectToWorld, pObj, Gamma(5) * Abs(pObj), &it.pError);
    it.n = objectToWorld.ApplyNormal(nObj);
    if (reverseOrientation) it.n = -it.n;
    *pdf = 1 / (2 * Pi * (1 - cosThetaMax));
    return it;
  }
  float Pdf(const Interaction &ref, const Vec3f &wi, const Interaction &onShape) const override {
    Vec3f pCenter = objectToWorld.ApplyPoint(Vec3f(0, 0, 0));
    Vec3f pOrigin = OffsetRayOrigin(ref.p, ref.pError, ref.n, pCenter - ref.p);
    if (DistanceSquared(pOrigin, pCenter) <= radius * radius) return Shape::Pdf(ref, wi, onShape);
    float sinThetaMax2 = radius * radius / DistanceSquared(ref.p, pCenter);
    float cosThetaMax = std::sqrt(std::max(0.f, 1 - sinThetaMax2));
    return UniformConePdf(cosThetaMax);
  }

  const float radius, thetaZMin, thetaZMax;
};

ShapeBuildResult CreateSphere(const Transform &o2w, bool ro, const TextureParams &tp) {
  float radius = tp.GetFloat("radius", 1.f);
  float zmin = tp.GetFloat("zmin", -radius), zmax = tp.GetFloat("zmax", radius);
  float phimax = tp.GetFloat("phimax", 360.f);
  ShapeBuildResult r;
  if (!(radius != 0) || !std::isfinite(radius)) {  // no surface: its normals would be NaN
    tp.Warning("sphere with radius 0 has no surface; skipping it");
    return r;
  }
  r.analytic = std::make_shared<Sphere>(o2w, ro, radius, zmin, zmax, phimax);
  return r;
}

// ---------------------------------------------------------------- disk

class Disk : public Quadric<Disk> {
 public:
  Disk(const Transform &o2w, bool ro, float height, float radius, float innerRadius, float phiMax)
      : Quadric(o2w, ro, phiMax, height, height), height(height), radius(radius), innerRadius(innerRadius) {}
  Bounds3f ObjectBound() const override { return BoundOfRadius(radius); }
  float Area() const override { return phiMax * 0.5f * (radius * radius - innerRadius * innerRadius); }

  static constexpr bool kQuadratic = false;
  int Roots(const DRay &r, double t[2]) const {  // a plane: one root
    if (r.d[2] == 0) return 0;
    t[0] = (height - r.o[2]) / r.d[2];
    return 1;
  }
  void Refine(double p[3]) const { p[2] = height; }
  bool ClippedBy(const double p[3]) const {
    double dist2 = p[0] * p[0] + p[1] * p[1];
    return dist2 > double(radius) * radius || dist2 < double(innerRadius) * innerRadius;
  }
  QuadricGeometry Geometry(const Vec3f &pHit, float phi) const {
    QuadricGeometry g;
    float rHit = std::sqrt(pHit.x * pHit.x + pHit.y * pHit.y);
    g.uv = Vec2f(phi / phiMax, 1 - (rHit - innerRadius) / (radius - innerRadius));
    g.dpdu = rHit > 0 ? Vec3f(-phiMax * pHit.y, phiMax * pHit.x, 0) : Vec3f(0, phiMax * 1e-6f, 0);
    g.dpdv = rHit > 0 ? Vec3f(pHit.x, pHit.y, 0.f) * ((innerRadius - radius) / rHit) : Vec3f(innerRadius - radius, 0, 0);
    g.pError = g.dndu = g.dndv = Vec3f(0, 0, 0);
    return g;
  }
  Interaction Sample(Vec2f u, float *pdf) const override {
    Vec2f pd = ConcentricSampleDisk(u);
    Vec3f pObj(pd.x * radius, pd.y * radius, height);
    Interaction it;
    it.n = Normalize(objectToWorld.ApplyNormal(Vec3f(0, 0, 1)));
    if (reverseOrientation) it.n = -it.n;
    it.p = TransformPoint(objectToWorld, pObj, Vec3f(0, 0, 0), &it.pError);
    *pdf = 1 / Area();
    return it;
  }
  using Shape::Sample;
  const float height, radius, innerRadius;
};

ShapeBuildResult CreateDisk(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Disk>(o2w, ro, tp.GetFloat("height", 0.f), tp.GetFloat("radius", 1.f),
                                      tp.GetFloat("innerradius", 0.f), tp.GetFloat("phimax", 360.f));
  return r;
}

// ---------------------------------------------------------------- cylinder

class Cylinder : public Quadric<Cylinder> {
 public:
  Cylinder(const Transform &o2w, bool ro, float radius, float z0, float z1, float phiMax)
      : Quadric(o2w, ro, phiMax, std::min(z0, z1), std::max(z0, z1)), radius(radius) {}
  Bounds3f ObjectBound() const override { return BoundOfRadius(radius); }
  float Area() const override { return (zMax - zMin) * radius * phiMax; }

  void Coefficients(const DRay &r, double *a, double *b, double *c) const {
    *a = r.d[0] * r.d[0] + r.d[1] * r.d[1];
    *b = 2 * (r.d[0] * r.o[0] + r.d[1] * r.o[1]);
    *c = r.o[0] * r.o[0] + r.o[1] * r.o[1] - double(radius) * radius;
  }
  void Refine(double p[3]) const {
    double hitRad = std::sqrt(p[0] * p[0] + p[1] * p[1]);
    p[0] *= radius / hitRad;
    p[1] *= radius / hitRad;
  }
  QuadricGeometry Geometry(const Vec3f &pHit, float phi) const {
    QuadricGeometry g;
    g.uv = Vec2f(phi / phiMax, (pHit.z - zMin) / (zMax - zMin));
    g.dpdu = Vec3f(-phiMax * pHit.y, phiMax * pHit.x, 0);
    g.dpdv = Vec3f(0, 0, zMax - zMin);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(pHit.x, pHit.y, 0);
    Weingarten(g.dpdu, g.dpdv, d2Pduu, Vec3f(), Vec3f(), &g.dndu, &g.dndv);
    g.pError = Gamma(3) * Abs(Vec3f(pHit.x, pHit.y, 0));
    return g;
  }
  Interaction Sample(Vec2f u, float *pdf) const override {
    float z = Lerp(u.x, zMin, zMax), phi = u.y * phiMax;
    Vec3f pObj(radius * std::cos(phi), radius * std::sin(phi), z);
    Interaction it;
    it.n = Normalize(objectToWorld.ApplyNormal(Vec3f(pObj.x, pObj.y, 0)));
    if (reverseOrientation) it.n = -it.n;
    float hitRad = std::sqrt(pObj.x * pObj.x + pObj.y * pObj.y);
    pObj.x *= radius / hitRad;
    pObj.y *= radius / hitRad;
    it.p = TransformPoint(objectToWorld, pObj, Gamma(3) * Abs(Vec3f(pObj.x, pObj.y, 0)), &it.pError);
    *pdf = 1 / Area();
    return it;
  }
  using Shape::Sample;
  const float radius;
};

ShapeBuildResult CreateCylinder(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  const float radius = tp.GetFloat("radius", 1.f);
  if (!(radius != 0) || !std::isfinite(radius)) {  // grazing hits would have NaN normals
    tp.Warning("cylinder with radius 0 has no surface; skipping it");
    return r;
  }
  r.analytic = std::make_shared<Cylinder>(o2w, ro, radius, tp.GetFloat("zmin", -1.f), tp.GetFloat("zmax", 1.f),
                                          tp.GetFloat("phimax", 360.f));
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "sphere", CreateSphere);
LSC_REGISTER_PLUGIN(ShapeRegistry, "disk", CreateDisk);
LSC_REGISTER_PLUGIN(ShapeRegistry, "cylinder", CreateCylinder);

}  // namespace
}  // namespace lsc
