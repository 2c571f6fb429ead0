// pbrt-v3's "loopsubdiv" shape: Loop subdivision of a triangle mesh
// ("integer nlevels", default 3 — pbrt-v3 reads "nlevels"; a "levels"
// parameter is not read by it and is reported unused here too), with
// pbrt-v3's even/odd and boundary rules, vertices pushed to their limit
// positions and limit normals from the limit tangents. The result is a
// triangle mesh with per-vertex normals.
//
// Topology is kept in flat index arrays (vertices, faces with neighbour
// faces) instead of pbrt-v3's pointer graph. Input that the face walk cannot
// handle (out-of-range or repeated indices in a face, an edge used twice in
// the same direction, i.e. non-manifold or inconsistently oriented) is
// rejected with an error rather than looping or crashing.
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "geometry/tessellation.h"
#include "geometry/shape.h"

namespace lsc {
namespace {

inline int Next(int i) { return (i + 1) % 3; }
inline int Prev(int i) { return (i + 2) % 3; }

struct SDVertex {
  Vec3f p;
  int startFace = -1;
  int child = -1;
  bool regular = false, boundary = false;
};

struct SDFace {
  int v[3] = {-1, -1, -1};
  int f[3] = {-1, -1, -1};   // f[i]: neighbour across edge (v[i], v[i+1])
  int children[4] = {-1, -1, -1, -1};
};

struct Mesh {
  std::vector<SDVertex> verts;
  std::vector<SDFace> faces;

  int VNum(int face, int vert) const {
    const SDFace &f = faces[size_t(face)];
    for (int i = 0; i < 3; ++i)
      if (f.v[i] == vert) return i;
    return -1;  // cannot happen on validated topology
  }
  int NextFace(int face, int vert) const { return faces[size_t(face)].f[VNum(face, vert)]; }
  int PrevFace(int face, int vert) const { return faces[size_t(face)].f[Prev(VNum(face, vert))]; }
  int NextVert(int face, int vert) const { return faces[size_t(face)].v[Next(VNum(face, vert))]; }
  int PrevVert(int face, int vert) const { return faces[size_t(face)].v[Prev(VNum(face, vert))]; }
  int OtherVert(int face, int v0, int v1) const {
    for (int x : faces[size_t(face)].v)
      if (x != v0 && x != v1) return x;
    return -1;
  }

  int Valence(int vi) const {
    const SDVertex &v = verts[size_t(vi)];
    int f = v.startFace;
    if (!v.boundary) {
      int nf = 1;
      while ((f = NextFace(f, vi)) != v.startFace) ++nf;
      return nf;
    }
    int nf = 1;
    while ((f = NextFace(f, vi)) != -1) ++nf;
    f = v.startFace;
    while ((f = PrevFace(f, vi)) != -1) ++nf;
    return nf + 1;
  }

  // Neighbours in pbrt-v3's order: interior vertices around from the start
  // face; boundary vertices from one boundary neighbour to the other.
  void OneRing(int vi, std::vector<Vec3f> *ring) const {
    ring->clear();
    const SDVertex &v = verts[size_t(vi)];
    if (!v.boundary) {
      int f = v.startFace;
      do {
        ring->push_back(verts[size_t(NextVert(f, vi))].p);
        f = NextFace(f, vi);
      } while (f != v.startFace);
    } else {
      int f = v.startFace, f2;
      while ((f2 = NextFace(f, vi)) != -1) f = f2;
      ring->push_back(verts[size_t(NextVert(f, vi))].p);
      do {
        ring->push_back(verts[size_t(PrevVert(f, vi))].p);
        f = PrevFace(f, vi);
      } while (f != -1);
    }
  }

  Vec3f WeightOneRing(int vi, float beta, std::vector<Vec3f> *ring) const {
    OneRing(vi, ring);
    int valence = int(ring->size());
    Vec3f p = (1 - float(valence) * beta) * verts[size_t(vi)].p;
    for (const Vec3f &q : *ring) p = p + beta * q;
    return p;
  }
  Vec3f WeightBoundary(int vi, float beta, std::vector<Vec3f> *ring) const {
    OneRing(vi, ring);
    Vec3f p = (1 - 2 * beta) * verts[size_t(vi)].p;
    return p + beta * ring->front() + beta * ring->back();
  }
};

float Beta(int valence) { return valence == 3 ? 3.f / 16.f : 3.f / (8.f * float(valence)); }
float LoopGamma(int valence) { return 1.f / (float(valence) + 3.f / (8.f * Beta(valence))); }

uint64_t EdgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

}  // namespace

bool LoopSubdivide(const std::vector<Vec3f> &P, const std::vector<int> &indices, int nLevels,
                   std::vector<Vec3f> *pOut, std::vector<Vec3f> *nOut, std::vector<int> *indicesOut,
                   std::string *error) {
  if (indices.size() % 3 != 0 || indices.empty()) {
    *error = "loopsubdiv: number of \"indices\" (" + std::to_string(indices.size()) + ") is not a positive multiple of 3";
    return false;
  }
  Mesh m;
  // Only vertices used by a face take part (pbrt-v3 would crash on the others).
  std::vector<int> remap(P.size(), -1);
  for (size_t i = 0; i < indices.size(); ++i) {
    int vi = indices[i];
    if (vi < 0 || size_t(vi) >= P.size()) {
      *error = "loopsubdiv: vertex index " + std::to_string(vi) + " out of range (" + std::to_string(P.size()) +
               " \"P\" values were given)";
      return false;
    }
    if (remap[size_t(vi)] < 0) {
      remap[size_t(vi)] = int(m.verts.size());
      m.verts.push_back(SDVertex{P[size_t(vi)]});
    }
  }
  size_t nFaces = indices.size() / 3;
  m.faces.resize(nFaces);
  for (size_t i = 0; i < nFaces; ++i) {
    SDFace &f = m.faces[i];
    for (int j = 0; j < 3; ++j) {
      f.v[j] = remap[size_t(indices[3 * i + size_t(j)])];
      m.verts[size_t(f.v[j])].startFace = int(i);
    }
    if (f.v[0] == f.v[1] || f.v[1] == f.v[2] || f.v[0] == f.v[2]) {
      *error = "loopsubdiv: triangle " + std::to_string(i) + " repeats a vertex";
      return false;
    }
  }
  // Neighbours: an undirected edge seen once is a boundary so far; twice
  // links the faces; a third time or twice in the same direction is rejected.
  struct EdgeRec { int face, edgeNum; bool matched; };
  std::unordered_map<uint64_t, EdgeRec> edges;
  edges.reserve(nFaces * 3);
  for (size_t i = 0; i < nFaces; ++i) {
    SDFace &f = m.faces[i];
    for (int e = 0; e < 3; ++e) {
      uint64_t key = EdgeKey(f.v[e], f.v[Next(e)]);
      auto it = edges.find(key);
      if (it == edges.end()) {
        edges.emplace(key, EdgeRec{int(i), e, false});
        continue;
      }
      EdgeRec &r = it->second;
      SDFace &g = m.faces[size_t(r.face)];
      if (r.matched || g.v[r.edgeNum] == f.v[e]) {
        *error = "loopsubdiv: the mesh is not a consistently oriented manifold (edge " +
                 std::to_string(f.v[e]) + "-" + std::to_string(f.v[Next(e)]) + " of triangle " + std::to_string(i) +
                 ")";
        return false;
      }
      g.f[r.edgeNum] = int(i);
      f.f[e] = r.face;
      r.matched = true;
    }
  }
  for (size_t i = 0; i < m.verts.size(); ++i) {
    SDVertex &v = m.verts[i];
    int f = v.startFace;
    // Bounded walk: a non-manifold vertex (two fans) must not loop forever.
    size_t steps = 0;
    do {
      f = m.NextFace(f, int(i));
    } while (f != -1 && f != v.startFace && ++steps <= nFaces);
    if (steps > nFaces) {
      *error = "loopsubdiv: non-manifold vertex " + std::to_string(i);
      return false;
    }
    v.boundary = f == -1;
    int val = m.Valence(int(i));
    v.regular = (!v.boundary && val == 6) || (v.boundary && val == 4);
  }

  std::vector<int> fl(nFaces), vl(m.verts.size());
  for (size_t i = 0; i < nFaces; ++i) fl[i] = int(i);
  for (size_t i = 0; i < vl.size(); ++i) vl[i] = int(i);
  std::vector<Vec3f> ring;
  for (int level = 0; level < nLevels; ++level) {
    std::vector<int> newFaces, newVerts;
    newFaces.reserve(fl.size() * 4);
    for (int vi : vl) {
      SDVertex c;
      c.regular = m.verts[size_t(vi)].regular;
      c.boundary = m.verts[size_t(vi)].boundary;
      m.verts[size_t(vi)].child = int(m.verts.size());
      newVerts.push_back(int(m.verts.size()));
      m.verts.push_back(c);
    }
    for (int fi : fl)
      for (int k = 0; k < 4; ++k) {
        m.faces[size_t(fi)].children[k] = int(m.faces.size());
        newFaces.push_back(int(m.faces.size()));
        m.faces.emplace_back();
      }
    // Even vertices.
    for (int vi : vl) {
      const SDVertex &v = m.verts[size_t(vi)];
      Vec3f p;
      if (!v.boundary) p = m.WeightOneRing(vi, v.regular ? 1.f / 16.f : Beta(m.Valence(vi)), &ring);
      else p = m.WeightBoundary(vi, 1.f / 8.f, &ring);
      m.verts[size_t(v.child)].p = p;
    }
    // Odd (edge) vertices.
    std::unordered_map<uint64_t, int> edgeVerts;
    edgeVerts.reserve(fl.size() * 2);
    for (int fi : fl) {
      for (int k = 0; k < 3; ++k) {
        const SDFace &face = m.faces[size_t(fi)];
        int a = face.v[k], b = face.v[Next(k)];
        uint64_t key = EdgeKey(a, b);
        if (edgeVerts.count(key)) continue;
        SDVertex nv;
        nv.regular = true;
        nv.boundary = face.f[k] == -1;
        nv.startFace = face.children[3];
        const Vec3f &pa = m.verts[size_t(a)].p, &pb = m.verts[size_t(b)].p;
        if (nv.boundary) {
          nv.p = 0.5f * pa + 0.5f * pb;
        } else {
          nv.p = 3.f / 8.f * pa + 3.f / 8.f * pb + 1.f / 8.f * m.verts[size_t(m.OtherVert(fi, a, b))].p +
                 1.f / 8.f * m.verts[size_t(m.OtherVert(face.f[k], a, b))].p;
        }
        edgeVerts[key] = int(m.verts.size());
        newVerts.push_back(int(m.verts.size()));
        m.verts.push_back(nv);
      }
    }
    // Topology of the children.
    for (int vi : vl) {
      const SDVertex &v = m.verts[size_t(vi)];
      int vn = m.VNum(v.startFace, vi);
      m.verts[size_t(v.child)].startFace = m.faces[size_t(v.startFace)].children[vn];
    }
    for (int fi : fl) {
      const SDFace face = m.faces[size_t(fi)];
      for (int j = 0; j < 3; ++j) {
        m.faces[size_t(face.children[3])].f[j] = face.children[Next(j)];
        m.faces[size_t(face.children[j])].f[Next(j)] = face.children[3];
        int f2 = face.f[j];
        m.faces[size_t(face.children[j])].f[j] =
            f2 >= 0 ? m.faces[size_t(f2)].children[m.VNum(f2, face.v[j])] : -1;
        f2 = face.f[Prev(j)];
        m.faces[size_t(face.children[j])].f[Prev(j)] =
            f2 >= 0 ? m.faces[size_t(f2)].children[m.VNum(f2, face.v[j])] : -1;
      }
    }
    for (int fi : fl) {
      const SDFace face = m.faces[size_t(fi)];
      for (int j = 0; j < 3; ++j) {
        m.faces[size_t(face.children[j])].v[j] = m.verts[size_t(face.v[j])].child;
        int ov = edgeVerts[EdgeKey(face.v[j], face.v[Next(j)])];
        m.faces[size_t(face.children[j])].v[Next(j)] = ov;
        m.faces[size_t(face.children[Next(j)])].v[j] = ov;
        m.faces[size_t(face.children[3])].v[j] = ov;
      }
    }
    fl.swap(newFaces);
    vl.swap(newVerts);
  }

  // Limit positions (computed from the unmoved level, then applied).
  std::vector<Vec3f> pLimit(vl.size());
  for (size_t i = 0; i < vl.size(); ++i) {
    int vi = vl[i];
    pLimit[i] = m.verts[size_t(vi)].boundary ? m.WeightBoundary(vi, 1.f / 5.f, &ring)
                                             : m.WeightOneRing(vi, LoopGamma(m.Valence(vi)), &ring);
  }
  for (size_t i = 0; i < vl.size(); ++i) m.verts[size_t(vl[i])].p = pLimit[i];
  // Limit normals from the two limit tangents.
  nOut->clear();
  nOut->reserve(vl.size());
  for (int vi : vl) {
    m.OneRing(vi, &ring);
    int valence = int(ring.size());
    const Vec3f &p = m.verts[size_t(vi)].p;
    Vec3f S(0, 0, 0), T(0, 0, 0);
    if (!m.verts[size_t(vi)].boundary) {
      for (int j = 0; j < valence; ++j) {
        float a = 2 * Pi * float(j) / float(valence);
        S = S + std::cos(a) * ring[size_t(j)];
        T = T + std::sin(a) * ring[size_t(j)];
      }
    } else {
      S = ring[size_t(valence - 1)] - ring[0];
      if (valence == 2) {
        T = ring[0] + ring[1] - 2.f * p;
      } else if (valence == 3) {
        T = ring[1] - p;
      } else if (valence == 4) {
        T = -1.f * ring[0] + 2.f * ring[1] + 2.f * ring[2] - 1.f * ring[3] - 2.f * p;
      } else {
        float theta = Pi / float(valence - 1);
        T = std::sin(theta) * (ring[0] + ring[size_t(valence - 1)]);
        for (int k = 1; k < valence - 1; ++k)
          T = T + ((2 * std::cos(theta) - 2) * std::sin(float(k) * theta)) * ring[size_t(k)];
        T = -1.f * T;
      }
    }
    nOut->push_back(Cross(S, T));
  }
  *pOut = std::move(pLimit);
  std::unordered_map<int, int> outIndex;
  outIndex.reserve(vl.size());
  for (size_t i = 0; i < vl.size(); ++i) outIndex[vl[i]] = int(i);
  indicesOut->clear();
  indicesOut->reserve(fl.size() * 3);
  for (int fi : fl)
    for (int j = 0; j < 3; ++j) indicesOut->push_back(outIndex[m.faces[size_t(fi)].v[j]]);
  return true;
}

namespace {

ShapeBuildResult CreateLoopSubdiv(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  const ParamSet &ps = tp.params;
  int nLevels = tp.GetInt("nlevels", 3);
  std::vector<int> vi = ps.GetInts("indices");
  std::vector<Vec3f> P = ps.GetPoint3s("P");
  tp.GetString("scheme", "loop");  // pbrt-v3 reads and ignores it
  if (vi.empty()) {
    tp.Error("Vertex indices \"indices\" not provided for LoopSubdiv shape.");
    return {};
  }
  if (P.empty()) {
    tp.Error("Vertex positions \"P\" not provided for LoopSubdiv shape.");
    return {};
  }
  if (nLevels < 0) {
    tp.Error("loopsubdiv: \"nlevels\" must be >= 0; using 0");
    nLevels = 0;
  }
  // Each level multiplies the triangle count by 4; stop before memory runs out.
  size_t tris = vi.size() / 3;
  int maxLevels = 0;
  while (maxLevels < nLevels && tris * 4 <= (size_t(1) << 25)) {
    tris *= 4;
    ++maxLevels;
  }
  if (maxLevels < nLevels) {
    tp.Warning("loopsubdiv: " + std::to_string(nLevels) + " levels would exceed 32M triangles; using " +
               std::to_string(maxLevels));
    nLevels = maxLevels;
  }
  auto mesh = std::make_shared<TriangleMesh>();
  std::vector<Vec3f> pObj, nObj;
  std::string err;
  if (!LoopSubdivide(P, vi, nLevels, &pObj, &nObj, &mesh->indices, &err)) {
    tp.Error(err);
    return {};
  }
  mesh->p.reserve(pObj.size());
  for (auto &p : pObj) mesh->p.push_back(o2w.ApplyPoint(p));
  for (auto &n : nObj) mesh->n.push_back(o2w.ApplyNormal(n));
  mesh->reverseOrientation = reverseOrientation;
  mesh->transformSwapsHandedness = o2w.SwapsHandedness();
  ShapeBuildResult r;
  r.mesh = std::move(mesh);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "loopsubdiv", CreateLoopSubdiv);

}  // namespace
}  // namespace lsc
