// The analytic quadrics' handling of rays spawned on them (geometry/quadric.h):
// pbrt-v3 rejects a root inside its EFloat error interval and offsets rays
// from cones, paraboloids and hyperboloids by the error bound of the ray
// equation. The refs scene's hyperboloid (p1 (0.45, 0, -0.45), p2 (0, 0.2,
// 0.45)) is the hard case: its implicit coefficients are ~3000 (it is a
// two-sheet hyperboloid, nearly two cones), and its parametric normal, which
// pbrt-v3 offsets along and shades with, is far from the surface's true one.
#include <doctest/doctest.h>

#include <memory>

#include "camera/camera.h"
#include "parser/parser.h"
#include "sampler/rng.h"
#include "scene/scene.h"
#include "scene/scene_builder.h"

using namespace lsc;

namespace {

struct Spawned {
  int hits = 0, blocked = 0, blockedNear = 0;  // near: within 1e-3 of the origin
};

// Camera rays through pixels of [x0, x1) x [y0, y1) of a 128x128 view of the
// hyperboloid; from each hit a shadow ray towards `toLight`.
Spawned ShadowRays(Vec3f toLight, float x0, float x1, float y0, float y1) {
  auto desc = ParseString(R"(LookAt 0 0 -5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 16 ]
Film "image" "integer xresolution" [ 128 ] "integer yresolution" [ 128 ]
WorldBegin
AttributeBegin
  Rotate -80 1 0 0
  Material "matte"
  Shape "hyperboloid" "point p1" [ 0.45 0 -0.45 ] "point p2" [ 0 0.2 0.45 ] "float phimax" [ 360 ]
AttributeEnd
WorldEnd
)",
                          "hyperboloid.pbrt", ".");
  BuildOptions bo;
  bo.quiet = true;
  auto scene = BuildScene(*desc, bo);
  const Vec3f L = Normalize(toLight);
  RNG rng(7);
  Spawned s;
  for (int i = 0; i < 20000; ++i) {
    CameraSample cs;
    cs.pFilm = Vec2f(x0 + (x1 - x0) * rng.UniformFloat(), y0 + (y1 - y0) * rng.UniformFloat());
    cs.pLens = Vec2f(.5f, .5f);
    cs.time = 0;
    RayDifferential ray;
    if (scene->camera->GenerateRayDifferential(cs, &ray) == 0) continue;
    SurfaceInteraction si;
    if (!scene->Intersect(ray, &si)) continue;
    ++s.hits;
    Ray shadow = si.SpawnRay(L);
    SurfaceInteraction blocker;
    if (scene->Intersect(shadow, &blocker)) {
      ++s.blocked;
      if (Distance(shadow.o, blocker.p) < 1e-3f) ++s.blockedNear;
    }
  }
  return s;
}

}  // namespace

TEST_CASE("quadrics: shadow rays leaving the hyperboloid do not find it again at their origin") {
  // Lit from the front and above: the surface facing the camera is lit; a
  // shadow ray that hits the surface it starts on is acne. Before the error
  // bound 9.4 % of these did (within 1e-8 to 1e-4 of their origins), now
  // 3 %, near the waist where even pbrt-v3's image is speckled (darker than
  // lsc's there).
  Spawned s = ShadowRays(Vec3f(0, 1, -1), 40, 88, 20, 110);
  REQUIRE(s.hits > 5000);
  INFO("hits " << s.hits << ", blocked within 1e-3: " << s.blockedNear);
  CHECK(double(s.blockedNear) / s.hits < 0.05);
}

TEST_CASE("quadrics: the hyperboloid's upper sheet shadows its own front from a light above, as in pbrt-v3") {
  // The front of the upper sheet faces down and towards the camera; light
  // from above reaches its inside, not this side. pbrt-v3 renders it dark
  // (its shadow rays, offset by the ray equation's error bound, find the
  // sheet); with gamma(10) |p| offsets lsc lit most of it, through the wall.
  Spawned s = ShadowRays(Vec3f(0.2f, 1, 0.1f), 64, 74, 25, 55);
  REQUIRE(s.hits > 1000);
  INFO("hits " << s.hits << ", blocked " << s.blocked);
  CHECK(double(s.blocked) / s.hits > 0.9);
}

// Light::MayBeHitBy (Shape::MayIntersect) lets next-event estimation skip
// the scene ray of a BSDF sample that misses an area light's shape: it may
// say false only where Scene::Intersect cannot end on the light.
TEST_CASE("quadrics: an area light's MayBeHitBy is true wherever the scene ray ends on it") {
  auto desc = ParseString(R"(LookAt 0 0 -5  0 0 0  0 1 0
Camera "perspective"
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]
  Translate -0.5 0.3 0.2
  Rotate 70 1 0 0
  Shape "disk" "float radius" [ 0.6 ] "float innerradius" [ 0.1 ]
AttributeEnd
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ] "bool twosided" "true"
  Translate 0.6 -0.2 0.1
  Shape "sphere" "float radius" [ 0.4 ] "float zmin" [ -0.2 ] "float phimax" [ 270 ]
AttributeEnd
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]
  Translate 0 -0.8 0.5
  Rotate -90 1 0 0
  Shape "cylinder" "float radius" [ 0.3 ] "float zmin" [ -0.2 ] "float zmax" [ 0.2 ]
AttributeEnd
Material "matte"
Shape "sphere" "float radius" [ 0.25 ]
WorldEnd
)",
                          "maybehit.pbrt", ".");
  BuildOptions bo;
  bo.quiet = true;
  auto scene = BuildScene(*desc, bo);
  REQUIRE(scene->lights.size() == 3);
  RNG rng(11);
  int hits = 0, skipped = 0;
  for (int i = 0; i < 200000; ++i) {
    Vec3f o(4 * rng.UniformFloat() - 2, 4 * rng.UniformFloat() - 2, 4 * rng.UniformFloat() - 2);
    Vec3f d = Normalize(Vec3f(2 * rng.UniformFloat() - 1, 2 * rng.UniformFloat() - 1, 2 * rng.UniformFloat() - 1));
    Ray ray(o, d);
    SurfaceInteraction si;
    const bool found = scene->Intersect(ray, &si);
    for (const auto &light : scene->lights) {
      const bool may = light->MayBeHitBy(ray);
      if (found && si.areaLight == light.get()) {
        CHECK(may);
        ++hits;
      }
      if (!may) ++skipped;
    }
  }
  CHECK(hits > 1000);
  CHECK(skipped > 100000);  // most random rays miss each light, and are told so
}
