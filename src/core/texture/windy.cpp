// pbrt-v3's "windy" texture: wave height (6-octave FBm) modulated by a
// low-frequency wind strength (3-octave FBm at a tenth of the frequency).
// It has no parameters besides the 3D texture space (the CTM).
#include "texture/noise.h"
#include "texture/texture.h"

namespace lsc {
namespace {

template <typename T>
class WindyTexture : public Texture<T> {
 public:
  explicit WindyTexture(TextureMapping3D m) : mapping(std::move(m)) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec3f dpdx, dpdy, p = mapping.Map(si, &dpdx, &dpdy);
    float windStrength = FBm(.1f * p, .1f * dpdx, .1f * dpdy, .5f, 3);
    float waveHeight = FBm(p, dpdx, dpdy, .5f, 6);
    return T(std::abs(windStrength) * waveHeight);
  }
  TextureMapping3D mapping;
};

template <typename T>
std::shared_ptr<Texture<T>> CreateWindy(const Transform &textureToWorld, const TextureParams &) {
  return std::make_shared<WindyTexture<T>>(TextureMapping3D{textureToWorld});
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "windy", CreateWindy<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "windy", CreateWindy<Spectrum>);

}  // namespace
}  // namespace lsc
