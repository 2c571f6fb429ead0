// perspective, orthographic and environment cameras (pbrt-v3).
#include "camera/camera.h"
#include "math/warp.h"

namespace lsc {
namespace {

struct ScreenWindow {
  float xmin, xmax, ymin, ymax;
};

// Shared parameters of pbrt-v3's projective cameras.
struct ProjectiveParams {
  float shutterOpen, shutterClose, lensRadius, focalDistance;
  ScreenWindow screen;
};

ProjectiveParams ReadProjective(const TextureParams &tp, const FilmGeometry &film) {
  ProjectiveParams p;
  p.shutterOpen = tp.GetFloat("shutteropen", 0.f);
  p.shutterClose = tp.GetFloat("shutterclose", 1.f);
  if (p.shutterClose < p.shutterOpen) {
    tp.Warning("Shutter close time < shutter open; swapping them");
    std::swap(p.shutterOpen, p.shutterClose);
  }
  p.lensRadius = tp.GetFloat("lensradius", 0.f);
  p.focalDistance = tp.GetFloat("focaldistance", 1e6f);
  float frame = tp.GetFloat("frameaspectratio", float(film.xResolution) / float(film.yResolution));
  if (frame > 1.f) p.screen = {-frame, frame, -1.f, 1.f};
  else p.screen = {-1.f, 1.f, -1.f / frame, 1.f / frame};
  std::vector<float> sw = tp.params.GetFloats("screenwindow");
  if (sw.size() == 4) p.screen = {sw[0], sw[1], sw[2], sw[3]};
  else if (!sw.empty()) tp.Error("\"screenwindow\" should have four values");
  return p;
}

// Camera space to world space, differentials included.
void RayToWorld(const Transform &c2w, RayDifferential *r) {
  r->o = c2w.ApplyPoint(r->o);
  r->d = c2w.ApplyVector(r->d);
  r->rxOrigin = c2w.ApplyPoint(r->rxOrigin);
  r->ryOrigin = c2w.ApplyPoint(r->ryOrigin);
  r->rxDirection = c2w.ApplyVector(r->rxDirection);
  r->ryDirection = c2w.ApplyVector(r->ryDirection);
}

Transform ScreenToRaster(const ScreenWindow &s, const FilmGeometry &film) {
  return Scale(float(film.xResolution), float(film.yResolution), 1) *
         Scale(1 / (s.xmax - s.xmin), 1 / (s.ymin - s.ymax), 1) * Translate(Vec3f(-s.xmin, -s.ymax, 0));
}

class PerspectiveCamera : public Camera {
 public:
  PerspectiveCamera(const AnimatedTransform &c2w, const ProjectiveParams &pp, float fov, const FilmGeometry &film)
      : Camera(c2w, pp.shutterOpen, pp.shutterClose), lensRadius(pp.lensRadius), focalDistance(pp.focalDistance) {
    Transform cameraToScreen = Perspective(fov, 1e-2f, 1000.f);
    Transform rasterToScreen = Inverse(ScreenToRaster(pp.screen, film));
    rasterToCamera = Inverse(cameraToScreen) * rasterToScreen;
    dxCamera = rasterToCamera.ApplyPoint(Vec3f(1, 0, 0)) - rasterToCamera.ApplyPoint(Vec3f(0, 0, 0));
    dyCamera = rasterToCamera.ApplyPoint(Vec3f(0, 1, 0)) - rasterToCamera.ApplyPoint(Vec3f(0, 0, 0));
    cameraToRaster = Inverse(rasterToCamera);
    // Image-plane area at z = 1 (for the importance function).
    Vec3f pMin = rasterToCamera.ApplyPoint(Vec3f(0, 0, 0));
    Vec3f pMax = rasterToCamera.ApplyPoint(Vec3f(float(film.xResolution), float(film.yResolution), 0));
    pMin = pMin / pMin.z;
    pMax = pMax / pMax.z;
    imagePlaneArea = std::abs((pMax.x - pMin.x) * (pMax.y - pMin.y));
    std::optional<Transform> storage;
    w2c_ = Inverse(Frame(0, &storage));
    forward_ = Forward(Frame(0, &storage));
  }
  bool SupportsImportance() const override { return true; }
  bool UsesLensSample() const override { return lensRadius > 0; }
  // cos of the angle between ray.d and the camera's forward direction.
  float CosTheta(const Ray &ray) const {
    if (!Animated()) return Dot(ray.d, forward_);
    return Dot(ray.d, Forward(cameraToWorld.Interpolate(ray.time)));
  }
  // Raster point of a ray leaving the lens (camera frame at ray.time);
  // false behind the camera.
  bool RasterPoint(const Ray &ray, float *cosThetaOut, Vec2f *pRaster) const {
    std::optional<Transform> storage;
    const Transform &c2w = Frame(ray.time, &storage);
    float cosTheta = Dot(ray.d, Animated() ? Forward(c2w) : forward_);
    *cosThetaOut = cosTheta;
    if (cosTheta <= 0) return false;
    Vec3f pFocus = ray((lensRadius > 0 ? focalDistance : 1) / cosTheta);
    Vec3f pCamera = Animated() ? Inverse(c2w).ApplyPoint(pFocus) : w2c_.ApplyPoint(pFocus);
    Vec3f pr = cameraToRaster.ApplyPoint(pCamera);
    *pRaster = Vec2f(pr.x, pr.y);
    return true;
  }
  static Vec3f Forward(const Transform &c2w) { return Normalize(c2w.ApplyVector(Vec3f(0, 0, 1))); }
  float LensArea() const { return lensRadius != 0 ? Pi * lensRadius * lensRadius : 1; }
  Spectrum We(const Ray &ray, Vec2f *pRaster) const override {
    float cosTheta;
    Vec2f pr;
    if (!RasterPoint(ray, &cosTheta, &pr)) return Spectrum(0.f);
    if (pRaster) *pRaster = pr;
    float cos2Theta = cosTheta * cosTheta;
    return Spectrum(1 / (imagePlaneArea * LensArea() * cos2Theta * cos2Theta));
  }
  void Pdf_We(const Ray &ray, float *pdfPos, float *pdfDir) const override {
    // RasterPoint's test only: the raster point is not clipped (camera.h).
    float cosTheta = CosTheta(ray);
    if (cosTheta <= 0) {
      *pdfPos = *pdfDir = 0;
      return;
    }
    *pdfPos = 1 / LensArea();
    *pdfDir = 1 / (imagePlaneArea * cosTheta * cosTheta * cosTheta);
  }
  Spectrum Sample_Wi(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf, Vec2f *pRaster,
                     Interaction *pLensOut) const override {
    Vec2f pl = ConcentricSampleDisk(u) * lensRadius;
    Interaction lens;
    std::optional<Transform> storage;
    const Transform &c2w = Frame(ref.time, &storage);
    lens.p = c2w.ApplyPoint(Vec3f(pl.x, pl.y, 0));
    lens.n = Animated() ? Forward(c2w) : forward_;
    lens.time = ref.time;
    *pLensOut = lens;
    Vec3f d = lens.p - ref.p;
    float dist = Length(d);
    if (dist == 0) {
      *pdf = 0;
      return Spectrum(0.f);
    }
    *wi = d / dist;
    float cosLens = AbsDot(lens.n, *wi);
    *pdf = cosLens > 0 ? (dist * dist) / (cosLens * LensArea()) : 0;
    return We(lens.SpawnRay(-*wi), pRaster);
  }
  float GenerateRayDifferential(const CameraSample &sample, RayDifferential *ray) const override {
    Vec3f pCamera = rasterToCamera.ApplyPoint(Vec3f(sample.pFilm.x, sample.pFilm.y, 0));
    Vec3f dir = Normalize(pCamera);
    Vec3f o(0, 0, 0);
    Vec2f pLens;
    if (lensRadius > 0) {
      pLens = ConcentricSampleDisk(sample.pLens) * lensRadius;
      float ft = focalDistance / dir.z;
      Vec3f pFocus = dir * ft;
      o = Vec3f(pLens.x, pLens.y, 0);
      dir = Normalize(pFocus - o);
    }
    RayDifferential r;
    r.o = o;
    r.d = dir;
    r.tMax = INFINITY;
    if (lensRadius > 0) {
      Vec3f dx = Normalize(pCamera + dxCamera);
      Vec3f pFocus = dx * (focalDistance / dx.z);
      r.rxOrigin = Vec3f(pLens.x, pLens.y, 0);
      r.rxDirection = Normalize(pFocus - r.rxOrigin);
      Vec3f dy = Normalize(pCamera + dyCamera);
      pFocus = dy * (focalDistance / dy.z);
      r.ryOrigin = Vec3f(pLens.x, pLens.y, 0);
      r.ryDirection = Normalize(pFocus - r.ryOrigin);
    } else {
      r.rxOrigin = r.ryOrigin = r.o;
      r.rxDirection = Normalize(pCamera + dxCamera);
      r.ryDirection = Normalize(pCamera + dyCamera);
    }
    r.hasDifferentials = true;
    r.time = SampleTime(sample.time);
    std::optional<Transform> storage;
    RayToWorld(Frame(r.time, &storage), &r);
    *ray = r;
    return 1;
  }
  Transform rasterToCamera, cameraToRaster;
  Vec3f dxCamera, dyCamera;
  float lensRadius, focalDistance;
  float imagePlaneArea = 1;
  // Of a camera that does not move (Camera::Frame): its frame's inverse and forward direction.
  Transform w2c_;
  Vec3f forward_;
};

std::unique_ptr<Camera> CreatePerspective(const AnimatedTransform &c2w, const TextureParams &tp, const FilmGeometry &film) {
  ProjectiveParams pp = ReadProjective(tp, film);
  float fov = tp.GetFloat("fov", 90.f);
  float halffov = tp.GetFloat("halffov", -1.f);
  if (halffov > 0.f) fov = 2.f * halffov;
  return std::make_unique<PerspectiveCamera>(c2w, pp, fov, film);
}

class OrthographicCamera : public Camera {
 public:
  OrthographicCamera(const AnimatedTransform &c2w, const ProjectiveParams &pp, const FilmGeometry &film)
      : Camera(c2w, pp.shutterOpen, pp.shutterClose), lensRadius(pp.lensRadius), focalDistance(pp.focalDistance) {
    Transform cameraToScreen = Orthographic(0, 1);
    Transform rasterToScreen = Inverse(ScreenToRaster(pp.screen, film));
    rasterToCamera = Inverse(cameraToScreen) * rasterToScreen;
    dxCamera = rasterToCamera.ApplyVector(Vec3f(1, 0, 0));
    dyCamera = rasterToCamera.ApplyVector(Vec3f(0, 1, 0));
  }
  bool UsesLensSample() const override { return lensRadius > 0; }
  float GenerateRayDifferential(const CameraSample &sample, RayDifferential *ray) const override {
    Vec3f pCamera = rasterToCamera.ApplyPoint(Vec3f(sample.pFilm.x, sample.pFilm.y, 0));
    RayDifferential r;
    r.o = pCamera;
    r.d = Vec3f(0, 0, 1);
    r.tMax = INFINITY;
    if (lensRadius > 0) {
      Vec2f pLens = ConcentricSampleDisk(sample.pLens) * lensRadius;
      float ft = focalDistance / r.d.z;
      Vec3f pFocus = r.o + r.d * ft;
      r.o = Vec3f(pLens.x, pLens.y, 0);
      r.d = Normalize(pFocus - r.o);
      Vec3f pFx = pCamera + dxCamera + Vec3f(0, 0, 1) * ft, pFy = pCamera + dyCamera + Vec3f(0, 0, 1) * ft;
      r.rxOrigin = r.ryOrigin = r.o;
      r.rxDirection = Normalize(pFx - r.rxOrigin);
      r.ryDirection = Normalize(pFy - r.ryOrigin);
    } else {
      r.rxOrigin = r.o + dxCamera;
      r.ryOrigin = r.o + dyCamera;
      r.rxDirection = r.ryDirection = r.d;
    }
    r.hasDifferentials = true;
    r.time = SampleTime(sample.time);
    std::optional<Transform> storage;
    RayToWorld(Frame(r.time, &storage), &r);
    *ray = r;
    return 1;
  }
  Transform rasterToCamera;
  Vec3f dxCamera, dyCamera;
  float lensRadius, focalDistance;
};

std::unique_ptr<Camera> CreateOrthographic(const AnimatedTransform &c2w, const TextureParams &tp, const FilmGeometry &film) {
  return std::make_unique<OrthographicCamera>(c2w, ReadProjective(tp, film), film);
}

// Lat-long environment camera (behaviour 13).
class EnvironmentCamera : public Camera {
 public:
  EnvironmentCamera(const AnimatedTransform &c2w, float so, float sc, const FilmGeometry &film)
      : Camera(c2w, so, sc), film(film) {}
  bool UsesLensSample() const override { return false; }
  // The polar angle of film row position y and the azimuth of column x,
  // as sine and cosine.
  struct Angle {
    float sin, cos;
  };
  Angle Theta(float y) const {
    float theta = Pi * y / float(film.yResolution);
    return {std::sin(theta), std::cos(theta)};
  }
  Angle Phi(float x) const {
    float phi = 2 * Pi * x / float(film.xResolution);
    return {std::sin(phi), std::cos(phi)};
  }
  static Vec3f Direction(const Transform &c2w, Angle theta, Angle phi) {
    return c2w.ApplyVector(Vec3f(theta.sin * phi.cos, theta.cos, theta.sin * phi.sin));
  }
  float GenerateRayDifferential(const CameraSample &sample, RayDifferential *ray) const override {
    RayDifferential r;
    r.time = SampleTime(sample.time);
    std::optional<Transform> storage;
    const Transform &c2w = Frame(r.time, &storage);
    r.o = c2w.ApplyPoint(Vec3f(0, 0, 0));
    const Angle theta = Theta(sample.pFilm.y), phi = Phi(sample.pFilm.x);
    r.d = Direction(c2w, theta, phi);
    r.tMax = INFINITY;
    // Differentials by finite differences, as pbrt-v3's generic
    // Camera::GenerateRayDifferential does (a step in x keeps the polar
    // angle, a step in y the azimuth: their sines and cosines are reused).
    const float eps = .05f;
    r.rxOrigin = r.ryOrigin = r.o;
    r.rxDirection = r.d + (Direction(c2w, theta, Phi(sample.pFilm.x + eps)) - r.d) * (1 / eps);
    r.ryDirection = r.d + (Direction(c2w, Theta(sample.pFilm.y + eps), phi) - r.d) * (1 / eps);
    r.hasDifferentials = true;
    *ray = r;
    return 1;
  }
  FilmGeometry film;
};

std::unique_ptr<Camera> CreateEnvironment(const AnimatedTransform &c2w, const TextureParams &tp, const FilmGeometry &film) {
  // pbrt-v3 reads (and so marks used) the projective parameters, then ignores them.
  ProjectiveParams pp = ReadProjective(tp, film);
  return std::make_unique<EnvironmentCamera>(c2w, pp.shutterOpen, pp.shutterClose, film);
}

LSC_REGISTER_PLUGIN(CameraRegistry, "perspective", CreatePerspective);
LSC_REGISTER_PLUGIN(CameraRegistry, "orthographic", CreateOrthographic);
LSC_REGISTER_PLUGIN(CameraRegistry, "environment", CreateEnvironment);

}  // namespace
}  // namespace lsc
