// `lsc-pbrt --lsc`: render the light groups (or read them with
// --lsc-buffers), run the Light Source Cleaner, write the reduced scene and
// the report, verify.
#pragma once
#include "app/command_line.h"
#include "parser/scene_description.h"

namespace lsc {

int RunLscCommand(const SceneDescription &scene, const CommandLine &cl);

}  // namespace lsc
