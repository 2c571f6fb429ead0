// SceneHash: a fingerprint of what a scene says, not of how its files are
// written. Renders that are merged (lsc-pbrt --merge, light_group_exr.h)
// must come from the same scene; comparing file bytes would refuse a scene
// re-saved with other spacing, comments or Include layout, and comparing
// file names would accept an edited scene.
//
// What is hashed: every directive in order (Includes expanded in place, the
// Include statements themselves skipped), its kind, numeric arguments (as
// IEEE bits, so "2" and "2.0" agree), string arguments, and its parameters
// sorted by name, each with its canonical type (pbrt-v3's synonyms "color"
// / "rgb", "point" / "point3" agree) and values. Not hashed: spans, comments,
// whitespace, file names of the scene files. Files the scene only names
// (PLY meshes, image textures, spectra) are hashed by name, not content.
#pragma once
#include <cstdint>
#include <string>

#include "parser/scene_description.h"

namespace lsc {

uint64_t SceneHash(const SceneDescription &scene);
// The hash as 16 lower-case hex digits (EXR metadata "lsc:sceneHash").
std::string SceneHashString(const SceneDescription &scene);

}  // namespace lsc
