// Writing what a render produced: the beauty in any format image_io.h
// writes (EXR, PFM and PNG in the core, others through the OpenImageIO
// module), and with EXR the light groups as layers of the same file.
#pragma once
#include <string>

#include "app/command_line.h"
#include "film/light_group_image.h"
#include "parser/scene_description.h"
#include "render/render.h"

namespace lsc {

RenderOptions MakeRenderOptions(const CommandLine &cl);
// --outfile, else Film "filename", else pbrt-v3's default "pbrt.exr".
std::string OutputFileName(const SceneDescription &scene, const CommandLine &cl);
// With EXR the file records the scene's hash, the integrator and
// RenderSettingsText (light_group_exr.h: lsc:sceneHash, ...).
bool WriteRenderOutput(const std::string &path, const LightGroupImage &image, const SceneDescription &scene,
                       const CommandLine &cl, std::string *error);
// The options that change the pixels or the layers of the output and no
// other attribute records (EXR lsc:settings): "quick=0 lightgroups=on".
// A merge of parts writes group layers unless it says lightgroups=off.
std::string RenderSettingsText(const CommandLine &cl);
// Renders the scene and writes `path` as WriteRenderOutput does. A film
// over the budget (--film-memory) is banded: with EXR its rows stream into
// the file as they complete (LightGroupExrStream, committed at the end);
// other formats keep only the beauty (float RGB) of the whole image.
// False on failure, with *error empty when the render's own diagnostics
// already said why.
bool RenderToOutput(const SceneDescription &scene, const std::string &path, const CommandLine &cl,
                    const RenderOptions &options, RenderStats *stats, std::string *error);
// Why a render produced no image (RenderStats::rendered false): the count
// of errors and the way to render anyway (--permissive).
std::string NotRenderedMessage(const RenderStats &stats);
// --lsc-buffers: true when `buffers` can be a render of `scene` under this
// command line: the same full frame as the scene's film (after --quick),
// and no layer whose light or filter weight sums to less than zero (no
// render gives that: the values were negated). Otherwise false with *error.
// Checked whether verification runs or not (with it off, nothing else
// would notice).
bool CheckBuffersForScene(const LightGroupImage &buffers, const SceneDescription &scene, const CommandLine &cl,
                          std::string *error);
// Integrator "lsc" in a scene file may name the LSC's output ("string
// lsc.out"), but a scene from someone else must not choose which files are
// replaced: a scene-named output must be a .pbrt file that does not exist,
// with no <stem>.json, .html or .rejected.pbrt beside it, and
// "lsc.in-place" is refused (in-place rewriting only from the command line,
// --lsc-in-place). The same holds for the default output <stem>.lsc.pbrt
// when the scene alone asked for the LSC (no --lsc or other --lsc-* flag):
// a plain render of a scene with Integrator "lsc" never replaces an earlier
// answer. What the command line gives (--lsc-out, --lsc-in-place, --lsc
// with its default output) wins and is not checked here; --lsc-overwrite
// lets scene-chosen names replace existing files (still .pbrt only, never
// an input). `lscIntegrator` is the scene's Integrator before
// ExtractLscIntegrator. False with *error ("file:line:col: error: ...").
bool CheckSceneNamedLscOutputs(const Entity &lscIntegrator, const SceneDescription &scene, const CommandLine &cl,
                               std::string *error);
// True when the names of the files the LSC (or --lsc-apply) writes come from
// the scene, as above, and --lsc-overwrite is not given: every file it
// writes, Include copies and the report too, must then be new
// (LscOptions::replaceExisting false).
bool LscOutputsMustBeNew(const Entity &lscIntegrator, const CommandLine &cl);
// One line that bench/render.sh reads:
// "lsc-pbrt stats: wall W s, render R s, samples/s S, rays/s Y, peak RSS M MB",
// then "lsc-pbrt film: ..." (FilmMemoryReport).
void PrintRenderStats(const RenderStats &stats, double wallSeconds);

}  // namespace lsc
