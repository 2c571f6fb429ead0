// Malformed input: every case must end in a ParseError whose message is
// exactly "file:line:col: error: <what> (got '<token>')", never a crash,
// a hang or unbounded memory.
#include <doctest/doctest.h>

#include "parser_test_util.h"

using namespace lsc;
using namespace lsc::parser_test;

namespace {
// Checks the location prefix, a fragment of the description and the token.
void Expect(const std::string &text, const std::string &prefix, const std::string &what,
            const std::string &got, const std::string &name = "t.pbrt") {
  std::string e = ErrorOf(text, name);
  INFO("message: " << e);
  CHECK(StartsWith(e, prefix + " error: "));
  CHECK(Contains(e, what));
  CHECK(Contains(e, "(got '" + got + "')"));
  CHECK(e.back() == ')');
}
}  // namespace

TEST_CASE("parse errors: lexical") {
  Expect("WorldBegin\nShape \"sphere\n", "t.pbrt:2:7:", "unterminated string", "\"sphere\\n");
  Expect("Film \"image\" \"string filename\" \"a\\qb\"", "t.pbrt:1:34:", "unknown escape sequence", "\\q");
  Expect("Translate 1e 0 0", "t.pbrt:1:11:", "malformed number", "1e");
  Expect("Translate 1 2.3.4 0", "t.pbrt:1:13:", "malformed number", "2.3.4");
  Expect(std::string("WorldBegin\n\x01\x00\xfe garbage", 20), "t.pbrt:2:1:", "unknown directive", "\\x01\\x00\\xfe");
  Expect("]", "t.pbrt:1:1:", "expected a directive", "]");
  Expect("\"float fov\" 45", "t.pbrt:1:1:", "expected a directive", "\"float fov\"");
}

TEST_CASE("parse errors: directives and arguments") {
  Expect("Foo 1 2", "t.pbrt:1:1:", "unknown directive", "Foo");
  Expect("translate 1 2 3", "t.pbrt:1:1:", "unknown directive", "translate");
  Expect("Translate 1 2\nWorldBegin", "t.pbrt:2:1:", "'Translate' expects a number, found a directive", "WorldBegin");
  Expect("LookAt 0 0 0  0 0 1  0 1", "t.pbrt:1:25:", "'LookAt' expects a number", "end of file");
  Expect("Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0]", "t.pbrt:1:41:", "'Transform' needs 16 numbers, got 15", "]");
  Expect("ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 7]", "t.pbrt:1:50:", "needs 16 numbers, got more", "7");
  Expect("Translate 1 \"2\" 3", "t.pbrt:1:13:", "'Translate' expects a number, found a string", "\"2\"");
  Expect("WorldBegin\nShape 1", "t.pbrt:2:7:", "'Shape' expects a quoted type name, found a number", "1");
  Expect("MediumInterface 2", "t.pbrt:1:17:", "expects a quoted medium name", "2");
  Expect("ActiveTransform Sometimes", "t.pbrt:1:17:", "expects StartTime, EndTime or All", "Sometimes");
  Expect("WorldBegin\nTexture \"t\" \"vector\" \"constant\"", "t.pbrt:2:13:", "unknown texture type \"vector\"", "\"vector\"");
}

TEST_CASE("parse errors: parameters") {
  Expect("WorldBegin\nShape \"sphere\" \"float radius\" \"big\"", "t.pbrt:2:31:",
         "parameter 'float radius' expects numbers, found a string", "\"big\"");
  Expect("WorldBegin\nShape \"sphere\" \"floot radius\" 1", "t.pbrt:2:16:", "unknown parameter type 'floot'",
         "\"floot radius\"");
  Expect("WorldBegin\nShape \"sphere\" \"radius\" 1", "t.pbrt:2:16:", "malformed parameter declaration", "\"radius\"");
  Expect("WorldBegin\nShape \"sphere\" \"float radius\" [ 1\nWorldEnd\n", "t.pbrt:3:1:", "missing ']'", "WorldEnd");
  Expect("WorldBegin\nShape \"sphere\" \"float radius\" [ 1", "t.pbrt:2:34:", "missing ']'", "end of file");
  Expect("WorldBegin\nShape \"sphere\" \"float radius\" [ ]", "t.pbrt:2:33:", "empty value list for parameter 'float radius'", "]");
  Expect("WorldBegin\nShape \"sphere\" \"float radius\"", "t.pbrt:2:30:", "missing value for parameter 'float radius'", "end of file");
  Expect("Film \"image\" \"integer xresolution\" [1.5]", "t.pbrt:1:37:", "needs integer values", "1.5");
  Expect("Film \"image\" \"integer xresolution\" [99999999999]", "t.pbrt:1:37:", "integer out of range", "99999999999");
  Expect("WorldBegin\nShape \"disk\" \"bool flip\" \"maybe\"", "t.pbrt:2:26:", "expects \"true\" or \"false\"", "\"maybe\"");
  Expect("Film \"image\" \"string filename\" 5", "t.pbrt:1:32:", "expects quoted strings, found a number", "5");
  Expect("WorldBegin\nLightSource \"point\" \"blackbody I\" [6500 1 3000]", "t.pbrt:2:35:",
         "blackbody values are temperature/scale pairs, got an odd count (3)", "[6500 1 3000]");
  Expect("WorldBegin\nMaterial \"metal\" \"spectrum eta\" [400 1.5 500]", "t.pbrt:2:33:",
         "spectrum values are wavelength/value pairs, got an odd count (3)", "[400 1.5 500]");
  Expect("WorldBegin\nMaterial \"metal\" \"spectrum eta\" [\"a.spd\" 400]", "t.pbrt:2:42:",
         "either one file/named-spectrum string or wavelength/value pairs", "400");
  Expect("WorldBegin\nMaterial \"matte\" \"rgb Kd\" [1 1]", "t.pbrt:2:27:", "needs a multiple of 3 values, got 2", "[1 1]");
  Expect("WorldBegin\nMaterial \"matte\" \"texture Kd\" [\"a\" \"b\"]", "t.pbrt:2:31:", "takes exactly one texture name", "[\"a\" \"b\"]");
}

TEST_CASE("parse errors: block structure") {
  Expect("Camera \"perspective\"\nWorldEnd", "t.pbrt:2:1:", "WorldEnd without WorldBegin", "WorldEnd");
  Expect("WorldBegin\nAttributeEnd", "t.pbrt:2:1:", "AttributeEnd without matching AttributeBegin", "AttributeEnd");
  Expect("WorldBegin\nTransformEnd", "t.pbrt:2:1:", "TransformEnd without matching TransformBegin", "TransformEnd");
  Expect("WorldBegin\nAttributeBegin\nTransformEnd", "t.pbrt:3:1:", "TransformEnd does not match the open AttributeBegin at t.pbrt:2:1", "TransformEnd");
  Expect("WorldBegin\nObjectEnd", "t.pbrt:2:1:", "ObjectEnd without matching ObjectBegin", "ObjectEnd");
  Expect("WorldBegin\nObjectBegin \"a\"\n  ObjectBegin \"b\"", "t.pbrt:3:3:",
         "ObjectBegin inside the definition of object \"a\" (opened at t.pbrt:2:1)", "ObjectBegin");
  Expect("WorldBegin\nObjectBegin \"a\"\nObjectInstance \"a\"", "t.pbrt:3:1:", "ObjectInstance inside an object definition", "ObjectInstance");
  Expect("WorldBegin\nCamera \"perspective\"", "t.pbrt:2:1:", "'Camera' is not allowed inside the world block", "Camera");
  Expect("WorldBegin\nWorldBegin", "t.pbrt:2:1:", "'WorldBegin' is not allowed inside the world block", "WorldBegin");
  Expect("Shape \"sphere\"", "t.pbrt:1:1:", "'Shape' is only allowed inside the world block", "Shape");
  Expect("WorldBegin\nWorldEnd\nSampler \"halton\"", "t.pbrt:3:1:", "'Sampler' after WorldEnd", "Sampler");
}

TEST_CASE("parse errors: Include") {
  TempDir dir("err_include");
  // Missing file: located at the file-name argument.
  std::string main = dir.Write("main.pbrt", "WorldBegin\n  Include \"nothere.pbrt\"\nWorldEnd\n");
  std::string e;
  try {
    ParseFiles({main});
  } catch (const ParseError &err) {
    e = err.what();
  }
  INFO(e);
  CHECK(StartsWith(e, main + ":2:11: error: cannot Include 'nothere.pbrt'"));
  CHECK(Contains(e, "file not found (got '\"nothere.pbrt\"')"));

  // A cycle a -> b -> a, reported in b (the included file's own name).
  dir.Write("a.pbrt", "WorldBegin\nInclude \"b.pbrt\"\nWorldEnd\n");
  dir.Write("b.pbrt", "# b\nInclude \"a.pbrt\"\n");
  try {
    ParseFiles({(dir.path / "a.pbrt").string()});
    e = "<no error>";
  } catch (const ParseError &err) {
    e = err.what();
  }
  INFO(e);
  CHECK(StartsWith(e, "b.pbrt:2:9: error: Include cycle: 'a.pbrt' is already being read (got '\"a.pbrt\"')"));

  // A 200-level chain stops (names resolve against the first file's directory) at the depth limit with an error, not a stack overflow.
  for (int i = 0; i < 200; ++i)
    dir.Write("chain/c" + std::to_string(i) + ".pbrt", "Include \"c" + std::to_string(i + 1) + ".pbrt\"\n");
  dir.Write("chain/c200.pbrt", "WorldBegin\nWorldEnd\n");
  try {
    ParseFiles({(dir.path / "chain/c0.pbrt").string()});
    e = "<no error>";
  } catch (const ParseError &err) {
    e = err.what();
  }
  INFO(e);
  CHECK(StartsWith(e, "c64.pbrt:1:9: error: Include nested too deeply (limit 64 levels)"));
  ParseOptions deep;
  deep.maxIncludeDepth = 250;
  CHECK(ParseFiles({(dir.path / "chain/c0.pbrt").string()}, deep)->files.Count() == 201);

  // Not a regular file, and the size limit.
  CHECK(Contains(ErrorOf("Include \"/dev/zero\"", "t.pbrt", dir.path.string()), "not a regular file"));
  dir.Write("big.pbrt", std::string(5000, '#'));
  ParseOptions small;
  small.maxFileBytes = 4096;
  CHECK(Contains(ErrorOf("Include \"big.pbrt\"", "t.pbrt", dir.path.string(), small), "larger than the limit of 4096 bytes"));
}

TEST_CASE("parse errors: hostile sizes") {
  // An extremely long token: the message stays short.
  std::string e = ErrorOf(std::string(1 << 20, 'A'));
  CHECK(StartsWith(e, "t.pbrt:1:1: error: unknown directive (got 'AAAA"));
  CHECK(Contains(e, "...')"));
  CHECK(e.size() < 200);
  // A huge but valid string value parses.
  std::string longName(1 << 20, 'x');
  auto s = ParseString("Film \"image\" \"string filename\" \"" + longName + "\"", "t.pbrt", "");
  CHECK(s->film.params.GetString("filename", "") == longName);
  // Deep AttributeBegin nesting costs no more than the nesting itself.
  std::string deep = "WorldBegin\nTexture \"t\" \"float\" \"constant\"\n";
  for (int i = 0; i < 20000; ++i) deep += "AttributeBegin\n";
  deep += "Shape \"sphere\" \"texture alpha\" \"t\"\nWorldEnd\n";
  auto d = ParseString(deep, "t.pbrt", "");
  REQUIRE(d->shapes.size() == 1);
  CHECK(d->shapes[0].params.Items()[0].floatTexture == 0);
  CHECK(d->diagnostics.size() == 20000);  // "missing end to AttributeBegin" for each (pbrt-v3 warns too)
}
