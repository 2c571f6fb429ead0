#include "texture/texture.h"

#include "math/warp.h"
#include "scene/build_context.h"

namespace lsc {

// ---------------------------------------------------------------- mappings

Vec2f UVMapping2D::Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const {
  *dstdx = Vec2f(su * si.dudx, sv * si.dvdx);
  *dstdy = Vec2f(su * si.dudy, sv * si.dvdy);
  return {su * si.uv.x + du, sv * si.uv.y + dv};
}

static void WrapDerivative(Vec2f *d) {
  if (d->y > .5f) d->y = 1 - d->y;
  else if (d->y < -.5f) d->y = -(d->y + 1);
}

Vec2f SphericalMapping2D::Sphere(const Vec3f &p) const {
  Vec3f vec = Normalize(worldToTexture.ApplyPoint(p));
  return {SphericalTheta(vec) * InvPi, SphericalPhi(vec) * Inv2Pi};
}
Vec2f SphericalMapping2D::Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const {
  Vec2f st = Sphere(si.p);
  const float delta = .1f;
  *dstdx = (Sphere(si.p + delta * si.dpdx) - st) * (1 / delta);
  *dstdy = (Sphere(si.p + delta * si.dpdy) - st) * (1 / delta);
  WrapDerivative(dstdx);
  WrapDerivative(dstdy);
  return st;
}

Vec2f CylindricalMapping2D::Cylinder(const Vec3f &p) const {
  Vec3f vec = Normalize(worldToTexture.ApplyPoint(p));
  return {(Pi + std::atan2(vec.y, vec.x)) * Inv2Pi, vec.z};
}
Vec2f CylindricalMapping2D::Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const {
  Vec2f st = Cylinder(si.p);
  const float delta = .01f;
  *dstdx = (Cylinder(si.p + delta * si.dpdx) - st) * (1 / delta);
  *dstdy = (Cylinder(si.p + delta * si.dpdy) - st) * (1 / delta);
  WrapDerivative(dstdx);
  WrapDerivative(dstdy);
  return st;
}

Vec2f PlanarMapping2D::Map(const SurfaceInteraction &si, Vec2f *dstdx, Vec2f *dstdy) const {
  *dstdx = Vec2f(Dot(si.dpdx, vs), Dot(si.dpdx, vt));
  *dstdy = Vec2f(Dot(si.dpdy, vs), Dot(si.dpdy, vt));
  return {ds + Dot(si.p, vs), dt + Dot(si.p, vt)};
}

std::unique_ptr<TextureMapping2D> MakeMapping2D(const TextureParams &tp, const Transform &textureToWorld) {
  std::string type = tp.GetString("mapping", "uv");
  if (type == "uv")
    return std::make_unique<UVMapping2D>(tp.GetFloat("uscale", 1.f), tp.GetFloat("vscale", 1.f),
                                         tp.GetFloat("udelta", 0.f), tp.GetFloat("vdelta", 0.f));
  if (type == "spherical") return std::make_unique<SphericalMapping2D>(Inverse(textureToWorld));
  if (type == "cylindrical") return std::make_unique<CylindricalMapping2D>(Inverse(textureToWorld));
  if (type == "planar")
    return std::make_unique<PlanarMapping2D>(tp.params.GetVector3("v1", Vec3f(1, 0, 0)),
                                             tp.params.GetVector3("v2", Vec3f(0, 1, 0)),
                                             tp.GetFloat("udelta", 0.f), tp.GetFloat("vdelta", 0.f));
  tp.Error("2D texture mapping \"" + type + "\" unknown");
  return std::make_unique<UVMapping2D>();
}

// ---------------------------------------------------------------- TextureParams

void TextureParams::Warning(const std::string &msg) const { ctx.Warning(where, msg); }
void TextureParams::Error(const std::string &msg) const { ctx.Error(where, msg); }

std::string TextureParams::GetFilename(const std::string &name, const std::string &def) const {
  std::string f = params.GetString(name, def);
  if (f.empty()) return f;
  return ctx.desc.ResolvePath(f);
}

bool TextureParams::GetSpectrum(const std::string &name, Spectrum *out) const {
  return ctx.LookupSpectrum(params, name, out);
}

std::shared_ptr<SpectrumTexture> TextureParams::GetSpectrumTextureOrNull(const std::string &name) const {
  if (const Param *p = params.Find(name, ParamType::Texture)) {
    int idx = p->texture;
    if (idx >= 0 && size_t(idx) < ctx.spectrumTextures.size() && ctx.spectrumTextures[size_t(idx)])
      return ctx.spectrumTextures[size_t(idx)];
    std::string texName = p->strings.empty() ? std::string() : p->strings[0];
    ctx.Error(p->span, "Couldn't find spectrum texture named \"" + texName + "\" for parameter \"" + name + "\"");
    return nullptr;
  }
  Spectrum v;
  if (GetSpectrum(name, &v)) return std::make_shared<ConstantTexture<Spectrum>>(v);
  return nullptr;
}

std::shared_ptr<SpectrumTexture> TextureParams::GetSpectrumTexture(const std::string &name, const Spectrum &def) const {
  if (auto t = GetSpectrumTextureOrNull(name)) return t;
  return std::make_shared<ConstantTexture<Spectrum>>(def);
}

std::shared_ptr<FloatTexture> TextureParams::GetFloatTextureOrNull(const std::string &name) const {
  if (const Param *p = params.Find(name, ParamType::Texture)) {
    int idx = p->texture;
    if (idx >= 0 && size_t(idx) < ctx.floatTextures.size() && ctx.floatTextures[size_t(idx)])
      return ctx.floatTextures[size_t(idx)];
    std::string texName = p->strings.empty() ? std::string() : p->strings[0];
    ctx.Error(p->span, "Couldn't find float texture named \"" + texName + "\" for parameter \"" + name + "\"");
    return nullptr;
  }
  if (const Param *p = params.Find(name, ParamType::Float); p && !p->numbers.empty())
    return std::make_shared<ConstantTexture<float>>(float(p->numbers[0]));
  return nullptr;
}

std::shared_ptr<FloatTexture> TextureParams::GetFloatTexture(const std::string &name, float def) const {
  if (auto t = GetFloatTextureOrNull(name)) return t;
  return std::make_shared<ConstantTexture<float>>(def);
}

// ---------------------------------------------------------------- basic textures

namespace {

template <typename T>
std::shared_ptr<Texture<T>> GetTex(const TextureParams &tp, const std::string &name, const T &def);
template <>
std::shared_ptr<Texture<float>> GetTex(const TextureParams &tp, const std::string &name, const float &def) {
  return tp.GetFloatTexture(name, def);
}
template <>
std::shared_ptr<Texture<Spectrum>> GetTex(const TextureParams &tp, const std::string &name, const Spectrum &def) {
  return tp.GetSpectrumTexture(name, def);
}
template <typename T> T Make(float v);
template <> float Make(float v) { return v; }
template <> Spectrum Make(float v) { return Spectrum(v); }

template <typename T>
std::shared_ptr<Texture<T>> CreateConstant(const Transform &, const TextureParams &tp) {
  if constexpr (std::is_same_v<T, float>) {
    return std::make_shared<ConstantTexture<float>>(tp.GetFloat("value", 1.f));
  } else {
    Spectrum v(1.f);
    tp.GetSpectrum("value", &v);
    return std::make_shared<ConstantTexture<Spectrum>>(v);
  }
}

template <typename T>
class ScaleTexture : public Texture<T> {
 public:
  ScaleTexture(std::shared_ptr<Texture<T>> a, std::shared_ptr<Texture<T>> b) : a(std::move(a)), b(std::move(b)) {}
  T Evaluate(const SurfaceInteraction &si) const override { return a->Evaluate(si) * b->Evaluate(si); }
  std::shared_ptr<Texture<T>> a, b;
};
template <typename T>
std::shared_ptr<Texture<T>> CreateScale(const Transform &, const TextureParams &tp) {
  return std::make_shared<ScaleTexture<T>>(GetTex<T>(tp, "tex1", Make<T>(1.f)), GetTex<T>(tp, "tex2", Make<T>(1.f)));
}

template <typename T>
class MixTexture : public Texture<T> {
 public:
  MixTexture(std::shared_ptr<Texture<T>> a, std::shared_ptr<Texture<T>> b, std::shared_ptr<FloatTexture> amount)
      : a(std::move(a)), b(std::move(b)), amount(std::move(amount)) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    float amt = amount->Evaluate(si);
    T t1 = Make<T>(0.f), t2 = Make<T>(0.f);
    if (amt != 1) t1 = a->Evaluate(si);
    if (amt != 0) t2 = b->Evaluate(si);
    return (1 - amt) * t1 + amt * t2;
  }
  std::shared_ptr<Texture<T>> a, b;
  std::shared_ptr<FloatTexture> amount;
};
template <typename T>
std::shared_ptr<Texture<T>> CreateMix(const Transform &, const TextureParams &tp) {
  return std::make_shared<MixTexture<T>>(GetTex<T>(tp, "tex1", Make<T>(0.f)), GetTex<T>(tp, "tex2", Make<T>(1.f)),
                                         tp.GetFloatTexture("amount", 0.5f));
}

template <typename T>
class BilerpTexture : public Texture<T> {
 public:
  BilerpTexture(std::unique_ptr<TextureMapping2D> m, T v00, T v01, T v10, T v11)
      : mapping(std::move(m)), v00(v00), v01(v01), v10(v10), v11(v11) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec2f dx, dy, st = mapping->Map(si, &dx, &dy);
    return (1 - st.x) * (1 - st.y) * v00 + (1 - st.x) * st.y * v01 + st.x * (1 - st.y) * v10 + st.x * st.y * v11;
  }
  std::unique_ptr<TextureMapping2D> mapping;
  T v00, v01, v10, v11;
};
template <typename T>
std::shared_ptr<Texture<T>> CreateBilerp(const Transform &xf, const TextureParams &tp) {
  auto m = MakeMapping2D(tp, xf);
  if constexpr (std::is_same_v<T, float>) {
    return std::make_shared<BilerpTexture<float>>(std::move(m), tp.GetFloat("v00", 0.f), tp.GetFloat("v01", 1.f),
                                                  tp.GetFloat("v10", 0.f), tp.GetFloat("v11", 1.f));
  } else {
    Spectrum v00(0.f), v01(1.f), v10(0.f), v11(1.f);
    tp.GetSpectrum("v00", &v00); tp.GetSpectrum("v01", &v01);
    tp.GetSpectrum("v10", &v10); tp.GetSpectrum("v11", &v11);
    return std::make_shared<BilerpTexture<Spectrum>>(std::move(m), v00, v01, v10, v11);
  }
}

class UVTexture : public Texture<Spectrum> {
 public:
  explicit UVTexture(std::unique_ptr<TextureMapping2D> m) : mapping(std::move(m)) {}
  Spectrum Evaluate(const SurfaceInteraction &si) const override {
    Vec2f dx, dy, st = mapping->Map(si, &dx, &dy);
    return {st.x - std::floor(st.x), st.y - std::floor(st.y), 0.f};
  }
  std::unique_ptr<TextureMapping2D> mapping;
};
std::shared_ptr<SpectrumTexture> CreateUV(const Transform &xf, const TextureParams &tp) {
  return std::make_shared<UVTexture>(MakeMapping2D(tp, xf));
}

template <typename T>
class Checkerboard2DTexture : public Texture<T> {
 public:
  Checkerboard2DTexture(std::unique_ptr<TextureMapping2D> m, std::shared_ptr<Texture<T>> t1,
                        std::shared_ptr<Texture<T>> t2, bool closedForm)
      : mapping(std::move(m)), tex1(std::move(t1)), tex2(std::move(t2)), closedForm(closedForm) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec2f dstdx, dstdy, st = mapping->Map(si, &dstdx, &dstdy);
    auto pointSample = [&]() {
      if ((int(std::floor(st.x)) + int(std::floor(st.y))) % 2 == 0) return tex1->Evaluate(si);
      return tex2->Evaluate(si);
    };
    if (!closedForm) return pointSample();
    float ds = std::max(std::abs(dstdx.x), std::abs(dstdy.x));
    float dt = std::max(std::abs(dstdx.y), std::abs(dstdy.y));
    float s0 = st.x - ds, s1 = st.x + ds, t0 = st.y - dt, t1 = st.y + dt;
    if (std::floor(s0) == std::floor(s1) && std::floor(t0) == std::floor(t1)) return pointSample();
    auto bumpInt = [](float x) {
      return std::floor(x / 2) + 2 * std::max(x / 2 - std::floor(x / 2) - 0.5f, 0.f);
    };
    float sint = (bumpInt(s1) - bumpInt(s0)) / (2 * ds);
    float tint = (bumpInt(t1) - bumpInt(t0)) / (2 * dt);
    float area2 = sint + tint - 2 * sint * tint;
    if (ds > 1 || dt > 1) area2 = .5f;
    return (1 - area2) * tex1->Evaluate(si) + area2 * tex2->Evaluate(si);
  }
  std::unique_ptr<TextureMapping2D> mapping;
  std::shared_ptr<Texture<T>> tex1, tex2;
  bool closedForm;
};

template <typename T>
class Checkerboard3DTexture : public Texture<T> {
 public:
  Checkerboard3DTexture(TextureMapping3D m, std::shared_ptr<Texture<T>> t1, std::shared_ptr<Texture<T>> t2)
      : mapping(std::move(m)), tex1(std::move(t1)), tex2(std::move(t2)) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec3f dx, dy, p = mapping.Map(si, &dx, &dy);
    if ((int(std::floor(p.x)) + int(std::floor(p.y)) + int(std::floor(p.z))) % 2 == 0) return tex1->Evaluate(si);
    return tex2->Evaluate(si);
  }
  TextureMapping3D mapping;
  std::shared_ptr<Texture<T>> tex1, tex2;
};

template <typename T>
std::shared_ptr<Texture<T>> CreateCheckerboard(const Transform &xf, const TextureParams &tp) {
  int dim = tp.GetInt("dimension", 2);
  if (dim != 2 && dim != 3) {
    tp.Error(std::to_string(dim) + " dimensional checkerboard texture not supported");
    return nullptr;
  }
  auto t1 = GetTex<T>(tp, "tex1", Make<T>(1.f)), t2 = GetTex<T>(tp, "tex2", Make<T>(0.f));
  if (dim == 2) {
    auto m = MakeMapping2D(tp, xf);
    std::string aa = tp.GetString("aamode", "closedform");
    bool closed = true;
    if (aa == "none") closed = false;
    else if (aa != "closedform") tp.Error("Antialiasing mode \"" + aa + "\" not understood by Checkerboard2DTexture; using \"closedform\"");
    return std::make_shared<Checkerboard2DTexture<T>>(std::move(m), t1, t2, closed);
  }
  return std::make_shared<Checkerboard3DTexture<T>>(TextureMapping3D{xf}, t1, t2);
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "constant", CreateConstant<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "constant", CreateConstant<Spectrum>);
LSC_REGISTER_PLUGIN(FloatTextureRegistry, "scale", CreateScale<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "scale", CreateScale<Spectrum>);
LSC_REGISTER_PLUGIN(FloatTextureRegistry, "mix", CreateMix<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "mix", CreateMix<Spectrum>);
LSC_REGISTER_PLUGIN(FloatTextureRegistry, "bilerp", CreateBilerp<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "bilerp", CreateBilerp<Spectrum>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "uv", CreateUV);
LSC_REGISTER_PLUGIN(FloatTextureRegistry, "checkerboard", CreateCheckerboard<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "checkerboard", CreateCheckerboard<Spectrum>);

}  // namespace
}  // namespace lsc
