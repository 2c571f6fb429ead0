// Helpers for material and texture tests: build the textures and materials
// of a small scene text through the real registries (as the scene builder
// does), and a flat SurfaceInteraction to evaluate them at.
#pragma once
#include <memory>
#include <random>
#include <string>

#include "material/material.h"
#include "parser/parser.h"
#include "scene/build_context.h"
#include "texture/texture.h"

namespace lsc::test {

struct MiniScene {
  std::unique_ptr<SceneDescription> desc;
  std::unique_ptr<SceneBuildContext> ctx;

  // world: directives between WorldBegin and WorldEnd.
  explicit MiniScene(const std::string &world, const std::string &searchDir = ".") {
    std::string text = "Camera \"perspective\"\nWorldBegin\n" + world + "\nWorldEnd\n";
    desc = ParseString(text, "test.pbrt", searchDir);
    BuildOptions opts;
    opts.quiet = true;
    ctx = std::make_unique<SceneBuildContext>(*desc, opts);
    ctx->floatTextures.resize(desc->textures.size());
    ctx->spectrumTextures.resize(desc->textures.size());
    for (size_t i = 0; i < desc->textures.size(); ++i) {
      const TextureEntity &t = desc->textures[i];
      TextureParams tp(t.params, *ctx, t.span);
      if (t.isFloat) {
        if (auto *f = FloatTextureRegistry::Instance().Find(t.type)) ctx->floatTextures[i] = (*f)(t.textureToWorld, tp);
      } else {
        if (auto *f = SpectrumTextureRegistry::Instance().Find(t.type))
          ctx->spectrumTextures[i] = (*f)(t.textureToWorld, tp);
      }
    }
  }
  std::shared_ptr<FloatTexture> FloatTex(const std::string &name) const {
    for (size_t i = 0; i < desc->textures.size(); ++i)
      if (desc->textures[i].name == name && desc->textures[i].isFloat) return ctx->floatTextures[i];
    return nullptr;
  }
  std::shared_ptr<SpectrumTexture> SpectrumTex(const std::string &name) const {
    for (size_t i = 0; i < desc->textures.size(); ++i)
      if (desc->textures[i].name == name && !desc->textures[i].isFloat) return ctx->spectrumTextures[i];
    return nullptr;
  }
  // The last material that is not the parser's synthetic default.
  std::shared_ptr<Material> LastMaterial() {
    for (int i = int(desc->materials.size()) - 1; i >= 0; --i)
      if (!desc->materials[size_t(i)].IsSyntheticDefault()) return ctx->GetMaterial(i);
    return nullptr;
  }
  int Errors() const {
    int n = 0;
    for (auto &d : ctx->diagnostics)
      if (d.severity == Diagnostic::Severity::Error) ++n;
    return n;
  }
};

// A point on the z = 0 plane, normal +z, dpdu = +x, dpdv = +y.
inline SurfaceInteraction FlatInteraction(Vec2f uv = Vec2f(0.5f, 0.5f), Vec3f p = Vec3f(0, 0, 0)) {
  SurfaceInteraction si;
  si.Set(p, Vec3f(0, 0, 0), uv, Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 0), Vec3f(0, 0, 0), 0.f,
         false);
  return si;
}

// The material's scattering functions at FlatInteraction(uv), seen from wo
// (radiance transport, allowMultipleLobes as the path integrator passes it).
inline SurfaceInteraction ScatteringAtFlat(const Material &material, Vec3f wo, MemoryArena &arena,
                                           Vec2f uv = Vec2f(0.5f, 0.5f)) {
  SurfaceInteraction si = FlatInteraction(uv);
  si.wo = wo;
  material.ComputeScatteringFunctions(&si, arena, TransportMode::Radiance, true);
  return si;
}

inline Vec3f UniformSphere(std::mt19937_64 &rng) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  float z = 1 - 2 * U(rng), r = std::sqrt(std::max(0.f, 1 - z * z)), phi = 2 * Pi * U(rng);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace lsc::test
