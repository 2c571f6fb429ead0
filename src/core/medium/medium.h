// Participating media (pbrt-v3 semantics): a Medium attenuates light along
// a ray (Tr) and samples where a ray scatters inside it (Sample). Rays carry
// the medium they travel in (Ray::medium, nullptr = vacuum); surfaces
// carry the media on their two sides (Interaction::mediumInside/Outside),
// so a ray leaving a surface picks up the medium on its side.
//
// Adding a medium: derive from Medium, write a MediumFactory and register it
// by its "string type" name:
//   LSC_REGISTER_PLUGIN(MediumRegistry, "homogeneous", CreateHomogeneous);
#pragma once
#include <memory>

#include "geometry/interaction.h"
#include "math/transform.h"
#include "scene/build_context.h"
#include "spectrum/spectrum.h"
#include "texture/texture.h"
#include "util/registry.h"

namespace lsc {

class Sampler;
class Scene;

// Henyey-Greenstein phase function. Directions follow pbrt's convention:
// wo and wi both point AWAY from the scattering point, so forward
// scattering (g > 0) favours wi close to -wo.
float PhaseHG(float cosTheta, float g);  // cosTheta = Dot(wo, wi)

class HenyeyGreenstein {
 public:
  explicit HenyeyGreenstein(float g = 0) : g(g) {}
  float p(const Vec3f &wo, const Vec3f &wi) const { return PhaseHG(Dot(wo, wi), g); }
  // Samples wi exactly proportionally to p; returns p (== the pdf).
  float Sample_p(const Vec3f &wo, Vec3f *wi, Vec2f u) const;
  float g;
};

// A scattering event inside a medium: the point, -ray.d as wo, and the
// phase function there. phase == nullptr means "no event" (the ray
// reached its surface hit or escaped).
struct MediumInteraction : Interaction {
  const HenyeyGreenstein *phase = nullptr;
  const Medium *medium = nullptr;
  bool IsValid() const { return phase != nullptr; }
  void Set(const Vec3f &p_, const Vec3f &wo_, float time_, const Medium *m, const HenyeyGreenstein *ph) {
    p = p_; wo = Normalize(wo_); time = time_; n = pError = Vec3f(0, 0, 0);
    medium = m; mediumInside = mediumOutside = m;
    phase = ph;
  }
};

struct Medium {
  virtual ~Medium() = default;
  // Transmittance between ray.o and ray(ray.tMax) (tMax may be infinite).
  virtual Spectrum Tr(const Ray &ray, Sampler &sampler) const = 0;
  // Samples a distance along the ray up to tMax. When the ray scatters,
  // fills *mi and returns Tr * sigma_s / pdf; otherwise leaves *mi invalid
  // and returns Tr / P(no scattering before tMax). Either way the weight
  // multiplies the path throughput (pbrt-v3's Medium::Sample).
  virtual Spectrum Sample(const Ray &ray, Sampler &sampler, MediumInteraction *mi) const = 0;
};

// The shadow-ray transmittance between two points: 0 when an opaque surface
// (one with a material) blocks it, else the product of the media's Tr along
// the segments between interface surfaces. Starts in p0's medium. When
// lastMedium is given and the segment is not blocked, it is set to the
// medium of the last piece, the one that reaches p1 (nullptr: vacuum).
Spectrum Transmittance(const Scene &scene, const Interaction &p0, const Interaction &p1, Sampler &sampler,
                       const Medium **lastMedium = nullptr);

// Closest hit with a material, passing through interface surfaces; *Tr
// accumulates the media's transmittance up to that hit (or to infinity).
// ray.medium is updated as interfaces are crossed (pbrt-v3's IntersectTr).
bool IntersectTr(const Scene &scene, Ray ray, Sampler &sampler, SurfaceInteraction *isect, Spectrum *Tr);

// pbrt-v3's medium parameters shared by all media: "preset" (measured
// media table), "sigma_a", "sigma_s", "scale", "g". Reports bad values;
// returns false when the medium cannot be built.
bool ReadMediumCoefficients(const MediumEntity &m, const TextureParams &tp, Spectrum *sig_a, Spectrum *sig_s,
                            float *g);

using MediumFactory = std::shared_ptr<Medium> (*)(const MediumEntity &medium, const TextureParams &tp);
using MediumRegistry = Registry<MediumFactory, struct MediumTag>;

}  // namespace lsc
