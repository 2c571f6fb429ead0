// The renderable scene: Embree BVH over all shapes (meshes as native
// triangles, quadrics as user geometry, ObjectInstance as Embree instances),
// materials, lights (each with its light-group index), camera, sampler
// prototype, filter and film settings.
#pragma once
#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "camera/camera.h"
#include "film/light_group_film.h"
#include "filter/filter.h"
#include "geometry/shape.h"
#include "light/light.h"
#include "material/material.h"
#include "sampler/sampler.h"
#include "scene/build_context.h"
#include "scene/ray_blame.h"

namespace lsc {

// What one Embree geometry is, so a hit can be turned into an interaction.
struct GeometryRecord {
  enum class Kind : uint8_t { Mesh, Analytic, Instance } kind = Kind::Mesh;
  const TriangleMesh *mesh = nullptr;
  const AnalyticShape *analytic = nullptr;
  const Material *material = nullptr;
  // Area lights: lights[firstLight + primID] (meshes), lights[firstLight] (analytic); -1 = none.
  int firstLight = -1;
  int shape = -1;  // SceneDescription::shapes index (warnings about its rays)
  // Instances: the object's records and the instance-to-world transform;
  // for a moving instance (animated ObjectInstance or animated shape) its
  // motion, evaluated at the ray's time (instanceToWorld is then the start).
  int object = -1;
  Transform instanceToWorld, worldToInstance;
  const AnimatedTransform *motion = nullptr;
  // MediumInterface of the shape; when it is no transition (inside ==
  // outside), hits keep the ray's medium (pbrt-v3's GeometricPrimitive).
  bool mediumTransition = false;
  const Medium *mediumInside = nullptr, *mediumOutside = nullptr;
};

struct ObjectScene {
  RTCScene scene = nullptr;
  std::vector<GeometryRecord> geoms;
};

// An instance whose transform moves during the shutter: Embree user
// geometry that transforms the ray with `motion` at the ray's time and
// traces the object's scene (pbrt-v3's TransformedPrimitive).
struct MovingInstance {
  RTCScene object = nullptr;
  AnimatedTransform motion;
  Bounds3f objectBounds;
  float time0 = 0, time1 = 1;  // TransformTimes: Embree's ray time 0..1 maps onto them
};

class Scene {
 public:
  Scene() = default;
  ~Scene();
  Scene(const Scene &) = delete;
  Scene &operator=(const Scene &) = delete;

  // Closest hit; fills si (with material and area light). Counts a ray.
  bool Intersect(const Ray &ray, SurfaceInteraction *si) const;
  // The same when the caller only wants the hit if it is on `light`
  // (next-event estimation's BSDF-sampled ray): si is filled, exactly as
  // Intersect fills it, only then; elsewhere si->areaLight is null and the
  // rest of si is left as it was. Most such rays miss the light, and the
  // hit point's frame is what a hit costs most.
  bool IntersectEmitter(const Ray &ray, const Light &light, SurfaceInteraction *si) const;
  // Any hit (shadow rays). Counts a ray.
  bool IntersectP(const Ray &ray) const;
  void WorldBound(Vec3f *center, float *radius) const;
  int64_t RayCount() const;

  const SceneDescription *desc = nullptr;
  Bounds3f bounds;
  std::vector<std::shared_ptr<Light>> lights;
  std::vector<const Light *> infiniteLights;
  std::vector<const AreaLight *> areaLightTable;   // indexed by GeometryRecord::firstLight + prim
  std::vector<LightGroup> lightGroups;
  std::unique_ptr<Camera> camera;
  const Medium *cameraMedium = nullptr;             // medium camera rays start in (behaviour 19)
  std::vector<std::shared_ptr<Medium>> media;        // MakeNamedMedium, in file order (nullptr: failed)
  std::unique_ptr<Sampler> sampler;
  std::unique_ptr<Filter> filter;
  FilmParams filmParams;
  std::unique_ptr<SceneBuildContext> ctx;           // diagnostics, textures, materials

  // Embree
  RTCDevice device = nullptr;
  RTCScene root = nullptr;
  std::vector<GeometryRecord> rootGeoms;
  std::vector<ObjectScene> objects;
  std::vector<std::unique_ptr<MovingInstance>> movingInstances;
  float motionTime0 = 0, motionTime1 = 1;           // TransformTimes (ray time -> Embree's 0..1)
  std::vector<std::shared_ptr<TriangleMesh>> meshes;
  std::vector<std::shared_ptr<AnalyticShape>> analyticShapes;

  mutable tbb::enumerable_thread_specific<int64_t> rayCounter{int64_t(0)};
  // Rays Embree would abort on (NaN or huge origin/direction), skipped as
  // misses; the renderer warns when there were any, per statement to blame
  // (scene/ray_blame.h): InvalidRaysByBlame() after the render.
  mutable std::atomic<int64_t> invalidRays{0};
  struct InvalidRayCount {
    RayBlame::Kind kind;
    int index;  // SceneDescription::shapes / lights index (-1 for the camera and unknown)
    int64_t rays;
  };
  // Most rays first.
  std::vector<InvalidRayCount> InvalidRaysByBlame() const;

 private:
  // Counts a skipped ray against the statement tlsRayBlame names (the slow path).
  void CountInvalidRay(bool shadowRay, bool originOk) const;
  mutable std::mutex invalidMutex_;
  mutable std::map<std::pair<int, int>, int64_t> invalidByBlame_;
  // ++ of this thread's rayCounter slot; the slot is cached per thread
  // (keyed by uid_, never reused) so the hot path skips TBB's hash lookup.
  void CountRay() const;
  // Every query's first step: counts r, and false (counted as a skipped ray)
  // when Embree cannot take it.
  bool CountTraceable(const Ray &r, bool shadowRay) const;
  const uint64_t uid_ = NextUid();
  static uint64_t NextUid();
};

}  // namespace lsc
