// Cameras with pbrt-v3's raster/screen conventions: raster y grows
// downwards, the screen window spans [-1,1] along the SHORTER image axis
// (so "fov" is the shorter axis' field of view), camera looks down +z.
//
// Adding a camera: derive from Camera, write a CameraFactory and register it:
//   LSC_REGISTER_PLUGIN(CameraRegistry, "perspective", CreatePerspective);
#pragma once
#include <memory>
#include <optional>

#include "geometry/interaction.h"
#include "math/animated_transform.h"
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
  // cameraToWorld moves over [startTime, endTime] of TransformTimes; rays
  // get a time in [shutterOpen, shutterClose] and the camera frame of that
  // time (pbrt-v3).
  Camera(const AnimatedTransform &cameraToWorld, float shutterOpen, float shutterClose)
      : cameraToWorld(cameraToWorld),
        shutterOpen(shutterOpen),
        shutterClose(shutterClose),
        animated_(cameraToWorld.IsAnimated()),
        staticFrame_(cameraToWorld.Interpolate(0)) {}
  virtual ~Camera() = default;
  // Returns the ray's weight (0 = no ray). Fills the differentials too.
  virtual float GenerateRayDifferential(const CameraSample &sample, RayDifferential *ray) const = 0;
  // False when GenerateRayDifferential never reads sample.pLens (a pinhole):
  // the renderer then consumes its dimensions without computing them.
  virtual bool UsesLensSample() const { return true; }

  // Importance for light tracing (pbrt-v3's We / Pdf_We / Sample_Wi), for
  // cameras with SupportsImportance() (perspective only, as in pbrt-v3).
  // *pRaster is the full-frame raster point the ray maps to; it is NOT
  // clipped to the film (the camera does not know the crop window): callers
  // treat points outside the film's sample bounds as zero importance.
  virtual bool SupportsImportance() const { return false; }
  virtual Spectrum We(const Ray &ray, Vec2f *pRaster) const {
    (void)ray, (void)pRaster;
    return Spectrum(0.f);
  }
  // Densities of generating `ray`: *pdfPos w.r.t. lens area, *pdfDir w.r.t.
  // solid angle.
  virtual void Pdf_We(const Ray &ray, float *pdfPos, float *pdfDir) const {
    (void)ray;
    *pdfPos = *pdfDir = 0;
  }
  // Samples a point on the lens as seen from ref: returns We / nothing else,
  // *wi towards the lens, *pdf w.r.t. solid angle at ref, *pLens the lens
  // point (with the camera's forward direction as its normal).
  virtual Spectrum Sample_Wi(const Interaction &ref, Vec2f u, Vec3f *wi, float *pdf, Vec2f *pRaster,
                             Interaction *pLens) const {
    (void)ref, (void)u, (void)wi, (void)pRaster, (void)pLens;
    *pdf = 0;
    return Spectrum(0.f);
  }

  // The ray time of a sample (CameraSample::time in [0,1)).
  float SampleTime(float u) const { return Lerp(u, shutterOpen, shutterClose); }

  // The camera frame at `time`. A camera that does not move has one frame,
  // kept: Interpolate would find it by comparing the animated transform's
  // two matrices and copy it, on every ray (light tracing asks several
  // times per path vertex). *storage holds an animated camera's frame.
  const Transform &Frame(float time, std::optional<Transform> *storage) const {
    if (!animated_) return staticFrame_;
    return storage->emplace(cameraToWorld.Interpolate(time));
  }
  bool Animated() const { return animated_; }

  AnimatedTransform cameraToWorld;
  float shutterOpen, shutterClose;

 private:
  const bool animated_;
  const Transform staticFrame_;  // cameraToWorld of a camera that does not move
};

struct FilmGeometry {
  int xResolution = 640, yResolution = 480;  // full frame
  float diagonal = 35;                        // mm (Film "diagonal"; the realistic camera's sensor size)
};

using CameraFactory = std::unique_ptr<Camera> (*)(const AnimatedTransform &cameraToWorld, const TextureParams &tp,
                                                  const FilmGeometry &film);
using CameraRegistry = Registry<CameraFactory, struct CameraTag>;

}  // namespace lsc
