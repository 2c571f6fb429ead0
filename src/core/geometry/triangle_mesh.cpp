// Triangle meshes: pbrt-v3's "trianglemesh" shape, its hit-point
// reconstruction (normal convention of refs/README.md behaviour 5) and area
// sampling.
#include "geometry/shape.h"
#include "geometry/triangle_mesh_params.h"
#include "math/warp.h"
#include "scene/build_context.h"

namespace lsc {

Vec3f TransformPoint(const Transform &t, const Vec3f &p, const Vec3f &pError, Vec3f *pErrorOut) {
  const auto &m = t.Matrix().m;
  Vec3f r = t.ApplyPoint(p);
  Vec3f err;
  for (int i = 0; i < 3; ++i) {
    err[i] = (Gamma(3) + 1) * (std::abs(m[i][0]) * pError.x + std::abs(m[i][1]) * pError.y +
                               std::abs(m[i][2]) * pError.z) +
             Gamma(3) * (std::abs(m[i][0] * p.x) + std::abs(m[i][1] * p.y) + std::abs(m[i][2] * p.z) +
                         std::abs(m[i][3]));
  }
  *pErrorOut = err;
  return r;
}

void TransformInteraction(const Transform &t, SurfaceInteraction *si) {
  Vec3f err;
  si->p = TransformPoint(t, si->p, si->pError, &err);
  si->pError = err;
  si->n = Normalize(t.ApplyNormal(si->n));
  si->wo = Normalize(t.ApplyVector(si->wo));
  si->dpdu = t.ApplyVector(si->dpdu);
  si->dpdv = t.ApplyVector(si->dpdv);
  si->dndu = t.ApplyNormal(si->dndu);
  si->dndv = t.ApplyNormal(si->dndv);
  si->shading.n = FaceForward(Normalize(t.ApplyNormal(si->shading.n)), si->n);
  si->shading.dpdu = t.ApplyVector(si->shading.dpdu);
  si->shading.dpdv = t.ApplyVector(si->shading.dpdv);
  si->shading.dndu = t.ApplyNormal(si->shading.dndu);
  si->shading.dndv = t.ApplyNormal(si->shading.dndv);
}

Interaction Shape::Sample(const Interaction &ref, Vec2f u, float *pdf) const {
  Interaction intr = Sample(u, pdf);
  ToSolidAngle(ref, intr, pdf);
  return intr;
}

void Shape::ToSolidAngle(const Interaction &ref, const Interaction &intr, float *pdf, Vec3f *wiOut) {
  Vec3f wi = intr.p - ref.p;
  if (LengthSquared(wi) == 0) {
    *pdf = 0;
    return;
  }
  wi = Normalize(wi);
  *pdf *= DistanceSquared(ref.p, intr.p) / AbsDot(intr.n, -wi);
  if (std::isinf(*pdf)) *pdf = 0;
  if (wiOut) *wiOut = wi;
}

float Shape::Pdf(const Interaction &ref, const Vec3f &wi, const Interaction &onShape) const {
  float pdf = DistanceSquared(ref.p, onShape.p) / (AbsDot(onShape.n, -wi) * Area());
  return std::isinf(pdf) ? 0.f : pdf;
}

// ---------------------------------------------------------------- triangles

static void TriangleUVs(const TriangleMesh &m, const int *v, Vec2f uv[3]) {
  if (!m.uv.empty()) {
    uv[0] = m.uv[size_t(v[0])]; uv[1] = m.uv[size_t(v[1])]; uv[2] = m.uv[size_t(v[2])];
  } else {
    uv[0] = Vec2f(0, 0); uv[1] = Vec2f(1, 0); uv[2] = Vec2f(1, 1);
  }
}

TriangleMesh::Frame TriangleMesh::ComputeFrame(int tri) const {
  const int *v = &indices[size_t(tri) * 3];
  const Vec3f &p0 = p[size_t(v[0])], &p1 = p[size_t(v[1])], &p2 = p[size_t(v[2])];
  Vec2f uv[3];
  TriangleUVs(*this, v, uv);
  Vec2f duv02 = uv[0] - uv[2], duv12 = uv[1] - uv[2];
  Vec3f dp02 = p0 - p2, dp12 = p1 - p2;
  float det = duv02.x * duv12.y - duv02.y * duv12.x;
  bool degenerateUV = std::abs(det) < 1e-8f;
  Frame f;
  if (!degenerateUV) {
    float invdet = 1 / det;
    f.dpdu = (duv12.y * dp02 - duv02.y * dp12) * invdet;
    f.dpdv = (-duv12.x * dp02 + duv02.x * dp12) * invdet;
  }
  if (degenerateUV || LengthSquared(Cross(f.dpdu, f.dpdv)) == 0) {
    Vec3f ng = Cross(p2 - p0, p1 - p0);
    CoordinateSystem(Normalize(ng), &f.dpdu, &f.dpdv);
  }
  f.ng = Normalize(Cross(dp02, dp12));
  if (!n.empty()) {
    Vec3f dn1 = n[size_t(v[0])] - n[size_t(v[2])], dn2 = n[size_t(v[1])] - n[size_t(v[2])];
    if (degenerateUV) {
      Vec3f dn = Cross(n[size_t(v[2])] - n[size_t(v[0])], n[size_t(v[1])] - n[size_t(v[0])]);
      if (LengthSquared(dn) != 0) CoordinateSystem(Normalize(dn), &f.dndu, &f.dndv);
    } else {
      float invDet = 1 / det;
      f.dndu = (duv12.y * dn1 - duv02.y * dn2) * invDet;
      f.dndv = (-duv12.x * dn1 + duv02.x * dn2) * invDet;
    }
  }
  return f;
}

// The shading frame at a hit with interpolated normal ns (already
// normalised) and tangent ss (pbrt-v3's Triangle::Intersect, then
// SurfaceInteraction::SetShadingGeometry(ss, ts, dndu, dndv, true)); ng
// becomes the geometric normal faced to it.
static void ShadingFromNormal(const TriangleMesh::Frame &f, const Vec3f &ns, Vec3f ss, ShadingFrame *shading,
                              Vec3f *ng) {
  Vec3f ts = Cross(ss, ns);
  if (LengthSquared(ts) > 0) {
    ts = Normalize(ts);
    ss = Cross(ts, ns);
  } else {
    CoordinateSystem(ns, &ss, &ts);
  }
  *shading = {Normalize(Cross(ss, ts)), ss, ts, f.dndu, f.dndv};
  *ng = FaceForward(*ng, shading->n);
}

void TriangleMesh::CacheFrames() {
  frames.resize(size_t(NumTriangles()));
  for (int t = 0; t < NumTriangles(); ++t) {
    Frame f = ComputeFrame(t);
    const int *v = &indices[size_t(t) * 3];
    if (!n.empty() && s.empty() && n[size_t(v[0])] == n[size_t(v[1])] && n[size_t(v[0])] == n[size_t(v[2])]) {
      const Vec3f &n0 = n[size_t(v[0])];
      const Vec3f ns = LengthSquared(n0) > 0 ? Normalize(n0) : f.ng;
      ShadingFrame sh;
      Vec3f ng = f.ng;
      ShadingFromNormal(f, ns, f.dpdu, &sh, &ng);
      f.ng = FaceForward(ng, sh.n);
      f.sn = sh.n;
      f.ss = sh.dpdu;
      f.ts = sh.dpdv;
      f.flat = true;
    }
    frames[size_t(t)] = f;
  }
}

void TriangleMesh::ComputeInteraction(int tri, float b0, float b1, float b2, const Vec3f &wo, float time,
                                      SurfaceInteraction *si) const {
  const int *v = &indices[size_t(tri) * 3];
  const Vec3f &p0 = p[size_t(v[0])], &p1 = p[size_t(v[1])], &p2 = p[size_t(v[2])];
  const Frame f = frames.empty() ? ComputeFrame(tri) : frames[size_t(tri)];
  Vec2f uv[3];
  TriangleUVs(*this, v, uv);
  Vec3f pAbsSum = Abs(b0 * p0) + Abs(b1 * p1) + Abs(b2 * p2);
  Vec3f pError = Gamma(7) * pAbsSum;
  Vec3f pHit = b0 * p0 + b1 * p1 + b2 * p2;
#ifdef __FMA__
  // Fused as GCC fused it before the frames were cached (the same bits; its
  // choice of which products to fuse changed with the code around it).
  Vec2f uvHit(std::fma(uv[2].x, b2, std::fma(uv[1].x, b1, uv[0].x * b0)),
              std::fma(uv[2].y, b2, std::fma(uv[1].y, b1, uv[0].y * b0)));
#else
  Vec2f uvHit = uv[0] * b0 + uv[1] * b1 + uv[2] * b2;
#endif
  si->p = pHit;
  si->pError = pError;
  si->uv = uvHit;
  si->wo = wo;
  si->time = time;
  si->dpdu = f.dpdu;
  si->dpdv = f.dpdv;
  si->dndu = si->dndv = Vec3f();
  si->faceIndex = faceIndices.empty() ? 0 : faceIndices[size_t(tri)];
  // The frame is built in locals and stored once. pbrt-v3's
  // SurfaceInteraction constructor would first set n = normalize(dpdu x
  // dpdv), which the face normal replaces at once: that square root and
  // division are skipped, everything else is computed as pbrt-v3 does.
  if (f.flat) {
    si->n = f.ng;
    si->shading = {f.sn, f.ss, f.ts, f.dndu, f.dndv};
    return;
  }
  Vec3f ng = f.ng;
  ShadingFrame shading{ng, f.dpdu, f.dpdv, Vec3f(), Vec3f()};
  if (!n.empty() || !s.empty()) {
    Vec3f ns;
    if (!n.empty()) {
      ns = b0 * n[size_t(v[0])] + b1 * n[size_t(v[1])] + b2 * n[size_t(v[2])];
      ns = LengthSquared(ns) > 0 ? Normalize(ns) : ng;
    } else {
      ns = ng;
    }
    Vec3f ss;
    if (!s.empty()) {
      ss = b0 * s[size_t(v[0])] + b1 * s[size_t(v[1])] + b2 * s[size_t(v[2])];
      if (LengthSquared(ss) == 0) ss = f.dpdu;
    } else {
      ss = f.dpdu;
    }
    ShadingFromNormal(f, ns, ss, &shading, &ng);
  }
  if (!n.empty()) ng = FaceForward(ng, shading.n);
  else if (reverseOrientation ^ transformSwapsHandedness) shading.n = ng = -ng;
  si->n = ng;
  si->shading = shading;
}

Bounds3f Triangle::WorldBound() const {
  Bounds3f b;
  for (int i = 0; i < 3; ++i) b.Expand(mesh->p[size_t(mesh->indices[size_t(tri) * 3 + size_t(i)])]);
  return b;
}

Triangle::Triangle(const TriangleMesh *mesh, int tri)
    : Shape(mesh->reverseOrientation, mesh->transformSwapsHandedness), mesh(mesh), tri(tri) {
  const int *v = &mesh->indices[size_t(tri) * 3];
  for (int i = 0; i < 3; ++i) p_[i] = mesh->p[size_t(v[i])];
  const Vec3f c = Cross(p_[1] - p_[0], p_[2] - p_[0]);
  area_ = 0.5f * Length(c);
  faceNormal_ = Normalize(c);
}

Interaction Triangle::Sample(Vec2f u, float *pdf) const {
  const Vec3f &p0 = p_[0], &p1 = p_[1], &p2 = p_[2];
  Vec2f b = UniformSampleTriangle(u);
  float b2 = 1 - b.x - b.y;
  Interaction it;
  it.p = b.x * p0 + b.y * p1 + b2 * p2;
  it.n = faceNormal_;
  if (!mesh->n.empty()) {
    const int *v = &mesh->indices[size_t(tri) * 3];
    Vec3f ns = b.x * mesh->n[size_t(v[0])] + b.y * mesh->n[size_t(v[1])] + b2 * mesh->n[size_t(v[2])];
    it.n = FaceForward(it.n, ns);
  } else if (reverseOrientation ^ transformSwapsHandedness) {
    it.n = -it.n;
  }
  it.pError = Gamma(6) * (Abs(b.x * p0) + Abs(b.y * p1) + Abs(b2 * p2));
  *pdf = 1 / area_;
  return it;
}

// ---------------------------------------------------------------- "trianglemesh"

bool ReadTriangleMeshParams(const TextureParams &tp, TriangleMeshData *out, std::vector<int> *faceIndicesOut) {
  const ParamSet &ps = tp.params;
  std::vector<int> vi = ps.GetInts("indices");
  std::vector<Vec3f> P = ps.GetPoint3s("P");
  std::vector<Vec2f> uvs = ps.GetPoint2s("uv");
  if (uvs.empty()) uvs = ps.GetPoint2s("st");
  if (uvs.empty()) {
    std::vector<float> f = ps.GetFloats("uv");
    if (f.empty()) f = ps.GetFloats("st");
    for (size_t i = 0; i + 1 < f.size(); i += 2) uvs.emplace_back(f[i], f[i + 1]);
  }
  ps.GetBool("discarddegenerateUVs", false);
  if (P.empty()) {
    tp.Error("Vertex positions \"P\" not provided for triangle mesh shape");
    return false;
  }
  if (vi.empty()) {
    if (P.size() == 3) {
      vi = {0, 1, 2};
    } else {
      tp.Error("Vertex indices \"indices\" not provided with triangle mesh shape");
      return false;
    }
  }
  if (vi.size() % 3 != 0) {
    tp.Error("Number of vertex indices " + std::to_string(vi.size()) +
             " not a multiple of 3. Discarding " + std::to_string(vi.size() % 3) + " excess.");
    vi.resize(vi.size() - vi.size() % 3);
  }
  if (!uvs.empty() && uvs.size() < P.size()) {
    tp.Error("Not enough \"uv\"s for triangle mesh. Expected " + std::to_string(P.size()) + ", found " +
             std::to_string(uvs.size()) + ". Discarding.");
    uvs.clear();
  } else if (uvs.size() > P.size()) {
    tp.Warning("More \"uv\"s provided than will be used for triangle mesh.");
  }
  for (int i : vi)
    if (i < 0 || size_t(i) >= P.size()) {
      tp.Error("trianglemesh has out of-bounds vertex index " + std::to_string(i) + " (" +
               std::to_string(P.size()) + " \"P\" values were given)");
      return false;
    }
  std::vector<Vec3f> S = ps.GetVector3s("S");
  if (!S.empty() && S.size() != P.size()) {
    tp.Error("Number of \"S\"s for triangle mesh must match \"P\"s");
    S.clear();
  }
  std::vector<Vec3f> N = ps.GetNormal3s("N");
  if (!N.empty() && N.size() != P.size()) {
    tp.Error("Number of \"N\"s for triangle mesh must match \"P\"s");
    N.clear();
  }
  std::vector<int> faceIndices = ps.GetInts("faceIndices");
  if (!faceIndices.empty() && faceIndices.size() != vi.size() / 3) {
    tp.Error("Number of face indices does not match number of triangles. Discarding face indices.");
    faceIndices.clear();
  }
  out->indices = std::move(vi);
  out->p = std::move(P);
  out->n = std::move(N);
  out->s = std::move(S);
  out->uv = std::move(uvs);
  if (faceIndicesOut) *faceIndicesOut = std::move(faceIndices);
  return true;
}

namespace {

ShapeBuildResult CreateTriangleMesh(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  const ParamSet &ps = tp.params;
  TriangleMeshData data;
  std::vector<int> faceIndices;
  if (!ReadTriangleMeshParams(tp, &data, &faceIndices)) return {};
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->indices = std::move(data.indices);
  mesh->p.reserve(data.p.size());
  for (auto &p : data.p) mesh->p.push_back(o2w.ApplyPoint(p));
  for (auto &n : data.n) mesh->n.push_back(o2w.ApplyNormal(n));
  for (auto &s : data.s) mesh->s.push_back(o2w.ApplyVector(s));
  mesh->uv = std::move(data.uv);
  mesh->faceIndices = std::move(faceIndices);
  mesh->reverseOrientation = reverseOrientation;
  mesh->transformSwapsHandedness = o2w.SwapsHandedness();
  // Alpha cut-outs: a float texture, or a constant 0 ("float alpha" 0).
  mesh->alphaMask = tp.GetFloatTextureOrNull("alpha");
  if (auto *a = ps.Find("alpha", ParamType::Float); a && !a->numbers.empty() && a->numbers[0] != 0) mesh->alphaMask = nullptr;
  mesh->shadowAlphaMask = tp.GetFloatTextureOrNull("shadowalpha");
  if (auto *a = ps.Find("shadowalpha", ParamType::Float); a && !a->numbers.empty() && a->numbers[0] != 0)
    mesh->shadowAlphaMask = nullptr;
  ShapeBuildResult r;
  r.mesh = std::move(mesh);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "trianglemesh", CreateTriangleMesh);

}  // namespace
}  // namespace lsc
