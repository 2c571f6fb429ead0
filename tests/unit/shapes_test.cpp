// Tessellated shapes (loopsubdiv, heightfield, nurbs) and the curve shape:
// topology and geometry invariants, and ray hits on curves through the
// scene builder.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include "geometry/shape.h"
#include "geometry/tessellation.h"
#include "parser/parser.h"
#include "scene/scene_builder.h"

using namespace lsc;

namespace {

std::unique_ptr<Scene> BuildFromText(const std::string &world, std::unique_ptr<SceneDescription> *keep) {
  *keep = ParseString("Camera \"perspective\"\nWorldBegin\n" + world + "\nWorldEnd\n", "test.pbrt", ".");
  BuildOptions opts;
  opts.quiet = true;
  return BuildScene(**keep, opts);
}

size_t ErrorCount(const Scene &s) {
  size_t n = 0;
  for (auto &d : s.ctx->diagnostics) n += d.severity == Diagnostic::Severity::Error;
  return n;
}

}  // namespace

TEST_CASE("loopsubdiv: tetrahedron refines 4x per level and stays inside its hull") {
  std::vector<Vec3f> P = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  // Outward-facing (counter-clockwise seen from outside).
  std::vector<int> idx = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  for (int levels : {0, 1, 2, 3}) {
    std::vector<Vec3f> p, n;
    std::vector<int> tri;
    std::string err;
    REQUIRE(LoopSubdivide(P, idx, levels, &p, &n, &tri, &err));
    CHECK(tri.size() / 3 == size_t(4) << (2 * levels));
    // V - E + F = 2 for a closed genus-0 surface: V = F/2 + 2.
    CHECK(p.size() == tri.size() / 3 / 2 + 2);
    CHECK(n.size() == p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      // Inside the tetrahedron: for each face plane, on the inner side.
      for (int f = 0; f < 4; ++f) {
        Vec3f a = P[size_t(idx[size_t(3 * f)])], b = P[size_t(idx[size_t(3 * f + 1)])],
              c = P[size_t(idx[size_t(3 * f + 2)])];
        Vec3f nf = Cross(b - a, c - a);
        CHECK(Dot(p[i] - a, nf) <= 1e-5f * Length(nf));
      }
      // pbrt-v3's limit normal cross(S, T) walks the one-ring clockwise (seen
      // from outside) for counter-clockwise faces, so it points INWARD here.
      CHECK(Dot(n[i], p[i]) < 0);
    }
  }
  std::vector<Vec3f> p, n;
  std::vector<int> tri;
  std::string err;
  // Vertex valence 3 everywhere: by symmetry the limit points are all the same distance from the centre.
  REQUIRE(LoopSubdivide(P, idx, 0, &p, &n, &tri, &err));
  for (auto &q : p) CHECK(Length(q) == doctest::Approx(Length(p[0])).epsilon(1e-5));
  CHECK(Length(p[0]) < Length(P[0]));
}

TEST_CASE("loopsubdiv: boundary rules keep a planar patch planar and its border on the border") {
  // Two triangles forming the unit square in z = 0 (open mesh: all vertices on the boundary).
  std::vector<Vec3f> P = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<int> idx = {0, 1, 2, 0, 2, 3};
  std::vector<Vec3f> p, n;
  std::vector<int> tri;
  std::string err;
  REQUIRE(LoopSubdivide(P, idx, 2, &p, &n, &tri, &err));
  CHECK(tri.size() == 2 * 16 * 3);
  for (auto &q : p) {
    CHECK(q.z == doctest::Approx(0));
    CHECK(q.x >= -1e-6f);
    CHECK(q.x <= 1 + 1e-6f);
  }
  for (auto &m : n)
    if (LengthSquared(m) > 0) CHECK(std::abs(Normalize(m).z) == doctest::Approx(1).epsilon(1e-4));
}

TEST_CASE("loopsubdiv: bad topology is an error, not a crash") {
  std::vector<Vec3f> P = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<Vec3f> p, n;
  std::vector<int> tri;
  std::string err;
  CHECK_FALSE(LoopSubdivide(P, {0, 1, 7}, 1, &p, &n, &tri, &err));
  CHECK(err.find("out of range") != std::string::npos);
  CHECK_FALSE(LoopSubdivide(P, {0, 1, 1}, 1, &p, &n, &tri, &err));
  // Same directed edge twice (inconsistent orientation).
  CHECK_FALSE(LoopSubdivide(P, {0, 1, 2, 0, 1, 3}, 1, &p, &n, &tri, &err));
  CHECK_FALSE(LoopSubdivide(P, {0, 1}, 1, &p, &n, &tri, &err));
}

TEST_CASE("heightfield: pbrt-v3 grid, triangle count, bounds, uvs") {
  int nu = 4, nv = 3;
  std::vector<float> z(size_t(nu * nv));
  for (size_t i = 0; i < z.size(); ++i) z[i] = 0.1f * float(i) - 0.3f;
  std::vector<Vec3f> p;
  std::vector<Vec2f> uv;
  std::vector<int> tri;
  std::string err;
  REQUIRE(TessellateHeightfield(nu, nv, z, &p, &uv, &tri, &err));
  CHECK(tri.size() / 3 == size_t(2 * (nu - 1) * (nv - 1)));
  REQUIRE(p.size() == z.size());
  Bounds3f b;
  for (auto &q : p) b.Expand(q);
  CHECK(b.pMin.x == 0);
  CHECK(b.pMin.y == 0);
  CHECK(b.pMax.x == 1);
  CHECK(b.pMax.y == 1);
  CHECK(b.pMin.z == doctest::Approx(-0.3));
  CHECK(b.pMax.z == doctest::Approx(0.8));
  // Sample (x=2, y=1) is z[1*nu+2] at (2/3, 1/2).
  CHECK(p[6].x == doctest::Approx(2.f / 3));
  CHECK(p[6].y == doctest::Approx(0.5));
  CHECK(p[6].z == doctest::Approx(z[6]));
  CHECK(uv[6].x == p[6].x);
  CHECK(uv[6].y == p[6].y);
  // All triangles face +z in the xy projection (pbrt-v3's winding).
  for (size_t t = 0; t < tri.size(); t += 3) {
    Vec3f a = p[size_t(tri[t])], bb = p[size_t(tri[t + 1])], c = p[size_t(tri[t + 2])];
    CHECK(Cross(bb - a, c - a).z > 0);
  }
  CHECK_FALSE(TessellateHeightfield(4, 3, std::vector<float>(5), &p, &uv, &tri, &err));
  CHECK_FALSE(TessellateHeightfield(1, 3, std::vector<float>(3), &p, &uv, &tri, &err));
}

TEST_CASE("nurbs: a bilinear patch is planar, a bicubic one interpolates its corners") {
  NurbsPatch s;
  s.nu = s.nv = 2;
  s.uorder = s.vorder = 2;
  s.uknots = s.vknots = {0, 0, 1, 1};
  s.u0 = s.v0 = 0;
  s.u1 = s.v1 = 1;
  // A planar quad (non-rectangular) in the plane x + y + z = 1.
  Vec3f c[4] = {{1, 0, 0}, {0, 1, 0}, {0, -1, 2}, {-2, 1, 2}};
  for (auto &q : c) s.Pw.insert(s.Pw.end(), {q.x, q.y, q.z, 1});
  std::vector<Vec3f> p, n;
  std::vector<Vec2f> uv;
  std::vector<int> tri;
  std::string err;
  REQUIRE(TessellateNurbs(s, 30, &p, &n, &uv, &tri, &err));
  CHECK(p.size() == 900);
  CHECK(tri.size() / 3 == 2 * 29 * 29);
  Vec3f plane = Normalize(Vec3f(1, 1, 1));
  for (size_t i = 0; i < p.size(); ++i) {
    CHECK(p[i].x + p[i].y + p[i].z == doctest::Approx(1).epsilon(1e-5));
    CHECK(std::abs(Dot(n[i], plane)) == doctest::Approx(1).epsilon(1e-4));
  }
  CHECK(p[0].x == doctest::Approx(1));
  CHECK(p[899].x == doctest::Approx(-2));
  CHECK(uv[899].x == doctest::Approx(1));
  // Rational weights: a weight on one corner pulls the inside toward it but keeps the corners.
  NurbsPatch w = s;
  w.Pw[15] = 4;  // corner 3's weight (homogeneous: scale x, y, z too)
  for (int k = 12; k < 15; ++k) w.Pw[size_t(k)] *= 4;
  REQUIRE(TessellateNurbs(w, 30, &p, &n, &uv, &tri, &err));
  CHECK(p[899].x == doctest::Approx(-2));
  CHECK(p[899].z == doctest::Approx(2));
  // Inconsistent knots and counts are errors.
  NurbsPatch bad = s;
  bad.uknots = {0, 0, 1};
  CHECK_FALSE(TessellateNurbs(bad, 30, &p, &n, &uv, &tri, &err));
  bad = s;
  bad.vknots = {0, 1, 0, 1};
  CHECK_FALSE(TessellateNurbs(bad, 30, &p, &n, &uv, &tri, &err));
  bad = s;
  bad.Pw.resize(12);
  CHECK_FALSE(TessellateNurbs(bad, 30, &p, &n, &uv, &tri, &err));
}

TEST_CASE("shapes through the scene builder: counts and no errors") {
  std::unique_ptr<SceneDescription> d;
  auto s = BuildFromText(
      "Shape \"loopsubdiv\" \"integer nlevels\" [2] \"point P\" [1 1 1 1 -1 -1 -1 1 -1 -1 -1 1]\n"
      "  \"integer indices\" [0 1 2 0 3 1 0 2 3 1 3 2]\n"
      "Shape \"heightfield\" \"integer nu\" [3] \"integer nv\" [2] \"float Pz\" [0 1 0 0 1 0]\n"
      "Shape \"nurbs\" \"integer nu\" [2] \"integer nv\" [2] \"integer uorder\" [2] \"integer vorder\" [2]\n"
      "  \"float uknots\" [0 0 1 1] \"float vknots\" [0 0 1 1] \"point P\" [0 0 0 1 0 0 0 1 0 1 1 0]\n",
      &d);
  REQUIRE(s->meshes.size() == 3);
  CHECK(s->meshes[0]->NumTriangles() == 4 * 16);
  CHECK(s->meshes[0]->n.size() == s->meshes[0]->p.size());
  CHECK(s->meshes[1]->NumTriangles() == 4);
  CHECK(s->meshes[2]->NumTriangles() == 2 * 29 * 29);
  CHECK(ErrorCount(*s) == 0);
  // Bad parameters: errors with the shape's location, no crash.
  auto s2 = BuildFromText("Shape \"heightfield\" \"integer nu\" [3] \"integer nv\" [2] \"float Pz\" [0 1]\n"
                          "Shape \"nurbs\" \"integer nu\" [2]\n"
                          "Shape \"curve\" \"point P\" [0 0 0 1 0 0]\n"
                          "Shape \"curve\" \"string type\" \"ribbon\" \"point P\" [0 0 0 1 0 0 2 0 0 3 0 0]\n",
                          &d);
  CHECK(s2->meshes.empty());
  CHECK(s2->analyticShapes.empty());
  CHECK(ErrorCount(*s2) == 4);
}

namespace {

// A straight curve along x from -1 to 1 (evenly spaced control points, so u = (x+1)/2).
std::string StraightCurve(const std::string &extra) {
  return "Shape \"curve\" " + extra + " \"point P\" [-1 0 0  -0.333333 0 0  0.333333 0 0  1 0 0]\n";
}

bool Hit(const Scene &s, Vec3f o, Vec3f d, SurfaceInteraction *si, float *t) {
  Ray r(o, d, INFINITY);
  if (!s.Intersect(r, si)) return false;
  *t = Dot(si->p - o, Normalize(d)) / Length(d);
  return true;
}

}  // namespace

TEST_CASE("curve: flat curve hit distance, width, uv and ray-facing normal") {
  std::unique_ptr<SceneDescription> d;
  auto s = BuildFromText(StraightCurve("\"string type\" \"flat\" \"float width\" [0.2]"), &d);
  REQUIRE(s->analyticShapes.size() == 1);
  SurfaceInteraction si;
  float t;
  REQUIRE(Hit(*s, Vec3f(0.5f, 0.05f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK(t == doctest::Approx(5).epsilon(1e-4));
  CHECK(si.uv.x == doctest::Approx(0.75).epsilon(1e-3));
  CHECK(std::abs(si.uv.y - 0.5f) == doctest::Approx(0.25).epsilon(1e-3));
  CHECK(std::abs(si.n.z) == doctest::Approx(1).epsilon(1e-4));
  CHECK(Length(si.dpdv) == doctest::Approx(0.2).epsilon(1e-3));
  // The other side of the centre line has the other v.
  SurfaceInteraction si2;
  REQUIRE(Hit(*s, Vec3f(0.5f, -0.05f, -5), Vec3f(0, 0, 1), &si2, &t));
  CHECK(si2.uv.y + si.uv.y == doctest::Approx(1).epsilon(1e-3));
  // Just inside and just outside the half width; beyond the ends.
  CHECK(Hit(*s, Vec3f(0, 0.099f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(0, 0.101f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(1.05f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  // Flat curves face the ray: also hit from the side (along y) with the same width.
  CHECK(Hit(*s, Vec3f(0, -5, 0.099f), Vec3f(0, 1, 0), &si, &t));
  CHECK(t == doctest::Approx(5).epsilon(1e-4));
  CHECK_FALSE(Hit(*s, Vec3f(0, -5, 0.101f), Vec3f(0, 1, 0), &si, &t));
  // Shadow rays agree.
  CHECK(s->IntersectP(Ray(Vec3f(0, 0, -5), Vec3f(0, 0, 1), 10.f)));
  CHECK_FALSE(s->IntersectP(Ray(Vec3f(0, 0, -5), Vec3f(0, 0, 1), 4.9f)));
}

TEST_CASE("curve: width0/width1 taper and the cylinder normal") {
  std::unique_ptr<SceneDescription> d;
  auto s = BuildFromText(
      StraightCurve("\"string type\" \"cylinder\" \"float width0\" [0.4] \"float width1\" [0]"), &d);
  SurfaceInteraction si;
  float t;
  // At x = 0 (u = 0.5) the width is 0.2.
  CHECK(Hit(*s, Vec3f(0, 0.098f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(0, 0.102f, -5), Vec3f(0, 0, 1), &si, &t));
  // At x = -0.5 (u = 0.25) it is 0.3.
  CHECK(Hit(*s, Vec3f(-0.5f, 0.148f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(-0.5f, 0.152f, -5), Vec3f(0, 0, 1), &si, &t));
  // Cylinder: normal faces the ray on the centre line and turns sideways toward the edges.
  REQUIRE(Hit(*s, Vec3f(-0.5f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK(std::abs(si.n.z) == doctest::Approx(1).epsilon(1e-3));
  REQUIRE(Hit(*s, Vec3f(-0.5f, 0.1499f * std::sin(Pi / 4), -5), Vec3f(0, 0, 1), &si, &t));
  // v - 0.5 = distance / width; the normal is rotated by (v - 0.5) * 180 degrees (~63.6).
  float expect = std::cos(Radians(180.f * (0.1499f * std::sin(Pi / 4) / 0.3f)));
  CHECK(std::abs(si.n.z) == doctest::Approx(expect).epsilon(2e-3));
  CHECK(std::abs(si.n.x) < 1e-3f);
}

TEST_CASE("curve: ribbon orientation, bspline and multi-segment bezier") {
  std::unique_ptr<SceneDescription> d;
  // Ribbon lying in the xz plane (normal +y): seen from above it is full width,
  // seen along z (edge-on) it is not hit.
  auto s = BuildFromText(StraightCurve("\"string type\" \"ribbon\" \"float width\" [0.2] "
                                       "\"normal N\" [0 1 0.001  0 1 -0.001]"),
                         &d);
  SurfaceInteraction si;
  float t;
  CHECK(Hit(*s, Vec3f(0.2f, 5, 0.095f), Vec3f(0, -1, 0), &si, &t));
  CHECK(t == doctest::Approx(5).epsilon(1e-4));
  CHECK(std::abs(si.n.y) == doctest::Approx(1).epsilon(1e-3));
  CHECK_FALSE(Hit(*s, Vec3f(0.2f, 5, 0.105f), Vec3f(0, -1, 0), &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(0.2f, 0.05f, -5), Vec3f(0, 0, 1), &si, &t));
  // 45 degrees: the visible width is 0.2 * cos 45.
  Vec3f dir = Normalize(Vec3f(0, -1, 1));
  // Through (0.2, y, y) the ray meets the plane y = 0 at z = 2y: inside for y < 0.05.
  CHECK(Hit(*s, Vec3f(0.2f, 0.048f, 0.048f) - 5.f * dir, dir, &si, &t));
  CHECK_FALSE(Hit(*s, Vec3f(0.2f, 0.052f, 0.052f) - 5.f * dir, dir, &si, &t));

  // Quadratic uniform b-spline with control points on a line: the curve runs
  // from the first leg's midpoint to the last leg's midpoint.
  auto b = BuildFromText("Shape \"curve\" \"string basis\" \"bspline\" \"integer degree\" [2] \"float width\" [0.1]\n"
                         "  \"point P\" [-2 0 0  -1 0 0  0 0 0  1 0 0  2 0 0]\n",
                         &d);
  CHECK(Hit(*b, Vec3f(-1.45f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK(Hit(*b, Vec3f(1.45f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*b, Vec3f(-1.55f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*b, Vec3f(1.55f, 0, -5), Vec3f(0, 0, 1), &si, &t));
  // Two cubic Bezier segments (7 points) through (0, 1, 0): u restarts per segment.
  auto m = BuildFromText("Shape \"curve\" \"float width\" [0.1] \"integer splitdepth\" [1]\n"
                         "  \"point P\" [-2 0 0  -1.5 0.5 0  -0.5 1 0  0 1 0  0.5 1 0  1.5 0.5 0  2 0 0]\n",
                         &d);
  REQUIRE(Hit(*m, Vec3f(0, 1.02f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK((si.uv.x < 0.02f || si.uv.x > 0.98f));
  CHECK(Hit(*m, Vec3f(-1.99f, 0.005f, -5), Vec3f(0, 0, 1), &si, &t));
  CHECK_FALSE(Hit(*m, Vec3f(0, 1.06f, -5), Vec3f(0, 0, 1), &si, &t));
}

TEST_CASE("skipped rays are charged to the statement that made them (scene/ray_blame.h)") {
  std::unique_ptr<SceneDescription> keep;
  auto scene = BuildFromText(
      "LightSource \"point\" \"point from\" [0 0 -3]\nShape \"disk\"\nShape \"sphere\" \"float radius\" 0.5\n", &keep);
  REQUIRE(ErrorCount(*scene) == 0);
  const float nan = std::nanf("");
  SurfaceInteraction si;
  // A camera ray with a NaN origin: the camera's.
  BlameCameraRay();
  CHECK_FALSE(scene->Intersect(Ray(Vec3f(nan, 0, -5), Vec3f(0, 0, 1)), &si));
  // A hit on the sphere (shape 1; the disk at z = 0 is behind it), then a
  // continuation ray with a NaN direction: the sphere's.
  REQUIRE(scene->Intersect(Ray(Vec3f(0, 0, -5), Vec3f(0, 0, 1)), &si));
  CHECK(si.p.z == doctest::Approx(-0.5f));
  CHECK_FALSE(scene->Intersect(Ray(si.p, Vec3f(nan, 0, 1)), &si));
  // A light sampled, then a shadow ray with a huge direction: the light's; a
  // shadow ray with a bad origin stays the surface's.
  BlameSampledLight(0);
  CHECK_FALSE(scene->IntersectP(Ray(Vec3f(0, 0, -0.5f), Vec3f(0, 0, -1e19f), 0.999f)));
  CHECK_FALSE(scene->IntersectP(Ray(Vec3f(0, 0, -0.5f), Vec3f(0, 0, -3e19f), 0.999f)));
  CHECK_FALSE(scene->IntersectP(Ray(Vec3f(0, 0, 1e19f), Vec3f(0, 0, -1), 0.999f)));
  CHECK(scene->invalidRays.load() == 5);
  // Most rays first: the sphere (the NaN direction, the bad origin) and the
  // light (two shadow rays), then the camera.
  std::vector<Scene::InvalidRayCount> b = scene->InvalidRaysByBlame();
  REQUIRE(b.size() == 3);
  auto rays = [&](RayBlame::Kind kind, int index) -> int64_t {
    for (const Scene::InvalidRayCount &c : b)
      if (c.kind == kind && c.index == index) return c.rays;
    return 0;
  };
  CHECK(rays(RayBlame::kShape, 1) == 2);
  CHECK(rays(RayBlame::kLight, 0) == 2);
  CHECK(rays(RayBlame::kCamera, -1) == 1);
  CHECK(b[2].kind == RayBlame::kCamera);
}

TEST_CASE("trianglemesh: cached per-triangle frames give the interaction computed per hit") {
  // Smooth normals, flat normals (all three equal), degenerate uvs, no
  // normals with reversed orientation, and tangents.
  auto check = [](TriangleMesh m, bool flatTolerance) {
    TriangleMesh cached = m;
    cached.CacheFrames();
    REQUIRE(cached.frames.size() == size_t(m.NumTriangles()));
    for (int t = 0; t < m.NumTriangles(); ++t)
      for (float b1 : {0.f, 0.2f, 0.7f})
        for (float b2 : {0.05f, 0.3f}) {
          const float b0 = 1 - b1 - b2;
          SurfaceInteraction a, b;
          m.ComputeInteraction(t, b0, b1, b2, Vec3f(0.3f, 0.4f, -0.5f), 0.25f, &a);
          cached.ComputeInteraction(t, b0, b1, b2, Vec3f(0.3f, 0.4f, -0.5f), 0.25f, &b);
          CHECK(a.p == b.p);
          CHECK(a.pError == b.pError);
          CHECK(a.dpdu == b.dpdu);
          CHECK(a.dpdv == b.dpdv);
          CHECK((a.uv.x == b.uv.x && a.uv.y == b.uv.y));
          const Vec3f *va[] = {&a.n, &a.shading.n, &a.shading.dpdu, &a.shading.dpdv, &a.shading.dndu, &a.shading.dndv};
          const Vec3f *vb[] = {&b.n, &b.shading.n, &b.shading.dpdu, &b.shading.dpdv, &b.shading.dndu, &b.shading.dndv};
          for (int k = 0; k < 6; ++k) {
            if (!flatTolerance || !cached.frames[size_t(t)].flat) {
              CHECK(*va[k] == *vb[k]);
            } else {
              for (int c = 0; c < 3; ++c)
                CHECK(std::abs((*va[k])[c] - (*vb[k])[c]) <= 1e-6f * (1 + std::abs((*va[k])[c])));
            }
          }
        }
  };
  TriangleMesh m;
  m.p = {{0, 0, 0}, {1, 0, 0.2f}, {0.1f, 1, 0}, {1.2f, 1.1f, 0.5f}, {0.5f, 0.5f, 1}};
  m.indices = {0, 1, 2, 1, 3, 2, 2, 3, 4, 0, 4, 1};
  m.uv = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0.5f, 0.5f}};
  m.n = {Normalize(Vec3f(0.1f, 0.2f, 1)), Normalize(Vec3f(-0.3f, 0.1f, 1)), Normalize(Vec3f(0, -0.2f, 1)),
         Normalize(Vec3f(0.2f, 0.2f, 1)), Normalize(Vec3f(0.5f, 0, 1))};
  check(m, false);  // smooth: exactly the same
  TriangleMesh flat = m;
  flat.n.assign(flat.p.size(), Normalize(Vec3f(0.05f, -0.1f, 1)));
  check(flat, true);  // flat: the same to rounding
  TriangleMesh degenerate = m;
  degenerate.uv.assign(m.p.size(), Vec2f(0.5f, 0.5f));
  check(degenerate, false);
  TriangleMesh plain = m;
  plain.n.clear();
  plain.uv.clear();
  plain.reverseOrientation = true;
  check(plain, false);
  TriangleMesh tangents = flat;
  tangents.s.assign(m.p.size(), Vec3f(1, 0.1f, 0));
  check(tangents, false);  // tangents: never flat
  TriangleMesh cached = flat;
  cached.CacheFrames();
  for (const TriangleMesh::Frame &f : cached.frames) CHECK(f.flat);
}
