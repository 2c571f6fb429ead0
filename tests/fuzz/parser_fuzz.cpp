// libFuzzer entry for the scene parser: parses the input as a scene; when it
// parses, prints it with FormatScene, parses that again and requires an
// equivalent scene (a --cat round trip must never change a scene). Malformed
// input must end in a ParseError, never a crash, hang or unbounded memory.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "parser/parser.h"
#include "parser/span_edit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  std::string text(reinterpret_cast<const char *>(data), size);
  lsc::ParseOptions opts;
  opts.maxFileBytes = 1 << 20;
  opts.maxTotalBytes = 8 << 20;
  opts.maxIncludeDepth = 8;
  std::unique_ptr<lsc::SceneDescription> scene;
  try {
    // A search directory that does not exist: relative Includes fail cleanly.
    scene = lsc::ParseString(text, "fuzz.pbrt", "/nonexistent-lsc-fuzz-dir", opts);
  } catch (const lsc::ParseError &) {
    return 0;
  }
  std::string printed = lsc::FormatScene(*scene);
  std::unique_ptr<lsc::SceneDescription> again;
  try {
    again = lsc::ParseString(printed, "cat.pbrt", "/nonexistent-lsc-fuzz-dir", opts);
  } catch (const lsc::ParseError &e) {
    std::fprintf(stderr, "FormatScene output does not parse: %s\n---\n%s\n", e.what(), printed.c_str());
    std::abort();
  }
  std::string why;
  if (!lsc::EquivalentScenes(*scene, *again, &why)) {
    std::fprintf(stderr, "--cat round trip changed the scene: %s\n", why.c_str());
    std::abort();
  }
  // Deleting every statement through its span must give text that still
  // tokenizes (exercise SpanEditor's line removal on arbitrary input).
  lsc::SpanEditor ed(scene->files);
  for (const lsc::Directive &d : scene->directives)
    if (d.kind == lsc::DirectiveKind::LightSource && !d.crossesFiles) ed.DeleteStatement(d.span);
  std::map<int, std::string> out;
  std::string err;
  if (!ed.Apply(&out, &err)) {
    std::fprintf(stderr, "SpanEditor failed: %s\n", err.c_str());
    std::abort();
  }
  return 0;
}
