// pbrt-v3's "nurbs" shape: a rational B-spline patch evaluated (de Boor's
// algorithm on homogeneous points) on a fixed 30 x 30 grid over
// [u0,u1] x [v0,v1] and turned into a triangle mesh with the patch's normals
// and (u, v) as texture coordinates, as pbrt-v3 does.
#include <algorithm>

#include "geometry/shape.h"
#include "geometry/tessellation.h"

namespace lsc {
namespace {

struct H4 {
  float x = 0, y = 0, z = 0, w = 0;
};
H4 Mix(const H4 &a, const H4 &b, float alpha) {  // alpha * a + (1 - alpha) * b
  return {a.x * alpha + b.x * (1 - alpha), a.y * alpha + b.y * (1 - alpha), a.z * alpha + b.z * (1 - alpha),
          a.w * alpha + b.w * (1 - alpha)};
}

// Index of the knot span [knot[k], knot[k+1]] holding t (k in [order-1, np-1]).
int KnotSpan(const float *knot, int order, int np, float t) {
  int k = order - 1;
  while (k < np - 1 && t > knot[k + 1]) ++k;
  return k;
}

// Point on the curve given by np control points cp[i * stride], and
// optionally its (non-homogeneous) derivative.
H4 EvalCurve(int order, const float *knot, const H4 *cp, int np, int stride, float t, Vec3f *deriv) {
  int span = KnotSpan(knot, order, np, t);
  const float *kn = knot + span;
  int first = span - order + 1;
  H4 work[32];
  for (int i = 0; i < order; ++i) work[i] = cp[(first + i) * stride];
  auto ratio = [](float num, float den) { return den != 0 ? num / den : 0.f; };
  for (int i = 0; i < order - 2; ++i)
    for (int j = 0; j < order - 1 - i; ++j) {
      float alpha = ratio(kn[1 + j] - t, kn[1 + j] - kn[j + 2 - order + i]);
      work[j] = Mix(work[j], work[j + 1], alpha);
    }
  float alpha = ratio(kn[1] - t, kn[1] - kn[0]);
  H4 val = Mix(work[0], work[1], alpha);
  if (deriv) {
    float factor = ratio(float(order - 1), kn[1] - kn[0]);
    H4 d{(work[1].x - work[0].x) * factor, (work[1].y - work[0].y) * factor, (work[1].z - work[0].z) * factor,
         (work[1].w - work[0].w) * factor};
    float w2 = val.w * val.w;
    *deriv = Vec3f(d.x / val.w - val.x * d.w / w2, d.y / val.w - val.y * d.w / w2, d.z / val.w - val.z * d.w / w2);
  }
  return val;
}

Vec3f EvalSurface(const NurbsPatch &s, const std::vector<H4> &cp, float u, float v, Vec3f *dpdu, Vec3f *dpdv) {
  int uFirst = KnotSpan(s.uknots.data(), s.uorder, s.nu, u) - s.uorder + 1;
  // Isoparametric curve in u through the columns that influence u.
  std::vector<H4> row(size_t(s.nu));
  for (int i = 0; i < s.uorder; ++i)
    row[size_t(uFirst + i)] = EvalCurve(s.vorder, s.vknots.data(), &cp[size_t(uFirst + i)], s.nv, s.nu, v, nullptr);
  H4 P = EvalCurve(s.uorder, s.uknots.data(), row.data(), s.nu, 1, u, dpdu);
  int vFirst = KnotSpan(s.vknots.data(), s.vorder, s.nv, v) - s.vorder + 1;
  std::vector<H4> col(size_t(s.nv));
  for (int i = 0; i < s.vorder; ++i)
    col[size_t(vFirst + i)] =
        EvalCurve(s.uorder, s.uknots.data(), &cp[size_t(vFirst + i) * size_t(s.nu)], s.nu, 1, u, nullptr);
  (void)EvalCurve(s.vorder, s.vknots.data(), col.data(), s.nv, 1, v, dpdv);
  return Vec3f(P.x / P.w, P.y / P.w, P.z / P.w);
}

}  // namespace

bool TessellateNurbs(const NurbsPatch &s, int dice, std::vector<Vec3f> *pOut, std::vector<Vec3f> *nOut,
                     std::vector<Vec2f> *uvOut, std::vector<int> *indicesOut, std::string *error) {
  auto fail = [&](const std::string &m) { *error = m; return false; };
  if (s.nu < 1 || s.nv < 1) return fail("NURBS needs positive \"nu\" and \"nv\"");
  if (s.uorder < 2 || s.vorder < 2 || s.uorder > 32 || s.vorder > 32)
    return fail("NURBS \"uorder\"/\"vorder\" must be in [2, 32] (got " + std::to_string(s.uorder) + ", " +
                std::to_string(s.vorder) + ")");
  if (s.nu < s.uorder || s.nv < s.vorder)
    return fail("NURBS needs at least order control points in each direction (nu " + std::to_string(s.nu) +
                ", uorder " + std::to_string(s.uorder) + ", nv " + std::to_string(s.nv) + ", vorder " +
                std::to_string(s.vorder) + ")");
  if (s.uknots.size() != size_t(s.nu + s.uorder))
    return fail("Number of knots in u knot vector " + std::to_string(s.uknots.size()) +
                " doesn't match sum of number of u control points " + std::to_string(s.nu) + " and u order " +
                std::to_string(s.uorder) + ".");
  if (s.vknots.size() != size_t(s.nv + s.vorder))
    return fail("Number of knots in v knot vector " + std::to_string(s.vknots.size()) +
                " doesn't match sum of number of v control points " + std::to_string(s.nv) + " and v order " +
                std::to_string(s.vorder) + ".");
  for (size_t i = 1; i < s.uknots.size(); ++i)
    if (!(s.uknots[i] >= s.uknots[i - 1])) return fail("NURBS \"uknots\" must be non-decreasing");
  for (size_t i = 1; i < s.vknots.size(); ++i)
    if (!(s.vknots[i] >= s.vknots[i - 1])) return fail("NURBS \"vknots\" must be non-decreasing");
  if (s.Pw.size() != size_t(s.nu) * size_t(s.nv) * 4)
    return fail("NURBS shape was expecting " + std::to_string(s.nu) + "x" + std::to_string(s.nv) + "=" +
                std::to_string(s.nu * s.nv) + " control points, was given " + std::to_string(s.Pw.size() / 4));
  if (dice < 2) return fail("NURBS dicing rate must be >= 2");
  // Parameters outside the valid knot range would extrapolate; clamp them.
  float uLo = s.uknots[size_t(s.uorder - 1)], uHi = s.uknots[size_t(s.nu)];
  float vLo = s.vknots[size_t(s.vorder - 1)], vHi = s.vknots[size_t(s.nv)];
  float u0 = Clamp(s.u0, uLo, uHi), u1 = Clamp(s.u1, uLo, uHi);
  float v0 = Clamp(s.v0, vLo, vHi), v1 = Clamp(s.v1, vLo, vHi);
  std::vector<H4> cp(size_t(s.nu) * size_t(s.nv));
  for (size_t i = 0; i < cp.size(); ++i) cp[i] = {s.Pw[4 * i], s.Pw[4 * i + 1], s.Pw[4 * i + 2], s.Pw[4 * i + 3]};
  pOut->clear();
  nOut->clear();
  uvOut->clear();
  indicesOut->clear();
  for (int v = 0; v < dice; ++v)
    for (int u = 0; u < dice; ++u) {
      float uu = Lerp(float(u) / float(dice - 1), u0, u1), vv = Lerp(float(v) / float(dice - 1), v0, v1);
      Vec3f dpdu, dpdv;
      Vec3f p = EvalSurface(s, cp, uu, vv, &dpdu, &dpdv);
      Vec3f n = Cross(dpdu, dpdv);
      float l2 = LengthSquared(n);
      n = (l2 > 0 && std::isfinite(l2)) ? n / std::sqrt(l2) : Vec3f(0, 0, 0);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return fail("NURBS evaluates to a non-finite point (zero weight?) at u=" + std::to_string(uu) +
                    ", v=" + std::to_string(vv));
      pOut->push_back(p);
      nOut->push_back(n);
      uvOut->emplace_back(uu, vv);
    }
  auto vn = [dice](int u, int v) { return v * dice + u; };
  for (int v = 0; v < dice - 1; ++v)
    for (int u = 0; u < dice - 1; ++u) {
      for (int i : {vn(u, v), vn(u + 1, v), vn(u + 1, v + 1)}) indicesOut->push_back(i);
      for (int i : {vn(u, v), vn(u + 1, v + 1), vn(u, v + 1)}) indicesOut->push_back(i);
    }
  return true;
}

namespace {

ShapeBuildResult CreateNurbs(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  const ParamSet &ps = tp.params;
  NurbsPatch s;
  s.nu = tp.GetInt("nu", -1);
  if (s.nu == -1) { tp.Error("Must provide number of control points \"nu\" with NURBS shape."); return {}; }
  s.uorder = tp.GetInt("uorder", -1);
  if (s.uorder == -1) { tp.Error("Must provide u order \"uorder\" with NURBS shape."); return {}; }
  s.uknots = ps.GetFloats("uknots");
  if (s.uknots.empty()) { tp.Error("Must provide u knot vector \"uknots\" with NURBS shape."); return {}; }
  s.nv = tp.GetInt("nv", -1);
  if (s.nv == -1) { tp.Error("Must provide number of control points \"nv\" with NURBS shape."); return {}; }
  s.vorder = tp.GetInt("vorder", -1);
  if (s.vorder == -1) { tp.Error("Must provide v order \"vorder\" with NURBS shape."); return {}; }
  s.vknots = ps.GetFloats("vknots");
  if (s.vknots.empty()) { tp.Error("Must provide v knot vector \"vknots\" with NURBS shape."); return {}; }
  auto knotAt = [](const std::vector<float> &k, int i) { return i >= 0 && size_t(i) < k.size() ? k[size_t(i)] : 0.f; };
  s.u0 = tp.GetFloat("u0", knotAt(s.uknots, s.uorder - 1));
  s.u1 = tp.GetFloat("u1", knotAt(s.uknots, s.nu));
  s.v0 = tp.GetFloat("v0", knotAt(s.vknots, s.vorder - 1));
  s.v1 = tp.GetFloat("v1", knotAt(s.vknots, s.nv));
  std::vector<Vec3f> P = ps.GetPoint3s("P");
  if (!P.empty()) {
    for (auto &p : P) s.Pw.insert(s.Pw.end(), {p.x, p.y, p.z, 1.f});
  } else {
    s.Pw = ps.GetFloats("Pw");
    if (s.Pw.empty()) {
      tp.Error("Must provide control points via \"P\" or \"Pw\" parameter to NURBS shape.");
      return {};
    }
    if (s.Pw.size() % 4 != 0) {
      tp.Error("Number of \"Pw\" control points provided to NURBS shape must be multiple of four");
      return {};
    }
  }
  auto mesh = std::make_shared<TriangleMesh>();
  std::vector<Vec3f> pObj, nObj;
  std::string err;
  if (!TessellateNurbs(s, 30, &pObj, &nObj, &mesh->uv, &mesh->indices, &err)) {
    tp.Error(err);
    return {};
  }
  for (auto &p : pObj) mesh->p.push_back(o2w.ApplyPoint(p));
  for (auto &n : nObj) mesh->n.push_back(o2w.ApplyNormal(n));
  mesh->reverseOrientation = reverseOrientation;
  mesh->transformSwapsHandedness = o2w.SwapsHandedness();
  ShapeBuildResult r;
  r.mesh = std::move(mesh);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "nurbs", CreateNurbs);

}  // namespace
}  // namespace lsc
