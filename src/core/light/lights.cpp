// pbrt-v3's point, spot, distant, infinite (constant or lat-long map) and
// diffuse area lights.
#include <filesystem>

#include "light/light.h"
#include "math/warp.h"
#include "scene/build_context.h"
#include "scene/scene.h"

namespace lsc {

bool VisibilityTester::Unoccluded(const Scene &scene) const { return !scene.IntersectP(p0.SpawnRayTo(p1)); }

namespace {

Spectrum SpectrumParam(const TextureParams &tp, const char *name, const Spectrum &def) {
  Spectrum s = def;
  tp.GetSpectrum(name, &s);
  return s;
}
int SamplesParam(const TextureParams &tp) {
  int n = tp.GetInt("samples", tp.GetInt("nsamples", 1));
  if (tp.ctx.options.quick) n = std::max(1, n / 4);
  return n;
}

// ---------------------------------------------------------------- point

class PointLight : public Light {
 public:
  PointLight(const Transform &l2w, const Spectrum &I) : Light(LIGHT_DELTA_POSITION, l2w), I(I) {
    pLight = l2w.ApplyPoint(Vec3f(0, 0, 0));
  }
  Spectrum Sample_Li(const Interaction &ref, Vec2f, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    *wi = Normalize(pLight - ref.p);
    *pdf = 1;
    vis->p0 = ref;
    vis->p1 = Interaction();
    vis->p1.p = pLight;
    vis->p1.time = ref.time;
    return I / DistanceSquared(pLight, ref.p);
  }
  float Pdf_Li(const Interaction &, const Vec3f &, const Interaction *) const override { return 0; }
  Spectrum Power() const override { return 4 * Pi * I; }
  Vec3f pLight;
  Spectrum I;
};

std::shared_ptr<Light> CreatePoint(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum I = SpectrumParam(tp, "I", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  Vec3f from = tp.params.GetPoint3("from", Vec3f(0, 0, 0));
  Transform l2w = e.lightToWorld.start * Translate(from);
  return std::make_shared<PointLight>(l2w, I);
}

// ---------------------------------------------------------------- spot

class SpotLight : public Light {
 public:
  SpotLight(const Transform &l2w, const Spectrum &I, float totalWidth, float falloffStart)
      : Light(LIGHT_DELTA_POSITION, l2w), I(I), cosTotalWidth(std::cos(Radians(totalWidth))),
        cosFalloffStart(std::cos(Radians(falloffStart))) {
    pLight = l2w.ApplyPoint(Vec3f(0, 0, 0));
  }
  float Falloff(const Vec3f &w) const {
    Vec3f wl = Normalize(worldToLight.ApplyVector(w));
    float cosTheta = wl.z;
    if (cosTheta < cosTotalWidth) return 0;
    if (cosTheta >= cosFalloffStart) return 1;
    float delta = (cosTheta - cosTotalWidth) / (cosFalloffStart - cosTotalWidth);
    return (delta * delta) * (delta * delta);
  }
  Spectrum Sample_Li(const Interaction &ref, Vec2f, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    *wi = Normalize(pLight - ref.p);
    *pdf = 1;
    vis->p0 = ref;
    vis->p1 = Interaction();
    vis->p1.p = pLight;
    vis->p1.time = ref.time;
    return I * Falloff(-*wi) / DistanceSquared(pLight, ref.p);
  }
  float Pdf_Li(const Interaction &, const Vec3f &, const Interaction *) const override { return 0; }
  Spectrum Power() const override { return I * 2 * Pi * (1 - .5f * (cosFalloffStart + cosTotalWidth)); }
  Vec3f pLight;
  Spectrum I;
  float cosTotalWidth, cosFalloffStart;
};

std::shared_ptr<Light> CreateSpot(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum I = SpectrumParam(tp, "I", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  float coneangle = tp.GetFloat("coneangle", 30.f);
  float conedelta = tp.GetFloat("conedeltaangle", 5.f);
  Vec3f from = tp.params.GetPoint3("from", Vec3f(0, 0, 0)), to = tp.params.GetPoint3("to", Vec3f(0, 0, 1));
  Vec3f dir = Normalize(to - from), du, dv;
  CoordinateSystem(dir, &du, &dv);
  float m[16] = {du.x, du.y, du.z, 0, dv.x, dv.y, dv.z, 0, dir.x, dir.y, dir.z, 0, 0, 0, 0, 1};
  Transform dirToZ{Matrix4(m)};
  Transform l2w = e.lightToWorld.start * Translate(from) * Inverse(dirToZ);
  return std::make_shared<SpotLight>(l2w, I, coneangle, coneangle - conedelta);
}

// ---------------------------------------------------------------- distant

class DistantLight : public Light {
 public:
  DistantLight(const Transform &l2w, const Spectrum &L, const Vec3f &w)
      : Light(LIGHT_DELTA_DIRECTION, l2w), L(L), w(Normalize(l2w.ApplyVector(w))) {}
  void Preprocess(const Scene &scene) override { scene.WorldBound(&worldCenter, &worldRadius); }
  Spectrum Sample_Li(const Interaction &ref, Vec2f, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    *wi = w;
    *pdf = 1;
    vis->p0 = ref;
    vis->p1 = Interaction();
    vis->p1.p = ref.p + w * (2 * worldRadius);
    vis->p1.time = ref.time;
    return L;
  }
  float Pdf_Li(const Interaction &, const Vec3f &, const Interaction *) const override { return 0; }
  Spectrum Power() const override { return L * Pi * worldRadius * worldRadius; }
  Spectrum L;
  Vec3f w, worldCenter;
  float worldRadius = 1;
};

std::shared_ptr<Light> CreateDistant(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum L = SpectrumParam(tp, "L", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  Vec3f from = tp.params.GetPoint3("from", Vec3f(0, 0, 0)), to = tp.params.GetPoint3("to", Vec3f(0, 0, 1));
  return std::make_shared<DistantLight>(e.lightToWorld.start, L, from - to);
}

// ---------------------------------------------------------------- infinite

// RGB image with pbrt-v3's bilinear lookup (repeat wrap), row 0 = v 0.
struct RGBMap {
  int w = 1, h = 1;
  std::vector<Spectrum> texels{Spectrum(1.f)};
  const Spectrum &Texel(int x, int y) const {
    x = ((x % w) + w) % w;
    y = ((y % h) + h) % h;
    return texels[size_t(y) * size_t(w) + size_t(x)];
  }
  Spectrum Lookup(Vec2f st) const {
    float s = st.x * float(w) - 0.5f, t = st.y * float(h) - 0.5f;
    int s0 = int(std::floor(s)), t0 = int(std::floor(t));
    float ds = s - float(s0), dt = t - float(t0);
    return (1 - ds) * (1 - dt) * Texel(s0, t0) + (1 - ds) * dt * Texel(s0, t0 + 1) +
           ds * (1 - dt) * Texel(s0 + 1, t0) + ds * dt * Texel(s0 + 1, t0 + 1);
  }
  Spectrum Average() const {
    Spectrum s(0.f);
    for (auto &t : texels) s += t;
    return s / float(texels.size());
  }
};

class InfiniteAreaLight : public Light {
 public:
  InfiniteAreaLight(const Transform &l2w, RGBMap map, int nSamples)
      : Light(LIGHT_INFINITE, l2w, nSamples), Lmap(std::move(map)) {
    // Sampling distribution: luminance of the map at twice its resolution,
    // weighted by sin(theta) (pbrt-v3).
    int width = 2 * Lmap.w, height = 2 * Lmap.h;
    std::vector<float> img(size_t(width) * size_t(height));
    for (int v = 0; v < height; ++v) {
      float vp = (float(v) + .5f) / float(height);
      float sinTheta = std::sin(Pi * vp);
      for (int u = 0; u < width; ++u) {
        float up = (float(u) + .5f) / float(width);
        img[size_t(v) * size_t(width) + size_t(u)] = std::max(0.f, Lmap.Lookup(Vec2f(up, vp)).Luminance()) * sinTheta;
      }
    }
    distribution = Distribution2D(img.data(), width, height);
  }
  void Preprocess(const Scene &scene) override { scene.WorldBound(&worldCenter, &worldRadius); }
  Spectrum Sample_Li(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    float mapPdf;
    Vec2f uv = distribution.SampleContinuous(u, &mapPdf);
    if (mapPdf == 0) return Spectrum(0.f);
    float theta = uv.y * Pi, phi = uv.x * 2 * Pi;
    float cosTheta = std::cos(theta), sinTheta = std::sin(theta);
    float sinPhi = std::sin(phi), cosPhi = std::cos(phi);
    *wi = lightToWorld.ApplyVector(Vec3f(sinTheta * cosPhi, sinTheta * sinPhi, cosTheta));
    *pdf = sinTheta == 0 ? 0 : mapPdf / (2 * Pi * Pi * sinTheta);
    vis->p0 = ref;
    vis->p1 = Interaction();
    vis->p1.p = ref.p + *wi * (2 * worldRadius);
    vis->p1.time = ref.time;
    return Lmap.Lookup(uv);
  }
  float Pdf_Li(const Interaction &, const Vec3f &w, const Interaction *) const override {
    Vec3f wi = worldToLight.ApplyVector(w);
    float theta = SphericalTheta(wi), phi = SphericalPhi(wi), sinTheta = std::sin(theta);
    if (sinTheta == 0) return 0;
    return distribution.Pdf(Vec2f(phi * Inv2Pi, theta * InvPi)) / (2 * Pi * Pi * sinTheta);
  }
  Spectrum Le(const RayDifferential &ray) const override {
    Vec3f w = Normalize(worldToLight.ApplyVector(ray.d));
    return Lmap.Lookup(Vec2f(SphericalPhi(w) * Inv2Pi, SphericalTheta(w) * InvPi));
  }
  Spectrum Power() const override { return Pi * worldRadius * worldRadius * Lmap.Average(); }
  RGBMap Lmap;
  Distribution2D distribution;
  Vec3f worldCenter;
  float worldRadius = 1;
};

std::shared_ptr<Light> CreateInfinite(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum L = SpectrumParam(tp, "L", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  std::string mapname = tp.GetFilename("mapname", "");
  int nSamples = SamplesParam(tp);
  RGBMap map;
  map.texels[0] = L;
  if (!mapname.empty()) {
    tp.Warning("infinite light \"mapname\" images are not supported yet; using constant L");
  }
  return std::make_shared<InfiniteAreaLight>(e.lightToWorld.start, std::move(map), nSamples);
}

// ---------------------------------------------------------------- diffuse area

class DiffuseAreaLight : public AreaLight {
 public:
  DiffuseAreaLight(const Transform &l2w, const Spectrum &Lemit, int nSamples, std::shared_ptr<Shape> shape,
                   bool twoSided)
      : AreaLight(LIGHT_AREA, l2w, nSamples), Lemit(Lemit), shape(std::move(shape)), twoSided(twoSided),
        area(this->shape->Area()) {}
  Spectrum L(const Interaction &it, const Vec3f &w) const override {
    return (twoSided || Dot(it.n, w) > 0) ? Lemit : Spectrum(0.f);
  }
  Spectrum Sample_Li(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    Interaction pShape = shape->Sample(ref, u, pdf);
    pShape.time = ref.time;
    if (*pdf == 0 || LengthSquared(pShape.p - ref.p) == 0) {
      *pdf = 0;
      return Spectrum(0.f);
    }
    *wi = Normalize(pShape.p - ref.p);
    vis->p0 = ref;
    vis->p1 = pShape;
    return L(pShape, -*wi);
  }
  float Pdf_Li(const Interaction &ref, const Vec3f &wi, const Interaction *hit) const override {
    if (!hit) return 0;
    return shape->Pdf(ref, wi, *hit);
  }
  Spectrum Power() const override { return (twoSided ? 2.f : 1.f) * Lemit * area * Pi; }
  Spectrum Lemit;
  std::shared_ptr<Shape> shape;
  bool twoSided;
  float area;
};

std::shared_ptr<AreaLight> CreateDiffuse(const LightEntity &e, const TextureParams &tp, std::shared_ptr<Shape> shape,
                                         float powerScale) {
  Spectrum L = SpectrumParam(tp, "L", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  bool twoSided = tp.GetBool("twosided", false);
  int nSamples = SamplesParam(tp);
  return std::make_shared<DiffuseAreaLight>(e.lightToWorld.start, L, nSamples, std::move(shape), twoSided);
}

LSC_REGISTER_PLUGIN(LightRegistry, "point", CreatePoint);
LSC_REGISTER_PLUGIN(LightRegistry, "spot", CreateSpot);
LSC_REGISTER_PLUGIN(LightRegistry, "distant", CreateDistant);
LSC_REGISTER_PLUGIN(LightRegistry, "infinite", CreateInfinite);
LSC_REGISTER_PLUGIN(AreaLightRegistry, "diffuse", CreateDiffuse);
LSC_REGISTER_PLUGIN(AreaLightRegistry, "area", CreateDiffuse);

}  // namespace
}  // namespace lsc
