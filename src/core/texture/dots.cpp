// pbrt-v3's "dots" texture: one randomly placed dot per unit cell of (s, t)
// where Noise(cell centre) > 0.
//
// pbrt-v3 quirk, reproduced (behaviour 4 of refs/README.md): its factories
// pass "inside" and "outside" to the constructor in swapped order, so the
// "inside" value is what you see OUTSIDE the dots, and "outside" inside them.
#include "texture/noise.h"
#include "texture/texture.h"

namespace lsc {
namespace {

template <typename T>
class DotsTexture : public Texture<T> {
 public:
  DotsTexture(std::unique_ptr<TextureMapping2D> m, std::shared_ptr<Texture<T>> inDot, std::shared_ptr<Texture<T>> outDot)
      : mapping(std::move(m)), insideDot(std::move(inDot)), outsideDot(std::move(outDot)) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec2f dstdx, dstdy, st = mapping->Map(si, &dstdx, &dstdy);
    float sc = std::floor(st.x + .5f), tc = std::floor(st.y + .5f);
    if (Noise(sc + .5f, tc + .5f) > 0) {
      constexpr float radius = .35f, maxShift = 0.5f - radius;
      float sCenter = sc + maxShift * Noise(sc + 1.5f, tc + 2.8f);
      float tCenter = tc + maxShift * Noise(sc + 4.5f, tc + 9.8f);
      float ds = st.x - sCenter, dt = st.y - tCenter;
      if (ds * ds + dt * dt < radius * radius) return insideDot->Evaluate(si);
    }
    return outsideDot->Evaluate(si);
  }
  std::unique_ptr<TextureMapping2D> mapping;
  std::shared_ptr<Texture<T>> insideDot, outsideDot;
};

std::shared_ptr<FloatTexture> CreateDotsFloat(const Transform &textureToWorld, const TextureParams &tp) {
  auto m = MakeMapping2D(tp, textureToWorld);
  auto in = tp.GetFloatTexture("inside", 1.f), out = tp.GetFloatTexture("outside", 0.f);
  return std::make_shared<DotsTexture<float>>(std::move(m), /*inside dot:*/ out, /*outside:*/ in);
}
std::shared_ptr<SpectrumTexture> CreateDotsSpectrum(const Transform &textureToWorld, const TextureParams &tp) {
  auto m = MakeMapping2D(tp, textureToWorld);
  auto in = tp.GetSpectrumTexture("inside", Spectrum(1.f)), out = tp.GetSpectrumTexture("outside", Spectrum(0.f));
  return std::make_shared<DotsTexture<Spectrum>>(std::move(m), /*inside dot:*/ out, /*outside:*/ in);
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "dots", CreateDotsFloat);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "dots", CreateDotsSpectrum);

}  // namespace
}  // namespace lsc
