// Who made the rays a thread traces next, so that a ray Embree would abort on
// (NaN or |x| > 1.8e18 in its origin or direction; Scene::Intersect and
// IntersectP skip it) is charged to the scene statement responsible and the
// warning names it with file:line:col. Each render thread keeps:
//  * `surface`: where continuation rays start: the camera (set when a camera
//    ray is made), the shape last hit (Scene::Intersect), or the light that
//    emitted a light path (Sample_Le);
//  * `light`: the light sampled last (Sample_Li), which shadow rays go to.
// A skipped shadow ray (IntersectP) whose origin is fine is the light's; any
// other skipped ray is `surface`'s. Only the skipped rays' path reads this; the
// hot path pays two thread-local stores per hit and one per light sample.
#pragma once
#include <cstdint>

namespace lsc {

struct RayBlame {
  enum Kind : int8_t { kUnknown = 0, kCamera, kShape, kLight };
  Kind surfaceKind = kUnknown;
  int32_t surface = -1;  // SceneDescription::shapes / lights index (kShape / kLight)
  int32_t light = -1;    // SceneDescription::lights index, -1 = none
};

inline thread_local RayBlame tlsRayBlame;

// A camera ray: a new path, nothing hit or sampled yet.
inline void BlameCameraRay() { tlsRayBlame = RayBlame{RayBlame::kCamera, -1, -1}; }
// A ray emitted by light `descIndex` (light tracing).
inline void BlameEmittedRay(int descIndex) { tlsRayBlame = RayBlame{RayBlame::kLight, descIndex, descIndex}; }
// Light `descIndex` sampled for a shadow ray.
inline void BlameSampledLight(int descIndex) { tlsRayBlame.light = descIndex; }
// A hit on shape `shapeIndex` (< 0: a shape the builder made up; unknown).
inline void BlameHitShape(int shapeIndex) {
  tlsRayBlame.surfaceKind = shapeIndex >= 0 ? RayBlame::kShape : RayBlame::kUnknown;
  tlsRayBlame.surface = shapeIndex;
}

}  // namespace lsc
