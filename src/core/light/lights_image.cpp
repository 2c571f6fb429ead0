// pbrt-v3's image-driven point lights: "goniometric" (intensity scaled by a
// lat-long map, with y and z swapped: theta = 0 is the light's +y axis) and
// "projection" (a slide projected along +z; fov spans the shorter image
// axis). Maps are read without sRGB decoding, as pbrt-v3 does for lights.
#include <memory>

#include "image/image_io.h"
#include "light/light.h"
#include "math/warp.h"
#include "scene/build_context.h"
#include "texture/mipmap.h"

namespace lsc {
namespace {

Spectrum SpectrumParam(const TextureParams &tp, const char *name, const Spectrum &def) {
  Spectrum s = def;
  tp.GetSpectrum(name, &s);
  return s;
}

std::unique_ptr<MIPMap<Spectrum>> LoadLightMap(const TextureParams &tp, const std::string &path) {
  if (path.empty()) return nullptr;
  Image img;
  std::string err;
  if (!CheckMIPMapFits(path, sizeof(Spectrum), &err) || !ReadImage(path, &img, &err, false)) {
    tp.Error(err);
    return nullptr;
  }
  img = ToRGB(img);
  std::vector<Spectrum> texels(size_t(img.width) * size_t(img.height));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      texels[size_t(y) * size_t(img.width) + size_t(x)] = Spectrum(img.At(x, y, 0), img.At(x, y, 1), img.At(x, y, 2));
  return std::make_unique<MIPMap<Spectrum>>(img.width, img.height, texels.data());
}

class PointLikeLight : public Light {
 public:
  PointLikeLight(const Transform &l2w, const Spectrum &I) : Light(LIGHT_DELTA_POSITION, l2w), I(I) {
    pLight = l2w.ApplyPoint(Vec3f(0, 0, 0));
  }
  virtual Spectrum Scale(const Vec3f &w) const = 0;
  Spectrum Sample_Li(const Interaction &ref, Vec2f, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    *wi = Normalize(pLight - ref.p);
    *pdf = 1;
    vis->p0 = ref;
    vis->p1 = Interaction();
    vis->p1.p = pLight;
    vis->p1.time = ref.time;
    return I * Scale(-*wi) / DistanceSquared(pLight, ref.p);
  }
  float Pdf_Li(const Interaction &, const Vec3f &, const Interaction *) const override { return 0; }
  // Anywhere around the light, with its mean intensity (subclasses narrow it).
  bool Bounds(LightBounds *b) const override {
    b->bounds = Bounds3f();
    b->bounds.Expand(pLight);
    b->intensity = Power().Luminance() / (4 * Pi);
    b->cosThetaO = -1;
    b->cosThetaE = 0;
    return true;
  }
  Vec3f pLight;
  Spectrum I;
};

class GonioPhotometricLight : public PointLikeLight {
 public:
  GonioPhotometricLight(const Transform &l2w, const Spectrum &I, std::unique_ptr<MIPMap<Spectrum>> map)
      : PointLikeLight(l2w, I), mipmap(std::move(map)) {}
  Spectrum Scale(const Vec3f &w) const override {
    Vec3f wp = Normalize(worldToLight.ApplyVector(w));
    std::swap(wp.y, wp.z);
    Vec2f st(SphericalPhi(wp) * Inv2Pi, SphericalTheta(wp) * InvPi);
    return mipmap ? mipmap->Lookup(st) : Spectrum(1.f);
  }
  Spectrum Power() const override {
    return 4 * Pi * I * (mipmap ? mipmap->Lookup(Vec2f(.5f, .5f), .5f) : Spectrum(1.f));
  }
  std::unique_ptr<MIPMap<Spectrum>> mipmap;
};

std::shared_ptr<Light> CreateGoniometric(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum I = SpectrumParam(tp, "I", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  auto map = LoadLightMap(tp, tp.GetFilename("mapname", ""));
  return std::make_shared<GonioPhotometricLight>(e.lightToWorld.start, I, std::move(map));
}

class ProjectionLight : public PointLikeLight {
 public:
  ProjectionLight(const Transform &l2w, const Spectrum &I, std::unique_ptr<MIPMap<Spectrum>> map, float fov)
      : PointLikeLight(l2w, I), projectionMap(std::move(map)) {
    float aspect = projectionMap ? float(projectionMap->Width()) / float(projectionMap->Height()) : 1.f;
    // pbrt-v3 takes the aspect of the (possibly power-of-two resampled) map.
    if (aspect > 1) { sxMin = -aspect; sxMax = aspect; syMin = -1; syMax = 1; }
    else { sxMin = -1; sxMax = 1; syMin = -1 / aspect; syMax = 1 / aspect; }
    lightProjection = Perspective(fov, near, 1e30f);
    float opposite = std::tan(Radians(fov) / 2);
    float tanDiag = opposite * std::sqrt(1 + 1 / (aspect * aspect));
    cosTotalWidth = std::cos(std::atan(tanDiag));
  }
  Spectrum Scale(const Vec3f &w) const override {
    Vec3f wl = worldToLight.ApplyVector(w);
    if (wl.z < near) return Spectrum(0.f);
    Vec3f p = lightProjection.ApplyPoint(wl);
    if (p.x < sxMin || p.x > sxMax || p.y < syMin || p.y > syMax) return Spectrum(0.f);
    if (!projectionMap) return Spectrum(1.f);
    Vec2f st((p.x - sxMin) / (sxMax - sxMin), (p.y - syMin) / (syMax - syMin));
    return projectionMap->Lookup(st);
  }
  Spectrum Power() const override {
    return (projectionMap ? projectionMap->Lookup(Vec2f(.5f, .5f), .5f) : Spectrum(1.f)) * I * 2 * Pi *
           (1 - cosTotalWidth);
  }
  // Nothing leaves outside the cone around +z through the slide's corners
  // (kept a hair wider: a direction at a corner must not round outside).
  bool Bounds(LightBounds *b) const override {
    PointLikeLight::Bounds(b);
    b->intensity = ((projectionMap ? projectionMap->Lookup(Vec2f(.5f, .5f), .5f) : Spectrum(1.f)) * I).Luminance();
    b->w = Normalize(lightToWorld.ApplyVector(Vec3f(0, 0, 1)));
    b->cosThetaO = std::max(-1.f, cosTotalWidth - 1e-4f);
    b->cosThetaE = 1;
    return true;
  }
  std::unique_ptr<MIPMap<Spectrum>> projectionMap;
  Transform lightProjection;
  float sxMin, sxMax, syMin, syMax, cosTotalWidth;
  static constexpr float near = 1e-3f;
};

std::shared_ptr<Light> CreateProjection(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum I = SpectrumParam(tp, "I", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  float fov = tp.GetFloat("fov", 45.f);
  auto map = LoadLightMap(tp, tp.GetFilename("mapname", ""));
  return std::make_shared<ProjectionLight>(e.lightToWorld.start, I, std::move(map), fov);
}

LSC_REGISTER_PLUGIN(LightRegistry, "goniometric", CreateGoniometric);
LSC_REGISTER_PLUGIN(LightRegistry, "projection", CreateProjection);

}  // namespace
}  // namespace lsc
