// pbrt-v3's RealisticCamera (camera/realistic.h).
//
// Lens space: the film is the plane z = 0 and the elements lie at negative
// z, the front element at -LensFrontZ(); camera space is lens space with z
// flipped (scene in front of the camera at +z), as in pbrt-v3.
#include "camera/realistic.h"

#include <tbb/parallel_for.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "camera/camera.h"
#include "material/bxdf.h"  // Refract
#include "math/quadratic.h"
#include "sampler/lowdiscrepancy.h"
#include "util/input_files.h"

namespace lsc {

bool ParseLensTable(const std::string &text, const std::string &name, std::vector<LensElementInterface> *out,
                    std::string *error) {
  std::vector<float> values;
  std::vector<int> lineOf;
  int line = 1;
  size_t i = 0;
  while (i < text.size()) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else {
      size_t end = i;
      while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end])) && text[end] != '#') ++end;
      std::string word = text.substr(i, end - i);
      char *stop = nullptr;
      errno = 0;
      double v = std::strtod(word.c_str(), &stop);
      if (stop != word.c_str() + word.size() || errno == ERANGE || !std::isfinite(v)) {
        *error = name + ":" + std::to_string(line) + ": error: expected a number in the lens table (got '" +
                 word.substr(0, 40) + "')";
        return false;
      }
      values.push_back(float(v));
      lineOf.push_back(line);
      i = end;
    }
  }
  if (values.empty()) {
    *error = name + ":" + std::to_string(line) + ": error: lens table is empty (expected rows of four numbers: "
             "curvature radius, thickness, index of refraction, aperture diameter)";
    return false;
  }
  if (values.size() % 4 != 0) {
    *error = name + ":" + std::to_string(lineOf.back()) + ": error: lens table has " +
             std::to_string(values.size()) + " numbers; expected a multiple of four (radius, thickness, eta, "
             "aperture diameter per interface)";
    return false;
  }
  out->clear();
  for (size_t k = 0; k < values.size(); k += 4) {
    const std::string where = name + ":" + std::to_string(lineOf[k]) + ": error: ";
    if (values[k + 1] < 0) {
      *error = where + "negative element thickness " + std::to_string(values[k + 1]);
      return false;
    }
    if (values[k + 2] < 0) {
      *error = where + "negative index of refraction " + std::to_string(values[k + 2]);
      return false;
    }
    if (!(values[k + 3] > 0)) {
      *error = where + "aperture diameter must be positive (got " + std::to_string(values[k + 3]) + ")";
      return false;
    }
    out->push_back({values[k] * .001f, values[k + 1] * .001f, values[k + 2], values[k + 3] * .001f / 2});
  }
  return true;
}

namespace {

struct Bounds2 {
  Vec2f pMin{INFINITY, INFINITY}, pMax{-INFINITY, -INFINITY};
  void Expand(Vec2f p) {
    pMin = Vec2f(std::min(pMin.x, p.x), std::min(pMin.y, p.y));
    pMax = Vec2f(std::max(pMax.x, p.x), std::max(pMax.y, p.y));
  }
  bool Inside(Vec2f p) const { return p.x >= pMin.x && p.x <= pMax.x && p.y >= pMin.y && p.y <= pMax.y; }
  float Area() const { return (pMax.x - pMin.x) * (pMax.y - pMin.y); }
  Vec2f Lerp(Vec2f t) const { return {lsc::Lerp(t.x, pMin.x, pMax.x), lsc::Lerp(t.y, pMin.y, pMax.y)}; }
};

// The ray's hit with the sphere of `radius` centred on the axis at zCenter:
// the near or far root, as the ray direction and curvature sign select.
bool IntersectSphericalElement(float radius, float zCenter, const Ray &ray, float *t, Vec3f *n) {
  Vec3f o = ray.o - Vec3f(0, 0, zCenter);
  double A = double(ray.d.x) * ray.d.x + double(ray.d.y) * ray.d.y + double(ray.d.z) * ray.d.z;
  double B = 2 * (double(ray.d.x) * o.x + double(ray.d.y) * o.y + double(ray.d.z) * o.z);
  double C = double(o.x) * o.x + double(o.y) * o.y + double(o.z) * o.z - double(radius) * radius;
  double t0, t1;
  if (!SolveQuadratic(A, B, C, &t0, &t1)) return false;
  bool useCloserT = (ray.d.z > 0) ^ (radius < 0);
  *t = float(useCloserT ? t0 : t1);
  if (*t < 0) return false;
  *n = FaceForward(Normalize(o + ray.d * *t), -ray.d);
  return true;
}

Ray FlipZ(const Ray &r) {
  Ray out = r;
  out.o.z = -out.o.z;
  out.d.z = -out.d.z;
  return out;
}

class RealisticCamera : public Camera {
 public:
  RealisticCamera(const AnimatedTransform &c2w, float so, float sc, bool simpleWeighting,
                  std::vector<LensElementInterface> elements, const FilmGeometry &film)
      : Camera(c2w, so, sc), simpleWeighting_(simpleWeighting), elements_(std::move(elements)), film_(film) {
    diagonal_ = film.diagonal * .001f;
    float aspect = float(film.yResolution) / float(film.xResolution);
    float x = std::sqrt(diagonal_ * diagonal_ / (1 + aspect * aspect));
    float y = aspect * x;
    extent_.pMin = Vec2f(-x / 2, -y / 2);
    extent_.pMax = Vec2f(x / 2, y / 2);
  }

  // Moves the lens so that the plane at focusDistance (meters from the
  // film) is in focus; false (with *error) when the lens cannot.
  bool Focus(float focusDistance, std::string *error) {
    float pz[2], fz[2];
    if (!ThickLensApproximation(pz, fz)) {
      *error = "no paraxial ray gets through the lens system (is the aperture stop extremely small?)";
      return false;
    }
    float f = fz[0] - pz[0];
    float z = -focusDistance;
    float c = (pz[1] - z - pz[0]) * (pz[1] - z - 4 * f - pz[0]);
    if (!(c > 0)) {
      *error = "\"focusdistance\" " + std::to_string(focusDistance) + " is too short for this lens (focal length " +
               std::to_string(f * 1000) + " mm)";
      return false;
    }
    float delta = 0.5f * (pz[1] - z + pz[0] - std::sqrt(c));
    elements_.back().thickness += delta;
    if (!(elements_.back().thickness > 0)) {
      *error = "focusing at \"focusdistance\" " + std::to_string(focusDistance) +
               " would put the film inside the lens";
      return false;
    }
    return true;
  }

  // pbrt-v3's exit-pupil bounds: for 64 rings of film radius, the bounding
  // box on the rear-element plane of the points a film ray can pass
  // through, from 2^20 low-discrepancy rays each.
  void ComputeExitPupilBounds() {
    const int nRings = 64;
    pupilBounds_.resize(nRings);
    tbb::parallel_for(0, nRings, [&](int i) {
      float r0 = float(i) / nRings * diagonal_ / 2, r1 = float(i + 1) / nRings * diagonal_ / 2;
      pupilBounds_[size_t(i)] = BoundExitPupil(r0, r1);
    });
  }

  float GenerateRayDifferential(const CameraSample &sample, RayDifferential *rd) const override {
    Ray r;
    float wt = GenerateRay(sample, &r);
    if (wt == 0) return 0;
    RayDifferential out;
    static_cast<Ray &>(out) = r;
    // Differentials by finite differences, as pbrt-v3's generic
    // Camera::GenerateRayDifferential (a vignetted neighbour drops the ray).
    for (int axis = 0; axis < 2; ++axis) {
      float wtShift = 0;
      for (float eps : {.05f, -.05f}) {
        CameraSample shifted = sample;
        (axis == 0 ? shifted.pFilm.x : shifted.pFilm.y) += eps;
        Ray rs;
        wtShift = GenerateRay(shifted, &rs);
        Vec3f o = r.o + (rs.o - r.o) * (1 / eps), d = r.d + (rs.d - r.d) * (1 / eps);
        if (axis == 0) out.rxOrigin = o, out.rxDirection = d;
        else out.ryOrigin = o, out.ryDirection = d;
        if (wtShift != 0) break;
      }
      if (wtShift == 0) return 0;
    }
    out.hasDifferentials = true;
    *rd = out;
    return wt;
  }

 private:
  float LensRearZ() const { return elements_.back().thickness; }
  float LensFrontZ() const {
    float z = 0;
    for (const auto &e : elements_) z += e.thickness;
    return z;
  }
  float RearElementRadius() const { return elements_.back().apertureRadius; }

  float GenerateRay(const CameraSample &sample, Ray *ray) const {
    Vec2f s(sample.pFilm.x / float(film_.xResolution), sample.pFilm.y / float(film_.yResolution));
    Vec2f pFilm2 = extent_.Lerp(s);
    Vec3f pFilm(-pFilm2.x, pFilm2.y, 0);
    float pupilArea;
    Vec3f pRear = SampleExitPupil(Vec2f(pFilm.x, pFilm.y), sample.pLens, &pupilArea);
    Ray rFilm(pFilm, pRear - pFilm, INFINITY, SampleTime(sample.time));
    if (!TraceLensesFromFilm(rFilm, ray)) return 0;
    *ray = cameraToWorld.ApplyRay(*ray);
    ray->d = Normalize(ray->d);
    ray->tMax = INFINITY;
    float cosTheta = Normalize(rFilm.d).z;
    float cos4Theta = (cosTheta * cosTheta) * (cosTheta * cosTheta);
    if (simpleWeighting_) return cos4Theta * pupilArea / pupilBounds_[0].Area();
    return (shutterClose - shutterOpen) * (cos4Theta * pupilArea) / (LensRearZ() * LensRearZ());
  }

  // Index of refraction behind interface i (0 in the table means air).
  float EtaBehind(int i) const { return i >= 0 && elements_[size_t(i)].eta != 0 ? elements_[size_t(i)].eta : 1; }

  // Takes the lens-space ray through interface e at elementZ: false when it
  // misses the surface, its aperture stops it, or it is totally internally
  // reflected (etaI on the ray's side, etaT beyond).
  static bool PassInterface(const LensElementInterface &e, float elementZ, float etaI, float etaT, Ray *rLens) {
    float t;
    Vec3f n;
    bool isStop = e.curvatureRadius == 0;
    if (isStop) t = (elementZ - rLens->o.z) / rLens->d.z;  // behind the ray (or parallel): not >= 0 / infinite
    else if (!IntersectSphericalElement(e.curvatureRadius, elementZ + e.curvatureRadius, *rLens, &t, &n))
      return false;
    if (!(t >= 0)) return false;
    Vec3f pHit = (*rLens)(t);
    if (!(pHit.x * pHit.x + pHit.y * pHit.y <= e.apertureRadius * e.apertureRadius)) return false;
    rLens->o = pHit;
    if (isStop) return true;
    Vec3f w;
    if (!Refract(Normalize(-rLens->d), n, etaI / etaT, &w)) return false;
    rLens->d = w;
    return true;
  }

  // Camera-space ray from the film out of the front element; false when an
  // element's aperture stops it or it is totally internally reflected.
  // (pbrt-v3 takes a 0 eta behind an interface literally on this side; its
  // lens files write air as 1, where both agree.)
  bool TraceLensesFromFilm(const Ray &rCamera, Ray *rOut) const {
    float elementZ = 0;
    Ray rLens = FlipZ(rCamera);
    for (int i = int(elements_.size()) - 1; i >= 0; --i) {
      elementZ -= elements_[size_t(i)].thickness;
      if (!PassInterface(elements_[size_t(i)], elementZ, EtaBehind(i), EtaBehind(i - 1), &rLens)) return false;
    }
    if (rOut) *rOut = FlipZ(rLens);
    return true;
  }

  bool TraceLensesFromScene(const Ray &rCamera, Ray *rOut) const {
    float elementZ = -LensFrontZ();
    Ray rLens = FlipZ(rCamera);
    for (int i = 0; i < int(elements_.size()); ++i) {
      if (!PassInterface(elements_[size_t(i)], elementZ, EtaBehind(i - 1), EtaBehind(i), &rLens)) return false;
      elementZ += elements_[size_t(i)].thickness;
    }
    if (rOut) *rOut = FlipZ(rLens);
    return true;
  }

  // Principal plane and focal point (z, camera space) from a ray parallel
  // to the axis and its image.
  static void CardinalPoints(const Ray &rIn, const Ray &rOut, float *pz, float *fz) {
    float tf = -rOut.o.x / rOut.d.x;
    *fz = -rOut(tf).z;
    float tp = (rIn.o.x - rOut.o.x) / rOut.d.x;
    *pz = -rOut(tp).z;
  }

  bool ThickLensApproximation(float pz[2], float fz[2]) const {
    float x = .001f * diagonal_;  // close to the axis
    Ray rScene(Vec3f(x, 0, LensFrontZ() + 1), Vec3f(0, 0, -1));
    Ray rFilm;
    if (!TraceLensesFromScene(rScene, &rFilm) || rFilm.d.x == 0) return false;
    CardinalPoints(rScene, rFilm, &pz[0], &fz[0]);
    rFilm = Ray(Vec3f(x, 0, LensRearZ() - 1), Vec3f(0, 0, 1));
    if (!TraceLensesFromFilm(rFilm, &rScene) || rScene.d.x == 0) return false;
    CardinalPoints(rFilm, rScene, &pz[1], &fz[1]);
    return std::isfinite(pz[0]) && std::isfinite(pz[1]) && std::isfinite(fz[0]) && std::isfinite(fz[1]);
  }

  static constexpr int kPupilSamples = 1024 * 1024;
  // The (base 2, base 3) radical-inverse points BoundExitPupil uses, made
  // once per process (every ring of every realistic camera shares them).
  static const std::vector<Vec2f> &PupilSamplePoints() {
    static const std::vector<Vec2f> points = [] {
      std::vector<Vec2f> p(kPupilSamples);
      for (int i = 0; i < kPupilSamples; ++i) p[size_t(i)] = Vec2f(RadicalInverse(0, uint64_t(i)), RadicalInverse(1, uint64_t(i)));
      return p;
    }();
    return points;
  }

  // The bounding box of the rear-plane points whose film ray gets through;
  // a point inside the box found so far cannot change it, so it is not
  // traced (pbrt-v3's shortcut).
  Bounds2 BoundExitPupil(float pFilmX0, float pFilmX1) const {
    Bounds2 pupil;
    const int nSamples = kPupilSamples;
    const std::vector<Vec2f> &points = PupilSamplePoints();
    int exiting = 0;
    float rearRadius = RearElementRadius();
    Bounds2 projRear;
    projRear.pMin = Vec2f(-1.5f * rearRadius, -1.5f * rearRadius);
    projRear.pMax = Vec2f(1.5f * rearRadius, 1.5f * rearRadius);
    for (int i = 0; i < nSamples; ++i) {
      Vec3f pFilm(Lerp((float(i) + 0.5f) / nSamples, pFilmX0, pFilmX1), 0, 0);
      const Vec2f u = points[size_t(i)];
      Vec3f pRear(Lerp(u.x, projRear.pMin.x, projRear.pMax.x), Lerp(u.y, projRear.pMin.y, projRear.pMax.y),
                  LensRearZ());
      Vec2f p2(pRear.x, pRear.y);
      if (pupil.Inside(p2) || TraceLensesFromFilm(Ray(pFilm, pRear - pFilm), nullptr)) {
        pupil.Expand(p2);
        ++exiting;
      }
    }
    if (exiting == 0) return projRear;  // nothing gets through: the whole element
    // Pad by the sample spacing.
    Vec2f diag = projRear.pMax - projRear.pMin;
    float pad = 2 * std::sqrt(diag.x * diag.x + diag.y * diag.y) / std::sqrt(float(nSamples));
    pupil.pMin = pupil.pMin - Vec2f(pad, pad);
    pupil.pMax = pupil.pMax + Vec2f(pad, pad);
    return pupil;
  }

  // A point on the rear element's plane inside the exit pupil of pFilm's
  // ring, rotated from the +x axis to pFilm's angle.
  Vec3f SampleExitPupil(Vec2f pFilm, Vec2f lensSample, float *boundsArea) const {
    float rFilm = std::sqrt(pFilm.x * pFilm.x + pFilm.y * pFilm.y);
    int rIndex = int(rFilm / (diagonal_ / 2) * float(pupilBounds_.size()));
    rIndex = std::min(int(pupilBounds_.size()) - 1, rIndex);
    const Bounds2 &b = pupilBounds_[size_t(rIndex)];
    *boundsArea = b.Area();
    Vec2f pLens = b.Lerp(lensSample);
    float sinTheta = rFilm != 0 ? pFilm.y / rFilm : 0;
    float cosTheta = rFilm != 0 ? pFilm.x / rFilm : 1;
    return {cosTheta * pLens.x - sinTheta * pLens.y, sinTheta * pLens.x + cosTheta * pLens.y, LensRearZ()};
  }

  bool simpleWeighting_;
  std::vector<LensElementInterface> elements_;
  FilmGeometry film_;
  float diagonal_;  // meters
  Bounds2 extent_;  // the film's physical extent (meters)
  std::vector<Bounds2> pupilBounds_;
};

std::unique_ptr<Camera> CreateRealistic(const AnimatedTransform &c2w, const TextureParams &tp,
                                        const FilmGeometry &film) {
  float so = tp.GetFloat("shutteropen", 0.f), sc = tp.GetFloat("shutterclose", 1.f);
  if (sc < so) {
    tp.Warning("Shutter close time < shutter open; swapping them");
    std::swap(so, sc);
  }
  std::string lensFile = tp.GetFilename("lensfile", "");
  float apertureDiameter = tp.GetFloat("aperturediameter", 1.f);
  float focusDistance = tp.GetFloat("focusdistance", 10.f);
  bool simpleWeighting = tp.GetBool("simpleweighting", true);
  if (lensFile.empty()) {
    tp.Error("realistic camera: no \"string lensfile\" given; no image is rendered");
    return nullptr;
  }
  if (std::string why; !CheckInputFile(lensFile, &why)) {
    tp.Error("realistic camera: cannot read lens file \"" + lensFile + "\": " + why);
    return nullptr;
  }
  std::ifstream in(lensFile, std::ios::binary);
  std::stringstream text;
  if (in) text << in.rdbuf();
  if (!in) {
    tp.Error("realistic camera: cannot read lens file \"" + lensFile + "\": " + std::strerror(errno));
    return nullptr;
  }
  std::vector<LensElementInterface> elements;
  std::string err;
  if (!ParseLensTable(text.str(), lensFile, &elements, &err)) {
    tp.Error("realistic camera: " + err);
    return nullptr;
  }
  for (auto &e : elements)
    if (e.curvatureRadius == 0) {
      // Diameter in mm as the file has it.
      float fileDiameter = e.apertureRadius * 2 * 1000;
      if (apertureDiameter > fileDiameter)
        tp.Warning("Specified aperture diameter " + std::to_string(apertureDiameter) +
                   " is greater than maximum possible " + std::to_string(fileDiameter) + ". Clamping it.");
      else
        e.apertureRadius = apertureDiameter * .001f / 2;
    }
  if (!(film.diagonal > 0)) {
    tp.Error("realistic camera: Film \"diagonal\" must be positive");
    return nullptr;
  }
  auto cam = std::make_unique<RealisticCamera>(c2w, so, sc, simpleWeighting, std::move(elements), film);
  if (!cam->Focus(focusDistance, &err)) {
    tp.Error("realistic camera with lens file \"" + lensFile + "\": " + err + "; no image is rendered");
    return nullptr;
  }
  cam->ComputeExitPupilBounds();
  return cam;
}

LSC_REGISTER_PLUGIN(CameraRegistry, "realistic", CreateRealistic);

}  // namespace
}  // namespace lsc
