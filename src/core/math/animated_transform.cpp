#include "math/animated_transform.h"

namespace lsc {

namespace {

using Mat3d = double[3][3];

bool Inverse3(const Mat3d a, Mat3d inv) {
  double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
  if (std::abs(det) < 1e-300) return false;
  double id = 1 / det;
  inv[0][0] = c00 * id;
  inv[1][0] = c01 * id;
  inv[2][0] = c02 * id;
  inv[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * id;
  inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * id;
  inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * id;
  inv[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * id;
  inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * id;
  inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * id;
  return true;
}

double Det3(const Mat3d a) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

}  // namespace

// ---------------------------------------------------------------- Quaternion

Quaternion::Quaternion(const Transform &t) {
  const auto &m = t.Matrix().m;
  float trace = m[0][0] + m[1][1] + m[2][2];
  if (trace > 0) {
    float s = std::sqrt(trace + 1);  // = 2w
    w = s / 2;
    s = 0.5f / s;
    v = Vec3f((m[2][1] - m[1][2]) * s, (m[0][2] - m[2][0]) * s, (m[1][0] - m[0][1]) * s);
  } else {
    // The largest diagonal element picks the best-conditioned component.
    const int nxt[3] = {1, 2, 0};
    int i = 0;
    if (m[1][1] > m[0][0]) i = 1;
    if (m[2][2] > m[i][i]) i = 2;
    int j = nxt[i], k = nxt[j];
    float s = std::sqrt((m[i][i] - (m[j][j] + m[k][k])) + 1);
    float q[3];
    q[i] = s * 0.5f;
    if (s != 0) s = 0.5f / s;
    w = (m[k][j] - m[j][k]) * s;
    q[j] = (m[j][i] + m[i][j]) * s;
    q[k] = (m[k][i] + m[i][k]) * s;
    v = Vec3f(q[0], q[1], q[2]);
  }
}

Transform Quaternion::ToTransform() const {
  float xx = v.x * v.x, yy = v.y * v.y, zz = v.z * v.z;
  float xy = v.x * v.y, xz = v.x * v.z, yz = v.y * v.z;
  float wx = v.x * w, wy = v.y * w, wz = v.z * w;
  Matrix4 m;
  m.m[0][0] = 1 - 2 * (yy + zz); m.m[0][1] = 2 * (xy - wz); m.m[0][2] = 2 * (xz + wy);
  m.m[1][0] = 2 * (xy + wz); m.m[1][1] = 1 - 2 * (xx + zz); m.m[1][2] = 2 * (yz - wx);
  m.m[2][0] = 2 * (xz - wy); m.m[2][1] = 2 * (yz + wx); m.m[2][2] = 1 - 2 * (xx + yy);
  return Transform(m, Transpose(m));  // orthonormal: the inverse is the transpose
}

Quaternion Slerp(float t, const Quaternion &q1, const Quaternion &q2) {
  float cosTheta = Dot(q1, q2);
  if (cosTheta > .9995f) return Normalize(q1 * (1 - t) + q2 * t);
  float theta = std::acos(Clamp(cosTheta, -1.f, 1.f));
  float thetap = theta * t;
  Quaternion qperp = Normalize(q2 - q1 * cosTheta);
  return q1 * std::cos(thetap) + qperp * std::sin(thetap);
}

// ---------------------------------------------------------------- decomposition

void DecomposeTransform(const Matrix4 &m, Vec3f *T, Quaternion *Rquat, Matrix4 *S) {
  *T = Vec3f(m.m[0][3], m.m[1][3], m.m[2][3]);
  Mat3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M[i][j] = m.m[i][j];
  // Polar decomposition: R_{k+1} = (R_k + R_k^-T) / 2 converges to the
  // orthogonal factor. Done in double to a tighter tolerance than pbrt-v3's
  // float loop (same limit, less residual error).
  Mat3d R, Rit, Rinv;
  std::copy(&M[0][0], &M[0][0] + 9, &R[0][0]);
  for (int iter = 0; iter < 100; ++iter) {
    if (!Inverse3(R, Rinv)) break;  // singular: keep what we have
    double norm = 0;
    for (int i = 0; i < 3; ++i) {
      double rowDiff = 0;
      for (int j = 0; j < 3; ++j) {
        Rit[i][j] = Rinv[j][i];
        double next = 0.5 * (R[i][j] + Rit[i][j]);
        rowDiff += std::abs(next - R[i][j]);
        R[i][j] = next;
      }
      norm = std::max(norm, rowDiff);
    }
    if (norm < 1e-12) break;
  }
  // A mirroring M has an improper orthogonal factor, which no quaternion
  // represents: take -R (a rotation) and fold the sign into S.
  if (Det3(R) < 0)
    for (auto &row : R)
      for (double &x : row) x = -x;
  Matrix4 Rm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Rm.m[i][j] = float(R[i][j]);
  *Rquat = Normalize(Quaternion(Transform(Rm, Transpose(Rm))));
  // S = R^T M (R orthogonal).
  Matrix4 Sm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += R[k][i] * M[k][j];
      Sm.m[i][j] = float(s);
    }
  *S = Sm;
}

// ---------------------------------------------------------------- AnimatedTransform

AnimatedTransform::AnimatedTransform(const Transform &start, float startTime, const Transform &end, float endTime)
    : start(start), end(end), startTime(startTime), endTime(endTime) {
  if (!IsAnimated()) return;
  DecomposeTransform(start.Matrix(), &T_[0], &R_[0], &S_[0]);
  DecomposeTransform(end.Matrix(), &T_[1], &R_[1], &S_[1]);
  if (Dot(R_[0], R_[1]) < 0) R_[1] = -R_[1];  // the shortest way round
  hasRotation_ = Dot(R_[0], R_[1]) < 0.9995f;
}

Transform AnimatedTransform::Interpolate(float time) const {
  if (!IsAnimated() || !(time > startTime)) return start;
  if (time >= endTime) return end;
  float dt = (time - startTime) / (endTime - startTime);
  Vec3f trans = T_[0] * (1 - dt) + T_[1] * dt;
  Quaternion rot = Slerp(dt, R_[0], R_[1]);
  Matrix4 scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale.m[i][j] = Lerp(dt, S_[0].m[i][j], S_[1].m[i][j]);
  return Translate(trans) * rot.ToTransform() * Transform(scale);
}

Ray AnimatedTransform::ApplyRay(const Ray &r) const {
  if (!IsAnimated()) return start.ApplyRay(r);
  return Interpolate(r.time).ApplyRay(r);
}

Bounds3f AnimatedTransform::MotionBounds(const Bounds3f &b) const {
  if (b.Empty()) return b;
  if (!IsAnimated()) return start.ApplyBounds(b);
  Bounds3f out = start.ApplyBounds(b);
  out.Expand(end.ApplyBounds(b));
  if (!hasRotation_) return out;  // every corner moves on a straight line
  // p(t) = T(t) + R(t) S(t) c with |R(t) S(t) c| = |S(t) c| <= max over
  // the keyframes (S(t) c is linear in t): each corner stays within that
  // radius of the translation, which moves on a straight line.
  float radius = 0;
  for (int i = 0; i < 8; ++i) {
    Vec3f c((i & 1) ? b.pMax.x : b.pMin.x, (i & 2) ? b.pMax.y : b.pMin.y, (i & 4) ? b.pMax.z : b.pMin.z);
    for (int k = 0; k < 2; ++k) radius = std::max(radius, Length(Transform(S_[k]).ApplyVector(c)));
  }
  Vec3f r(radius, radius, radius);
  for (int k = 0; k < 2; ++k) {
    out.Expand(T_[k] - r);
    out.Expand(T_[k] + r);
  }
  return out;
}

}  // namespace lsc
