#include "app/lsc_command.h"

#include <cstdio>

namespace lsc {

int RunLscCommand(const SceneDescription &, const CommandLine &) {
  std::fprintf(stderr, "lsc-pbrt: error: the Light Source Cleaner is not wired into this build yet\n");
  return 1;
}

}  // namespace lsc
