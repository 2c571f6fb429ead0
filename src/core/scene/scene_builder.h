// SceneDescription -> Scene. Plugins are created by name through their
// registries; unknown names and unsupported features produce a warning that
// names the feature and its file:line, never a crash. After building, every
// parameter that no plugin looked up is reported like pbrt-v3 does
// ('file:line:col: warning: parameter "x" not used').
#pragma once
#include <memory>

#include "scene/build_context.h"
#include "scene/scene.h"

namespace lsc {

std::unique_ptr<Scene> BuildScene(const SceneDescription &desc, const BuildOptions &options);

// Warns for unused parameters of one entity (used by the renderer for the
// integrator, which is created after the scene).
void WarnUnusedParameters(const ParamSet &params, SceneBuildContext &ctx);

}  // namespace lsc
