// lsc-pbrt: pbrt-v3's command line, rendering with light groups, and the
// Light Source Cleaner.
#include <cstdio>
#include <iostream>

#include "app/command_line.h"
#include "parser/parser.h"

using namespace lsc;

namespace {

void PrintDiagnostics(const SceneDescription &scene, bool quiet) {
  for (const Diagnostic &d : scene.diagnostics) {
    if (quiet && d.severity != Diagnostic::Severity::Error) continue;
    const char *what = d.severity == Diagnostic::Severity::Error   ? "error"
                       : d.severity == Diagnostic::Severity::Warning ? "warning"
                                                                     : "note";
    std::fprintf(stderr, "%s: %s: %s\n", scene.Location(d.span).c_str(), what, d.message.c_str());
  }
}

}  // namespace

int main(int argc, char **argv) {
  CommandLine cl;
  std::string error;
  if (!ParseCommandLine(argc, argv, &cl, &error)) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", error.c_str());
    return 1;
  }
  if (cl.help) {
    std::fputs(UsageText().c_str(), stdout);
    return 0;
  }
  std::vector<std::string> files = cl.files;
  if (files.empty()) files.push_back("-");  // pbrt-v3 reads standard input

  std::unique_ptr<SceneDescription> scene;
  try {
    scene = ParseFiles(files);
  } catch (const ParseError &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "lsc-pbrt: error: %s\n", e.what());
    return 1;
  }
  PrintDiagnostics(*scene, cl.quiet);

  if (cl.cat) {
    std::fputs(FormatScene(*scene).c_str(), stdout);
    return 0;
  }
  std::fprintf(stderr, "lsc-pbrt: rendering is not available in this build yet\n");
  return 1;
}
