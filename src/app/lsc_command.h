// `lsc-pbrt --lsc` (or a scene with Integrator "lsc"): render the light
// groups with two independent sample halves (or read them with
// --lsc-buffers), run the Light Source Cleaner, write the reduced scene and
// the report, verify by independent renders, print a summary.
#pragma once
#include "app/command_line.h"
#include "parser/scene_description.h"

namespace lsc {

// Returns the process exit code: 0 on success, 1 on errors or when the
// verification finds the reduced scene outside the bounds beyond the noise.
int RunLscCommand(SceneDescription &scene, const CommandLine &cl);

}  // namespace lsc
