#include <doctest/doctest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "lsc/scene_rewriter.h"
#include "parser/parser.h"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

void WriteText(const fs::path &p, const std::string &t) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << t;
}
std::string ReadText(const fs::path &p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// A fresh temporary scene folder:
//   scene.pbrt  includes lights/inc.pbrt (two lights) and geom.pbrt (none)
fs::path MakeScene(const std::string &tag) {
  fs::path dir = fs::temp_directory_path() / ("lsc_rewriter_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  WriteText(dir / "scene.pbrt",
            "# test scene\n"
            "LookAt 0 0 5  0 0 0  0 1 0\n"
            "Camera \"perspective\" \"float fov\" [45]\n"
            "Film \"image\" \"integer xresolution\" [16] \"integer yresolution\" [16] \"string filename\" \"out.exr\"\n"
            "WorldBegin\n"
            "LightSource \"point\" \"rgb I\" [1 2 3] # key light\n"
            "  LightSource \"spot\" \"rgb I\" [0.5 0.25 0.1]   \"rgb scale\" [2 2 2] \"point from\" [0 1 0]\n"
            "AttributeBegin\n"
            "  AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
            "  Shape \"sphere\" \"float radius\" [0.5]\n"
            "AttributeEnd\n"
            "Include \"lights/inc.pbrt\"\n"
            "Include \"geom.pbrt\"\n"
            "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"tex.png\"\n"
            "ObjectBegin \"obj\"\n"
            "  LightSource \"point\" \"rgb I\" [1 1 1]\n"
            "ObjectEnd\n"
            "WorldEnd\n");
  WriteText(dir / "lights" / "inc.pbrt",
            "# included lights\n"
            "LightSource \"distant\" \"blackbody L\" [3000 1] \"point to\" [0 0 -1]\n"
            "LightSource \"infinite\" \"rgb L\" [0.1 0.2 0.3]\n");
  WriteText(dir / "geom.pbrt", "Shape \"sphere\"  # plain geometry\n");
  return dir;
}

// Text with the given spans removed and whitespace-only lines dropped.
std::string WithoutSpans(const std::string &text, std::vector<std::pair<uint32_t, uint32_t>> spans) {
  std::sort(spans.begin(), spans.end());
  std::string out;
  uint32_t pos = 0;
  for (auto [b, e] : spans) {
    if (b < pos) continue;
    out += text.substr(pos, b - pos);
    pos = e;
  }
  out += text.substr(pos);
  std::stringstream in(out);
  std::string line, res;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) res += line + "\n";
  return res;
}

// Everything but light statements and Include names of one file.
std::string NonLightBytes(const SceneDescription &s, int file) {
  std::vector<std::pair<uint32_t, uint32_t>> spans;
  for (const Directive &d : s.directives) {
    if (d.fileIndex != file) continue;
    if (d.kind == DirectiveKind::LightSource || d.kind == DirectiveKind::AreaLightSource)
      spans.push_back({d.span.begin, d.span.end});
    if (d.kind == DirectiveKind::Include) spans.push_back({d.argSpans[0].begin, d.argSpans[0].end});
  }
  return WithoutSpans(s.files.Get(file).text, spans);
}

int FileIndex(const SceneDescription &s, const std::string &suffix) {
  for (int f = 0; f < s.files.Count(); ++f) {
    const std::string &p = s.files.Get(f).path;
    if (p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0) return f;
  }
  return -1;
}

}  // namespace

TEST_CASE("lsc rewriter: edits only light statements, writes changed includes beside the output") {
  fs::path dir = MakeScene("basic");
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  REQUIRE(scene->lights.size() == 6);  // point, spot, area, object point, distant, infinite (file order)
  SceneRewriter rw(*scene);
  // Identify lights by type.
  auto idx = [&](const std::string &type, bool inObject = false) {
    for (size_t i = 0; i < scene->lights.size(); ++i)
      if (scene->lights[i].type == type && (scene->lights[i].object >= 0) == inObject) return int(i);
    return -1;
  };
  int point = idx("point"), spot = idx("spot"), area = idx("diffuse"), objp = idx("point", true),
      distant = idx("distant"), inf = idx("infinite");
  REQUIRE(point >= 0);
  REQUIRE(objp >= 0);
  CHECK_FALSE(rw.Editability()[size_t(objp)].removable);
  CHECK(rw.Editability()[size_t(area)].removable);

  std::vector<float> s(scene->lights.size(), 1.f);
  s[size_t(point)] = 0;
  s[size_t(spot)] = 2;
  s[size_t(area)] = 0;
  s[size_t(distant)] = 0.5f;
  s[size_t(inf)] = 1;
  RewriteOptions o;
  o.outputPath = (dir / "scene.lsc.pbrt").string();
  RewriteResult r = rw.Rewrite(s, o);
  CHECK(r.removedLights == 2);
  CHECK(r.scaledLights == 2);
  REQUIRE(r.files.size() == 2);
  CHECK(r.files[0].path == o.outputPath);
  CHECK(fs::path(r.files[1].path).filename() == "inc.lsc.pbrt");
  SceneRewriter::Write(r);
  // Inputs untouched.
  CHECK(ReadText(dir / "lights" / "inc.pbrt").find("blackbody L\" [3000 1] \"point") != std::string::npos);

  const std::string top = ReadText(o.outputPath), inc = ReadText(dir / "inc.lsc.pbrt");
  CHECK(top.find("key light") != std::string::npos);  // the comment stays
  CHECK(top.find("LightSource \"point\" \"rgb I\" [1 2 3]") == std::string::npos);
  CHECK(top.find("\"rgb scale\" [4 4 4]") != std::string::npos);           // 2 * existing [2 2 2]
  CHECK(top.find("\"rgb I\" [0.5 0.25 0.1]") != std::string::npos);         // colour untouched
  CHECK(top.find("AreaLightSource") == std::string::npos);
  CHECK(top.find("Shape \"sphere\" \"float radius\" [0.5]") != std::string::npos);
  CHECK(top.find("Include \"inc.lsc.pbrt\"") != std::string::npos);
  CHECK(top.find("Include \"geom.pbrt\"") != std::string::npos);           // unchanged include as it was
  CHECK(inc.find("LightSource \"distant\" \"rgb scale\" [0.5 0.5 0.5] \"blackbody L\" [3000 1]") != std::string::npos);
  CHECK(inc.find("LightSource \"infinite\" \"rgb L\" [0.1 0.2 0.3]\n") != std::string::npos);

  // Re-parse: everything but the light statements is byte-identical.
  auto out = ParseFiles({o.outputPath});
  CHECK(out->lights.size() == 4);
  CHECK(out->shapes.size() == scene->shapes.size());
  for (const ShapeEntity &sh : out->shapes) CHECK(sh.areaLight == -1);
  CHECK(NonLightBytes(*out, 0) == NonLightBytes(*scene, 0));
  int incOut = FileIndex(*out, "inc.lsc.pbrt"), incIn = FileIndex(*scene, "inc.pbrt");
  REQUIRE(incOut >= 0);
  CHECK(NonLightBytes(*out, incOut) == NonLightBytes(*scene, incIn));
  // The distant light's effective colour: blackbody kept, grey scale 0.5.
  for (const LightEntity &l : out->lights)
    if (l.type == "distant") {
      const Param *p = l.params.FindAnyType("scale");
      REQUIRE(p);
      CHECK(p->numbers == std::vector<double>{0.5, 0.5, 0.5});
      CHECK(l.params.FindAnyType("L")->type == ParamType::Blackbody);
    }
  fs::remove_all(dir);
}

TEST_CASE("lsc rewriter: output elsewhere keeps every path resolving, errors and in-place") {
  fs::path dir = MakeScene("paths");
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  SceneRewriter rw(*scene);
  std::vector<float> s(scene->lights.size(), 1.f);
  int distant = -1, objp = -1, point = -1;
  for (size_t i = 0; i < scene->lights.size(); ++i) {
    if (scene->lights[i].type == "distant") distant = int(i);
    if (scene->lights[i].type == "point" && scene->lights[i].object >= 0) objp = int(i);
    if (scene->lights[i].type == "point" && scene->lights[i].object < 0) point = int(i);
  }
  s[size_t(distant)] = 0;
  fs::create_directories(dir / "out" / "sub");
  RewriteOptions o;
  o.outputPath = (dir / "out" / "sub" / "scene.pbrt").string();
  RewriteResult r = rw.Rewrite(s, o);
  SceneRewriter::Write(r);
  std::string top = ReadText(o.outputPath);
  CHECK(top.find("Include \"../../geom.pbrt\"") != std::string::npos);
  CHECK(top.find("Include \"inc.lsc.pbrt\"") != std::string::npos);
  CHECK(top.find("\"string filename\" \"../../tex.png\"") != std::string::npos);
  CHECK(top.find("\"string filename\" \"out.exr\"") != std::string::npos);  // Film output: not a scene asset
  auto out = ParseFiles({o.outputPath});
  CHECK(out->lights.size() == scene->lights.size() - 1);

  // Overwriting an input without in-place is refused; so is removing an instanced light.
  o.outputPath = (dir / "scene.pbrt").string();
  CHECK_THROWS_AS(rw.Rewrite(s, o), RewriteError);
  o.outputPath = (dir / "x.pbrt").string();
  std::vector<float> bad = s;
  bad[size_t(objp)] = 0;
  CHECK_THROWS_WITH_AS(rw.Rewrite(bad, o), doctest::Contains("ObjectBegin"), RewriteError);
  bad = s;
  bad.pop_back();
  CHECK_THROWS_AS(rw.Rewrite(bad, o), RewriteError);

  // Read-only folder: clear error, nothing written.
  if (geteuid() != 0) {
    fs::create_directories(dir / "ro");
    chmod((dir / "ro").c_str(), 0555);
    o.outputPath = (dir / "ro" / "scene.pbrt").string();
    RewriteResult rr = rw.Rewrite(s, o);
    CHECK_THROWS_WITH_AS(SceneRewriter::Write(rr), doctest::Contains("not writable"), RewriteError);
    CHECK(fs::is_empty(dir / "ro"));
    chmod((dir / "ro").c_str(), 0755);
  } else {
    // Root writes anywhere: use a folder no one can create files in.
    o.outputPath = "/proc/lsc_rewriter_test.pbrt";
    RewriteResult rr = rw.Rewrite(s, o);
    CHECK_THROWS_WITH_AS(SceneRewriter::Write(rr), doctest::Contains("cannot write"), RewriteError);
    CHECK_FALSE(fs::exists("/proc/lsc_rewriter_test.pbrt"));
  }
  o.outputPath = (dir / "no" / "such" / "folder" / "scene.pbrt").string();
  RewriteResult missing = rw.Rewrite(s, o);
  CHECK_THROWS_WITH_AS(SceneRewriter::Write(missing), doctest::Contains("does not exist"), RewriteError);

  // In place: the originals change, no new files.
  std::vector<float> s2(scene->lights.size(), 1.f);
  s2[size_t(point)] = 0;
  RewriteOptions ip;
  ip.inPlace = true;
  RewriteResult r2 = rw.Rewrite(s2, ip);
  REQUIRE(r2.files.size() == 1);
  SceneRewriter::Write(r2);
  CHECK(ReadText(dir / "scene.pbrt").find("\"rgb I\" [1 2 3]") == std::string::npos);
  CHECK(ReadText(dir / "lights" / "inc.pbrt").find("distant") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("lsc rewriter: nested area lights are not removable, number format round-trips") {
  auto scene = ParseString(
      "WorldBegin\nAttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\n"
      "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\nShape \"sphere\"\nAttributeEnd\n"
      "AttributeEnd\nAttributeBegin\nAreaLightSource \"diffuse\" \"spectrum L\" [400 1 700 2]\nShape \"sphere\"\n"
      "AttributeEnd\nWorldEnd\n",
      "mem.pbrt", ".");
  REQUIRE(scene->lights.size() == 3);
  SceneRewriter rw(*scene);
  CHECK(rw.Editability()[0].removable);
  CHECK_FALSE(rw.Editability()[1].removable);
  CHECK(rw.Editability()[1].scalable);
  CHECK(rw.Editability()[2].removable);
  for (float v : {0.1f, 1.f / 3.f, 2.f, 1234.5678f, 1e-7f}) CHECK(std::stof(FormatSceneNumber(v)) == v);
}

TEST_CASE("lsc rewriter: several top-level files are rewritten as one scene") {
  // pbrt-v3 reads several files given on its command line as one scene, in
  // order. Here the camera is in the first, the world with the lights in the
  // second: the change is in the second file.
  fs::path dir = fs::temp_directory_path() / ("lsc_rw_multi_" + std::to_string(getpid()));
  fs::remove_all(dir);
  WriteText(dir / "camera.pbrt", "# camera\nLookAt 0 0 -5 0 0 0 0 1 0\nCamera \"perspective\"\n");
  WriteText(dir / "world.pbrt",
            "WorldBegin\n# the key\nLightSource \"point\" \"rgb I\" [1 1 1]\n"
            "LightSource \"point\" \"rgb I\" [2 2 2] \"point from\" [1 0 0]\n"
            "Shape \"sphere\"\nWorldEnd\n");
  auto scene = ParseFiles({(dir / "camera.pbrt").string(), (dir / "world.pbrt").string()});
  REQUIRE(scene->lights.size() == 2);
  SceneRewriter rw(*scene);
  RewriteOptions o;
  o.outputPath = (dir / "camera.lsc.pbrt").string();
  RewriteResult r = rw.Rewrite({0.f, 3.f}, o);
  REQUIRE(r.topLevelFiles.size() == 2);
  CHECK(r.topLevelFiles[0] == o.outputPath);
  CHECK(fs::path(r.topLevelFiles[1]).filename() == "world.lsc.pbrt");
  SceneRewriter::Write(r);
  CHECK(ReadText(dir / "camera.lsc.pbrt") == ReadText(dir / "camera.pbrt"));
  CHECK(ReadText(dir / "world.pbrt").find("[1 1 1]") != std::string::npos);  // input untouched
  CHECK(ReadText(dir / "world.lsc.pbrt") ==
        "WorldBegin\n# the key\n"  // a statement alone on its line goes with its line
        "LightSource \"point\" \"rgb scale\" [3 3 3] \"rgb I\" [2 2 2] \"point from\" [1 0 0]\n"
        "Shape \"sphere\"\nWorldEnd\n");
  bool noted = false;
  for (const std::string &n : r.notes) noted = noted || n.find("world.lsc.pbrt") != std::string::npos;
  CHECK(noted);
  auto out = ParseFiles(r.topLevelFiles);
  REQUIRE(out->lights.size() == 1);
  CHECK(out->lights[0].params.FindAnyType("scale")->numbers == std::vector<double>{3, 3, 3});
  fs::remove_all(dir);
}
