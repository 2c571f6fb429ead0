// pbrt-v3's "fbm" texture: fractional Brownian motion of Perlin noise in the
// 3D texture space (behaviour 3 of refs/README.md: the CTM at the Texture
// directive maps world points to texture space).
#include "texture/noise.h"
#include "texture/texture.h"

namespace lsc {
namespace {

template <typename T>
class FBmTexture : public Texture<T> {
 public:
  FBmTexture(TextureMapping3D m, int octaves, float omega) : mapping(std::move(m)), octaves(octaves), omega(omega) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec3f dpdx, dpdy, p = mapping.Map(si, &dpdx, &dpdy);
    return T(FBm(p, dpdx, dpdy, omega, octaves));
  }
  TextureMapping3D mapping;
  int octaves;
  float omega;
};

template <typename T>
std::shared_ptr<Texture<T>> CreateFBm(const Transform &textureToWorld, const TextureParams &tp) {
  return std::make_shared<FBmTexture<T>>(TextureMapping3D{textureToWorld}, tp.GetInt("octaves", 8),
                                         tp.GetFloat("roughness", .5f));
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "fbm", CreateFBm<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "fbm", CreateFBm<Spectrum>);

}  // namespace
}  // namespace lsc
