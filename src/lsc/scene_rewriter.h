// SceneRewriter: turns the LSC's answer (one scale per light) into pbrt-v3
// scene text, editing only light statements and keeping every other byte.
//
// Edits (decided so that colour can never change, for every light type and
// every way of giving the intensity, including blackbody and sampled
// spectra):
//  * scale 1: the statement is untouched.
//  * scale 0, LightSource: the statement is deleted (with its line when the
//    line holds nothing else).
//  * scale 0, AreaLightSource: the statement is deleted; the Shapes after it
//    stay as ordinary, non-emitting geometry. Only allowed when no other area
//    light of an enclosing scope would take over those shapes (otherwise the
//    light is reported as not removable).
//  * other scales: the light's spectrum "scale" parameter (pbrt-v3 multiplies
//    L or I by it for every light type) is multiplied by s: rgb/xyz values
//    are multiplied, blackbody (temperature, scale) pairs get their scale
//    multiplied, sampled spectra (lambda, value) get their values
//    multiplied. Without a "scale", `"rgb scale" [s s s]` is inserted right
//    after the type string; a "scale" of a non-spectrum type (which pbrt-v3
//    ignores) is replaced by it. A "scale" read from an .spd file cannot be
//    multiplied in the text: such a light is not scalable.
// Colour (the light mixer, `--lsc-apply`): a light may also get an RGB tint t,
// its spectrum multiplied by s * t channel by channel (the renderer is RGB,
// as pbrt-v3's default build, so the light's image scales exactly by s * t):
// an rgb "scale" is multiplied per channel; an xyz, blackbody or sampled
// "scale" is converted to RGB by the renderer's own conversion and replaced
// by `"rgb scale"`; without a "scale", `"rgb scale" [s*t]` is inserted, or
// `"blackbody scale" [K s]` when the tint is the blackbody of K kelvin
// (BlackbodyNormalized(K), so that the file says what the artist chose).
// Lights inside ObjectBegin blocks, statements that continue across an
// Include boundary and lights without a source span are not editable: the
// driver fixes their groups at scale 1; asking to change them is an error.
//
// Files: the (first) top-level file is written to the output path; further
// top-level files (several on the command line) are handled like Include
// files, and RewriteResult::topLevelFiles lists what to render. An Include file
// with changed lights (or an including file of one) is written as
// "<stem>.lsc.pbrt" beside the output, and its Include statement in the
// (rewritten) including file names the new file. Unchanged Include files are
// used as they are. pbrt-v3 resolves relative paths against the top-level
// file's directory: when the output lives elsewhere, relative Include and
// asset paths ("filename" of shapes/textures, "mapname", "bsdffile",
// "lensfile", spectrum files) in rewritten files are rewritten to paths
// relative to the output directory, and every file containing such a path is
// rewritten too (so that every path still resolves).
// In-place mode writes the changed files over the originals instead.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "parser/scene_description.h"

namespace lsc {

class RewriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LightEditability {
  bool removable = false;
  bool scalable = false;
  std::string reason;  // why not, when either is false
};

struct RewriteOptions {
  std::string outputPath;  // the new top-level file (ignored in place)
  bool inPlace = false;    // overwrite the input files
  // Include files with changes are written as "<stem><includeSuffix>.pbrt"
  // beside the output (a rejected answer uses ".lsc-rejected").
  std::string includeSuffix = ".lsc";
};

struct RewrittenFile {
  int sourceFile = -1;     // index into SceneDescription::files
  std::string path;        // where it goes
  std::string text;
  // In-place mode: replaces the input it was read from (AtomicFile may then
  // replace a file the run read: util/input_files.h).
  bool replacesInput = false;
};

struct RewriteResult {
  std::vector<RewrittenFile> files;  // files[0] is the top-level output (unless in place)
  // The top-level files to render the result with, in order: the output, then
  // for each further top-level input file its rewritten copy
  // ("<stem>.lsc.pbrt" beside the output) or, when unchanged, the input.
  std::vector<std::string> topLevelFiles;
  int removedLights = 0, scaledLights = 0;
  std::vector<std::string> notes;
};

// One light's change: its spectrum times scale * tint. kelvin > 0 says that
// tint is BlackbodyNormalized(kelvin) (the rewriter recomputes it).
struct LightChange {
  float scale = 1.f;
  float tint[3] = {1.f, 1.f, 1.f};
  float kelvin = 0.f;
  bool HasTint() const { return kelvin > 0 || tint[0] != 1.f || tint[1] != 1.f || tint[2] != 1.f; }
};

class SceneRewriter {
 public:
  explicit SceneRewriter(const SceneDescription &scene);

  // One entry per SceneDescription::lights index.
  const std::vector<LightEditability> &Editability() const { return edit_; }

  // lightScales: one per light (>= 0, finite). Throws RewriteError when a
  // non-removable light gets 0, a non-scalable light gets s != 1, the sizes
  // differ, or an output would overwrite an input outside in-place mode.
  RewriteResult Rewrite(const std::vector<float> &lightScales, const RewriteOptions &options) const;
  // The same with a tint per light (see the top of this file); a change with
  // scale 0 removes the light, one with scale 1 and no tint leaves it alone.
  // Throws RewriteError also for a non-finite or negative tint.
  RewriteResult Rewrite(const std::vector<LightChange> &changes, const RewriteOptions &options) const;

  // Writes every file atomically: all temporaries first, renamed only when
  // all were written (a failure leaves no partial or new file). Throws
  // RewriteError naming the path (e.g. a read-only folder). newFilesOnly:
  // every file must be new (names a scene chose, app/outputs.h): an
  // existing one is an error before anything is written (and AtomicFile's
  // kNoReplace catches one created in between).
  static void Write(const RewriteResult &result, bool newFilesOnly = false);

 private:
  const SceneDescription &scene_;
  std::vector<LightEditability> edit_;
};

// Shortest text that reads back as exactly this float.
std::string FormatSceneNumber(double v);

}  // namespace lsc
