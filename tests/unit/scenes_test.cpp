// The bundled scenes (scenes/, written by scripts/gen_scenes.py): they parse,
// have the light counts their READMEs promise, their meshes load, the study
// scenes' two variants differ only by the 17 appended lights, and the
// emitters of the scenes with a known LSC answer are wound towards the scene
// and cover each other as documented.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/ply.h"
#include "parser/parser.h"

namespace fs = std::filesystem;
using namespace lsc;

namespace {

std::string ScenePath(const std::string &rel) { return std::string(LSC_SOURCE_DIR) + "/scenes/" + rel; }

std::string ReadText(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Expected {
  const char *file;
  size_t lights;
};

const Expected kScenes[] = {
    {"luxballs33/luxballs33.pbrt", 33}, {"dragon50/dragon50.pbrt", 50}, {"fish100/fish100.pbrt", 100},
    {"balls/balls.pbrt", 30},           {"balls/balls_extra.pbrt", 47}, {"dragon/dragon.pbrt", 20},
    {"dragon/dragon_extra.pbrt", 37},   {"corridor/corridor.pbrt", 10}, {"corridor/corridor_extra.pbrt", 27},
    {"cherry/cherry.pbrt", 31},         {"cherry/cherry_extra.pbrt", 48}, {"watch/watch.pbrt", 11},
    {"watch/watch_extra.pbrt", 28},     {"demo/demo.pbrt", 12},         {"simple/simple.pbrt", 1},
};

bool HaveScenes() {
  if (fs::exists(ScenePath("simple/simple.pbrt"))) return true;
  MESSAGE("skipped: no bundled scenes under " << ScenePath(""));
  return false;
}

// World-space triangles of a trianglemesh shape, pbrt-v3 facing: the normal of
// (p0, p1, p2) is cross(p0 - p2, p1 - p2) (none of these shapes flips it).
struct Quad {
  Vec3f centroid, normal;  // normal not normalised: |normal| / 2 = area of a triangle
  float area = 0;
};

Quad WorldQuad(const ShapeEntity &s) {
  std::vector<Vec3f> P = s.params.GetPoint3s("P");
  std::vector<int> idx = s.params.GetInts("indices");
  Quad q;
  Vec3f c(0, 0, 0), n(0, 0, 0);
  for (auto &p : P) p = s.objectToWorld.start.ApplyPoint(p);
  for (const Vec3f &p : P) c = c + p;
  q.centroid = c / float(P.size());
  for (size_t f = 0; f + 2 < idx.size(); f += 3) {
    Vec3f nf = Cross(P[idx[f]] - P[idx[f + 2]], P[idx[f + 1]] - P[idx[f + 2]]);
    n = n + nf;
    q.area += 0.5f * Length(nf);
  }
  q.normal = n;
  return q;
}

}  // namespace

TEST_CASE("bundled scenes parse with the light counts their READMEs give") {
  if (!HaveScenes()) return;
  for (const Expected &e : kScenes) {
    CAPTURE(e.file);
    std::unique_ptr<SceneDescription> scene;
    try {
      scene = ParseFiles({ScenePath(e.file)});
    } catch (const std::exception &ex) {
      FAIL("parse error: " << ex.what());
      continue;
    }
    CHECK(scene->sawWorldEnd);
    for (const Diagnostic &d : scene->diagnostics)
      CHECK_MESSAGE(d.severity != Diagnostic::Severity::Error, scene->Location(d.span) << ": " << d.message);
    CHECK(scene->lights.size() == e.lights);
    for (const LightEntity &l : scene->lights) {
      CHECK(l.lightGroup.empty());                   // every light is its own group
      if (l.isArea) CHECK(l.shapes.size() == 1);     // one directive = one emitter shape
    }
    CHECK(scene->film.params.GetInt("xresolution", 640) <= 400);
  }
}

TEST_CASE("study scene variants differ only by 17 lights appended before WorldEnd") {
  if (!HaveScenes()) return;
  const std::string tail = "\nWorldEnd\n";
  for (const char *name : {"balls", "dragon", "corridor", "cherry", "watch"}) {
    CAPTURE(name);
    std::string base = ReadText(ScenePath(std::string(name) + "/" + name + ".pbrt"));
    std::string extra = ReadText(ScenePath(std::string(name) + "/" + name + "_extra.pbrt"));
    REQUIRE(base.size() > tail.size());
    REQUIRE(base.compare(base.size() - tail.size(), tail.size(), tail) == 0);
    std::string head = base.substr(0, base.size() - tail.size());
    CHECK(extra.compare(0, head.size(), head) == 0);
    CHECK(extra.compare(extra.size() - tail.size(), tail.size(), tail) == 0);
    // the appended part holds only light statements and comments
    std::string added = extra.substr(head.size(), extra.size() - head.size() - tail.size());
    CHECK(added.find("Shape \"plymesh\"") == std::string::npos);
    CHECK(added.find("Include") == std::string::npos);
    CHECK(added.find("Material \"matte\" \"rgb Kd\" [ 0 0 0 ]") != std::string::npos);  // emitters' black backs only
  }
}

TEST_CASE("bundled meshes load, are well formed and as detailed as promised") {
  if (!HaveScenes()) return;
  std::map<std::string, size_t> triangles;
  for (const Expected &e : kScenes) {
    auto scene = ParseFiles({ScenePath(e.file)});
    for (const ShapeEntity &s : scene->shapes) {
      if (s.type != "plymesh") continue;
      std::string path = fs::weakly_canonical(scene->ResolvePath(s.params.GetString("filename", ""))).string();
      if (triangles.count(path)) continue;
      CAPTURE(path);
      CHECK(fs::file_size(path) < size_t(5) << 20);  // every committed file under 5 MiB
      TriangleMeshData mesh;
      std::string error;
      REQUIRE_MESSAGE(LoadPly(path, &mesh, &error), error);
      bool inRange = true;
      for (int i : mesh.indices) inRange &= i >= 0 && size_t(i) < mesh.p.size();
      CHECK(inRange);
      triangles[path] = mesh.indices.size() / 3;
    }
  }
  auto count = [&](const std::string &suffix) -> size_t {
    for (auto &[path, n] : triangles)
      if (path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
        return n;
    return 0;
  };
  CHECK(count("dragon50/geometry/knot_dragon.ply.gz") >= 500000);
  CHECK(count("fish100/geometry/fish.ply.gz") >= 100000);
  CHECK(count("fish100/geometry/stone_wall.ply.gz") > 0);
  CHECK(count("cherry/geometry/water.ply.gz") > 0);
}

TEST_CASE("luxballs33: each arrangement's two small lights tile its big one") {
  if (!HaveScenes()) return;
  auto scene = ParseFiles({ScenePath("luxballs33/luxballs33.pbrt")});
  REQUIRE(scene->lights.size() == 33);
  const Vec3f target(0, 0.6f, 0.6f);
  for (size_t k = 0; k < 11; ++k) {
    CAPTURE(k);
    Quad q[3];
    std::vector<double> L[3];
    for (int j = 0; j < 3; ++j) {
      const LightEntity &l = scene->lights[3 * k + j];
      REQUIRE(l.isArea);
      REQUIRE(l.shapes.size() == 1);
      q[j] = WorldQuad(scene->shapes[l.shapes[0]]);
      L[j] = l.params.FindSpectrum("L")->numbers;
      // faces the spheres (one-sided emitter wound the right way)
      CHECK(Dot(q[j].normal, target - q[j].centroid) > 0);
    }
    CHECK(L[1] == L[0]);  // same radiance: half the area, half the power
    CHECK(L[2] == L[0]);
    CHECK(q[1].area + q[2].area == doctest::Approx(q[0].area).epsilon(1e-4));
    CHECK(q[1].area == doctest::Approx(0.5 * q[0].area).epsilon(1e-4));
    // coplanar and together centred on the big one
    Vec3f n = Normalize(q[0].normal);
    CHECK(std::abs(Dot(n, q[1].centroid - q[0].centroid)) < 1e-4f);
    CHECK(std::abs(Dot(n, q[2].centroid - q[0].centroid)) < 1e-4f);
    CHECK(Length((q[1].centroid + q[2].centroid) * 0.5f - q[0].centroid) < 1e-4f);
  }
}

TEST_CASE("dragon50: 25 pairs of identical coincident lights facing the model") {
  if (!HaveScenes()) return;
  auto scene = ParseFiles({ScenePath("dragon50/dragon50.pbrt")});
  REQUIRE(scene->lights.size() == 50);
  const Vec3f model(0, 1.2f, 0.3f);
  for (size_t k = 0; k < 25; ++k) {
    CAPTURE(k);
    const LightEntity &a = scene->lights[2 * k], &b = scene->lights[2 * k + 1];
    REQUIRE((a.isArea && b.isArea && a.shapes.size() == 1 && b.shapes.size() == 1));
    const ShapeEntity &sa = scene->shapes[a.shapes[0]], &sb = scene->shapes[b.shapes[0]];
    CHECK(sa.params.GetPoint3s("P") == sb.params.GetPoint3s("P"));
    CHECK(sa.params.GetInts("indices") == sb.params.GetInts("indices"));
    CHECK(a.params.FindSpectrum("L")->numbers == b.params.FindSpectrum("L")->numbers);
    Quad q = WorldQuad(sa);
    CHECK(Dot(q.normal, model - q.centroid) > 0);
  }
}
