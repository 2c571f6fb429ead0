// pbrt-v3's RealisticCamera: rays traced through a table of spherical lens
// interfaces ("lensfile", pbrt-v3's .dat format), focused by moving the lens
// with a thick-lens approximation, sampled over precomputed exit-pupil
// bounds. Exposed for tests; the camera registers itself as "realistic".
#pragma once
#include <string>
#include <vector>

namespace lsc {

// One row of the lens table, converted to meters (the file is in mm):
// curvature radius (0 = aperture stop), thickness to the next interface,
// index of refraction behind it (0 = air), aperture RADIUS.
struct LensElementInterface {
  float curvatureRadius, thickness, eta, apertureRadius;
};

// Parses pbrt-v3's lens table: whitespace-separated numbers, '#' starts a
// comment to the end of the line, four numbers per interface (radius,
// thickness, eta, aperture diameter, all lengths in mm). `name` is used in
// messages. On failure returns false with "name:line: what was expected".
bool ParseLensTable(const std::string &text, const std::string &name, std::vector<LensElementInterface> *out,
                    std::string *error);

}  // namespace lsc
