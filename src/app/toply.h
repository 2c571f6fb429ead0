// --toply (pbrt-v3): print the scene like --cat, with every "trianglemesh"
// shape written to a PLY file mesh_00001.ply, mesh_00002.ply, ... in the
// current directory (skipping names that exist) and printed as a "plymesh"
// shape naming it.
#pragma once
#include <string>

#include "parser/scene_description.h"

namespace lsc {

// Prints to stdout; returns the exit code (1 when a PLY file could not be
// written, or when there were errors and not `permissive`). plyDirectory:
// where the PLY files go ("" = current directory; the printed file names
// are relative to it, as pbrt-v3's). An existing file is never replaced:
// its number is skipped.
int RunToPly(const SceneDescription &desc, bool quiet, bool permissive, const std::string &plyDirectory = "");

}  // namespace lsc
