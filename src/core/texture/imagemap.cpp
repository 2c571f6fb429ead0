// pbrt-v3's "imagemap" texture (float and spectrum): an image file filtered
// through a MIPMap (EWA by default, trilinear with "bool trilinear"), with
// pbrt-v3's parameters: filename, wrap (repeat|black|clamp), maxanisotropy,
// trilinear, scale, gamma (default true for .png/.tga: the file is decoded
// from sRGB), plus the 2D mapping parameters. "bool invert" (1 - value,
// clamped at 0; a pbrt-v4 addition) is accepted as well.
//
// Conventions copied from pbrt-v3:
//  - rows are flipped: t = 0 is the bottom row of the file;
//  - texels are converted as scale * (gamma ? srgbToLinear(x) : x); a float
//    texture takes the luminance of the file's RGB first and decodes sRGB
//    afterwards (pbrt-v3's order);
//  - a file that cannot be read gives an error and a constant texture of
//    value "scale";
//  - identical (file, filtering, wrap, scale, gamma) lookups share one MIPMap.
#include <map>
#include <mutex>
#include <tuple>

#include "image/image_io.h"
#include "texture/mipmap.h"
#include "texture/texture.h"

namespace lsc {
namespace {

struct MIPMapKey {
  std::string filename;
  bool trilinear;
  float maxAniso;
  ImageWrap wrap;
  float scale;
  bool gamma, invert, isFloat;
  bool operator<(const MIPMapKey &o) const {
    return std::tie(filename, trilinear, maxAniso, wrap, scale, gamma, invert, isFloat) <
           std::tie(o.filename, o.trilinear, o.maxAniso, o.wrap, o.scale, o.gamma, o.invert, o.isFloat);
  }
};

// Weak references: a MIPMap lives as long as some texture uses it, and is
// shared while it does (several scenes may be built in one process).
template <typename T>
class MIPMapCache {
 public:
  static MIPMapCache &Instance() {
    static MIPMapCache c;
    return c;
  }
  std::shared_ptr<const MIPMap<T>> Get(const MIPMapKey &key, const TextureParams &tp) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(key);
    if (it != cache_.end())
      if (auto m = it->second.lock()) return m;
    auto m = Load(key, tp);
    cache_[key] = m;
    return m;
  }

 private:
  static T Convert(float r, float g, float b, const MIPMapKey &k);
  static std::shared_ptr<const MIPMap<T>> Load(const MIPMapKey &key, const TextureParams &tp) {
    Image img;
    std::string err;
    if (!key.filename.empty() && !CheckMIPMapFits(key.filename, sizeof(T), &err)) {
      tp.Error("image texture \"" + key.filename + "\" is too large: " + err + "; using a constant texture");
      T one = Convert(1.f, 1.f, 1.f, MIPMapKey{key.filename, false, 8, ImageWrap::Repeat, key.scale, false, key.invert,
                                               key.isFloat});
      return std::make_shared<MIPMap<T>>(1, 1, &one);
    }
    // Read undecoded: the sRGB decode happens per texel below, in pbrt-v3's
    // order relative to the luminance conversion of float textures.
    if (key.filename.empty() || !ReadImage(key.filename, &img, &err, false) || img.width <= 0 || img.height <= 0) {
      tp.Error(key.filename.empty() ? std::string("imagemap: no \"string filename\" given; using a constant texture")
                                    : "unable to read image texture \"" + key.filename + "\"" +
                                          (err.empty() ? std::string() : ": " + err) +
                                          "; using a constant texture");
      T one = Convert(1.f, 1.f, 1.f, MIPMapKey{key.filename, false, 8, ImageWrap::Repeat, key.scale, false, key.invert,
                                               key.isFloat});
      return std::make_shared<MIPMap<T>>(1, 1, &one);
    }
    Image rgb = ToRGB(img);
    std::vector<T> texels(size_t(rgb.width) * size_t(rgb.height));
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) {
        int fy = rgb.height - 1 - y;  // t = 0 at the bottom row
        texels[size_t(fy) * size_t(rgb.width) + size_t(x)] =
            Convert(rgb.At(x, y, 0), rgb.At(x, y, 1), rgb.At(x, y, 2), key);
      }
    return std::make_shared<MIPMap<T>>(rgb.width, rgb.height, texels.data(), key.trilinear, key.maxAniso, key.wrap);
  }

  std::mutex mutex_;
  std::map<MIPMapKey, std::weak_ptr<const MIPMap<T>>> cache_;
};

inline float Decode(float v, const MIPMapKey &k) {
  float x = k.scale * (k.gamma ? SrgbToLinear(v) : v);
  return k.invert ? std::max(0.f, 1 - x) : x;
}
template <>
float MIPMapCache<float>::Convert(float r, float g, float b, const MIPMapKey &k) {
  return Decode(Spectrum(r, g, b).Luminance(), k);
}
template <>
Spectrum MIPMapCache<Spectrum>::Convert(float r, float g, float b, const MIPMapKey &k) {
  return {Decode(r, k), Decode(g, k), Decode(b, k)};
}

template <typename T>
class ImageTexture : public Texture<T> {
 public:
  ImageTexture(std::unique_ptr<TextureMapping2D> m, std::shared_ptr<const MIPMap<T>> mip)
      : mapping(std::move(m)), mipmap(std::move(mip)) {}
  T Evaluate(const SurfaceInteraction &si) const override {
    Vec2f dstdx, dstdy, st = mapping->Map(si, &dstdx, &dstdy);
    return mipmap->Lookup(st, dstdx, dstdy);
  }
  std::unique_ptr<TextureMapping2D> mapping;
  std::shared_ptr<const MIPMap<T>> mipmap;
};

template <typename T>
std::shared_ptr<Texture<T>> CreateImageMap(const Transform &textureToWorld, const TextureParams &tp) {
  auto mapping = MakeMapping2D(tp, textureToWorld);
  MIPMapKey key;
  key.maxAniso = tp.GetFloat("maxanisotropy", 8.f);
  key.trilinear = tp.GetBool("trilinear", false);
  std::string wrap = tp.GetString("wrap", "repeat");
  key.wrap = ImageWrap::Repeat;
  // pbrt-v3 silently treats unknown names as "repeat"; say so.
  if (!ParseImageWrap(wrap, &key.wrap))
    tp.Warning("imagemap: wrap mode \"" + wrap + "\" unknown (expected repeat, black or clamp); using \"repeat\"");
  key.scale = tp.GetFloat("scale", 1.f);
  key.filename = tp.GetFilename("filename", "");
  key.gamma = tp.GetBool("gamma", DefaultTextureGamma(key.filename));
  key.invert = tp.GetBool("invert", false);
  key.isFloat = std::is_same_v<T, float>;
  auto mip = MIPMapCache<T>::Instance().Get(key, tp);
  return std::make_shared<ImageTexture<T>>(std::move(mapping), std::move(mip));
}

LSC_REGISTER_PLUGIN(FloatTextureRegistry, "imagemap", CreateImageMap<float>);
LSC_REGISTER_PLUGIN(SpectrumTextureRegistry, "imagemap", CreateImageMap<Spectrum>);

}  // namespace
}  // namespace lsc
