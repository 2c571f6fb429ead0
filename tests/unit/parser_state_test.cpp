// Graphics state applied as pbrt-v3 (mmp/pbrt-v3 13d871f api.cpp) applies it.
#include <doctest/doctest.h>

#include <cstdio>

#include "parser_test_util.h"

using namespace lsc;
using namespace lsc::parser_test;

namespace {
std::unique_ptr<SceneDescription> Parse(const std::string &text, const ParseOptions &opts = {}) {
  return ParseString(text, "t.pbrt", "", opts);
}
bool Near(const Vec3f &a, const Vec3f &b, float eps = 1e-5f) {
  return std::abs(a.x - b.x) < eps && std::abs(a.y - b.y) < eps && std::abs(a.z - b.z) < eps;
}
bool HasDiag(const SceneDescription &s, const std::string &frag) {
  for (const Diagnostic &d : s.diagnostics)
    if (d.message.find(frag) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("state: CTM composition order") {
  // Translate then Scale: points are scaled first, then translated.
  auto s = Parse("WorldBegin\nTranslate 1 0 0\nScale 2 2 2\nShape \"sphere\"\n"
                 "Identity\nRotate 90 0 0 1\nTranslate 1 0 0\nShape \"sphere\"\n"
                 "Identity\nConcatTransform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1]\nScale 2 1 1\nShape \"sphere\"\n"
                 "Transform [2 0 0 0  0 2 0 0  0 0 2 0  0 0 1 1]\nShape \"sphere\"\nWorldEnd\n");
  REQUIRE(s->shapes.size() == 4);
  CHECK(Near(s->shapes[0].objectToWorld.start.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(3, 0, 0)));
  // Rotate then Translate: translate first (to (2,0,0)), then rotate about z to (0,2,0).
  CHECK(Near(s->shapes[1].objectToWorld.start.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(0, 2, 0)));
  // Matrices are given column-major (translation in the last four numbers).
  CHECK(Near(s->shapes[2].objectToWorld.start.ApplyPoint(Vec3f(1, 1, 1)), Vec3f(7, 7, 8)));
  CHECK(Near(s->shapes[3].objectToWorld.start.ApplyPoint(Vec3f(1, 1, 1)), Vec3f(2, 2, 3)));
  CHECK_FALSE(s->shapes[0].objectToWorld.IsAnimated());
}

TEST_CASE("state: WorldBegin resets the CTM, camera transforms and named systems") {
  auto s = Parse("LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n"
                 "Shape \"sphere\"\n"
                 "CoordSysTransform \"camera\"\nLightSource \"point\"\n"
                 "CoordSysTransform \"world\"\nTranslate 0 1 0\nCoordinateSystem \"up\"\nIdentity\n"
                 "CoordSysTransform \"up\"\nLightSource \"point\"\n"
                 "CoordSysTransform \"nowhere\"\nWorldEnd\n");
  CHECK(s->shapes[0].objectToWorld.start.IsIdentity());
  // The camera sits at (0,0,-5): camera-to-world maps its origin there.
  CHECK(Near(s->camera.cameraToWorld.start.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 0, -5)));
  CHECK(Near(s->worldToCamera.start.ApplyPoint(Vec3f(0, 0, -5)), Vec3f(0, 0, 0)));
  CHECK(s->camera.type == "perspective");
  // "camera" = inverse of the CTM at Camera.
  REQUIRE(s->lights.size() == 2);
  CHECK(s->lights[0].lightToWorld.start == s->camera.cameraToWorld.start);
  CHECK(s->namedCoordinateSystems.at("camera") == s->camera.cameraToWorld.start);
  CHECK(Near(s->lights[1].lightToWorld.start.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 1, 0)));
  CHECK(HasDiag(*s, "couldn't find named coordinate system \"nowhere\""));
}

TEST_CASE("state: ActiveTransform and TransformTimes give animated transforms") {
  auto s = Parse("TransformTimes 0.25 0.75\nCamera \"perspective\"\nWorldBegin\n"
                 "ActiveTransform EndTime\nTranslate 0 0 1\nActiveTransform All\nShape \"sphere\"\n"
                 "ActiveTransform StartTime\nTranslate 0 0 1\nActiveTransform All\nShape \"sphere\"\n"
                 "AttributeBegin\nActiveTransform EndTime\nAttributeEnd\nTranslate 1 0 0\nShape \"sphere\"\n"
                 "WorldEnd\n");
  REQUIRE(s->shapes.size() == 3);
  const AnimatedTransform &a = s->shapes[0].objectToWorld;
  CHECK(a.IsAnimated());
  CHECK(a.start.IsIdentity());
  CHECK(Near(a.end.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 0, 1)));
  CHECK(a.startTime == 0.25f);
  CHECK(a.endTime == 0.75f);
  CHECK(s->camera.cameraToWorld.startTime == 0.25f);
  // Both now translated by (0,0,1): no longer animated.
  CHECK_FALSE(s->shapes[1].objectToWorld.IsAnimated());
  // AttributeEnd restores the active-transform bits.
  CHECK_FALSE(s->shapes[2].objectToWorld.IsAnimated());
  CHECK(Near(s->shapes[2].objectToWorld.start.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(1, 0, 1)));
}

TEST_CASE("state: AttributeBegin/End and TransformBegin/End scopes") {
  auto s = Parse("WorldBegin\n"
                 "Texture \"outer\" \"spectrum\" \"constant\"\n"
                 "MakeNamedMaterial \"global\" \"string type\" \"matte\"\n"
                 "AttributeBegin\n"
                 "  ReverseOrientation\n"
                 "  Translate 1 0 0\n"
                 "  Texture \"inner\" \"float\" \"constant\"\n"
                 "  MakeNamedMaterial \"scoped\" \"string type\" \"mirror\"\n"
                 "  Material \"plastic\"\n"
                 "  MediumInterface \"a\" \"b\"\n"
                 "  Shape \"sphere\" \"texture alpha\" \"inner\" \"texture x\" \"outer\"\n"
                 "AttributeEnd\n"
                 "Shape \"sphere\" \"texture alpha\" \"inner\" \"texture x\" \"outer\"\n"
                 "NamedMaterial \"scoped\"\n"
                 "Shape \"sphere\"\n"
                 "TransformBegin\n"
                 "  Translate 0 5 0\n"
                 "  Material \"glass\"\n"
                 "TransformEnd\n"
                 "Shape \"sphere\"\n"
                 "WorldEnd\n");
  REQUIRE(s->shapes.size() == 4);
  const ShapeEntity &in = s->shapes[0], &out = s->shapes[1];
  CHECK(in.reverseOrientation);
  CHECK_FALSE(out.reverseOrientation);
  CHECK(Near(in.objectToWorld.start.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(1, 0, 0)));
  CHECK(out.objectToWorld.start.IsIdentity());
  CHECK(in.media.inside == "a");
  CHECK(in.media.outside == "b");
  CHECK(out.media.outside.empty());
  CHECK(s->materials[size_t(in.material)].type == "plastic");
  // Before any Material: pbrt-v3's default matte (a synthetic entry).
  CHECK(s->materials[size_t(out.material)].type == "matte");
  CHECK(s->materials[size_t(out.material)].IsSyntheticDefault());
  // Textures are graphics state: "inner" is gone after AttributeEnd.
  CHECK(in.params.FindAnyType("alpha")->floatTexture >= 0);
  CHECK(out.params.FindAnyType("alpha")->floatTexture == -1);
  CHECK(out.params.FindAnyType("alpha")->texture == -1);
  CHECK(out.params.FindAnyType("x")->spectrumTexture == 0);
  CHECK(s->FindTexture(*out.params.FindAnyType("x"), false) == 0);
  CHECK(s->FindTexture(*out.params.FindAnyType("x"), true) == -1);
  // pbrt-v3 keeps named materials in the graphics state too: "scoped" was
  // forgotten at AttributeEnd, so NamedMaterial warns and keeps the material.
  CHECK(HasDiag(*s, "NamedMaterial \"scoped\" unknown"));
  CHECK(s->shapes[2].material == out.material);
  // TransformBegin/End restores only the CTM: the Material stays.
  CHECK(s->materials[size_t(s->shapes[3].material)].type == "glass");
  CHECK(s->shapes[3].objectToWorld.start.IsIdentity());

  // With scopedNamedMaterials = false named materials outlive AttributeEnd
  // (named media always do) while textures are still popped.
  ParseOptions global;
  global.scopedNamedMaterials = false;
  auto g = Parse("WorldBegin\nAttributeBegin\nMakeNamedMaterial \"m\" \"string type\" \"mirror\"\n"
                 "Texture \"t\" \"float\" \"constant\"\nMakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"
                 "AttributeEnd\nNamedMaterial \"m\"\nMediumInterface \"fog\" \"fog\"\n"
                 "Shape \"sphere\" \"texture alpha\" \"t\"\nWorldEnd\n",
                 global);
  REQUIRE(g->shapes.size() == 1);
  CHECK(g->materials[size_t(g->shapes[0].material)].type == "mirror");
  CHECK(g->materials[size_t(g->shapes[0].material)].name == "m");
  CHECK(g->shapes[0].params.Items()[0].texture == -1);
  CHECK_FALSE(HasDiag(*g, "undefined"));
}

TEST_CASE("state: materials, mix inputs, none and consumed parameters") {
  auto s = Parse("WorldBegin\n"
                 "MakeNamedMaterial \"a\" \"string type\" \"matte\"\n"
                 "MakeNamedMaterial \"b\" \"string type\" \"mirror\"\n"
                 "Material \"mix\" \"string namedmaterial1\" \"a\" \"string namedmaterial2\" \"b\" \"rgb amount\" [.5 .5 .5]\n"
                 "Shape \"sphere\"\n"
                 "Material \"none\"\nShape \"sphere\"\n"
                 "Material \"\"\nShape \"sphere\"\n"
                 "MakeNamedMaterial \"notype\" \"float x\" 1\n"
                 "Material \"mix\" \"string namedmaterial1\" \"zz\"\n"
                 "WorldEnd\n");
  REQUIRE(s->shapes.size() == 3);
  const MaterialEntity &mix = s->materials[size_t(s->shapes[0].material)];
  CHECK(mix.type == "mix");
  CHECK(s->materials[size_t(mix.namedMaterial1)].name == "a");
  CHECK(s->materials[size_t(mix.namedMaterial2)].name == "b");
  // namedmaterial1/2 and "type" are consumed by the parser: not reported unused.
  REQUIRE(mix.params.Unused().size() == 1);
  CHECK(mix.params.Unused()[0]->name == "amount");
  CHECK(s->materials[0].params.Unused().empty());
  CHECK(s->shapes[1].material == -1);
  CHECK(s->shapes[2].material == -1);
  CHECK(HasDiag(*s, "MakeNamedMaterial \"notype\": no \"string type\" given"));
  CHECK(HasDiag(*s, "named material \"zz\" undefined for mix material"));
}

TEST_CASE("state: area lights, light groups, media and the camera medium") {
  auto s = Parse("MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"
                 "MediumInterface \"\" \"fog\"\nCamera \"perspective\"\n"
                 "MediumInterface \"\" \"\"\n"
                 "WorldBegin\n"
                 "LightSource \"point\" \"string lightgroup\" \"key\"\n"
                 "AttributeBegin\n"
                 "  MediumInterface \"fog\"\n"
                 "  AreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"string lightgroup\" \"panel\"\n"
                 "  Shape \"disk\"\n"
                 "  ReverseOrientation\n"
                 "  Shape \"sphere\"\n"
                 "AttributeEnd\n"
                 "Shape \"sphere\"\n"
                 "LightSource \"spot\" \"integer lightgroup\" 3\n"
                 "MediumInterface \"ghost\" \"fog\"\n"
                 "Shape \"sphere\"\n"
                 "WorldEnd\n");
  REQUIRE(s->lights.size() == 3);
  REQUIRE(s->shapes.size() == 4);
  CHECK(s->lights[0].lightGroup == "key");
  CHECK(s->lights[0].params.Unused().empty());
  const LightEntity &area = s->lights[1];
  CHECK(area.isArea);
  CHECK(area.type == "diffuse");
  CHECK(area.lightGroup == "panel");
  CHECK(area.outsideMedium == "fog");
  CHECK(area.shapes == std::vector<int>{0, 1});
  CHECK(s->shapes[0].areaLight == 1);
  CHECK(s->shapes[1].areaLight == 1);
  CHECK(s->shapes[1].reverseOrientation);
  CHECK(s->shapes[2].areaLight == -1);  // popped at AttributeEnd
  // A wrongly typed lightgroup is ignored with a warning (and marked used).
  CHECK(s->lights[2].lightGroup.empty());
  CHECK(HasDiag(*s, "parameter \"lightgroup\" must be a \"string\""));
  CHECK(s->lights[2].params.Unused().empty());
  CHECK(HasDiag(*s, "named medium \"ghost\" undefined"));
  // Behaviour 19: the camera medium is the outside medium current at WorldEnd.
  CHECK(s->camera.medium == "fog");
  REQUIRE(s->media.size() == 1);
  CHECK(s->media[0].name == "fog");
  CHECK(s->media[0].type == "homogeneous");
}

TEST_CASE("state: object instances") {
  auto s = Parse("WorldBegin\n"
                 "ObjectBegin \"tree\"\n  Translate 0 1 0\n  Shape \"sphere\"\n  Shape \"cone\"\nObjectEnd\n"
                 "Shape \"disk\"\n"
                 "Translate 5 0 0\nObjectInstance \"tree\"\n"
                 "ObjectInstance \"bush\"\n"
                 "AttributeBegin\n  AreaLightSource \"diffuse\"\n"
                 "  ObjectBegin \"lamp\"\n    Shape \"sphere\"\n  ObjectEnd\nAttributeEnd\n"
                 "WorldEnd\n");
  REQUIRE(s->objects.size() == 2);
  CHECK(s->objects[0].name == "tree");
  CHECK(s->objects[0].shapes == std::vector<int>{0, 1});
  CHECK(s->shapes[0].object == 0);
  CHECK(s->shapes[2].object == -1);
  // ObjectBegin pushes the CTM: the disk after ObjectEnd is untranslated.
  CHECK(s->shapes[2].objectToWorld.start.IsIdentity());
  REQUIRE(s->instances.size() == 2);
  CHECK(s->instances[0].object == 0);
  CHECK(Near(s->instances[0].instanceToWorld.start.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(5, 0, 0)));
  CHECK(s->instances[1].object == -1);
  CHECK(HasDiag(*s, "no object named \"bush\""));  // an error (pbrt-v3's is one too)
  // pbrt-v3 does not support area lights in instances.
  CHECK(s->shapes[3].object == 1);
  CHECK(s->shapes[3].areaLight == -1);
  CHECK(HasDiag(*s, "area lights are not supported with object instancing"));
}

TEST_CASE("state: options directives, Accelerator note, Attribute warning, duplicates") {
  auto s = Parse("Accelerator \"kdtree\" \"integer maxprims\" 4\n"
                 "Sampler \"halton\" \"integer pixelsamples\" 4 \"integer pixelsamples\" 8\n"
                 "Film \"image\" \"float Kd\" 1 \"rgb Kd\" [1 1 1]\n"
                 "PixelFilter \"gaussian\"\nIntegrator \"path\"\n"
                 "WorldBegin\nAttribute \"shape\" \"float radius\" 2\nWorldEnd\n");
  CHECK(s->accelerator.type == "kdtree");
  CHECK(s->accelerator.params.Unused().empty());
  bool note = false;
  for (const Diagnostic &d : s->diagnostics)
    if (d.severity == Diagnostic::Severity::Note && d.message.find("ignored: Embree builds the BVH") != std::string::npos)
      note = true;
  CHECK(note);
  CHECK(HasDiag(*s, "'Attribute' (a pbrt-v4 directive) is ignored"));
  // A later duplicate replaces the earlier one of the same kind only.
  CHECK(s->sampler.params.Items().size() == 1);
  CHECK(s->sampler.params.GetInt("pixelsamples", 0) == 8);
  CHECK(s->film.params.Items().size() == 2);
  CHECK(s->filter.type == "gaussian");
  CHECK(s->integrator.type == "path");
  CHECK(s->sawWorldEnd);
}

TEST_CASE("state: parameter values of every type") {
  auto s = Parse("WorldBegin\nShape \"x\" \"integer i\" [1 -2 +3] \"float f\" 2.5 \"point2 p2\" [1 2]\n"
                 "  \"vector2 v2\" [3 4] \"point3 p3\" [1 2 3] \"point p\" [4 5 6] \"vector v\" [0 1 0]\n"
                 "  \"normal n\" [0 0 1] \"normal3 n3\" [1 0 0] \"bool b\" \"true\" \"bool c\" false\n"
                 "  \"string s\" [\"a\" \"b\"] \"color c\" [.1 .2 .3] \"xyz z\" [1 1 1]\n"
                 "  \"blackbody bb\" [5000 1 6000 2] \"spectrum sp\" [400 1 500 2] \"spectrum named\" \"metal-Cu-eta\"\nWorldEnd\n");
  const ParamSet &p = s->shapes[0].params;
  CHECK(p.GetInts("i") == std::vector<int>{1, -2, 3});
  CHECK(p.GetFloat("f", 0) == 2.5f);
  CHECK(p.GetPoint2("p2", {}).y == 2.f);
  CHECK(p.Find("v2", ParamType::Vector2) != nullptr);
  CHECK(p.GetPoint3("p3", {}) == Vec3f(1, 2, 3));
  CHECK(p.GetPoint3("p", {}) == Vec3f(4, 5, 6));
  CHECK(p.GetVector3("v", {}) == Vec3f(0, 1, 0));
  CHECK(p.GetNormal3("n", {}) == Vec3f(0, 0, 1));
  CHECK(p.GetNormal3("n3", {}) == Vec3f(1, 0, 0));
  CHECK(p.GetBool("b", false));
  CHECK_FALSE(p.GetBool("c", true));
  CHECK(p.GetStrings("s") == std::vector<std::string>{"a", "b"});
  const Param *c = p.FindSpectrum("c");
  REQUIRE(c);
  CHECK(c->type == ParamType::RGB);
  CHECK(c->typeName == "color");
  CHECK(p.FindSpectrum("z")->type == ParamType::XYZ);
  CHECK(p.FindSpectrum("bb")->numbers.size() == 4);
  CHECK(p.FindSpectrum("sp")->numbers == std::vector<double>{400, 1, 500, 2});
  CHECK(p.FindSpectrum("named")->strings == std::vector<std::string>{"metal-Cu-eta"});
  // Typed lookups: a float is not found as an integer.
  CHECK(p.GetInt("f", 7) == 7);
  CHECK(p.Unused().empty());
}

TEST_CASE("state: Include paths resolve against the first file's directory, stdin") {
  TempDir dir("paths");
  dir.Write("scenes/geometry/a.pbrt", "Include \"geometry/b.pbrt\"\n");  // relative to scenes/, not geometry/
  dir.Write("scenes/geometry/b.pbrt", "Shape \"sphere\"\n");
  std::string main = dir.Write("scenes/main.pbrt", "WorldBegin\nInclude \"geometry/a.pbrt\"\nWorldEnd\n");
  auto s = ParseFiles({main});
  CHECK(s->shapes.size() == 1);
  CHECK(s->searchDirectory == (dir.path / "scenes").string());
  CHECK(s->ResolvePath("textures/x.png") == (dir.path / "scenes" / "textures" / "x.png").string());
  CHECK(s->ResolvePath("/abs/x.png") == "/abs/x.png");
  CHECK(s->files.Get(2).displayName == "geometry/b.pbrt");

  // "-" reads standard input.
  std::string in = dir.Write("stdin.pbrt", "WorldBegin\nShape \"disk\"\nWorldEnd\n");
  REQUIRE(std::freopen(in.c_str(), "r", stdin));
  auto fromStdin = ParseFiles({"-"});
  CHECK(fromStdin->shapes.size() == 1);
  CHECK(fromStdin->files.Get(0).displayName == "<stdin>");
  std::clearerr(stdin);
}
