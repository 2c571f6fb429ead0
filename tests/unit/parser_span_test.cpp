// Spans: deleting every LightSource / AreaLightSource statement of a scene
// spread over three files through SpanEditor gives exactly the expected
// texts (written out here by hand), file by file.
#include <doctest/doctest.h>

#include "parser/span_edit.h"
#include "parser_test_util.h"

using namespace lsc;
using namespace lsc::parser_test;

namespace {

const char *kMain =
    "# main scene\n"
    "LookAt 0 0 -5  0 0 0  0 1 0\n"
    "Camera \"perspective\" \"float fov\" 40\n"
    "WorldBegin\n"
    "# key light\n"
    "LightSource \"point\" \"rgb I\" [ 10 10 10 ]\n"
    "  \"point from\" [0 4 0]   # trailing comment stays\n"
    "Include \"lights.pbrt\"\n"
    "AttributeBegin\n"
    "  AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
    "  Shape \"disk\" \"float radius\" 1\n"
    "AttributeEnd\n"
    "Include \"sub/geo.pbrt\"\n"
    "WorldEnd\n";

const char *kLights =
    "# lights file\r\n"
    "AttributeBegin\r\n"
    "    LightSource \"spot\" \"point from\" [0 5 0] \"point to\" [0 0 0]\r\n"
    "        \"float coneangle\" [30]\r\n"
    "    LightSource \"point\" \"rgb I\" [1 1 1] LightSource \"point\" \"rgb I\" [2 2 2]\r\n"
    "AttributeEnd\r\n"
    "AttributeBegin\r\n"
    "  AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ] # lamp\r\n"
    "  Shape \"sphere\" \"float radius\" 0.1\r\n"
    "AttributeEnd\r\n";

// No line break at the end of the file.
const char *kGeo =
    "Shape \"sphere\" # ball\n"
    "AreaLightSource \"diffuse\" \"string lightgroup\" \"g\"\n"
    "Shape \"disk\"\n"
    "LightSource \"distant\"";

const char *kMainExpected =
    "# main scene\n"
    "LookAt 0 0 -5  0 0 0  0 1 0\n"
    "Camera \"perspective\" \"float fov\" 40\n"
    "WorldBegin\n"
    "# key light\n"
    "   # trailing comment stays\n"
    "Include \"lights.pbrt\"\n"
    "AttributeBegin\n"
    "  Shape \"disk\" \"float radius\" 1\n"
    "AttributeEnd\n"
    "Include \"sub/geo.pbrt\"\n"
    "WorldEnd\n";

const char *kLightsExpected =
    "# lights file\r\n"
    "AttributeBegin\r\n"
    "AttributeEnd\r\n"
    "AttributeBegin\r\n"
    "   # lamp\r\n"
    "  Shape \"sphere\" \"float radius\" 0.1\r\n"
    "AttributeEnd\r\n";

const char *kGeoExpected =
    "Shape \"sphere\" # ball\n"
    "Shape \"disk\"";

}  // namespace

TEST_CASE("spans: deleting all lights across Included files") {
  TempDir dir("spans");
  std::string main = dir.Write("main.pbrt", kMain);
  dir.Write("lights.pbrt", kLights);
  dir.Write("sub/geo.pbrt", kGeo);
  auto scene = ParseFiles({main});
  REQUIRE(scene->files.Count() == 3);
  CHECK(scene->files.Get(1).displayName == "lights.pbrt");
  CHECK(scene->files.Get(1).includedFrom == 0);
  CHECK(scene->files.Get(2).displayName == "sub/geo.pbrt");

  // Entities and spans point into the right files.
  REQUIRE(scene->lights.size() == 8);
  CHECK(scene->lights[0].span.file == 0);
  CHECK(scene->Location(scene->lights[0].span) == main + ":6:1");
  CHECK(scene->files.Text(scene->lights[0].span) ==
        "LightSource \"point\" \"rgb I\" [ 10 10 10 ]\n  \"point from\" [0 4 0]");
  CHECK(scene->lights[1].span.file == 1);
  CHECK(scene->Location(scene->lights[1].span) == "lights.pbrt:3:5");
  CHECK(scene->files.Text(scene->lights[4].span) == "AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ]");
  CHECK(scene->lights[4].isArea);
  CHECK(scene->lights[4].shapes == std::vector<int>{0});
  CHECK(scene->lights[5].shapes == std::vector<int>{1});
  CHECK(scene->lights[6].shapes == std::vector<int>{3});
  CHECK(scene->shapes[2].areaLight == -1);  // AttributeEnd in main.pbrt ended the area light
  CHECK(scene->lights[7].span.file == 2);
  CHECK(scene->lights[6].lightGroup == "g");
  // The Include's span and the included file's record of it.
  const Directive &inc = scene->directives[size_t(scene->lights[1].directive - 2)];
  CHECK(inc.kind == DirectiveKind::Include);
  CHECK(inc.includedFile == 1);
  CHECK(scene->files.Text(scene->files.Get(1).includeSpan) == "Include \"lights.pbrt\"");
  // Parameter spans.
  const Param *from = scene->lights[0].params.FindAnyType("from");
  REQUIRE(from);
  CHECK(scene->files.Text(from->declSpan) == "\"point from\"");
  CHECK(scene->files.Text(from->valueSpan) == "[0 4 0]");
  CHECK(scene->files.Text(from->span) == "\"point from\" [0 4 0]");

  SpanEditor ed(scene->files);
  for (const Directive &d : scene->directives)
    if (d.kind == DirectiveKind::LightSource || d.kind == DirectiveKind::AreaLightSource) ed.DeleteStatement(d.span);
  std::map<int, std::string> out;
  std::string err;
  REQUIRE(ed.Apply(&out, &err));
  REQUIRE(out.size() == 3);
  CHECK(out[0] == kMainExpected);
  CHECK(out[1] == kLightsExpected);
  CHECK(out[2] == kGeoExpected);

  // The edited files still parse, without lights.
  dir.Write("main.pbrt", out[0]);
  dir.Write("lights.pbrt", out[1]);
  dir.Write("sub/geo.pbrt", out[2]);
  auto again = ParseFiles({main});
  CHECK(again->lights.empty());
  CHECK(again->shapes.size() == scene->shapes.size());
}

TEST_CASE("spans: SpanEditor replace, insert, plain delete and overlap errors") {
  auto scene = ParseString("WorldBegin\nLightSource \"point\" \"rgb I\" [1 1 1]\nWorldEnd\n", "t.pbrt", "");
  const Param &I = scene->lights[0].params.Items()[0];
  {
    SpanEditor ed(scene->files);
    ed.Replace(I.valueSpan, "[0.5 0.5 0.5]");
    ed.Insert(0, scene->lights[0].span.begin, "# scaled\n");
    std::map<int, std::string> out;
    REQUIRE(ed.Apply(&out));
    CHECK(out[0] == "WorldBegin\n# scaled\nLightSource \"point\" \"rgb I\" [0.5 0.5 0.5]\nWorldEnd\n");
  }
  {
    SpanEditor ed(scene->files);
    ed.Delete(scene->lights[0].span);  // without line removal
    std::map<int, std::string> out;
    REQUIRE(ed.Apply(&out));
    CHECK(out[0] == "WorldBegin\n\nWorldEnd\n");
  }
  {
    SpanEditor ed(scene->files);
    ed.DeleteStatement(scene->lights[0].span);
    ed.Replace(I.valueSpan, "[2 2 2]");  // inside the deleted statement
    std::map<int, std::string> out;
    std::string err;
    CHECK_FALSE(ed.Apply(&out, &err));
    CHECK(Contains(err, "overlapping edits in t.pbrt"));
  }
  {
    SpanEditor ed(scene->files);
    SourceSpan bad = I.valueSpan;
    bad.end = 100000;
    ed.Delete(bad);
    std::map<int, std::string> out;
    std::string err;
    CHECK_FALSE(ed.Apply(&out, &err));
    CHECK(Contains(err, "out of range"));
  }
}

TEST_CASE("spans: a statement continued after an Include (pbrt-v3 token stream)") {
  // As in the corpus cloud scene: the Included file ends inside
  // MakeNamedMedium and the includer adds parameters after the Include.
  TempDir dir("cross");
  dir.Write("grid.pbrt", "MakeNamedMedium \"smoke\" \"string type\" \"heterogeneous\"\n  \"float density\" [0 1]");
  std::string main = dir.Write("main.pbrt",
                               "WorldBegin\nInclude \"grid.pbrt\"\n  \"rgb sigma_a\" [1 2 3]\nWorldEnd\n");
  auto scene = ParseFiles({main});
  REQUIRE(scene->media.size() == 1);
  const MediumEntity &m = scene->media[0];
  CHECK(m.params.Items().size() == 3);
  CHECK(m.params.FindSpectrum("sigma_a") != nullptr);
  const Directive &d = scene->directives[size_t(m.directive)];
  CHECK(d.crossesFiles);
  CHECK(d.span.file == 1);
  CHECK(scene->files.Text(d.span) ==
        "MakeNamedMedium \"smoke\" \"string type\" \"heterogeneous\"\n  \"float density\" [0 1]");
}
