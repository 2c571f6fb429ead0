// Light groups: lights with the same "string lightgroup" share a group; any
// other light gets a group of its own, named
// light<ordinal>_<file-stem>_L<line> (ordinal = index in
// SceneDescription::lights), so the LSC can scale every light on its own.
// Names only contain [A-Za-z0-9_-] (they become EXR layer names).
#pragma once
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "parser/scene_description.h"

namespace lsc {

// Distinct "string lightgroup" names always give distinct groups; when two
// map to the same channel-safe name the later gets a suffix ("_2") and a
// warning in *diagnostics.
std::vector<LightGroup> BuildLightGroups(const SceneDescription &desc, std::vector<Diagnostic> *diagnostics = nullptr);
// For each SceneDescription light index, its group index.
std::vector<int> LightGroupIndexOfLights(const std::vector<LightGroup> &groups, size_t numLights);
std::string ChannelSafeName(const std::string &s);

}  // namespace lsc
