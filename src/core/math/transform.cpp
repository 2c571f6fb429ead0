#include "math/transform.h"

#include <cstring>

namespace lsc {

bool Matrix4::operator==(const Matrix4 &o) const {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (m[i][j] != o.m[i][j]) return false;
  return true;
}

bool Matrix4::IsIdentity() const { return *this == Matrix4(); }

Matrix4 Mul(const Matrix4 &a, const Matrix4 &b) {
  Matrix4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j] +
                  a.m[i][3] * b.m[3][j];
  return r;
}

Matrix4 Transpose(const Matrix4 &a) {
  Matrix4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r.m[i][j] = a.m[j][i];
  return r;
}

// Gauss-Jordan elimination with full pivoting, in double precision.
bool Inverse(const Matrix4 &a, Matrix4 *inv) {
  double m[4][8];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      m[i][j] = a.m[i][j];
      m[i][j + 4] = (i == j) ? 1.0 : 0.0;
    }
  for (int c = 0; c < 4; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    if (std::abs(m[pivot][c]) < 1e-30) return false;
    if (pivot != c)
      for (int j = 0; j < 8; ++j) std::swap(m[c][j], m[pivot][j]);
    double invP = 1.0 / m[c][c];
    for (int j = 0; j < 8; ++j) m[c][j] *= invP;
    for (int r = 0; r < 4; ++r) {
      if (r == c || m[r][c] == 0.0) continue;
      double f = m[r][c];
      for (int j = 0; j < 8; ++j) m[r][j] -= f * m[c][j];
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) inv->m[i][j] = float(m[i][j + 4]);
  return true;
}

Transform::Transform(const Matrix4 &m) : m_(m) {
  if (!Inverse(m, &mInv_)) {
    // A singular CTM is legal in a scene file (e.g. Scale 0 1 1); rays never
    // need its inverse in a way that matters, so keep NaN-free identity.
    mInv_ = Matrix4();
  }
}

Transform Transform::operator*(const Transform &o) const { return Transform(Mul(m_, o.m_), Mul(o.mInv_, mInv_)); }

Bounds3f Transform::ApplyBounds(const Bounds3f &b) const {
  Bounds3f out;
  for (int i = 0; i < 8; ++i)
    out.Expand(ApplyPoint(Vec3f((i & 1) ? b.pMax.x : b.pMin.x, (i & 2) ? b.pMax.y : b.pMin.y,
                                (i & 4) ? b.pMax.z : b.pMin.z)));
  return out;
}

bool Transform::SwapsHandedness() const {
  const auto &m = m_.m;
  float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
              m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
              m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  return det < 0;
}

Transform Translate(const Vec3f &d) {
  Matrix4 m, mi;
  m.m[0][3] = d.x; m.m[1][3] = d.y; m.m[2][3] = d.z;
  mi.m[0][3] = -d.x; mi.m[1][3] = -d.y; mi.m[2][3] = -d.z;
  return Transform(m, mi);
}

Transform Scale(float x, float y, float z) {
  Matrix4 m;
  m.m[0][0] = x; m.m[1][1] = y; m.m[2][2] = z;
  return Transform(m);
}

Transform RotateX(float theta) { return Rotate(theta, Vec3f(1, 0, 0)); }
Transform RotateY(float theta) { return Rotate(theta, Vec3f(0, 1, 0)); }
Transform RotateZ(float theta) { return Rotate(theta, Vec3f(0, 0, 1)); }

Transform Rotate(float theta, const Vec3f &axis) {
  Vec3f a = Normalize(axis);
  float s = std::sin(Radians(theta)), c = std::cos(Radians(theta));
  Matrix4 m;
  m.m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
  m.m[0][1] = a.x * a.y * (1 - c) - a.z * s;
  m.m[0][2] = a.x * a.z * (1 - c) + a.y * s;
  m.m[1][0] = a.x * a.y * (1 - c) + a.z * s;
  m.m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
  m.m[1][2] = a.y * a.z * (1 - c) - a.x * s;
  m.m[2][0] = a.x * a.z * (1 - c) - a.y * s;
  m.m[2][1] = a.y * a.z * (1 - c) + a.x * s;
  m.m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
  return Transform(m, Transpose(m));
}

bool LookAt(const Vec3f &pos, const Vec3f &look, const Vec3f &up, Transform *result) {
  Matrix4 camToWorld;
  camToWorld.m[0][3] = pos.x; camToWorld.m[1][3] = pos.y; camToWorld.m[2][3] = pos.z;
  Vec3f dir = look - pos;
  if (LengthSquared(dir) == 0 || LengthSquared(up) == 0) { *result = Transform(); return false; }
  dir = Normalize(dir);
  Vec3f right = Cross(Normalize(up), dir);
  if (Length(right) == 0) { *result = Transform(); return false; }
  right = Normalize(right);
  Vec3f newUp = Cross(dir, right);
  camToWorld.m[0][0] = right.x; camToWorld.m[1][0] = right.y; camToWorld.m[2][0] = right.z;
  camToWorld.m[0][1] = newUp.x; camToWorld.m[1][1] = newUp.y; camToWorld.m[2][1] = newUp.z;
  camToWorld.m[0][2] = dir.x; camToWorld.m[1][2] = dir.y; camToWorld.m[2][2] = dir.z;
  Matrix4 worldToCam;
  Inverse(camToWorld, &worldToCam);
  *result = Transform(worldToCam, camToWorld);
  return true;
}

Transform Orthographic(float zNear, float zFar) {
  return Scale(1, 1, 1 / (zFar - zNear)) * Translate(Vec3f(0, 0, -zNear));
}

Transform Perspective(float fov, float n, float f) {
  Matrix4 persp;
  persp.m[2][2] = f / (f - n);
  persp.m[2][3] = -f * n / (f - n);
  persp.m[3][2] = 1;
  persp.m[3][3] = 0;
  float invTan = 1 / std::tan(Radians(fov) / 2);
  return Scale(invTan, invTan, 1) * Transform(persp);
}

}  // namespace lsc
