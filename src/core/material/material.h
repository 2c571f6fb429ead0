// Materials: turn a SurfaceInteraction into a BSDF (allocated in the
// per-sample arena). pbrt-v3's models, parameter names and defaults.
//
// Adding a material: derive from Material, write a factory with the
// MaterialFactory signature that reads its parameters through TextureParams,
// and register it by name:
//   LSC_REGISTER_PLUGIN(MaterialRegistry, "matte", CreateMatteMaterial);
// A factory returning nullptr means "interface" (no BSDF: rays pass through).
#pragma once
#include <memory>

#include "geometry/interaction.h"
#include "material/bxdf.h"
#include "texture/texture.h"
#include "util/memory_arena.h"

namespace lsc {

class Material {
 public:
  virtual ~Material() = default;
  // Sets si->bsdf (may leave it nullptr for a surface that does not scatter).
  // allowMultipleLobes: false for integrators that cannot handle a
  // FresnelSpecular-style combined lobe (pbrt-v3 passes true from path).
  virtual void ComputeScatteringFunctions(SurfaceInteraction *si, MemoryArena &arena,
                                          TransportMode mode, bool allowMultipleLobes) const = 0;
  // Perturbs the shading frame by a displacement texture (pbrt-v3's Bump).
  static void Bump(const FloatTexture &d, SurfaceInteraction *si);
};

// pbrt-v3's smooth or rough dielectric interface (glass, and the boundary
// of the subsurface materials), added to bsdf: FresnelSpecular when smooth
// and allowMultipleLobes, else specular or Trowbridge-Reitz reflection (R)
// and transmission (T) from outside (IOR 1) into eta. Roughness is remapped
// with RoughnessToAlpha when remapRoughness.
void AddDielectricInterface(BSDF *bsdf, MemoryArena &arena, const Spectrum &R, const Spectrum &T, float eta,
                            float urough, float vrough, bool remapRoughness, TransportMode mode,
                            bool allowMultipleLobes);

class SceneBuildContext;
using MaterialFactory = std::shared_ptr<Material> (*)(const MaterialEntity &entity, const TextureParams &tp);
using MaterialRegistry = Registry<MaterialFactory, struct MaterialTag>;

}  // namespace lsc
