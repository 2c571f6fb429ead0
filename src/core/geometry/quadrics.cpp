// pbrt-v3's analytic quadrics as Embree user geometry: sphere, disk,
// cylinder. Intersections are solved in double precision (instead of
// pbrt-v3's EFloat intervals); hit points are reprojected onto the surface
// and get pbrt-v3's error bounds, so spawned rays are offset the same way.
#include "geometry/shape.h"
#include "math/warp.h"

namespace lsc {
namespace {

struct DRay {  // ray in object space, double precision
  double ox, oy, oz, dx, dy, dz, tMax;
};
DRay ToObject(const Transform &w2o, const Ray &r) {
  Vec3f o = w2o.ApplyPoint(r.o), d = w2o.ApplyVector(r.d);
  return {o.x, o.y, o.z, d.x, d.y, d.z, double(r.tMax)};
}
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
// Weingarten equations: normal derivatives from the second fundamental form.
void Weingarten(const Vec3f &dpdu, const Vec3f &dpdv, const Vec3f &d2Pduu, const Vec3f &d2Pduv,
                const Vec3f &d2Pdvv, Vec3f *dndu, Vec3f *dndv) {
  float E = Dot(dpdu, dpdu), F = Dot(dpdu, dpdv), G = Dot(dpdv, dpdv);
  Vec3f N = Normalize(Cross(dpdu, dpdv));
  float e = Dot(N, d2Pduu), f = Dot(N, d2Pduv), g = Dot(N, d2Pdvv);
  float denom = E * G - F * F;
  float invEGF2 = denom != 0 ? 1 / denom : 0;
  *dndu = ((f * F - e * G) * invEGF2) * dpdu + ((e * F - f * E) * invEGF2) * dpdv;
  *dndv = ((g * F - f * G) * invEGF2) * dpdu + ((f * F - g * E) * invEGF2) * dpdv;
}

// ---------------------------------------------------------------- sphere

class Sphere : public AnalyticShape {
 public:
  Sphere(const Transform &o2w, bool ro, float radius, float zMin, float zMax, float phiMax)
      : AnalyticShape(o2w, ro), radius(radius),
        zMin(Clamp(std::min(zMin, zMax), -radius, radius)), zMax(Clamp(std::max(zMin, zMax), -radius, radius)),
        thetaZMin(std::acos(Clamp(std::min(zMin, zMax) / radius, -1.f, 1.f))),
        thetaZMax(std::acos(Clamp(std::max(zMin, zMax) / radius, -1.f, 1.f))),
        phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {}
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-radius, -radius, zMin));
    b.Expand(Vec3f(radius, radius, zMax));
    return b;
  }
  float Area() const override { return phiMax * radius * (zMax - zMin); }

  // Hit point on the surface for parameter t, or false if clipped away.
  bool HitAt(const DRay &r, double t, Vec3f *pHit, float *phi) const {
    double x = r.ox + t * r.dx, y = r.oy + t * r.dy, z = r.oz + t * r.dz;
    double s = radius / std::sqrt(x * x + y * y + z * z);
    x *= s; y *= s; z *= s;
    if (x == 0 && y == 0) x = 1e-5 * radius;
    double ph = std::atan2(y, x);
    if (ph < 0) ph += 2 * M_PI;
    if ((zMin > -radius && z < zMin) || (zMax < radius && z > zMax) || ph > phiMax) return false;
    *pHit = Vec3f(float(x), float(y), float(z));
    *phi = float(ph);
    return true;
  }
  bool Intersect(const Ray &wr, float *tHit) const override {
    DRay r = ToObject(worldToObject, wr);
    double a = r.dx * r.dx + r.dy * r.dy + r.dz * r.dz, b = 2 * (r.dx * r.ox + r.dy * r.oy + r.dz * r.oz);
    double c = r.ox * r.ox + r.oy * r.oy + r.oz * r.oz - double(radius) * radius;
    double t0, t1;
    if (!SolveQuadratic(a, b, c, &t0, &t1)) return false;
    if (t0 > r.tMax || t1 <= 0) return false;
    Vec3f p;
    float phi;
    for (double t : {t0, t1}) {
      if (t <= 0 || t > r.tMax) continue;
      if (HitAt(r, t, &p, &phi)) {
        *tHit = float(t);
        return true;
      }
    }
    return false;
  }
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    DRay r = ToObject(worldToObject, wr);
    Vec3f pHit;
    float phi;
    if (!HitAt(r, tHit, &pHit, &phi)) {  // clipped by rounding: keep the point anyway
      double x = r.ox + tHit * r.dx, y = r.oy + tHit * r.dy, z = r.oz + tHit * r.dz;
      double s = radius / std::sqrt(x * x + y * y + z * z);
      pHit = Vec3f(float(x * s), float(y * s), float(z * s));
      phi = SphericalPhi(pHit);
    }
    float u = phi / phiMax, cosTheta = pHit.z / radius, theta = SafeACos(cosTheta);
    float v = (theta - thetaZMin) / (thetaZMax - thetaZMin);
    float zRadius = std::sqrt(pHit.x * pHit.x + pHit.y * pHit.y);
    float cosPhi = pHit.x / zRadius, sinPhi = pHit.y / zRadius;
    Vec3f dpdu(-phiMax * pHit.y, phiMax * pHit.x, 0);
    float sinTheta = SafeSqrt(1 - cosTheta * cosTheta);
    Vec3f dpdv = (thetaZMax - thetaZMin) * Vec3f(pHit.z * cosPhi, pHit.z * sinPhi, -radius * sinTheta);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(pHit.x, pHit.y, 0);
    Vec3f d2Pduv = (thetaZMax - thetaZMin) * pHit.z * phiMax * Vec3f(-sinPhi, cosPhi, 0.f);
    Vec3f d2Pdvv = -(thetaZMax - thetaZMin) * (thetaZMax - thetaZMin) * pHit;
    Vec3f dndu, dndv;
    Weingarten(dpdu, dpdv, d2Pduu, d2Pduv, d2Pdvv, &dndu, &dndv);
    Vec3f pError = Gamma(5) * Abs(pHit);
    si->Set(pHit, pError, Vec2f(u, v), -worldToObject.ApplyVector(wr.d), dpdu, dpdv, dndu, dndv, wr.time,
            reverseOrientation ^ transformSwapsHandedness);
    TransformInteraction(objectToWorld, si);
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

  const float radius, zMin, zMax, thetaZMin, thetaZMax, phiMax;
};

ShapeBuildResult CreateSphere(const Transform &o2w, bool ro, const TextureParams &tp) {
  float radius = tp.GetFloat("radius", 1.f);
  float zmin = tp.GetFloat("zmin", -radius), zmax = tp.GetFloat("zmax", radius);
  float phimax = tp.GetFloat("phimax", 360.f);
  ShapeBuildResult r;
  r.analytic = std::make_shared<Sphere>(o2w, ro, radius, zmin, zmax, phimax);
  return r;
}

// ---------------------------------------------------------------- disk

class Disk : public AnalyticShape {
 public:
  Disk(const Transform &o2w, bool ro, float height, float radius, float innerRadius, float phiMax)
      : AnalyticShape(o2w, ro), height(height), radius(radius), innerRadius(innerRadius),
        phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {}
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-radius, -radius, height));
    b.Expand(Vec3f(radius, radius, height));
    return b;
  }
  float Area() const override { return phiMax * 0.5f * (radius * radius - innerRadius * innerRadius); }
  bool Intersect(const Ray &wr, float *tHit) const override {
    DRay r = ToObject(worldToObject, wr);
    if (r.dz == 0) return false;
    double t = (height - r.oz) / r.dz;
    if (t <= 0 || t >= r.tMax) return false;
    double x = r.ox + t * r.dx, y = r.oy + t * r.dy;
    double dist2 = x * x + y * y;
    if (dist2 > double(radius) * radius || dist2 < double(innerRadius) * innerRadius) return false;
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * M_PI;
    if (phi > phiMax) return false;
    *tHit = float(t);
    return true;
  }
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    DRay r = ToObject(worldToObject, wr);
    double x = r.ox + tHit * r.dx, y = r.oy + tHit * r.dy;
    Vec3f pHit(float(x), float(y), height);
    float dist2 = pHit.x * pHit.x + pHit.y * pHit.y;
    float phi = std::atan2(pHit.y, pHit.x);
    if (phi < 0) phi += 2 * Pi;
    float u = phi / phiMax, rHit = std::sqrt(dist2);
    float v = 1 - (rHit - innerRadius) / (radius - innerRadius);
    Vec3f dpdu(-phiMax * pHit.y, phiMax * pHit.x, 0);
    Vec3f dpdv = rHit > 0 ? Vec3f(pHit.x, pHit.y, 0.f) * ((innerRadius - radius) / rHit) : Vec3f(innerRadius - radius, 0, 0);
    if (rHit == 0) dpdu = Vec3f(0, phiMax * 1e-6f, 0);
    si->Set(pHit, Vec3f(0, 0, 0), Vec2f(u, v), -worldToObject.ApplyVector(wr.d), dpdu, dpdv, Vec3f(), Vec3f(),
            wr.time, reverseOrientation ^ transformSwapsHandedness);
    TransformInteraction(objectToWorld, si);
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
  const float height, radius, innerRadius, phiMax;
};

ShapeBuildResult CreateDisk(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Disk>(o2w, ro, tp.GetFloat("height", 0.f), tp.GetFloat("radius", 1.f),
                                      tp.GetFloat("innerradius", 0.f), tp.GetFloat("phimax", 360.f));
  return r;
}

// ---------------------------------------------------------------- cylinder

class Cylinder : public AnalyticShape {
 public:
  Cylinder(const Transform &o2w, bool ro, float radius, float zMin, float zMax, float phiMax)
      : AnalyticShape(o2w, ro), radius(radius), zMin(std::min(zMin, zMax)), zMax(std::max(zMin, zMax)),
        phiMax(Radians(Clamp(phiMax, 0.f, 360.f))) {}
  Bounds3f ObjectBound() const override {
    Bounds3f b;
    b.Expand(Vec3f(-radius, -radius, zMin));
    b.Expand(Vec3f(radius, radius, zMax));
    return b;
  }
  float Area() const override { return (zMax - zMin) * radius * phiMax; }
  bool HitAt(const DRay &r, double t, Vec3f *pHit, float *phi) const {
    double x = r.ox + t * r.dx, y = r.oy + t * r.dy, z = r.oz + t * r.dz;
    double hitRad = std::sqrt(x * x + y * y);
    x *= radius / hitRad;
    y *= radius / hitRad;
    double ph = std::atan2(y, x);
    if (ph < 0) ph += 2 * M_PI;
    if (z < zMin || z > zMax || ph > phiMax) return false;
    *pHit = Vec3f(float(x), float(y), float(z));
    *phi = float(ph);
    return true;
  }
  bool Intersect(const Ray &wr, float *tHit) const override {
    DRay r = ToObject(worldToObject, wr);
    double a = r.dx * r.dx + r.dy * r.dy, b = 2 * (r.dx * r.ox + r.dy * r.oy);
    double c = r.ox * r.ox + r.oy * r.oy - double(radius) * radius;
    double t0, t1;
    if (!SolveQuadratic(a, b, c, &t0, &t1)) return false;
    if (t0 > r.tMax || t1 <= 0) return false;
    Vec3f p;
    float phi;
    for (double t : {t0, t1}) {
      if (t <= 0 || t > r.tMax) continue;
      if (HitAt(r, t, &p, &phi)) {
        *tHit = float(t);
        return true;
      }
    }
    return false;
  }
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    DRay r = ToObject(worldToObject, wr);
    Vec3f pHit;
    float phi;
    if (!HitAt(r, tHit, &pHit, &phi)) {
      double x = r.ox + tHit * r.dx, y = r.oy + tHit * r.dy, z = r.oz + tHit * r.dz;
      double hr = std::sqrt(x * x + y * y);
      pHit = Vec3f(float(x * radius / hr), float(y * radius / hr), float(z));
      phi = SphericalPhi(pHit);
    }
    float u = phi / phiMax, v = (pHit.z - zMin) / (zMax - zMin);
    Vec3f dpdu(-phiMax * pHit.y, phiMax * pHit.x, 0), dpdv(0, 0, zMax - zMin);
    Vec3f d2Pduu = -phiMax * phiMax * Vec3f(pHit.x, pHit.y, 0);
    Vec3f dndu, dndv;
    Weingarten(dpdu, dpdv, d2Pduu, Vec3f(), Vec3f(), &dndu, &dndv);
    Vec3f pError = Gamma(3) * Abs(Vec3f(pHit.x, pHit.y, 0));
    si->Set(pHit, pError, Vec2f(u, v), -worldToObject.ApplyVector(wr.d), dpdu, dpdv, dndu, dndv, wr.time,
            reverseOrientation ^ transformSwapsHandedness);
    TransformInteraction(objectToWorld, si);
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
  const float radius, zMin, zMax, phiMax;
};

ShapeBuildResult CreateCylinder(const Transform &o2w, bool ro, const TextureParams &tp) {
  ShapeBuildResult r;
  r.analytic = std::make_shared<Cylinder>(o2w, ro, tp.GetFloat("radius", 1.f), tp.GetFloat("zmin", -1.f),
                                          tp.GetFloat("zmax", 1.f), tp.GetFloat("phimax", 360.f));
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "sphere", CreateSphere);
LSC_REGISTER_PLUGIN(ShapeRegistry, "disk", CreateDisk);
LSC_REGISTER_PLUGIN(ShapeRegistry, "cylinder", CreateCylinder);

}  // namespace
}  // namespace lsc
