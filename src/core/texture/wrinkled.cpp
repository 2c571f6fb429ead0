// pbrt-v3's "wrinkled" texture: turbulence (sum of |noise| octaves) in the
// 3D texture space given by the CTM at the Texture directive.
#include "texture/noise.h"
#include "texture/texture.h"

namespace lsc {
namespace {

template <typename T>
class WrinkledTexture : public Texture<T> {
 public:
  WrinkledTexture(TextureMapping3D m, int octaves, float omega)
      : mapping(std::move(m)), octaves(octaves), omega(omega) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec3f dpdx, dpdy, p = mapping.Map(si, &dpdx, &dpdy);
    return T(Turbulence(p, dpdx, dpdy, omega, octaves));
  }
  TextureMapping3D mapping;
  int octaves;
  float omega;
};

template <typename T>
std::shared_ptr<Texture<T>> CreateWrinkled(const Transform &textureToWorld, const TextureParams &tp) {
  return std::make_shared<WrinkledTexture<T>>(TextureMapping3D{textureToWorld}, tp.GetInt("octaves", 8),
                                              tp.GetFloat("roughness", .5f));
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "wrinkled", CreateWrinkled<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "wrinkled", CreateWrinkled<Spectrum>);

}  // namespace
}  // namespace lsc
