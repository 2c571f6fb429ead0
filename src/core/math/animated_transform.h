// AnimatedTransform: a transform that moves between two keyframes over the
// shutter interval, interpolated as pbrt-v3 does: each keyframe is split as
// M = T R S (translation, rotation by polar decomposition, the symmetric
// remainder S), then T and S are lerped element by element and R is slerped
// (the shortest way round). Linear interpolation of the matrices would
// shrink rotating objects; Embree's quaternion motion blur splits M into an
// upper-triangular scale/skew instead of pbrt's symmetric S, so it agrees
// only for S diagonal — the scene builder therefore transforms rays itself
// with this class.
//
// The parser fills one per CTM pair (SceneDescription); `start` and `end`
// are public for reading, but the decomposition is made by the constructor:
// build a new AnimatedTransform rather than assigning `start`/`end`.
// `startTime`/`endTime` (TransformTimes) may be set afterwards.
#pragma once
#include "math/transform.h"

namespace lsc {

struct Quaternion {
  Vec3f v;
  float w = 1;
  Quaternion() = default;
  Quaternion(const Vec3f &v, float w) : v(v), w(w) {}
  // The rotation part of an orthonormal upper 3x3 of t (pbrt-v3 convention:
  // ToTransform(Quaternion(t)) == t for rotations).
  explicit Quaternion(const Transform &t);
  Transform ToTransform() const;
  Quaternion operator+(const Quaternion &q) const { return {v + q.v, w + q.w}; }
  Quaternion operator-(const Quaternion &q) const { return {v - q.v, w - q.w}; }
  Quaternion operator-() const { return {-v, -w}; }
  Quaternion operator*(float f) const { return {v * f, w * f}; }
};
inline float Dot(const Quaternion &a, const Quaternion &b) { return Dot(a.v, b.v) + a.w * b.w; }
inline Quaternion Normalize(const Quaternion &q) { return q * (1 / std::sqrt(Dot(q, q))); }
// Spherical linear interpolation (nearly parallel quaternions: normalized lerp).
Quaternion Slerp(float t, const Quaternion &q1, const Quaternion &q2);

// M = Translate(T) * R * S: T the last column, R the rotation of M's upper
// 3x3 by polar decomposition (iterated averaging with the inverse
// transpose), S = R^-1 M. Matrices with a projective row are decomposed as
// if it were (0 0 0 1).
void DecomposeTransform(const Matrix4 &m, Vec3f *T, Quaternion *R, Matrix4 *S);

class AnimatedTransform {
 public:
  AnimatedTransform() = default;  // identity, not animated
  explicit AnimatedTransform(const Transform &t) : start(t), end(t) {}
  AnimatedTransform(const Transform &start, float startTime, const Transform &end, float endTime);

  bool IsAnimated() const { return start != end; }
  bool HasRotation() const { return hasRotation_; }
  // The transform at `time` (clamped to [startTime, endTime]).
  Transform Interpolate(float time) const;
  Vec3f ApplyPoint(float time, const Vec3f &p) const { return Interpolate(time).ApplyPoint(p); }
  Vec3f ApplyVector(float time, const Vec3f &v) const { return Interpolate(time).ApplyVector(v); }
  // Uses r.time.
  Ray ApplyRay(const Ray &r) const;
  // A box holding b at every time of the interval (conservative: exact when
  // there is no rotation; with rotation each corner is bounded by the
  // sphere its distance from the moving translation cannot leave).
  Bounds3f MotionBounds(const Bounds3f &b) const;

  Transform start, end;
  float startTime = 0, endTime = 1;

 private:
  Vec3f T_[2];
  Quaternion R_[2];
  Matrix4 S_[2];
  bool hasRotation_ = false;
};

}  // namespace lsc
