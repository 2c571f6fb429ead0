// pbrt-v3's point, spot, distant, infinite (constant or lat-long map) and
// diffuse area lights.
#include <algorithm>
#include <filesystem>

#include "light/light.h"
#include "math/warp.h"
#include "scene/build_context.h"
#include "scene/scene.h"
#include "image/image_io.h"
#include "texture/mipmap.h"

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
  bool Bounds(LightBounds *b) const override {
    b->bounds = Bounds3f();
    b->bounds.Expand(pLight);
    b->intensity = I.Luminance();
    b->cosThetaO = -1;  // every direction
    b->cosThetaE = 0;
    return true;
  }
  Spectrum Sample_Le(Vec2f u1, Vec2f, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                     float *pdfDir) const override {
    *ray = Ray(pLight, UniformSampleSphere(u1), INFINITY, time);
    *nLight = ray->d;
    *pdfPos = 1;
    *pdfDir = UniformSpherePdf();
    return I;
  }
  void Pdf_Le(const Ray &, const Vec3f &, float *pdfPos, float *pdfDir) const override {
    *pdfPos = 0;
    *pdfDir = UniformSpherePdf();
  }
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
  // Full intensity inside the falloff start, some out to the total width:
  // the cone is the former, the spread the rest (thetaO + thetaE = width).
  bool Bounds(LightBounds *b) const override {
    b->bounds = Bounds3f();
    b->bounds.Expand(pLight);
    b->intensity = I.Luminance();
    b->w = Normalize(lightToWorld.ApplyVector(Vec3f(0, 0, 1)));
    b->cosThetaO = cosFalloffStart;
    b->cosThetaE = std::cos(
        std::max(0.f, std::acos(Clamp(cosTotalWidth, -1.f, 1.f)) - std::acos(Clamp(cosFalloffStart, -1.f, 1.f))));
    return true;
  }
  Spectrum Sample_Le(Vec2f u1, Vec2f, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                     float *pdfDir) const override {
    Vec3f w = UniformSampleCone(u1, cosTotalWidth);
    *ray = Ray(pLight, Normalize(lightToWorld.ApplyVector(w)), INFINITY, time);
    *nLight = ray->d;
    *pdfPos = 1;
    *pdfDir = UniformConePdf(cosTotalWidth);
    return I * Falloff(ray->d);
  }
  void Pdf_Le(const Ray &ray, const Vec3f &, float *pdfPos, float *pdfDir) const override {
    *pdfPos = 0;
    float cosTheta = Normalize(worldToLight.ApplyVector(ray.d)).z;
    *pdfDir = cosTheta >= cosTotalWidth ? UniformConePdf(cosTotalWidth) : 0;
  }
  Vec3f pLight;
  Spectrum I;
  float cosTotalWidth, cosFalloffStart;
};

std::shared_ptr<Light> CreateSpot(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum I = SpectrumParam(tp, "I", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  float coneangle = tp.GetFloat("coneangle", 30.f);
  float conedelta = tp.GetFloat("conedeltaangle", 5.f);
  Vec3f from = tp.params.GetPoint3("from", Vec3f(0, 0, 0)), to = tp.params.GetPoint3("to", Vec3f(0, 0, 1));
  if (!(Length(to - from) > 0) || !std::isfinite(Length(to - from))) {
    // Normalize(0) is NaN: every ray towards the light would be NaN.
    tp.Error("spot light: \"from\" and \"to\" are the same point, so the light has no direction; it is ignored");
    return nullptr;
  }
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
  bool Sample_LiIgnoresRef() const override { return true; }
  Spectrum Power() const override { return L * Pi * worldRadius * worldRadius; }
  // Rays start on a disk of the world's radius facing the light direction.
  Spectrum Sample_Le(Vec2f u1, Vec2f, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                     float *pdfDir) const override {
    Vec3f v1, v2;
    CoordinateSystem(w, &v1, &v2);
    Vec2f cd = ConcentricSampleDisk(u1);
    Vec3f pDisk = worldCenter + worldRadius * (cd.x * v1 + cd.y * v2);
    *ray = Ray(pDisk + worldRadius * w, -w, INFINITY, time);
    *nLight = ray->d;
    *pdfPos = 1 / (Pi * worldRadius * worldRadius);
    *pdfDir = 1;
    return L;
  }
  void Pdf_Le(const Ray &, const Vec3f &, float *pdfPos, float *pdfDir) const override {
    *pdfPos = 1 / (Pi * worldRadius * worldRadius);
    *pdfDir = 0;
  }
  Spectrum L;
  Vec3f w, worldCenter;
  float worldRadius = 1;
};

std::shared_ptr<Light> CreateDistant(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum L = SpectrumParam(tp, "L", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  Vec3f from = tp.params.GetPoint3("from", Vec3f(0, 0, 0)), to = tp.params.GetPoint3("to", Vec3f(0, 0, 1));
  const float len = Length(e.lightToWorld.start.ApplyVector(from - to));
  if (!(len > 0) || !std::isfinite(len)) {
    tp.Error(Length(from - to) > 0 ? "distant light: its transform maps the direction from \"from\" to \"to\" to "
                                     "zero (a Scale 0?); the light is ignored"
                                   : "distant light: \"from\" and \"to\" are the same point, so the light has no "
                                     "direction; it is ignored");
    return nullptr;
  }
  return std::make_shared<DistantLight>(e.lightToWorld.start, L, from - to);
}

// ---------------------------------------------------------------- infinite

class InfiniteAreaLight : public Light {
 public:
  InfiniteAreaLight(const Transform &l2w, int w, int h, std::vector<Spectrum> texels, int nSamples)
      : Light(LIGHT_INFINITE, l2w, nSamples), Lmap(w, h, texels.data()),
        constantL(std::all_of(texels.begin(), texels.end(), [&](const Spectrum &t) { return t == texels[0]; })),
        L0(texels.empty() ? Spectrum(0.f) : texels[0]) {
    // Sampling distribution: luminance of the filtered map at twice its
    // resolution, weighted by sin(theta) (pbrt-v3).
    distW_ = 2 * Lmap.Width();
    distH_ = 2 * Lmap.Height();
    sinTheta_.resize(size_t(distH_));
    for (int v = 0; v < distH_; ++v) sinTheta_[size_t(v)] = std::sin(Pi * ((float(v) + .5f) / float(distH_)));
    std::vector<float> img(size_t(distW_) * size_t(distH_));
    for (int v = 0; v < distH_; ++v)
      for (int u = 0; u < distW_; ++u) img[size_t(v) * size_t(distW_) + size_t(u)] = CellFunc(u, v);
    distribution = Distribution2D(img.data(), distW_, distH_);
    // A large map's distribution does not stay in the caches: its function
    // values are recomputed from the texels the sample reads anyway (the
    // same call as above, so the same bits) instead of being read from a
    // second table of that size.
    if (!constantL && img.size() * sizeof(float) > (256u << 10)) distribution.DropFunc();
    // A map of one value: when every row of the distribution holds one
    // function value, a direction's density does not depend on its azimuth.
    rowsUniform_ = constantL;
    for (int v = 0; v < distH_ && rowsUniform_; ++v)
      for (int u = 1; u < distW_ && rowsUniform_; ++u) rowsUniform_ = FuncAt(u, v) == FuncAt(0, v);
  }
  void Preprocess(const Scene &scene) override { scene.WorldBound(&worldCenter, &worldRadius); }
  Spectrum Sample_Li(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf, VisibilityTester *vis) const override {
    float mapPdf;
    Vec2f uv = SampleMap(u, &mapPdf);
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
    return Radiance(uv);
  }
  float Pdf_Li(const Interaction &, const Vec3f &w, const Interaction *) const override {
    Vec3f wi = worldToLight.ApplyVector(w);
    // (rowsUniform_: any azimuth finds the same function value; bdpt asks
    // this light's density for every escaped path and every s = 1 sample.)
    float theta = SphericalTheta(wi), phi = rowsUniform_ ? 0.f : SphericalPhi(wi), sinTheta = std::sin(theta);
    if (sinTheta == 0) return 0;
    return MapPdf(Vec2f(phi * Inv2Pi, theta * InvPi)) / (2 * Pi * Pi * sinTheta);
  }
  bool Sample_LiIgnoresRef() const override { return true; }
  Spectrum Le(const RayDifferential &ray) const override {
    if (constantL) return L0;  // no direction needed (most scenes' "infinite" has no map)
    Vec3f w = Normalize(worldToLight.ApplyVector(ray.d));
    return Lmap.Lookup(Vec2f(SphericalPhi(w) * Inv2Pi, SphericalTheta(w) * InvPi));
  }
  // The map's radiance at uv; a map of one value is that value wherever it
  // is looked up (the bilinear lookup's weights sum to 1 up to rounding).
  Spectrum Radiance(Vec2f uv) const { return constantL ? L0 : Lmap.Lookup(uv); }
  Spectrum Power() const override { return Pi * worldRadius * worldRadius * Lmap.Lookup(Vec2f(.5f, .5f), .5f); }
  // A direction from the map distribution, then an origin on the disk of the
  // world's radius perpendicular to it, outside the scene (pbrt-v3).
  Spectrum Sample_Le(Vec2f u1, Vec2f u2, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                     float *pdfDir) const override {
    float mapPdf;
    Vec2f uv = SampleMap(u1, &mapPdf);
    if (mapPdf == 0) {
      *pdfPos = *pdfDir = 0;
      return Spectrum(0.f);
    }
    float theta = uv.y * Pi, phi = uv.x * 2 * Pi;
    float cosTheta = std::cos(theta), sinTheta = std::sin(theta);
    Vec3f d = -lightToWorld.ApplyVector(Vec3f(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta));
    *nLight = d;
    Vec3f v1, v2;
    CoordinateSystem(-d, &v1, &v2);
    Vec2f cd = ConcentricSampleDisk(u2);
    Vec3f pDisk = worldCenter + worldRadius * (cd.x * v1 + cd.y * v2);
    *ray = Ray(pDisk + worldRadius * -d, d, INFINITY, time);
    *pdfDir = sinTheta == 0 ? 0 : mapPdf / (2 * Pi * Pi * sinTheta);
    *pdfPos = 1 / (Pi * worldRadius * worldRadius);
    return Radiance(uv);
  }
  void Pdf_Le(const Ray &ray, const Vec3f &, float *pdfPos, float *pdfDir) const override {
    Vec3f d = Normalize(-worldToLight.ApplyVector(ray.d));
    float theta = SphericalTheta(d), phi = SphericalPhi(d), sinTheta = std::sin(theta);
    float mapPdf = MapPdf(Vec2f(phi * Inv2Pi, theta * InvPi));
    *pdfDir = sinTheta == 0 ? 0 : mapPdf / (2 * Pi * Pi * sinTheta);
    *pdfPos = 1 / (Pi * worldRadius * worldRadius);
  }

 private:
  // The distribution's function value of cell (u, v): the map's luminance
  // at the cell's centre (a bilinear lookup of the base level: pbrt-v3's
  // lookup there with a filter width of one cell resolves to it) times
  // sin(theta). Out of line, so that the constructor and the samplers run
  // the same instructions and get the same bits.
  __attribute__((noinline)) float CellFunc(int u, int v) const {
    const float up = (float(u) + .5f) / float(distW_), vp = (float(v) + .5f) / float(distH_);
    return Lmap.Lookup(Vec2f(up, vp)).Luminance() * sinTheta_[size_t(v)];
  }
  float FuncAt(int iu, int iv) const { return distribution.HasFunc() ? distribution.Func(iu, iv) : CellFunc(iu, iv); }
  // pbrt-v3's distribution.SampleContinuous; the map's texels under the
  // sample (its radiance, and the function value when it is recomputed)
  // are fetched while the distribution row's CDF block is.
  Vec2f SampleMap(Vec2f u, float *mapPdf) const {
    return distribution.SampleContinuous(
        u, mapPdf,
        [&](float v, float u0, float u1) {
          if (!constantL) Lmap.PrefetchBilerp(0, u0, u1, v);
        },
        [&](int iu, int iv) { return FuncAt(iu, iv); });
  }
  // pbrt-v3's distribution.Pdf(p).
  float MapPdf(Vec2f p) const {
    int iu, iv;
    distribution.Cell(p, &iu, &iv);
    return distribution.PdfOfFunc(FuncAt(iu, iv));
  }

  MIPMap<Spectrum> Lmap;
  const bool constantL;  // every texel equal: Le and Sample_Li skip the lookup
  bool rowsUniform_ = false;  // every distribution row holds one value: Pdf_Li skips the azimuth
  const Spectrum L0;
  int distW_ = 1, distH_ = 1;    // the distribution's resolution (twice the map's)
  std::vector<float> sinTheta_;  // per distribution row: sin(theta) at its centre
  Distribution2D distribution;
  Vec3f worldCenter;
  float worldRadius = 1;
};

std::shared_ptr<Light> CreateInfinite(const LightEntity &e, const TextureParams &tp, float powerScale) {
  Spectrum L = SpectrumParam(tp, "L", Spectrum(1.f)) * SpectrumParam(tp, "scale", Spectrum(1.f)) * powerScale;
  std::string mapname = tp.GetFilename("mapname", "");
  int nSamples = SamplesParam(tp);
  int w = 1, h = 1;
  std::vector<Spectrum> texels{L};
  if (!mapname.empty()) {
    // pbrt-v3 reads light maps without sRGB decoding, whatever the format.
    Image img;
    std::string err;
    if (CheckMIPMapFits(mapname, sizeof(Spectrum), &err) && ReadImage(mapname, &img, &err, false)) {
      img = ToRGB(img);
      w = img.width;
      h = img.height;
      texels.assign(size_t(w) * size_t(h), Spectrum(0.f));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          texels[size_t(y) * size_t(w) + size_t(x)] = Spectrum(img.At(x, y, 0), img.At(x, y, 1), img.At(x, y, 2)) * L;
    } else {
      tp.Error(err);
    }
  }
  return std::make_shared<InfiniteAreaLight>(e.lightToWorld.start, w, h, std::move(texels), nSamples);
}

// ---------------------------------------------------------------- diffuse area

// The normal of the side a triangle emits from, when it is the same over the
// whole triangle: with vertex normals the emitting side follows the
// interpolated normal, which keeps one side of the face only when all three
// vertex normals do (then their convex combinations do too).
bool TriangleEmitNormal(const Triangle &t, Vec3f *out) {
  const TriangleMesh &m = *t.mesh;
  const int *v = &m.indices[size_t(t.tri) * 3];
  const Vec3f &p0 = m.p[size_t(v[0])], &p1 = m.p[size_t(v[1])], &p2 = m.p[size_t(v[2])];
  Vec3f c = Cross(p1 - p0, p2 - p0);
  if (!(LengthSquared(c) > 0) || !std::isfinite(LengthSquared(c))) return false;
  Vec3f ng = Normalize(c);
  if (!m.n.empty()) {
    int pos = 0, neg = 0;
    for (int i = 0; i < 3; ++i) {
      float d = Dot(ng, m.n[size_t(v[i])]);
      pos += d > 0;
      neg += d < 0;
    }
    if (pos == 3) *out = ng;
    else if (neg == 3) *out = -ng;
    else return false;
  } else {
    *out = (m.reverseOrientation ^ m.transformSwapsHandedness) ? -ng : ng;
  }
  return true;
}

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
  const Shape *SampledShape() const override { return shape.get(); }
  bool MayBeHitBy(const Ray &r) const override { return shape->MayIntersect(r); }
  bool UniformRadiance(Spectrum *L, bool *twoSidedOut) const override {
    *L = Lemit;
    *twoSidedOut = twoSided;
    return true;
  }
  // A triangle has one normal (the side L() emits from: the geometric
  // normal, or its flip, as Triangle::Sample and the hit point orient it);
  // other shapes get every direction and their mean intensity (a convex
  // body's mean projected area is a quarter of its area).
  bool Bounds(LightBounds *b) const override {
    b->bounds = shape->WorldBound();
    b->twoSided = twoSided;
    b->cosThetaE = 0;
    b->cosThetaO = -1;
    b->intensity = Power().Luminance() / (4 * Pi);
    Vec3f n;
    if (const auto *tri = dynamic_cast<const Triangle *>(shape.get()); tri && TriangleEmitNormal(*tri, &n)) {
      b->w = n;
      b->cosThetaO = 1;
      b->intensity = Lemit.Luminance() * area;  // along the normal
    }
    return true;
  }
  // Uniform point on the shape, cosine-weighted direction about its normal
  // (either side, half the density each, when two-sided).
  Spectrum Sample_Le(Vec2f u1, Vec2f u2, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                     float *pdfDir) const override {
    Interaction pShape = shape->Sample(u1, pdfPos);
    pShape.time = time;
    *nLight = pShape.n;
    Vec3f w;
    if (twoSided) {
      Vec2f u = u2;
      if (u.x < .5f) {
        u.x = std::min(u.x * 2, OneMinusEpsilon);
        w = CosineSampleHemisphere(u);
      } else {
        u.x = std::min((u.x - .5f) * 2, OneMinusEpsilon);
        w = CosineSampleHemisphere(u);
        w.z *= -1;
      }
      *pdfDir = 0.5f * CosineHemispherePdf(std::abs(w.z));
    } else {
      w = CosineSampleHemisphere(u2);
      *pdfDir = CosineHemispherePdf(w.z);
    }
    Vec3f v1, v2, n = pShape.n;
    CoordinateSystem(n, &v1, &v2);
    w = w.x * v1 + w.y * v2 + w.z * n;
    *ray = pShape.SpawnRay(w);
    return L(pShape, w);
  }
  void Pdf_Le(const Ray &ray, const Vec3f &n, float *pdfPos, float *pdfDir) const override {
    *pdfPos = area > 0 ? 1 / area : 0;  // Shape::Sample(u) is uniform by area
    *pdfDir = twoSided ? .5f * CosineHemispherePdf(AbsDot(n, ray.d)) : CosineHemispherePdf(Dot(n, ray.d));
  }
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
