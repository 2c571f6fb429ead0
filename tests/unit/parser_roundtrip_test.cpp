// --cat round trip: FormatScene output parses to an equivalent scene, for a
// feature-rich scene of our own and for every top-level .pbrt file of the
// shared corpus (../shared/pbrt-v3-scenes and ../shared/refs/scenes).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "parser_test_util.h"

using namespace lsc;
using namespace lsc::parser_test;

namespace {

const char *kRich = R"(# feature-rich scene for the --cat round trip
TransformTimes 0 1
ActiveTransform StartTime
Translate 0 0 0.1
ActiveTransform EndTime
Translate 0 0 -0.1
ActiveTransform All
Scale -1 1 1
LookAt 0 1 -5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 38.5 ] "float lensradius" .05 "float focaldistance" 5.
  "float screenwindow" [-1 1 -0.75 0.75]
Sampler "halton" "integer pixelsamples" 16
Film "image" "integer xresolution" [160] "integer yresolution" [120]
  "string filename" "out \"quoted\"\t.exr" "float cropwindow" [0 1 0 1] "float scale" 1.5
PixelFilter "mitchell" "float B" 0.333333333333333314829616256247 "float C" 1e-3
Integrator "volpath" "integer maxdepth" [ 5 ] "string lightsampler" "power"
Accelerator "bvh" "integer maxnodeprims" 4
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [.01 .01 .01] "color sigma_s" [.1 .1 .1]
  "float g" -0.3 "string preset" ""
MediumInterface "" "fog"
WorldBegin
CoordinateSystem "origin"
Texture "checks" "spectrum" "checkerboard" "float uscale" [8] "float vscale" 8
  "rgb tex1" [1 0 0] "rgb tex2" [0 0 1] "string mapping" "uv"
Texture "bumps" "float" "fbm" "integer octaves" 6 "float roughness" 0.5
TransformBegin
  Scale 3 3 3
  Texture "marble" "color" "marble" "float scale" 2
TransformEnd
Texture "both" "float" "constant" "float value" 0.5
Texture "both" "spectrum" "constant" "rgb value" [0.5 0.5 0.5]
Texture "mixed" "spectrum" "mix" "texture tex1" "checks" "texture tex2" "marble" "texture amount" "both"
MakeNamedMaterial "gold" "string type" "metal" "spectrum eta" [400 0.2 500 0.5 600 0.3]
  "spectrum k" "spds/Au.k.spd" "float uroughness" 0.01 "float vroughness" 0.05 "bool remaproughness" "false"
MakeNamedMaterial "glass" "string type" "glass" "float index" 1.5
MakeNamedMaterial "mixy" "string type" "mix" "string namedmaterial1" "gold" "string namedmaterial2" "glass"
  "rgb amount" [0.3 0.3 0.3]
LightSource "infinite" "string mapname" "env.exr" "rgb L" [1 1 1] "integer samples" 4
LightSource "distant" "point from" [0 10 0] "point to" [0 0 0] "blackbody L" [5500 1] "string lightgroup" "sun"
AttributeBegin
  Translate 0 3 0
  Rotate 90 1 0 0
  AreaLightSource "diffuse" "blackbody L" [6500 2 3000 1] "bool twosided" true "string lightgroup" "panel"
  ReverseOrientation
  Shape "disk" "float radius" 0.5
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
    "point P" [-1 0 -1  1 0 -1  1 0 1  -1 0 1] "normal N" [0 1 0 0 1 0 0 1 0 0 1 0]
    "point2 uv" [0 0 1 0 1 1 0 1] "vector S" [1 0 0 1 0 0 1 0 0 1 0 0]
AttributeEnd
AttributeBegin
  MediumInterface "fog" ""
  Material ""
  Shape "sphere" "float radius" 2
AttributeEnd
AttributeBegin
  NamedMaterial "mixy"
  Material "plastic" "texture Kd" "mixed" "texture bumpmap" "bumps" "float roughness" 0x1p-3
  Shape "plymesh" "string filename" "meshes/mesh.ply" "texture alpha" "both"
  Material "uber" "spectrum Kd" "metal-Cu-eta" "xyz Ks" [0.2 0.3 0.4] "rgb opacity" [.9 .9 .9]
  Shape "curve" "point P" [0 0 0 1 1 0 2 1 0 3 0 0] "float width0" 0.1 "float width1" 0.01
    "string type" "cylinder" "vector2 dummy" [1 2]
AttributeEnd
ObjectBegin "pair"
  Shape "sphere" "float radius" 0.1
  Translate 0.3 0 0
  Shape "sphere" "float radius" 0.1 "float zmin" -0.05 "float zmax" 0.05 "float phimax" 270
ObjectEnd
AttributeBegin
  ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1]
  ObjectInstance "pair"
  Transform [0.5 0 0 0 0 0.5 0 0 0 0 0.5 0 -1 -2 -3 1]
  ObjectInstance "pair"
AttributeEnd
CoordSysTransform "camera"
LightSource "spot" "point from" [0 0 0] "point to" [0 0 1] "float coneangle" 20 "float conedeltaangle" 5
  "rgb I" [ 1e2 1e+2 100. ] "string lightgroup" "headlamp"
CoordSysTransform "origin"
ActiveTransform EndTime
Rotate 45 0 1 0
ActiveTransform All
Shape "cylinder" "float radius" 1 "float zmin" -1 "float zmax" 1
Identity
LightSource "point" "point from" [0 2 0] "rgb I" [3 3 3] "rgb scale" [1 0.5 0.25]
WorldEnd
)";

bool RoundTrips(const SceneDescription &scene, std::string *why) {
  std::string printed = FormatScene(scene);
  std::unique_ptr<SceneDescription> again;
  try {
    again = ParseString(printed, "cat.pbrt", scene.searchDirectory);
  } catch (const ParseError &e) {
    *why = std::string("FormatScene output does not parse: ") + e.what();
    return false;
  }
  if (!EquivalentScenes(scene, *again, why)) return false;
  // Printing is a fixed point once Includes are expanded (the first print
  // still has "# Include" comments where the Include statements were).
  std::string second = FormatScene(*again);
  if (printed.find("# Include") == std::string::npos) {
    if (second != printed) {
      *why = "second FormatScene differs";
      return false;
    }
  } else if (FormatScene(*ParseString(second, "cat2.pbrt", scene.searchDirectory)) != second) {
    *why = "third FormatScene differs";
    return false;
  }
  return true;
}

}  // namespace

TEST_CASE("--cat round trip of a feature-rich scene") {
  auto scene = ParseString(kRich, "rich.pbrt", "");
  CHECK(scene->lights.size() == 5);
  CHECK(scene->shapes.size() == 8);
  CHECK(scene->instances.size() == 2);
  CHECK(scene->textures.size() == 6);
  CHECK(scene->shapes.back().objectToWorld.IsAnimated());
  CHECK(scene->camera.cameraToWorld.IsAnimated());
  // Texture names in both maps resolve to the right kind.
  const Param *amount = scene->textures[5].params.FindAnyType("amount");
  REQUIRE(amount);
  CHECK(scene->textures[size_t(scene->FindTexture(*amount, true))].isFloat);
  CHECK_FALSE(scene->textures[size_t(scene->FindTexture(*amount, false))].isFloat);
  std::string why;
  CHECK_MESSAGE(RoundTrips(*scene, &why), why);

  // EquivalentScenes is not trivially true: a changed number, string,
  // parameter type or graphics state is reported.
  auto changed = [&](const std::string &from, const std::string &to) {
    std::string text = kRich;
    size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    auto other = ParseString(text, "rich.pbrt", "");
    std::string w;
    bool eq = EquivalentScenes(*scene, *other, &w);
    CHECK_MESSAGE(!eq, from << " -> " << to);
    return w;
  };
  CHECK(Contains(changed("\"float radius\" 0.5", "\"float radius\" 0.50000000000000011"), "numbers differ"));
  CHECK(Contains(changed("\"meshes/mesh.ply\"", "\"meshes/mesh2.ply\""), "strings differ"));
  CHECK(Contains(changed("\"color sigma_s\"", "\"rgb sigma_s\""), "declaration differs"));
  CHECK(!changed("  ReverseOrientation\n", "").empty());
  CHECK(!changed("\"string lightgroup\" \"sun\"", "\"string lightgroup\" \"moon\"").empty());
}

TEST_CASE("--cat round trip of every corpus scene") {
  std::vector<std::filesystem::path> roots = {std::filesystem::path(LSC_SHARED_DIR) / "pbrt-v3-scenes",
                                              std::filesystem::path(LSC_SHARED_DIR) / "refs" / "scenes"};
  std::vector<std::string> files;
  for (const auto &root : roots) {
    if (!std::filesystem::is_directory(root)) {
      MESSAGE("skipped: " << root.string() << " not present");
      continue;
    }
    for (const auto &e : std::filesystem::recursive_directory_iterator(root))
      if (e.is_regular_file() && e.path().extension() == ".pbrt") files.push_back(e.path().string());
  }
  if (files.empty()) return;
  std::sort(files.begin(), files.end());

  // Rule for telling top-level files from Include-only fragments: every file
  // is parsed; a file may fail only if some file that parsed Includes it
  // (fragments start with world-block statements and fail on their own).
  std::set<std::string> included, failed;
  std::map<std::string, std::string> failures;
  int topLevel = 0;
  for (const std::string &f : files) {
    std::unique_ptr<SceneDescription> scene;
    try {
      scene = ParseFiles({f});
    } catch (const ParseError &e) {
      failed.insert(std::filesystem::weakly_canonical(f).string());
      failures[f] = e.what();
      continue;
    }
    ++topLevel;
    for (int i = 1; i < scene->files.Count(); ++i)
      included.insert(std::filesystem::weakly_canonical(scene->files.Get(i).path).string());
    // The corpus's own mistakes, which pbrt-v3 reports as errors too (and
    // renders on; lsc-pbrt does with --permissive): they must be reported,
    // and nothing else may be.
    static const std::vector<std::pair<std::string, std::string>> kCorpusErrors = {
        {"contemporary-bathroom.pbrt", "NamedMaterial \"light\" unknown"},
        {"contemporary-bathroom.pbrt", "NamedMaterial \"low_light\" unknown"},
    };
    const std::string name = std::filesystem::path(f).filename().string();
    for (const auto &[file, message] : kCorpusErrors) {
      if (file != name) continue;
      bool reported = false;
      for (const Diagnostic &d : scene->diagnostics)
        reported = reported || (d.severity == Diagnostic::Severity::Error && d.message.find(message) != std::string::npos);
      CHECK_MESSAGE(reported, f << ": the corpus's error '" << message << "' was not reported");
    }
    for (const Diagnostic &d : scene->diagnostics) {
      const bool known = std::any_of(kCorpusErrors.begin(), kCorpusErrors.end(), [&](const auto &k) {
        return k.first == name && d.message.find(k.second) != std::string::npos;
      });
      CHECK_MESSAGE((d.severity != Diagnostic::Severity::Error || known), f << ": " << d.message);
    }
    std::string why;
    CHECK_MESSAGE(RoundTrips(*scene, &why), f << ": " << why);
  }
  for (const auto &[f, msg] : failures)
    CHECK_MESSAGE(included.count(std::filesystem::weakly_canonical(f).string()) == 1,
                  "top-level file fails to parse: " << msg);
  MESSAGE(topLevel << " top-level scenes round-tripped, " << failures.size() << " Include-only fragments");
  CHECK(topLevel >= 20);
}
