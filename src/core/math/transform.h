// 4x4 affine/projective transforms, as pbrt-v3 composes them for the scene
// file's CTM (left-handed conventions: LookAt builds a left-handed frame).
#pragma once
#include "math/vecmath.h"

namespace lsc {

struct Matrix4 {
  float m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  Matrix4() = default;
  explicit Matrix4(const float v[16]) {
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = v[i];
  }
  bool operator==(const Matrix4 &o) const;
  bool operator!=(const Matrix4 &o) const { return !(*this == o); }
  bool IsIdentity() const;
  friend Matrix4 Mul(const Matrix4 &a, const Matrix4 &b);
  friend Matrix4 Transpose(const Matrix4 &a);
  // Returns false when the matrix is singular (inverse left unchanged).
  friend bool Inverse(const Matrix4 &a, Matrix4 *inv);
};
Matrix4 Mul(const Matrix4 &a, const Matrix4 &b);
Matrix4 Transpose(const Matrix4 &a);
bool Inverse(const Matrix4 &a, Matrix4 *inv);

class Transform {
 public:
  Transform() = default;
  explicit Transform(const Matrix4 &m);  // computes the inverse (identity-safe if singular)
  Transform(const Matrix4 &m, const Matrix4 &mInv) : m_(m), mInv_(mInv) {}
  const Matrix4 &Matrix() const { return m_; }
  const Matrix4 &InverseMatrix() const { return mInv_; }
  bool IsIdentity() const { return m_.IsIdentity(); }
  bool operator==(const Transform &o) const { return m_ == o.m_; }
  bool operator!=(const Transform &o) const { return m_ != o.m_; }
  Transform operator*(const Transform &o) const;

  Vec3f ApplyPoint(const Vec3f &p) const;
  Vec3f ApplyVector(const Vec3f &v) const;
  Vec3f ApplyNormal(const Vec3f &n) const;  // uses the inverse transpose
  Ray ApplyRay(const Ray &r) const;
  Bounds3f ApplyBounds(const Bounds3f &b) const;
  // True when the transform flips handedness (negative determinant of the
  // upper 3x3): triangle and quadric normals flip, as in pbrt-v3.
  bool SwapsHandedness() const;

  friend Transform Inverse(const Transform &t) { return Transform(t.mInv_, t.m_); }
  friend Transform Transpose(const Transform &t) {
    return Transform(Transpose(t.m_), Transpose(t.mInv_));
  }

 private:
  Matrix4 m_, mInv_;
};

Transform Translate(const Vec3f &delta);
Transform Scale(float x, float y, float z);
Transform RotateX(float thetaDeg);
Transform RotateY(float thetaDeg);
Transform RotateZ(float thetaDeg);
Transform Rotate(float thetaDeg, const Vec3f &axis);
// pbrt-v3's LookAt returns the world-to-camera transform.
// Returns false (and identity) when up and the view direction are parallel.
bool LookAt(const Vec3f &pos, const Vec3f &look, const Vec3f &up, Transform *result);
Transform Orthographic(float zNear, float zFar);
Transform Perspective(float fovDeg, float zNear, float zFar);

}  // namespace lsc
