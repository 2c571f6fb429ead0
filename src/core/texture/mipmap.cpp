#include "texture/mipmap.h"

#include "image/image_io.h"
#include "util/memory_limit.h"

#include <string>

namespace lsc {

bool ParseImageWrap(const std::string &name, ImageWrap *wrap) {
  if (name == "repeat") *wrap = ImageWrap::Repeat;
  else if (name == "black") *wrap = ImageWrap::Black;
  else if (name == "clamp") *wrap = ImageWrap::Clamp;
  else return false;
  return true;
}

namespace {

inline float ClampNonNegative(float v) { return std::max(v, 0.f); }
inline Spectrum ClampNonNegative(const Spectrum &v) { return ClampZero(v); }

inline bool IsPowerOf2(int v) { return v > 0 && (v & (v - 1)) == 0; }
inline int RoundUpPow2(int v) {
  int p = 1;
  while (p < v) p <<= 1;
  return p;
}
inline int Log2Int(int v) {
  int l = 0;
  while (v > 1) { v >>= 1; ++l; }
  return l;
}
inline int Mod(int a, int b) {
  int r = a % b;
  return r < 0 ? r + b : r;
}

// Lanczos-windowed sinc with tau = 2 (pbrt-v3's Lanczos()).
float Lanczos(float x, float tau = 2) {
  x = std::abs(x);
  if (x < 1e-5f) return 1;
  if (x > 1.f) return 0;
  x *= Pi;
  float s = std::sin(x * tau) / (x * tau);
  float lanczos = std::sin(x) / x;
  return s * lanczos;
}

struct ResampleWeight {
  int firstTexel;
  float weight[4];
};

std::vector<ResampleWeight> ResampleWeights(int oldRes, int newRes) {
  std::vector<ResampleWeight> wt(static_cast<size_t>(newRes));
  const float filterWidth = 2.f;
  for (int i = 0; i < newRes; ++i) {
    float center = (float(i) + .5f) * float(oldRes) / float(newRes);
    ResampleWeight &w = wt[size_t(i)];
    w.firstTexel = int(std::floor((center - filterWidth) + 0.5f));
    float sum = 0;
    for (int j = 0; j < 4; ++j) {
      float pos = float(w.firstTexel + j) + .5f;
      w.weight[j] = Lanczos((pos - center) / filterWidth);
      sum += w.weight[j];
    }
    for (float &v : w.weight) v /= sum;
  }
  return wt;
}

// Gaussian falloff exp(-2 r^2) - exp(-2) over r^2 in [0, 1], 128 entries.
struct EWAWeights {
  static constexpr int Size = 128;
  float lut[Size];
  EWAWeights() {
    for (int i = 0; i < Size; ++i) {
      float r2 = float(i) / float(Size - 1);
      lut[i] = std::exp(-2.f * r2) - std::exp(-2.f);
    }
  }
};
const EWAWeights &WeightTable() {
  static const EWAWeights table;
  return table;
}

inline float Length2(Vec2f v) { return v.x * v.x + v.y * v.y; }

}  // namespace

size_t MIPMapBuildBytes(int width, int height, int channels, size_t texelBytes) {
  const size_t w = size_t(std::max(width, 1)), h = size_t(std::max(height, 1));
  const size_t w2 = size_t(RoundUpPow2(int(std::min<size_t>(w, 1 << 30)))),
               h2 = size_t(RoundUpPow2(int(std::min<size_t>(h, 1 << 30))));
  const size_t decoded = w * h * size_t(std::max(channels, 3)) * sizeof(float);
  const size_t texels = w * h * texelBytes;
  const size_t pyramid = w2 * h2 * texelBytes / 3 * 4 + w2 * h * texelBytes;
  return decoded + texels + pyramid;
}

bool CheckMIPMapFits(const std::string &path, size_t texelBytes, std::string *why) {
  int w = 0, h = 0, c = 0;
  std::string err;
  if (!ReadImageSize(path, &w, &h, &c, &err)) return true;  // the reader will say what is wrong
  if (CheckFitsInMemory(MIPMapBuildBytes(w, h, c, texelBytes),
                        "the " + std::to_string(w) + "x" + std::to_string(h) + " image's MIP map", why))
    return true;
  *why = path + ": " + *why;
  return false;
}

template <typename T>
MIPMap<T>::MIPMap(int width, int height, const T *data, bool doTrilinear, float maxAnisotropy, ImageWrap wrap)
    : doTrilinear_(doTrilinear), maxAnisotropy_(maxAnisotropy), wrap_(wrap) {
  width = std::max(width, 1);
  height = std::max(height, 1);
  Level base;
  if (!IsPowerOf2(width) || !IsPowerOf2(height)) {
    int w2 = RoundUpPow2(width), h2 = RoundUpPow2(height);
    // Resample in s, then in t, with the wrap mode deciding what lies
    // beyond the edges (Black: nothing).
    std::vector<ResampleWeight> sW = ResampleWeights(width, w2), tW = ResampleWeights(height, h2);
    std::vector<T> zoomS(size_t(w2) * size_t(height), T(0.f));
    for (int t = 0; t < height; ++t)
      for (int s = 0; s < w2; ++s) {
        T v(0.f);
        for (int j = 0; j < 4; ++j) {
          int os = sW[size_t(s)].firstTexel + j;
          if (wrap == ImageWrap::Repeat) os = Mod(os, width);
          else if (wrap == ImageWrap::Clamp) os = Clamp(os, 0, width - 1);
          if (os >= 0 && os < width) v = v + sW[size_t(s)].weight[j] * data[size_t(t) * size_t(width) + size_t(os)];
        }
        zoomS[size_t(t) * size_t(w2) + size_t(s)] = v;
      }
    base.texels.assign(size_t(w2) * size_t(h2), T(0.f));
    for (int s = 0; s < w2; ++s)
      for (int t = 0; t < h2; ++t) {
        T v(0.f);
        for (int j = 0; j < 4; ++j) {
          int ot = tW[size_t(t)].firstTexel + j;
          if (wrap == ImageWrap::Repeat) ot = Mod(ot, height);
          else if (wrap == ImageWrap::Clamp) ot = Clamp(ot, 0, height - 1);
          if (ot >= 0 && ot < height) v = v + tW[size_t(t)].weight[j] * zoomS[size_t(ot) * size_t(w2) + size_t(s)];
        }
        base.texels[size_t(t) * size_t(w2) + size_t(s)] = ClampNonNegative(v);
      }
    width = w2;
    height = h2;
  } else {
    base.texels.assign(data, data + size_t(width) * size_t(height));
  }
  base.width = width;
  base.height = height;
  int nLevels = 1 + Log2Int(std::max(width, height));
  levels_.reserve(size_t(nLevels));
  levels_.push_back(std::move(base));
  for (int i = 1; i < nLevels; ++i) {
    Level l;
    l.width = std::max(1, levels_[size_t(i - 1)].width / 2);
    l.height = std::max(1, levels_[size_t(i - 1)].height / 2);
    l.texels.resize(size_t(l.width) * size_t(l.height));
    levels_.push_back(std::move(l));
    Level &cur = levels_.back();
    // Box-filter 2x2 texels of the finer level (through Texel: the wrap mode
    // supplies the missing row/column of a non-square pyramid's last levels).
    for (int t = 0; t < cur.height; ++t)
      for (int s = 0; s < cur.width; ++s)
        cur.texels[size_t(t) * size_t(cur.width) + size_t(s)] =
            .25f * (Texel(i - 1, 2 * s, 2 * t) + Texel(i - 1, 2 * s + 1, 2 * t) + Texel(i - 1, 2 * s, 2 * t + 1) +
                    Texel(i - 1, 2 * s + 1, 2 * t + 1));
  }
}

template <typename T>
T MIPMap<T>::Texel(int level, int s, int t) const {
  const Level &l = levels_[size_t(level)];
  switch (wrap_) {
    case ImageWrap::Repeat:
      s = Mod(s, l.width);
      t = Mod(t, l.height);
      break;
    case ImageWrap::Clamp:
      s = Clamp(s, 0, l.width - 1);
      t = Clamp(t, 0, l.height - 1);
      break;
    case ImageWrap::Black:
      if (s < 0 || s >= l.width || t < 0 || t >= l.height) return T(0.f);
      break;
  }
  return l.texels[size_t(t) * size_t(l.width) + size_t(s)];
}

// Texel coordinates of huge or non-finite (s, t) would overflow int; they
// are folded into a sane range first (the result is still a texel value).
static inline float SaneCoordinate(float v) {
  if (!std::isfinite(v)) return 0.f;
  return Clamp(v, -1e6f, 1e6f);
}

template <typename T>
T MIPMap<T>::Bilerp(int level, Vec2f st) const {
  level = Clamp(level, 0, Levels() - 1);
  const Level &l = levels_[size_t(level)];
  float s = SaneCoordinate(st.x) * float(l.width) - 0.5f;
  float t = SaneCoordinate(st.y) * float(l.height) - 0.5f;
  int s0 = int(std::floor(s)), t0 = int(std::floor(t));
  float ds = s - float(s0), dt = t - float(t0);
  // Away from the border the four texels need no wrap mode (Texel's Mod is
  // two integer divisions each): read them directly, the same values.
  if (s0 >= 0 && t0 >= 0 && s0 + 1 < l.width && t0 + 1 < l.height) {
    const T *row0 = &l.texels[size_t(t0) * size_t(l.width) + size_t(s0)], *row1 = row0 + l.width;
    return (1 - ds) * (1 - dt) * row0[0] + (1 - ds) * dt * row1[0] + ds * (1 - dt) * row0[1] + ds * dt * row1[1];
  }
  return (1 - ds) * (1 - dt) * Texel(level, s0, t0) + (1 - ds) * dt * Texel(level, s0, t0 + 1) +
         ds * (1 - dt) * Texel(level, s0 + 1, t0) + ds * dt * Texel(level, s0 + 1, t0 + 1);
}

template <typename T>
T MIPMap<T>::Lookup(Vec2f st, float width) const {
  if (width <= 0) return Bilerp(0, st);  // what the level below gives (no log2)
  float level = float(Levels() - 1) + std::log2(std::max(width, 1e-8f));
  if (!(level >= 0)) return Bilerp(0, st);  // also NaN widths
  if (level >= float(Levels() - 1)) return Texel(Levels() - 1, 0, 0);
  int iLevel = int(std::floor(level));
  float delta = level - float(iLevel);
  return (1 - delta) * Bilerp(iLevel, st) + delta * Bilerp(iLevel + 1, st);
}

template <typename T>
T MIPMap<T>::Lookup(Vec2f st, Vec2f dst0, Vec2f dst1) const {
  if (doTrilinear_) {
    float width = std::max(std::max(std::abs(dst0.x), std::abs(dst0.y)), std::max(std::abs(dst1.x), std::abs(dst1.y)));
    return Lookup(st, 2 * width);
  }
  if (Length2(dst0) < Length2(dst1)) std::swap(dst0, dst1);
  float majorLength = std::sqrt(Length2(dst0)), minorLength = std::sqrt(Length2(dst1));
  if (!std::isfinite(majorLength) || !std::isfinite(minorLength)) return Bilerp(0, st);
  // Clamp the ellipse's eccentricity (bounds the number of texels visited).
  if (minorLength * maxAnisotropy_ < majorLength && minorLength > 0) {
    float scale = majorLength / (minorLength * maxAnisotropy_);
    dst1 = dst1 * scale;
    minorLength *= scale;
  }
  if (minorLength == 0) return Bilerp(0, st);
  float lod = std::max(0.f, float(Levels() - 1) + std::log2(minorLength));
  int ilod = int(std::floor(lod));
  float d = lod - float(ilod);
  return (1 - d) * EWA(ilod, st, dst0, dst1) + d * EWA(ilod + 1, st, dst0, dst1);
}

template <typename T>
T MIPMap<T>::EWA(int level, Vec2f st, Vec2f dst0, Vec2f dst1) const {
  if (level >= Levels()) return Texel(Levels() - 1, 0, 0);
  const Level &l = levels_[size_t(level)];
  const Vec2f stOrig = st;
  float w = float(l.width), h = float(l.height);
  st.x = SaneCoordinate(st.x) * w - 0.5f;
  st.y = SaneCoordinate(st.y) * h - 0.5f;
  dst0.x *= w; dst0.y *= h;
  dst1.x *= w; dst1.y *= h;
  // Implicit ellipse A s^2 + B s t + C t^2 = F, normalised to F = 1.
  float A = dst0.y * dst0.y + dst1.y * dst1.y + 1;
  float B = -2 * (dst0.x * dst0.y + dst1.x * dst1.y);
  float C = dst0.x * dst0.x + dst1.x * dst1.x + 1;
  float invF = 1 / (A * C - B * B * 0.25f);
  A *= invF;
  B *= invF;
  C *= invF;
  float det = -B * B + 4 * A * C;
  float invDet = 1 / det;
  float uSqrt = std::sqrt(det * C), vSqrt = std::sqrt(A * det);
  float fs0 = std::ceil(st.x - 2 * invDet * uSqrt), fs1 = std::floor(st.x + 2 * invDet * uSqrt);
  float ft0 = std::ceil(st.y - 2 * invDet * vSqrt), ft1 = std::floor(st.y + 2 * invDet * vSqrt);
  // With the anisotropy clamp and the level choice the box spans a few
  // dozen texels; anything else is a degenerate footprint.
  if (!std::isfinite(fs0 + fs1 + ft0 + ft1) || fs1 - fs0 > 4096 || ft1 - ft0 > 4096) return Bilerp(level, stOrig);
  int s0 = int(fs0), s1 = int(fs1), t0 = int(ft0), t1 = int(ft1);
  const EWAWeights &wt = WeightTable();
  T sum(0.f);
  float sumWts = 0;
  for (int it = t0; it <= t1; ++it) {
    float tt = float(it) - st.y;
    for (int is = s0; is <= s1; ++is) {
      float ss = float(is) - st.x;
      float r2 = A * ss * ss + B * ss * tt + C * tt * tt;
      if (r2 < 1) {
        int index = std::min(int(r2 * EWAWeights::Size), EWAWeights::Size - 1);
        float weight = wt.lut[index];
        sum = sum + Texel(level, is, it) * weight;
        sumWts += weight;
      }
    }
  }
  if (sumWts <= 0) return Bilerp(level, stOrig);
  return sum * (1 / sumWts);
}

template class MIPMap<float>;
template class MIPMap<Spectrum>;

}  // namespace lsc
