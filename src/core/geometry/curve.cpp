// pbrt-v3's "curve" shape: cubic Bezier segments (bezier or uniform b-spline
// input, degree 2 or 3, converted to cubic Bezier), each split into
// 2^splitdepth pieces, intersected by recursive subdivision in a coordinate
// system whose z axis is the ray ("flat" = ray-facing ribbon, "cylinder" = the
// same ribbon with a cylinder-like normal, "ribbon" = oriented by normals
// slerped between the segment's endpoint normals).
//
// One Shape statement becomes one Embree user geometry holding all its
// pieces (pbrt-v3 makes one Shape per piece; visible results are the same: the
// closest piece hit wins). uv: u runs 0..1 along each Bezier segment (as in
// pbrt-v3, it restarts per segment), v 0..1 across the width.
//
// pbrt-v3 cannot sample points on curves (Curve::Sample aborts), so curve
// area lights do not exist there; here Sample() returns an approximate point
// (uniform in curve parameter over the pieces, on the centre line) so that a
// scene with one still renders.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "geometry/shape.h"

namespace lsc {
namespace {

enum class CurveType { Flat, Cylinder, Ribbon };

Vec3f LerpP(float t, const Vec3f &a, const Vec3f &b) { return (1 - t) * a + t * b; }

// de Casteljau evaluation of the blossom p(u0, u1, u2) of a cubic Bezier.
Vec3f Blossom(const Vec3f p[4], float u0, float u1, float u2) {
  Vec3f a[3] = {LerpP(u0, p[0], p[1]), LerpP(u0, p[1], p[2]), LerpP(u0, p[2], p[3])};
  Vec3f b[2] = {LerpP(u1, a[0], a[1]), LerpP(u1, a[1], a[2])};
  return LerpP(u2, b[0], b[1]);
}

// Control points of the two halves of a cubic Bezier (sharing cp[3]).
void Halve(const Vec3f cp[4], Vec3f out[7]) {
  out[0] = cp[0];
  out[1] = 0.5f * (cp[0] + cp[1]);
  out[2] = 0.25f * (cp[0] + 2.f * cp[1] + cp[2]);
  out[3] = 0.125f * (cp[0] + 3.f * cp[1] + 3.f * cp[2] + cp[3]);
  out[4] = 0.25f * (cp[1] + 2.f * cp[2] + cp[3]);
  out[5] = 0.5f * (cp[2] + cp[3]);
  out[6] = cp[3];
}

Vec3f EvalBezier(const Vec3f cp[4], float u, Vec3f *deriv) {
  Vec3f a[3] = {LerpP(u, cp[0], cp[1]), LerpP(u, cp[1], cp[2]), LerpP(u, cp[2], cp[3])};
  Vec3f b[2] = {LerpP(u, a[0], a[1]), LerpP(u, a[1], a[2])};
  if (deriv) {
    // Coincident control points make the true derivative vanish at an end;
    // fall back to the chord so a normal can still be built (as pbrt-v3).
    *deriv = LengthSquared(b[1] - b[0]) > 0 ? 3.f * (b[1] - b[0]) : cp[3] - cp[0];
  }
  return LerpP(u, b[0], b[1]);
}

// One cubic Bezier segment of the input curve (pbrt-v3's CurveCommon).
struct BezierSegment {
  Vec3f cp[4];
  float width[2];
  Vec3f n[2];               // ribbon only
  float normalAngle = 0, invSinNormalAngle = 0;
  float Width(float u) const { return Lerp(u, width[0], width[1]); }
  // Ribbon normal at u: slerp of the endpoint normals.
  Vec3f RibbonNormal(float u) const {
    if (normalAngle == 0) return n[0];  // pbrt-v3 produces NaN here; keep the (common) normal
    float s0 = std::sin((1 - u) * normalAngle) * invSinNormalAngle;
    float s1 = std::sin(u * normalAngle) * invSinNormalAngle;
    return s0 * n[0] + s1 * n[1];
  }
};

// A piece [uMin, uMax] of a segment (pbrt-v3's Curve).
struct Piece {
  int segment;
  float uMin, uMax;
  Bounds3f bound;  // object space, padded by half the width
};

struct RayFrame {  // orthonormal frame with z along the ray, origin at its origin
  Vec3f o, x, y, z;
  Vec3f ToRay(const Vec3f &p) const {
    Vec3f d = p - o;
    return Vec3f(Dot(d, x), Dot(d, y), Dot(d, z));
  }
  Vec3f VecToRay(const Vec3f &v) const { return Vec3f(Dot(v, x), Dot(v, y), Dot(v, z)); }
  Vec3f VecFromRay(const Vec3f &v) const { return v.x * x + v.y * y + v.z * z; }
};

struct CurveHit {
  float t;            // along the (object-space) ray, in units of |d|
  float u, v;         // u in the segment's parameter
  int segment;
  float hitWidth;
  Vec3f nRibbon;
  Vec3f dpcdwRay;     // unused outside, kept for clarity of the v sign
};

bool OutsideBox(const Vec3f cp[4], float halfWidth, float zMax) {
  auto mx = [&](int i) { return std::max(std::max(cp[0][i], cp[1][i]), std::max(cp[2][i], cp[3][i])); };
  auto mn = [&](int i) { return std::min(std::min(cp[0][i], cp[1][i]), std::min(cp[2][i], cp[3][i])); };
  return mx(1) + halfWidth < 0 || mn(1) - halfWidth > 0 || mx(0) + halfWidth < 0 || mn(0) - halfWidth > 0 ||
         mx(2) + halfWidth < 0 || mn(2) - halfWidth > zMax;
}

class Curve : public AnalyticShape {
 public:
  Curve(const Transform &o2w, bool ro, CurveType type, std::vector<BezierSegment> segs, int splitDepth)
      : AnalyticShape(o2w, ro), type(type), segments(std::move(segs)) {
    int n = 1 << splitDepth;
    for (int s = 0; s < int(segments.size()); ++s)
      for (int i = 0; i < n; ++i) {
        Piece p{s, float(i) / float(n), float(i + 1) / float(n), {}};
        Vec3f cp[4];
        PieceControlPoints(p, cp);
        for (auto &c : cp) p.bound.Expand(c);
        float hw = 0.5f * std::max(segments[size_t(s)].Width(p.uMin), segments[size_t(s)].Width(p.uMax));
        p.bound.pMin = p.bound.pMin - Vec3f(hw, hw, hw);
        p.bound.pMax = p.bound.pMax + Vec3f(hw, hw, hw);
        objBound.Expand(p.bound);
        pieces.push_back(p);
      }
  }

  Bounds3f ObjectBound() const override { return objBound; }

  float Area() const override {
    float a = 0;
    for (const Piece &p : pieces) a += PieceArea(p);
    return a;
  }

  Interaction Sample(Vec2f u, float *pdf) const override {
    // Approximate (see the header comment): piece by area, then a point on its centre line.
    float total = Area();
    float target = u.x * total, acc = 0;
    const Piece *chosen = &pieces.back();
    float uu = 0.5f;
    for (const Piece &p : pieces) {
      float a = PieceArea(p);
      if (acc + a >= target && a > 0) {
        chosen = &p;
        uu = Clamp((target - acc) / a, 0.f, 1.f);
        break;
      }
      acc += a;
    }
    const BezierSegment &s = segments[size_t(chosen->segment)];
    float us = Lerp(uu, chosen->uMin, chosen->uMax);
    Vec3f dpdu;
    Vec3f p = EvalBezier(s.cp, us, &dpdu);
    Vec3f nObj, t2;
    if (type == CurveType::Ribbon) nObj = s.RibbonNormal(us);
    else CoordinateSystem(Normalize(dpdu), &nObj, &t2);
    float w = s.Width(us);
    p = p + (u.y - 0.5f) * w * Normalize(Cross(nObj, dpdu));
    Interaction it;
    it.p = objectToWorld.ApplyPoint(p);
    it.n = Normalize(objectToWorld.ApplyNormal(nObj));
    if (reverseOrientation) it.n = -it.n;
    it.pError = Vec3f(2 * w, 2 * w, 2 * w);
    *pdf = total > 0 ? 1 / total : 0;
    return it;
  }
  using Shape::Sample;

  bool Intersect(const Ray &wr, float *tHit) const override { return IntersectPieces(0, NumPrimitives(), wr, tHit); }
  void ComputeInteraction(const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    ComputePiecesInteraction(0, NumPrimitives(), wr, tHit, si);
  }
  // Each piece is an Embree primitive.
  int NumPrimitives() const override { return int(pieces.size()); }
  Bounds3f PrimitiveWorldBound(int piece) const override {
    return objectToWorld.ApplyBounds(pieces[size_t(piece)].bound);
  }
  bool IntersectPrimitive(int piece, const Ray &wr, float *tHit) const override {
    return IntersectPieces(piece, piece + 1, wr, tHit);
  }
  void ComputePrimitiveInteraction(int piece, const Ray &wr, float tHit, SurfaceInteraction *si) const override {
    ComputePiecesInteraction(piece, piece + 1, wr, tHit, si);
  }

  const CurveType type;

 private:
  bool IntersectPieces(int first, int last, const Ray &wr, float *tHit) const {
    CurveHit h;
    if (!Closest(wr, first, last, &h)) return false;
    *tHit = h.t;
    return true;
  }

  // The hit at tHit among pieces [first, last), found again (intersection
  // only reports t) on the ray cut just past tHit, and its frame.
  void ComputePiecesInteraction(int first, int last, const Ray &wr, float tHit, SurfaceInteraction *si) const {
    Ray r = wr;
    r.tMax = tHit * (1 + 1e-4f) + 1e-6f;
    CurveHit h;
    Ray ro = worldToObject.ApplyRay(wr);
    if (!Closest(r, first, last, &h)) {  // should not happen; produce a sane frame anyway
      h = {tHit, 0.5f, 0.5f, 0, segments[0].Width(0.5f), segments[0].n[0], {}};
    }
    const BezierSegment &s = segments[size_t(h.segment)];
    RayFrame frame = MakeFrame(ro, s);
    Vec3f dpdu;
    EvalBezier(s.cp, h.u, &dpdu);
    Vec3f dpdv;
    if (type == CurveType::Ribbon) {
      dpdv = Normalize(Cross(h.nRibbon, dpdu)) * h.hitWidth;
    } else {
      // In the ray's frame: across the curve, perpendicular to the ray.
      Vec3f dpduPlane = frame.VecToRay(dpdu);
      Vec3f dpdvPlane = Normalize(Vec3f(-dpduPlane.y, dpduPlane.x, 0)) * h.hitWidth;
      if (type == CurveType::Cylinder) {
        // Turn it about the tangent so the normal sweeps a half cylinder across v.
        float theta = Lerp(h.v, -90.f, 90.f);
        dpdvPlane = Rotate(-theta, dpduPlane).ApplyVector(dpdvPlane);
      }
      dpdv = frame.VecFromRay(dpdvPlane);
    }
    Vec3f pHit = ro.o + h.t * ro.d;
    Vec3f pError(2 * h.hitWidth, 2 * h.hitWidth, 2 * h.hitWidth);
    si->Set(pHit, pError, Vec2f(h.u, h.v), -ro.d, dpdu, dpdv, Vec3f(), Vec3f(), wr.time,
            reverseOrientation ^ transformSwapsHandedness);
    TransformInteraction(objectToWorld, si);
  }

  void PieceControlPoints(const Piece &p, Vec3f cp[4]) const {
    const Vec3f *c = segments[size_t(p.segment)].cp;
    cp[0] = Blossom(c, p.uMin, p.uMin, p.uMin);
    cp[1] = Blossom(c, p.uMin, p.uMin, p.uMax);
    cp[2] = Blossom(c, p.uMin, p.uMax, p.uMax);
    cp[3] = Blossom(c, p.uMax, p.uMax, p.uMax);
  }
  float PieceArea(const Piece &p) const {
    Vec3f cp[4];
    PieceControlPoints(p, cp);
    const BezierSegment &s = segments[size_t(p.segment)];
    float len = Distance(cp[0], cp[1]) + Distance(cp[1], cp[2]) + Distance(cp[2], cp[3]);
    return len * 0.5f * (s.Width(p.uMin) + s.Width(p.uMax));
  }

  // pbrt-v3 orients the ray frame's "up" along the segment's chord so the
  // projected curve lies along x (tight y bounds, early outs).
  static RayFrame MakeFrame(const Ray &r, const BezierSegment &s) {
    // The chord of the piece would be pbrt-v3's choice; the frame's rotation
    // about the ray does not change hits, and v's sign only depends on the
    // curve's handedness in the frame, which a rotation keeps.
    Vec3f dx = Cross(r.d, s.cp[3] - s.cp[0]);
    if (LengthSquared(dx) == 0) {
      Vec3f dy;
      CoordinateSystem(Normalize(r.d), &dx, &dy);
    }
    RayFrame f;
    f.o = r.o;
    f.z = Normalize(r.d);
    f.x = Normalize(Cross(Normalize(dx), f.z));
    f.y = Cross(f.z, f.x);
    return f;
  }

  // The nearest hit among pieces [first, last) (the first of them on a tie).
  bool Closest(const Ray &wr, int first, int last, CurveHit *best) const {
    Ray r = worldToObject.ApplyRay(wr);
    float rayLength = Length(r.d);
    if (rayLength == 0) return false;
    bool found = false;
    float tMax = r.tMax;
    // Ray-space box per piece is exact enough; test object-space boxes first.
    Vec3f invD(1 / r.d.x, 1 / r.d.y, 1 / r.d.z);
    for (int i = first; i < last; ++i) {
      const Piece &p = pieces[size_t(i)];
      if (!RayHitsBox(r.o, invD, p.bound, tMax)) continue;
      const BezierSegment &s = segments[size_t(p.segment)];
      RayFrame frame = MakeFrame(r, s);
      Vec3f cpObj[4], cp[4];
      PieceControlPoints(p, cpObj);
      for (int i = 0; i < 4; ++i) cp[i] = frame.ToRay(cpObj[i]);
      float maxWidth = std::max(s.Width(p.uMin), s.Width(p.uMax));
      float zMax = rayLength * tMax;
      if (OutsideBox(cp, 0.5f * maxWidth, zMax)) continue;
      // Subdivision depth from the curve's flatness (pbrt-v3's bound).
      float L0 = 0;
      for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 3; ++k) L0 = std::max(L0, std::abs(cp[i][k] - 2 * cp[i + 1][k] + cp[i + 2][k]));
      float eps = std::max(s.width[0], s.width[1]) * .05f;
      float arg = 1.41421356237f * 6.f * L0 / (8.f * eps);
      int log2 = 0;
      if (arg >= 1) {
        uint32_t bits;
        std::memcpy(&bits, &arg, 4);
        log2 = int(bits >> 23) - 127 + ((bits & (1u << 22)) ? 1 : 0);
      }
      int maxDepth = Clamp(log2 / 2, 0, 10);
      CurveHit h;
      if (Recurse(r, rayLength, tMax, cp, p.segment, p.uMin, p.uMax, maxDepth, &h)) {
        *best = h;
        tMax = h.t;
        found = true;
      }
    }
    return found;
  }

  static bool RayHitsBox(const Vec3f &o, const Vec3f &invD, const Bounds3f &b, float tMax) {
    float t0 = 0, t1 = tMax;
    for (int i = 0; i < 3; ++i) {
      float tn = (b.pMin[i] - o[i]) * invD[i], tf = (b.pMax[i] - o[i]) * invD[i];
      if (std::isnan(tn) || std::isnan(tf)) {  // parallel ray exactly on a slab plane
        if (o[i] < b.pMin[i] || o[i] > b.pMax[i]) return false;
        continue;
      }
      if (tn > tf) std::swap(tn, tf);
      tf *= 1 + 2 * Gamma(3);
      t0 = std::max(t0, tn);
      t1 = std::min(t1, tf);
      if (t0 > t1) return false;
    }
    return true;
  }

  // Closest hit within [u0, u1] with t < tMax (pbrt-v3's recursiveIntersect,
  // but keeping the nearest of the sub-pieces' hits).
  bool Recurse(const Ray &r, float rayLength, float tMax, const Vec3f cp[4], int seg, float u0, float u1,
               int depth, CurveHit *hit) const {
    const BezierSegment &s = segments[size_t(seg)];
    if (depth > 0) {
      Vec3f split[7];
      Halve(cp, split);
      float u[3] = {u0, 0.5f * (u0 + u1), u1};
      bool any = false;
      for (int k = 0; k < 2; ++k) {
        const Vec3f *c = split + 3 * k;
        float maxWidth = std::max(s.Width(u[k]), s.Width(u[k + 1]));
        if (OutsideBox(c, 0.5f * maxWidth, rayLength * tMax)) continue;
        if (Recurse(r, rayLength, tMax, c, seg, u[k], u[k + 1], depth - 1, hit)) {
          any = true;
          tMax = hit->t;
        }
      }
      return any;
    }
    // Reject points beyond the perpendiculars to the tangents at both ends.
    if ((cp[1].y - cp[0].y) * -cp[0].y + cp[0].x * (cp[0].x - cp[1].x) < 0) return false;
    if ((cp[2].y - cp[3].y) * -cp[3].y + cp[3].x * (cp[3].x - cp[2].x) < 0) return false;
    // Closest point of the chord to the ray (the origin of the xy plane).
    float sx = cp[3].x - cp[0].x, sy = cp[3].y - cp[0].y;
    float denom = sx * sx + sy * sy;
    if (denom == 0) return false;
    float w = (-cp[0].x * sx - cp[0].y * sy) / denom;
    float u = Clamp(Lerp(w, u0, u1), u0, u1);
    float hitWidth = s.Width(u);
    Vec3f nHit;
    if (type == CurveType::Ribbon) {
      nHit = s.RibbonNormal(u);
      // A ribbon seen edge-on is thinner. (r.d is in object space; the
      // normal too, so this matches pbrt-v3.)
      hitWidth *= AbsDot(nHit, r.d) / rayLength;
    }
    Vec3f dpcdw;
    Vec3f pc = EvalBezier(cp, Clamp(w, 0.f, 1.f), &dpcdw);
    float dist2 = pc.x * pc.x + pc.y * pc.y;
    if (dist2 > hitWidth * hitWidth * .25f) return false;
    if (pc.z < 0 || pc.z > rayLength * tMax) return false;
    float dist = std::sqrt(dist2);
    float edge = dpcdw.x * -pc.y + pc.x * dpcdw.y;
    float v = edge > 0 ? 0.5f + dist / hitWidth : 0.5f - dist / hitWidth;
    float t = pc.z / rayLength;
    if (!(t < tMax)) return false;
    *hit = {t, u, v, seg, hitWidth, nHit, dpcdw};
    return true;
  }

  std::vector<BezierSegment> segments;
  std::vector<Piece> pieces;
  Bounds3f objBound;
};

ShapeBuildResult CreateCurve(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  const ParamSet &ps = tp.params;
  float width = tp.GetFloat("width", 1.f);
  float width0 = tp.GetFloat("width0", width), width1 = tp.GetFloat("width1", width);
  int degree = tp.GetInt("degree", 3);
  if (degree != 2 && degree != 3) {
    tp.Error("Invalid degree " + std::to_string(degree) + ": only degree 2 and 3 curves are supported.");
    return {};
  }
  std::string basis = tp.GetString("basis", "bezier");
  if (basis != "bezier" && basis != "bspline") {
    tp.Error("Invalid basis \"" + basis + "\": only \"bezier\" and \"bspline\" are supported.");
    return {};
  }
  std::vector<Vec3f> P = ps.GetPoint3s("P");
  int ncp = int(P.size());
  int nSegments;
  if (basis == "bezier") {
    if (ncp < degree + 1 || (ncp - 1 - degree) % degree != 0) {
      tp.Error("Invalid number of control points " + std::to_string(ncp) + ": for the degree " +
               std::to_string(degree) + " Bezier basis " + std::to_string(degree + 1) + " + n * " +
               std::to_string(degree) + " are required, for n >= 0.");
      return {};
    }
    nSegments = (ncp - 1) / degree;
  } else {
    if (ncp < degree + 1) {
      tp.Error("Invalid number of control points " + std::to_string(ncp) + ": for the degree " +
               std::to_string(degree) + " b-spline basis, must have >= " + std::to_string(degree + 1) + ".");
      return {};
    }
    nSegments = ncp - degree;
  }
  std::string typeName = tp.GetString("type", "flat");
  CurveType type;
  if (typeName == "flat") type = CurveType::Flat;
  else if (typeName == "ribbon") type = CurveType::Ribbon;
  else if (typeName == "cylinder") type = CurveType::Cylinder;
  else {
    tp.Error("Unknown curve type \"" + typeName + "\".  Using \"cylinder\".");
    type = CurveType::Cylinder;
  }
  std::vector<Vec3f> N = ps.GetNormal3s("N");
  if (!N.empty()) {
    if (type != CurveType::Ribbon) {
      tp.Warning("Curve normals are only used with \"ribbon\" type curves.");
      N.clear();
    } else if (int(N.size()) != nSegments + 1) {
      tp.Error("Invalid number of normals " + std::to_string(N.size()) + ": must provide " +
               std::to_string(nSegments + 1) + " normals for ribbon curves with " + std::to_string(nSegments) +
               " segments.");
      return {};
    }
  } else if (type == CurveType::Ribbon) {
    tp.Error("Must provide normals \"N\" at curve endpoints with ribbon curves.");
    return {};
  }
  int splitDepth = ps.Find("splitdepth", ParamType::Integer) ? tp.GetInt("splitdepth", 3)
                                                         : int(tp.GetFloat("splitdepth", 3.f));
  if (splitDepth < 0 || splitDepth > 12) {
    tp.Warning("\"splitdepth\" " + std::to_string(splitDepth) + " out of range [0, 12]; clamping.");
    splitDepth = Clamp(splitDepth, 0, 12);
  }
  for (auto &n : N)
    if (LengthSquared(n) == 0) {
      tp.Error("curve normal \"N\" of zero length");
      return {};
    }

  std::vector<BezierSegment> segs;
  for (int seg = 0; seg < nSegments; ++seg) {
    BezierSegment s;
    if (basis == "bezier") {
      const Vec3f *c = &P[size_t(seg * degree)];
      if (degree == 2) {  // elevate to a cubic
        s.cp[0] = c[0];
        s.cp[1] = LerpP(2.f / 3.f, c[0], c[1]);
        s.cp[2] = LerpP(1.f / 3.f, c[1], c[2]);
        s.cp[3] = c[2];
      } else {
        for (int i = 0; i < 4; ++i) s.cp[i] = c[i];
      }
    } else {
      const Vec3f *c = &P[size_t(seg)];
      if (degree == 2) {
        // Uniform quadratic b-spline span -> Bezier (midpoints of the legs), then elevate.
        Vec3f b0 = LerpP(0.5f, c[0], c[1]), b1 = c[1], b2 = LerpP(0.5f, c[1], c[2]);
        s.cp[0] = b0;
        s.cp[1] = LerpP(2.f / 3.f, b0, b1);
        s.cp[2] = LerpP(1.f / 3.f, b1, b2);
        s.cp[3] = b2;
      } else {
        // Uniform cubic b-spline span -> Bezier by blossoming.
        Vec3f a = LerpP(2.f / 3.f, c[0], c[1]);   // p122
        Vec3f b = LerpP(1.f / 3.f, c[1], c[2]);   // p223
        Vec3f d = LerpP(2.f / 3.f, c[1], c[2]);   // p233
        Vec3f e = LerpP(1.f / 3.f, c[2], c[3]);   // p334
        s.cp[0] = LerpP(0.5f, a, b);
        s.cp[1] = b;
        s.cp[2] = d;
        s.cp[3] = LerpP(0.5f, d, e);
      }
    }
    s.width[0] = Lerp(float(seg) / float(nSegments), width0, width1);
    s.width[1] = Lerp(float(seg + 1) / float(nSegments), width0, width1);
    if (!N.empty()) {
      s.n[0] = Normalize(N[size_t(seg)]);
      s.n[1] = Normalize(N[size_t(seg + 1)]);
      s.normalAngle = std::acos(Clamp(Dot(s.n[0], s.n[1]), 0.f, 1.f));
      s.invSinNormalAngle = s.normalAngle > 0 ? 1 / std::sin(s.normalAngle) : 0;
    }
    segs.push_back(s);
  }
  ShapeBuildResult r;
  r.analytic = std::make_shared<Curve>(o2w, reverseOrientation, type, std::move(segs), splitDepth);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "curve", CreateCurve);

}  // namespace
}  // namespace lsc
