// pbrt-v3's MIPMap: an image pyramid with trilinear and EWA (elliptically
// weighted average) filtering, same resampling, level selection, wrap modes
// and Gaussian weight table, so image textures filter as pbrt-v3's do.
//
// Texel (s, t) = (0, 0) is the first texel in memory; the image-texture code
// flips rows so that t = 0 is the BOTTOM row of the file, as pbrt-v3.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "math/vecmath.h"
#include "spectrum/spectrum.h"

namespace lsc {

enum class ImageWrap { Repeat, Black, Clamp };

// Parses pbrt-v3's "wrap" values; false for an unknown name.
bool ParseImageWrap(const std::string &name, ImageWrap *wrap);

template <typename T>
class MIPMap {
 public:
  // data: width*height texels, row-major. A size that is not a power of two
  // is resampled up to the next power of two with a Lanczos filter (negative
  // lobes clamped to zero), as pbrt-v3 does.
  MIPMap(int width, int height, const T *data, bool doTrilinear = false, float maxAnisotropy = 8.f,
         ImageWrap wrap = ImageWrap::Repeat);

  int Width() const { return levels_[0].width; }
  int Height() const { return levels_[0].height; }
  int Levels() const { return int(levels_.size()); }
  int LevelWidth(int level) const { return levels_[size_t(level)].width; }
  int LevelHeight(int level) const { return levels_[size_t(level)].height; }
  // One texel with the wrap mode applied to out-of-range coordinates.
  T Texel(int level, int s, int t) const;

  // Prefetches the texels Bilerp(level, (s, t)) reads for every s in
  // [s0, s1] (a hint: the values do not change; coordinates outside the
  // image or ranges wider than 64 texels prefetch nothing). Always inlined:
  // GCC finds a function of nothing but prefetches free of side effects and
  // deletes its calls.
  __attribute__((always_inline)) void PrefetchBilerp(int level, float s0, float s1, float t) const {
    const Level &l = levels_[size_t(level)];
    const float fs0 = s0 * float(l.width) - 0.5f, fs1 = s1 * float(l.width) - 0.5f, ft = t * float(l.height) - 0.5f;
    if (!(fs0 >= 0 && fs1 >= fs0 && fs1 - fs0 < 64 && ft >= 0)) return;
    const int i0 = int(fs0), i1 = int(fs1) + 1, j = int(ft);
    if (i1 >= l.width || j + 1 >= l.height) return;
    for (int r = j; r <= j + 1; ++r) {
      const char *p0 = reinterpret_cast<const char *>(&l.texels[size_t(r) * size_t(l.width) + size_t(i0)]);
      const char *p1 = reinterpret_cast<const char *>(&l.texels[size_t(r) * size_t(l.width) + size_t(i1)] + 1) - 1;
      for (const char *p = p0; p < p1; p += 64) __builtin_prefetch(p);
      __builtin_prefetch(p1);
    }
  }
  // Isotropic (trilinear) lookup with a filter width in [0,1]^2 units.
  T Lookup(Vec2f st, float width = 0.f) const;
  // Anisotropic lookup from the screen-space derivatives of (s, t): EWA,
  // or trilinear with width 2 * max |derivative| when doTrilinear.
  T Lookup(Vec2f st, Vec2f dst0, Vec2f dst1) const;

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<T> texels;
  };
  T Bilerp(int level, Vec2f st) const;  // pbrt-v3's "triangle" filter
  T EWA(int level, Vec2f st, Vec2f dst0, Vec2f dst1) const;

  bool doTrilinear_;
  float maxAnisotropy_;
  ImageWrap wrap_;
  std::vector<Level> levels_;
};

// Memory a MIPMap of a width x height image with texels of texelBytes
// takes while it is built: the power-of-two resampled base level, its
// pyramid (4/3 of it) and the resampling buffer; plus, for the caller that
// reads the image, the decoded float image and the texel copy.
size_t MIPMapBuildBytes(int width, int height, int channels, size_t texelBytes);
// Checks, from the image file's header only, that the MIPMap (or light map)
// built from it fits in memory. False with *why when it does not; true when
// it fits or the size cannot be told without decoding (the decoder checks).
bool CheckMIPMapFits(const std::string &path, size_t texelBytes, std::string *why);

extern template class MIPMap<float>;
extern template class MIPMap<Spectrum>;

}  // namespace lsc
