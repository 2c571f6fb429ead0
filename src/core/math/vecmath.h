// Small fixed-size vector types used everywhere. One 3-vector type serves
// points, vectors and normals; Transform has separate apply functions for
// each because they transform differently.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace lsc {

inline constexpr float Pi = 3.14159265358979323846f;
inline constexpr float InvPi = 0.31830988618379067154f;
inline constexpr float Inv2Pi = 0.15915494309189533577f;
inline constexpr float Inv4Pi = 0.07957747154594766788f;
inline constexpr float PiOver2 = 1.57079632679489661923f;
inline constexpr float PiOver4 = 0.78539816339744830961f;

inline float Radians(float deg) { return (Pi / 180.f) * deg; }
inline float Degrees(float rad) { return (180.f / Pi) * rad; }
template <typename T> inline T Clamp(T v, T lo, T hi) { return v < lo ? lo : (v > hi ? hi : v); }
inline float Lerp(float t, float a, float b) { return (1 - t) * a + t * b; }

struct Vec2f {
  float x = 0, y = 0;
  constexpr Vec2f() = default;
  constexpr Vec2f(float x_, float y_) : x(x_), y(y_) {}
  float operator[](int i) const { return i == 0 ? x : y; }
  float &operator[](int i) { return i == 0 ? x : y; }
  Vec2f operator+(Vec2f o) const { return {x + o.x, y + o.y}; }
  Vec2f operator-(Vec2f o) const { return {x - o.x, y - o.y}; }
  Vec2f operator*(float s) const { return {x * s, y * s}; }
};

struct Vec3f {
  float x = 0, y = 0, z = 0;
  constexpr Vec3f() = default;
  constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  float &operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  Vec3f operator+(const Vec3f &o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3f operator-(const Vec3f &o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3f operator-() const { return {-x, -y, -z}; }
  Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
  Vec3f operator/(float s) const { float inv = 1 / s; return {x * inv, y * inv, z * inv}; }
  Vec3f &operator+=(const Vec3f &o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3f &operator-=(const Vec3f &o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3f &operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
  bool operator==(const Vec3f &o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const Vec3f &o) const { return !(*this == o); }
};
inline Vec3f operator*(float s, const Vec3f &v) { return v * s; }
inline float Dot(const Vec3f &a, const Vec3f &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float AbsDot(const Vec3f &a, const Vec3f &b) { return std::abs(Dot(a, b)); }
inline Vec3f Cross(const Vec3f &a, const Vec3f &b) {
  // Computed in double: the float version cancels catastrophically for
  // nearly parallel vectors (pbrt-v3 does the same).
  double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
  return {float(ay * bz - az * by), float(az * bx - ax * bz), float(ax * by - ay * bx)};
}
inline float LengthSquared(const Vec3f &v) { return Dot(v, v); }
inline float Length(const Vec3f &v) { return std::sqrt(Dot(v, v)); }
inline Vec3f Normalize(const Vec3f &v) { return v / Length(v); }
inline float Distance(const Vec3f &a, const Vec3f &b) { return Length(a - b); }
inline float DistanceSquared(const Vec3f &a, const Vec3f &b) { return LengthSquared(a - b); }
inline Vec3f Abs(const Vec3f &v) { return {std::abs(v.x), std::abs(v.y), std::abs(v.z)}; }
inline Vec3f Min(const Vec3f &a, const Vec3f &b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
inline Vec3f Max(const Vec3f &a, const Vec3f &b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
inline Vec3f FaceForward(const Vec3f &n, const Vec3f &v) { return Dot(n, v) < 0.f ? -n : n; }
// Builds an orthonormal basis (v2, v3) around the unit vector v1
// (Duff et al. 2017, branchless).
inline void CoordinateSystem(const Vec3f &v1, Vec3f *v2, Vec3f *v3) {
  float sign = std::copysign(1.f, v1.z);
  float a = -1.f / (sign + v1.z), b = v1.x * v1.y * a;
  *v2 = Vec3f(1 + sign * v1.x * v1.x * a, sign * b, -sign * v1.x);
  *v3 = Vec3f(b, sign + v1.y * v1.y * a, -v1.y);
}

struct Bounds3f {
  Vec3f pMin{INFINITY, INFINITY, INFINITY}, pMax{-INFINITY, -INFINITY, -INFINITY};
  void Expand(const Vec3f &p) { pMin = Min(pMin, p); pMax = Max(pMax, p); }
  void Expand(const Bounds3f &b) { pMin = Min(pMin, b.pMin); pMax = Max(pMax, b.pMax); }
  bool Empty() const { return pMin.x > pMax.x || pMin.y > pMax.y || pMin.z > pMax.z; }
  Vec3f Diagonal() const { return pMax - pMin; }
  Vec3f Center() const { return (pMin + pMax) * 0.5f; }
};

struct Ray {
  Vec3f o, d;
  float tMax = INFINITY;
  float time = 0;
  const struct Medium *medium = nullptr;
  Ray() = default;
  Ray(const Vec3f &o_, const Vec3f &d_, float tMax_ = INFINITY, float time_ = 0.f,
      const Medium *m = nullptr)
      : o(o_), d(d_), tMax(tMax_), time(time_), medium(m) {}
  Vec3f operator()(float t) const { return o + d * t; }
};

}  // namespace lsc
