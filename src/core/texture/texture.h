// Textures: float and spectrum valued functions over a SurfaceInteraction,
// with pbrt-v3's 2D mappings (uv, spherical, cylindrical, planar) and 3D
// mapping (behaviour 3 of refs/README.md: the 3D mapping applies the CTM at
// the Texture directive itself, spherical/cylindrical apply its inverse,
// planar uses the world point).
//
// Adding a texture: write a class deriving from Texture<float> and/or
// Texture<Spectrum>, a factory with the signature of FloatTextureFactory /
// SpectrumTextureFactory, and register it by its scene-file name:
//   LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "checkerboard", CreateChecker);
// Factories read parameters through TextureParams (which resolves
// "texture" references, spectrum types and defaults like pbrt-v3).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "geometry/interaction.h"
#include "math/transform.h"
#include "parser/scene_description.h"
#include "spectrum/spectrum.h"
#include "util/registry.h"

namespace lsc {

template <typename T>
class Texture {
 public:
  virtual ~Texture() = default;
  virtual T Evaluate(const SurfaceInteraction &si) const = 0;
};
using FloatTexture = Texture<float>;
using SpectrumTexture = Texture<Spectrum>;

template <typename T>
class ConstantTexture : public Texture<T> {
 public:
  explicit ConstantTexture(const T &v) : value(v) {}
  T Evaluate(const SurfaceInteraction &) const override { return value; }
  T value;
};

// 2D mapping: (s, t) and their screen-space derivatives.
class TextureMapping2D {
 public:
  virtual ~TextureMapping2D() = default;
  virtual Vec2f Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const = 0;
};
class UVMapping2D : public TextureMapping2D {
 public:
  UVMapping2D(float su = 1, float sv = 1, float du = 0, float dv = 0) : su(su), sv(sv), du(du), dv(dv) {}
  Vec2f Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const override;
  float su, sv, du, dv;
};
class SphericalMapping2D : public TextureMapping2D {
 public:
  explicit SphericalMapping2D(const Transform &worldToTexture) : worldToTexture(worldToTexture) {}
  Vec2f Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const override;
  Vec2f Sphere(const Vec3f &p) const;
  Transform worldToTexture;
};
class CylindricalMapping2D : public TextureMapping2D {
 public:
  explicit CylindricalMapping2D(const Transform &worldToTexture) : worldToTexture(worldToTexture) {}
  Vec2f Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const override;
  Vec2f Cylinder(const Vec3f &p) const;
  Transform worldToTexture;
};
class PlanarMapping2D : public TextureMapping2D {
 public:
  PlanarMapping2D(const Vec3f &vs, const Vec3f &vt, float ds = 0, float dt = 0) : vs(vs), vt(vt), ds(ds), dt(dt) {}
  Vec2f Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const override;
  Vec3f vs, vt;
  float ds, dt;
};
// 3D mapping: p -> textureToWorld-CTM * p (behaviour 3).
struct TextureMapping3D {
  Transform xf;
  Vec3f Map(const SurfaceInteraction &si, Vec3f *dpdx, Vec3f *dpdy) const {
    *dpdx = xf.ApplyVector(si.dpdx);
    *dpdy = xf.ApplyVector(si.dpdy);
    return xf.ApplyPoint(si.p);
  }
};

class SceneBuildContext;

// Parameter access for texture and material factories, resolving texture
// references and literal values as pbrt-v3's TextureParams does.
class TextureParams {
 public:
  TextureParams(const ParamSet &params, SceneBuildContext &ctx, const SourceSpan &where)
      : params(params), ctx(ctx), where(where) {}
  std::shared_ptr<SpectrumTexture> GetSpectrumTexture(const std::string &name, const Spectrum &def) const;
  std::shared_ptr<SpectrumTexture> GetSpectrumTextureOrNull(const std::string &name) const;
  std::shared_ptr<FloatTexture> GetFloatTexture(const std::string &name, float def) const;
  std::shared_ptr<FloatTexture> GetFloatTextureOrNull(const std::string &name) const;
  // Literal spectrum parameter (rgb/xyz/blackbody/spectrum).
  bool GetSpectrum(const std::string &name, Spectrum *out) const;
  float GetFloat(const std::string &name, float def) const { return params.GetFloat(name, def); }
  int GetInt(const std::string &name, int def) const { return params.GetInt(name, def); }
  bool GetBool(const std::string &name, bool def) const { return params.GetBool(name, def); }
  std::string GetString(const std::string &name, const std::string &def) const { return params.GetString(name, def); }
  // A file name parameter resolved against the scene's search directory.
  std::string GetFilename(const std::string &name, const std::string &def) const;
  void Warning(const std::string &msg) const;
  void Error(const std::string &msg) const;

  const ParamSet &params;
  SceneBuildContext &ctx;
  SourceSpan where;
};

// Reads pbrt-v3's 2D mapping parameters (mapping, uscale, vscale, udelta,
// vdelta, v1, v2) for a texture whose CTM is textureToWorld.
std::unique_ptr<TextureMapping2D> MakeMapping2D(const TextureParams &tp, const Transform &textureToWorld);

using FloatTextureFactory = std::shared_ptr<FloatTexture> (*)(const Transform &textureToWorld,
                                                              const TextureParams &tp);
using SpectrumTextureFactory = std::shared_ptr<SpectrumTexture> (*)(const Transform &textureToWorld,
                                                                    const TextureParams &tp);
using FloatTextureRegistry = Registry<FloatTextureFactory, struct FloatTextureTag>;
using SpectrumTextureRegistry = Registry<SpectrumTextureFactory, struct SpectrumTextureTag>;

}  // namespace lsc
