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

  // Inline: every ray, hit and light sample goes through these (they were
  // 3-5 % of the SamplerIntegrator scenes' profiles as calls).
  Vec3f ApplyPoint(const Vec3f &p) const {
    const auto &m = m_.m;
    float x = m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3];
    float y = m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3];
    float z = m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3];
    float w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
    if (w == 1) return {x, y, z};
    return Vec3f(x, y, z) / w;
  }
  Vec3f ApplyVector(const Vec3f &v) const {
    const auto &m = m_.m;
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  Vec3f ApplyNormal(const Vec3f &n) const {  // uses the inverse transpose
    const auto &mi = mInv_.m;
    return {mi[0][0] * n.x + mi[1][0] * n.y + mi[2][0] * n.z, mi[0][1] * n.x + mi[1][1] * n.y + mi[2][1] * n.z,
            mi[0][2] * n.x + mi[1][2] * n.y + mi[2][2] * n.z};
  }
  Ray ApplyRay(const Ray &r) const {
    Ray out = r;
    out.o = ApplyPoint(r.o);
    out.d = ApplyVector(r.d);
    return out;
  }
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
