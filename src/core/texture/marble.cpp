// pbrt-v3's "marble" texture (spectrum only, as in pbrt-v3): bands along the
// texture-space y axis perturbed by FBm, coloured through a cubic Bezier
// spline over pbrt-v3's nine marble colours.
#include "texture/noise.h"
#include "texture/texture.h"

namespace lsc {
namespace {

class MarbleTexture : public Texture<Spectrum> {
 public:
  MarbleTexture(TextureMapping3D m, int octaves, float omega, float scale, float variation)
      : mapping(std::move(m)), octaves(octaves), omega(omega), scale(scale), variation(variation) {}
  Spectrum Evaluate(const SurfaceInteraction &si) const override {
    Vec3f dpdx, dpdy, p = mapping.Map(si, &dpdx, &dpdy);
    p *= scale;
    float marble = p.y + variation * FBm(p, scale * dpdx, scale * dpdy, omega, octaves);
    float t = .5f + .5f * std::sin(marble);
    static constexpr Spectrum c[9] = {{.58f, .58f, .6f}, {.58f, .58f, .6f}, {.58f, .58f, .6f},
                                      {.5f, .5f, .5f},   {.6f, .59f, .58f}, {.58f, .58f, .6f},
                                      {.58f, .58f, .6f}, {.2f, .2f, .33f},  {.58f, .58f, .6f}};
    constexpr int nSeg = 9 - 3;
    // pbrt-v3 picks the segment with min(1, ...), so only the first two
    // segments are ever used (t then runs past 1 along the second one).
    // Reproduced deliberately: it decides what marble looks like.
    int first = std::min(1, int(std::floor(t * nSeg)));
    t = t * nSeg - float(first);
    const Spectrum &c0 = c[first], &c1 = c[first + 1], &c2 = c[first + 2], &c3 = c[first + 3];
    // De Casteljau evaluation of the cubic Bezier segment.
    Spectrum s0 = (1.f - t) * c0 + t * c1;
    Spectrum s1 = (1.f - t) * c1 + t * c2;
    Spectrum s2 = (1.f - t) * c2 + t * c3;
    s0 = (1.f - t) * s0 + t * s1;
    s1 = (1.f - t) * s1 + t * s2;
    return 1.5f * ((1.f - t) * s0 + t * s1);  // 1.5: pbrt-v3's extra colour variation
  }
  TextureMapping3D mapping;
  int octaves;
  float omega, scale, variation;
};

std::shared_ptr<SpectrumTexture> CreateMarble(const Transform &textureToWorld, const TextureParams &tp) {
  return std::make_shared<MarbleTexture>(TextureMapping3D{textureToWorld}, tp.GetInt("octaves", 8),
                                         tp.GetFloat("roughness", .5f), tp.GetFloat("scale", 1.f),
                                         tp.GetFloat("variation", .2f));
}

LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "marble", CreateMarble);

}  // namespace
}  // namespace lsc
