// The light mixer on the command line:
//   lsc-pbrt --mixer [--lsc-buffers FILE.exr] scene.pbrt
//       renders the light groups (two half-sample sets, written to --outfile
//       when given) or reads them, writes <scene>.mixer.html (--mixer-out)
//       and prints its path;
//   lsc-pbrt --lsc --mixer scene.pbrt
//       runs the LSC as usual and writes the page with its answer as a preset;
//   lsc-pbrt --lsc-apply CHOICE.json [--lsc-out OUT.pbrt] scene.pbrt
//       writes the scene with the page's gains and tints through the LSC's
//       byte-preserving rewriter and verifies it (--lsc-verify off to skip):
//       the rewritten scene and the original are rendered again, and the
//       render of the rewritten one is compared with the original's light
//       groups recomposited with the same scales, noise-aware, exactly as the
//       LSC verifies its answer (exit code 1 when it fails beyond the noise).
#pragma once
#include "app/command_line.h"
#include "film/light_group_image.h"
#include "parser/scene_description.h"

namespace lsc {

struct LscResult;

int RunMixerCommand(const SceneDescription &scene, const CommandLine &cl);
int RunApplyCommand(SceneDescription &scene, const CommandLine &cl);  // may unwrap Integrator "lsc"
// After the LSC (--lsc --mixer): the page with the LSC's answer as a preset.
// Returns false (and prints the error) on failure.
bool WriteMixerPageAfterLsc(const SceneDescription &scene, const LightGroupImage &buffers, const LscResult &result,
                            const CommandLine &cl);

}  // namespace lsc
