// Spectrum: an RGB triple, as in pbrt-v3's default (RGBSpectrum) build.
// Spectral inputs (blackbody, sampled spectra, .spd files) are converted to
// RGB when the scene is built (see spectrum_conversion.h).
#pragma once
#include <algorithm>
#include <cmath>

namespace lsc {

struct Spectrum {
  float r = 0, g = 0, b = 0;
  constexpr Spectrum() = default;
  constexpr explicit Spectrum(float v) : r(v), g(v), b(v) {}
  constexpr Spectrum(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
  float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
  float &operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }
  Spectrum operator+(const Spectrum &o) const { return {r + o.r, g + o.g, b + o.b}; }
  Spectrum operator-(const Spectrum &o) const { return {r - o.r, g - o.g, b - o.b}; }
  Spectrum operator*(const Spectrum &o) const { return {r * o.r, g * o.g, b * o.b}; }
  Spectrum operator/(const Spectrum &o) const {
    return {o.r != 0 ? r / o.r : 0.f, o.g != 0 ? g / o.g : 0.f, o.b != 0 ? b / o.b : 0.f};
  }
  Spectrum operator*(float s) const { return {r * s, g * s, b * s}; }
  Spectrum operator/(float s) const { float inv = 1 / s; return {r * inv, g * inv, b * inv}; }
  Spectrum operator-() const { return {-r, -g, -b}; }
  Spectrum &operator+=(const Spectrum &o) { r += o.r; g += o.g; b += o.b; return *this; }
  Spectrum &operator*=(const Spectrum &o) { r *= o.r; g *= o.g; b *= o.b; return *this; }
  Spectrum &operator*=(float s) { r *= s; g *= s; b *= s; return *this; }
  bool operator==(const Spectrum &o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Spectrum &o) const { return !(*this == o); }
  bool IsBlack() const { return r == 0 && g == 0 && b == 0; }
  bool HasNaN() const { return std::isnan(r) || std::isnan(g) || std::isnan(b); }
  float MaxComponent() const { return std::max(r, std::max(g, b)); }
  float Average() const { return (r + g + b) / 3; }
  // Rec. 709 / sRGB luminance (pbrt-v3's y()).
  float Luminance() const { return 0.212671f * r + 0.715160f * g + 0.072169f * b; }
};
inline Spectrum operator*(float s, const Spectrum &c) { return c * s; }
inline Spectrum Sqrt(const Spectrum &c) { return {std::sqrt(c.r), std::sqrt(c.g), std::sqrt(c.b)}; }
inline Spectrum Exp(const Spectrum &c) { return {std::exp(c.r), std::exp(c.g), std::exp(c.b)}; }
inline Spectrum ClampZero(const Spectrum &c) { return {std::max(0.f, c.r), std::max(0.f, c.g), std::max(0.f, c.b)}; }

}  // namespace lsc
