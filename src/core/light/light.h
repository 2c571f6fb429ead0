// Lights with pbrt-v3's models and sampling. Every renderable light carries
// the index of its light group (film buffer) and of the SceneDescription
// light it came from (an area light on a mesh becomes one Light per
// triangle, all with the same group and description index).
//
// Adding a light: derive from Light (or AreaLight), write a factory with the
// LightFactory (AreaLightFactory) signature and register it by name:
//   LSC_REGISTER_PLUGIN(LightRegistry, "point", CreatePointLight);
// Factories must multiply their emission by `powerScale` (verification
// renders scale single lights; 1 normally).
#pragma once
#include <memory>

#include "geometry/interaction.h"
#include "geometry/shape.h"
#include "math/transform.h"
#include "spectrum/spectrum.h"
#include "texture/texture.h"
#include "util/registry.h"

namespace lsc {

class Scene;
class Sampler;

enum LightFlags : int {
  LIGHT_DELTA_POSITION = 1,
  LIGHT_DELTA_DIRECTION = 2,
  LIGHT_AREA = 4,
  LIGHT_INFINITE = 8,
};
inline bool IsDeltaLight(int flags) { return flags & (LIGHT_DELTA_POSITION | LIGHT_DELTA_DIRECTION); }

// A shadow ray between two points.
struct VisibilityTester {
  Interaction p0, p1;
  bool Unoccluded(const Scene &scene) const;
  // Transmittance through media (0 when blocked by a surface with a
  // material; interface surfaces pass). Defined in medium/medium.cpp.
  Spectrum Tr(const Scene &scene, Sampler &sampler) const;
};

// What a many-light sampler (integrator/light_bvh.h) knows of a bounded
// light: where it is, how bright it can be and which directions it can emit
// into. The orientation part must be conservative: the light sends nothing
// to a point p unless some emitter point q in `bounds` and some normal n
// within thetaO of `w` (or of -w when twoSided) have the angle between n and
// p - q at most thetaE. The light BVH gives a light zero probability only
// where that test fails, which keeps its estimates unbiased.
struct LightBounds {
  Bounds3f bounds;        // where the emitter is (a point for point lights)
  float intensity = 0;    // luminance of its largest radiant intensity (W/sr), the
                          // importance's scale: I / d^2 is irradiance-like for every kind
  Vec3f w{0, 0, 1};       // axis of the normal cone
  float cosThetaO = -1;   // normals within thetaO of w; -1: any direction
  float cosThetaE = 0;    // emission within thetaE of a normal; 0: a hemisphere (diffuse)
  bool twoSided = false;  // emits about -n too
};

class Light {
 public:
  Light(int flags, const Transform &lightToWorld, int nSamples = 1)
      : flags(flags), nSamples(std::max(1, nSamples)), lightToWorld(lightToWorld),
        worldToLight(Inverse(lightToWorld)) {}
  virtual ~Light() = default;
  // Incident radiance at ref from a sampled point on the light; *pdf is
  // w.r.t. solid angle (1 for delta lights). Delta lights (IsDeltaLight)
  // ignore u: integrators skip computing it (Sampler::Skip2D).
  virtual Spectrum Sample_Li(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf,
                             VisibilityTester *vis) const = 0;
  // Density of Sample_Li choosing direction wi; `hit` is the point where a
  // ray from ref along wi met this light (nullptr for infinite lights).
  virtual float Pdf_Li(const Interaction &ref, const Vec3f &wi, const Interaction *hit) const = 0;
  virtual Spectrum Power() const = 0;
  // Samples an emitted ray for light tracing (pbrt-v3's Sample_Le): u1 picks
  // the origin, u2 the direction; *nLight is the surface normal at the
  // origin (the ray direction for point/spot/distant/infinite lights, as in
  // pbrt-v3), *pdfPos w.r.t. area (1 for delta positions), *pdfDir w.r.t.
  // solid angle (1 for delta directions). Lights without light tracing
  // support return 0 with zero densities.
  virtual Spectrum Sample_Le(Vec2f u1, Vec2f u2, float time, Ray *ray, Vec3f *nLight, float *pdfPos,
                             float *pdfDir) const {
    (void)u1, (void)u2, (void)time, (void)ray, (void)nLight;
    *pdfPos = *pdfDir = 0;
    return Spectrum(0.f);
  }
  // Densities of Sample_Le producing `ray` leaving a point with normal nLight.
  virtual void Pdf_Le(const Ray &ray, const Vec3f &nLight, float *pdfPos, float *pdfDir) const {
    (void)ray, (void)nLight;
    *pdfPos = *pdfDir = 0;
  }
  // Radiance arriving along an escaped ray (infinite lights).
  virtual Spectrum Le(const RayDifferential &) const { return Spectrum(0.f); }
  virtual void Preprocess(const Scene &) {}
  // The light's LightBounds; false for lights without a finite position
  // (distant, infinite), which light samplers handle apart.
  virtual bool Bounds(LightBounds *) const { return false; }
  // True when Sample_Li's radiance, direction and pdf do not depend on the
  // reference point (distant and infinite lights: only the visibility
  // tester does). The spatial light distribution then evaluates such a
  // light once for all its voxels instead of 128 times per voxel.
  virtual bool Sample_LiIgnoresRef() const { return false; }
  // False only when the ray cannot reach this light's surface, so that
  // Scene::Intersect along it cannot end on the light (Shape::MayIntersect);
  // true when unsure, and for lights without a surface.
  virtual bool MayBeHitBy(const Ray &r) const {
    (void)r;
    return true;
  }

  const int flags;
  const int nSamples;
  int group = 0;           // light-group (film buffer) index
  int descIndex = -1;      // index into SceneDescription::lights
  int sceneIndex = -1;     // index into Scene::lights (set when the scene is built)
  const Medium *medium = nullptr;  // outside medium at the LightSource (behaviour 19)
  Transform lightToWorld, worldToLight;
};

class AreaLight : public Light {
 public:
  using Light::Light;
  // Emitted radiance at a point on the light towards w.
  virtual Spectrum L(const Interaction &it, const Vec3f &w) const = 0;
  // Non-null when Sample_Li(ref, u) is: pShape = shape->Sample(ref, u,
  // pdf); nothing when pdf is 0 or pShape is at ref; else wi =
  // Normalize(pShape.p - ref.p) and L(pShape, -wi) (DiffuseAreaLight). The
  // spatial light distribution then evaluates it from points it drew once.
  virtual const Shape *SampledShape() const { return nullptr; }
  // True when L(it, w) is *L wherever twoSided or Dot(it.n, w) > 0 holds
  // and zero elsewhere, all over the light (DiffuseAreaLight).
  virtual bool UniformRadiance(Spectrum * /*L*/, bool * /*twoSided*/) const { return false; }
};

using LightFactory = std::shared_ptr<Light> (*)(const LightEntity &light, const TextureParams &tp,
                                               float powerScale);
using LightRegistry = Registry<LightFactory, struct LightTag>;
using AreaLightFactory = std::shared_ptr<AreaLight> (*)(const LightEntity &light, const TextureParams &tp,
                                                       std::shared_ptr<Shape> shape, float powerScale);
using AreaLightRegistry = Registry<AreaLightFactory, struct AreaLightTag>;

}  // namespace lsc
