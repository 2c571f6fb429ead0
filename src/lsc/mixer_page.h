// The light mixer page: one self-contained HTML file (no network access at
// view time) that relights a render from its light-group buffers in the
// browser (src/lsc/mixer/mixer.js, mixer.css, embedded at build time).
//
// Data: every group's normalised RGB as half floats (Imath's rounding),
// sparse, one base64 block per group holding
//   u32 runs, u32 pixels, u32 bytes of the runs,
//   per run two LEB128 varints (gap from the previous run's end, length):
//     the runs of pixels that hold light, in row-major order (a dark gap of
//     one pixel joins its neighbours); every other pixel is black; a zero
//     byte pads them to an even length,
//   the run pixels' values, RGB half floats, interleaved,
// all little-endian: the page reads the values in place. A light lights part
// of the image and, at few samples per pixel, only some of its pixels:
// loading and recompositing cost what is lit, not groups x pixels. With
// zlibLevel > 0 a block is deflated when that makes it a quarter smaller
// ("deflated" in the page's metadata; the browser inflates it with
// DecompressionStream, on its main thread, which costs more load time than
// the larger base64 text does: off by default).
#pragma once
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "lsc/metrics.h"
#include "parser/scene_description.h"

namespace lsc {

struct MixerGroupInfo {
  std::string name;
  std::string type;       // "point", "area diffuse", "2 x spot", "mixed (3 lights)"
  std::string location;   // file:line of the first light's statement ("+N" for more)
  std::vector<int> lights;
  double share = 0;       // the group's share of the beauty's luminance
  bool editable = true;   // false: the rewriter cannot scale or remove it
  std::string note;       // why not
};

struct MixerPreset {
  std::string name;            // "LSC answer"
  std::vector<float> scales;   // one gain per group
};

struct MixerPageInput {
  std::string title;       // shown in the header
  std::string scenePath;   // written into the saved choice
  int width = 0, height = 0;
  std::vector<MixerGroupInfo> groups;
  const LightGroupImage *buffers = nullptr;  // groups' pixels (all halves merged)
  std::vector<MixerPreset> presets;
  std::string initialPreset;  // "" = the original lighting at load; else a preset's name
  float exposure = 1.f;    // the LSC's exposure (metrics, heat map, default view)
  Bounds bounds;           // shown beside the live metrics
};

struct MixerPageOptions {
  int zlibLevel = 0;  // 0: raw blocks (the fastest to open)
  // > 0: give up (an empty page, stats->overLimit) as soon as the pixel data
  // (before base64) would exceed this many bytes; the encoding stops there.
  size_t maxDataBytes = 0;
  bool embedded = false;  // the viewer inside another page (MixerViewerHtml)
};

struct MixerPageStats {
  size_t htmlBytes = 0;        // the whole page
  size_t dataBytes = 0;        // compressed pixel data (before base64)
  size_t runPixels = 0;        // pixels stored, summed over groups (the rest are black)
  int deflatedGroups = 0;      // groups whose block is deflated
  size_t halfBytes = 0;        // the same uncompressed (groups x pixels x 3 x 2)
  size_t floatBytes = 0;       // as float32
  double encodeSeconds = 0;
  bool overLimit = false;      // maxDataBytes exceeded: no page
  int encodedGroups = 0;       // groups encoded (all of them unless overLimit)
};

// Group rows from the scene and its buffers: names, light types and
// statements, shares of the beauty's luminance, editability (SceneRewriter).
// Throws LscError when the buffers do not match the scene.
std::vector<MixerGroupInfo> MixerGroupsFor(const SceneDescription &scene, const LightGroupImage &buffers);

// The whole page: <body class="lsc-mixer-page"> around MixerViewerHtml.
std::string MixerPageHtml(const MixerPageInput &input, const MixerPageOptions &options = {},
                          MixerPageStats *stats = nullptr);
// The viewer alone, for a page of its own or inside another one (the LSC's
// report): one <div class="lsc-mixer" id="lsc-mixer"> holding a heading line
// (headingHtml, then the title, size and the status), the toolbar, canvas,
// metrics and group list, the metadata, the pixel data and the script. Its
// element ids are fixed (one viewer per page); MixerViewerCss() is its style
// (every rule scoped to .lsc-mixer), which the page puts in its <head>.
std::string MixerViewerHtml(const MixerPageInput &input, const std::string &headingHtml,
                            const MixerPageOptions &options = {}, MixerPageStats *stats = nullptr);
std::string MixerViewerCss();
// Writes the page atomically; false and *error on failure.
bool WriteMixerPage(const std::string &path, const std::string &html, std::string *error);
// "<dir>/<stem>.mixer.html" of the scene's first file.
std::string DefaultMixerPagePath(const SceneDescription &scene);

// The table the page uses for blackbody tints: BlackbodyNormalized(T) (the
// renderer's RGB of pbrt-v3's "blackbody" [T 1]) for T = kMin, kMin + kStep, ..., kMax.
struct MixerBlackbodyTable {
  static constexpr int kMin = 1000, kMax = 12000, kStep = 10;
};

}  // namespace lsc
