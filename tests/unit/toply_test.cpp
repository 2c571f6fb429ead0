// --toply (pbrt-v3): trianglemesh shapes become PLY files mesh_00001.ply,
// ... in the current directory and plymesh statements in the printed
// scene; the printed scene re-parses and renders the same image (the PLY
// files hold the same float positions, normals and uvs).
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "geometry/ply.h"
#include "parser_test_util.h"
#include "render/render.h"

using namespace lsc;
using lsc::parser_test::Contains;
using lsc::parser_test::TempDir;

namespace {

int RunIn(const std::filesystem::path &dir, const std::string &args, std::string *output) {
  std::string cmd = "cd '" + dir.string() + "' && '" + std::string(LSC_PBRT_EXE) + "' " + args;
  FILE *p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
  int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::vector<float> RenderFile(const std::string &path) {
  auto desc = ParseFiles({path});
  RenderOptions ro;
  ro.quiet = true;
  ro.seed = 5;
  return Render(*desc, ro).Combine();
}

}  // namespace

TEST_CASE("cli: --toply writes PLY files and a scene that renders the same image") {
  TempDir dir("toply");
  dir.Write("scene.pbrt", R"(LookAt 0 3 5  0 0 0  0 1 0
Camera "perspective" "float fov" 40
Film "image" "integer xresolution" 24 "integer yresolution" 24
Sampler "random" "integer pixelsamples" 4
WorldBegin
LightSource "point" "rgb I" [5 5 5] "point from" [0 4 2]
Texture "checks" "spectrum" "checkerboard" "float uscale" 4 "float vscale" 4
Texture "cut" "float" "checkerboard" "float uscale" 3 "float vscale" 3 "float tex1" 1 "float tex2" 0
Material "matte" "texture Kd" "checks"
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-2 0 -2  2 0 -2  2 0 2  -2 0 2]
  "float uv" [0 0 1 0 1 1 0 1] "normal N" [0 1 0  0 1 0  0 1 0  0 1 0]
AttributeBegin
Translate 0 0.5 0
Shape "trianglemesh" "point P" [-0.5 0 0  0.5 0 0  0 1 0] "rgb Kd" [0.9 0.1 0.1]
  "point2 st" [0 0 1 0 0 1] "texture alpha" "cut"
AttributeEnd
Shape "sphere" "float radius" 0.3
WorldEnd
)");
  std::filesystem::create_directories(dir.path / "out");
  std::string printed;
  REQUIRE(RunIn(dir.path / "out", "--quiet --toply ../scene.pbrt 2>/dev/null", &printed) == 0);
  CHECK(Contains(printed, "Shape \"plymesh\""));
  CHECK(Contains(printed, "\"mesh_00001.ply\""));
  CHECK(Contains(printed, "\"mesh_00002.ply\""));
  CHECK(Contains(printed, "\"rgb Kd\""));          // the shape's own material parameter stays
  CHECK(Contains(printed, "\"texture alpha\""));   // and its alpha texture
  CHECK(Contains(printed, "Shape \"sphere\""));    // other shapes are printed as they are
  CHECK(!Contains(printed, "trianglemesh"));
  TriangleMeshData m;
  std::string err;
  REQUIRE(LoadPly((dir.path / "out" / "mesh_00001.ply").string(), &m, &err));
  CHECK(m.p.size() == 4);
  CHECK(m.indices.size() == 6);
  CHECK(m.n.size() == 4);
  CHECK(m.uv.size() == 4);
  REQUIRE(LoadPly((dir.path / "out" / "mesh_00002.ply").string(), &m, &err));
  CHECK(m.indices == std::vector<int>{0, 1, 2});  // implied for a single triangle
  CHECK(m.uv.size() == 3);

  std::string out = dir.Write("out/scene.ply.pbrt", printed);
  std::vector<float> a = RenderFile((dir.path / "scene.pbrt").string()), b = RenderFile(out);
  REQUIRE(a.size() == b.size());
  double maxDiff = 0, sum = 0;
  for (size_t i = 0; i < a.size(); ++i) maxDiff = std::max(maxDiff, double(std::abs(a[i] - b[i]))), sum += a[i];
  CHECK(sum > 0);
  CHECK(maxDiff == 0);
}

TEST_CASE("cli: --toply reports a broken trianglemesh with its location and prints it unchanged") {
  TempDir dir("toply_bad");
  dir.Write("bad.pbrt", "WorldBegin\nShape \"trianglemesh\" \"point P\" [0 0 0 1 0 0 0 1 0 1 1 0]\nWorldEnd\n");
  std::string printed;
  RunIn(dir.path, "--toply bad.pbrt 2>&1", &printed);
  CHECK(Contains(printed, "bad.pbrt:2:"));
  CHECK(Contains(printed, "\"indices\" not provided"));
  CHECK(Contains(printed, "Shape \"trianglemesh\""));
  CHECK(!std::filesystem::exists(dir.path / "mesh_00001.ply"));
}
