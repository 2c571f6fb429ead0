// The LSC report: scene.lsc.json (machine-readable) and scene.lsc.html
// (self-contained: images embedded as base64 PNG, the optimizer trace as an
// inline SVG plot, no external files or scripts).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace lsc {

struct LscResult;

// Writes both files atomically. Returns false and sets *error on failure.
// newFilesOnly: neither file may exist (AtomicFile::kNoReplace).
bool WriteLscReport(const LscResult &result, const std::string &jsonPath, const std::string &htmlPath,
                    std::string *error, bool newFilesOnly = false);

std::string LscReportJson(const LscResult &result);
std::string LscReportHtml(const LscResult &result);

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
