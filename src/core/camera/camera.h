// Cameras with pbrt-v3's raster/screen conventions: raster y grows
// downwards, the screen window spans [-1,1] along the SHORTER image axis
// (so "fov" is the shorter axis' field of view), camera looks down +z.
//
// Adding a camera: derive from Camera, write a CameraFactory and register it:
//   LSC_REGISTER_PLUGIN(CameraRegistry, "perspective", CreatePerspective);
#pragma once
#include <memory>

#include "geometry/interaction.h"
#include "math/transform.h"
#include "texture/texture.h"
#include "util/registry.h"

namespace lsc {

struct CameraSample {
  Vec2f pFilm;   // raster position, in pixels of the full frame
  Vec2f pLens;
  float time = 0;
};

class Camera {
 public:
  Camera(const Transform &cameraToWorld, float shutterOpen, float shutterClose)
      : cameraToWorld(cameraToWorld), shutterOpen(shutterOpen), shutterClose(shutterClose) {}
  virtual ~Camera() = default;
  // Returns the ray's weight (0 = no ray). Fills the differentials too.
  virtual float GenerateRayDifferential(const CameraSample &sample, RayDifferential *ray) const = 0;
  Transform cameraToWorld;
  float shutterOpen, shutterClose;
};

struct FilmGeometry {
  int xResolution = 640, yResolution = 480;  // full frame
};

using CameraFactory = std::unique_ptr<Camera> (*)(const Transform &cameraToWorld, const TextureParams &tp,
                                                  const FilmGeometry &film);
using CameraRegistry = Registry<CameraFactory, struct CameraTag>;

}  // namespace lsc
