// The LSC's settings by name, shared by the two ways a user gives them:
//   command line:  --lsc-max-mean-deltae 0.5   (name "max-mean-deltae")
//   scene file:    Integrator "lsc" "string integrator" "path"
//                    "float lsc.maxmeandeltae" 0.5 "string lsc.outfile" "x.pbrt"
// Scene-file names are the command-line names without dashes, prefixed
// "lsc."; all other parameters of Integrator "lsc" go to the inner integrator.
#pragma once
#include <string>
#include <vector>

#include "lsc/light_source_cleaner.h"
#include "parser/scene_description.h"

namespace lsc {

// Applies one setting given as text. Throws LscError naming the setting and
// what was expected on an unknown name or a malformed value.
void ApplyLscSetting(LscOptions *options, const std::string &name, const std::string &value);
// One line per setting: "name  meaning (default)".
std::string LscSettingsHelp();

// If the scene's Integrator is "lsc": replaces it in *scene by the inner
// integrator ("string integrator", default "path") with the remaining
// parameters, applies the lsc.* parameters to *options and returns true.
// Throws LscError (with file:line) on a bad lsc.* parameter.
bool ExtractLscIntegrator(SceneDescription *scene, LscOptions *options);

}  // namespace lsc
