// The LSC report: scene.lsc.json (machine-readable) and scene.lsc.html
// (self-contained, no external files: images embedded as base64 PNG, the
// optimizer trace as an inline SVG plot and, when the buffers are given, the
// light mixer's viewer (src/lsc/mixer_page.h) holding them, opened on the
// LSC's answer with A/B against the original).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace lsc {

struct LscResult;
struct SceneDescription;
class LightGroupImage;

// The report's interactive comparison: the light mixer's viewer over the
// LSC's buffers, its answer as the preset it opens on.
struct LscReportViewer {
  // In.
  const SceneDescription *scene = nullptr;
  const LightGroupImage *buffers = nullptr;  // the search data (every pass merged)
  // Size cap: the viewer's pixel data in the file (base64 of sparse half
  // floats) at most this many MiB; 0 = no viewer.
  double maxMiB = 32;
  // Out (PrepareLscReportViewer).
  bool prepared = false;
  std::string html;     // the viewer (empty: left out)
  size_t bytes = 0;     // of html
  std::string note;     // why it was left out ("" when embedded or not asked for)
};
// Builds the viewer for `result` (never throws: a viewer that cannot be made
// is left out with a note).
void PrepareLscReportViewer(const LscResult &result, LscReportViewer *viewer);
// The preset's name in the viewer (and in --lsc --mixer pages).
std::string LscAnswerPresetName(const LscResult &result);

// Writes both files atomically (viewer: prepared here when not yet).
// Returns false and sets *error on failure.
// newFilesOnly: neither file may exist (AtomicFile::kNoReplace).
bool WriteLscReport(const LscResult &result, const std::string &jsonPath, const std::string &htmlPath,
                    std::string *error, bool newFilesOnly = false, LscReportViewer *viewer = nullptr);

std::string LscReportJson(const LscResult &result, const LscReportViewer *viewer = nullptr);
std::string LscReportHtml(const LscResult &result, const LscReportViewer *viewer = nullptr);

// Helpers (exposed for tests).
std::string Base64Encode(const std::vector<unsigned char> &bytes);
// 8-bit PNG of interleaved RGB bytes, in memory (libpng, image/png_io.h). Empty on failure.
std::vector<unsigned char> EncodePng(int width, int height, const std::vector<unsigned char> &rgb);
// Display sRGB bytes of a linear image (exposure, clamp, sRGB curve).
std::vector<unsigned char> ToDisplayBytes(const std::vector<float> &rgb, float exposure);
// Per-pixel deltaE76 heat map: black (0) .. red .. yellow .. white (>= maxDeltaE).
std::vector<unsigned char> DeltaEHeatMap(const std::vector<float> &target, const std::vector<float> &candidate,
                                         float exposure, float maxDeltaE);

}  // namespace lsc
