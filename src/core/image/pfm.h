// PFM (portable float map) with pbrt-v3's semantics.
//
// Header: "PF" (3 channels) or "Pf" (1 channel), width, height, scale; the
// sign of scale gives the byte order (negative = little endian). Rows are
// stored bottom-to-top in the file. On reading, values are multiplied by
// |scale| when |scale| != 1 (pbrt-v3 does this; the netpbm spec leaves the
// magnitude's meaning open). Images come back with row 0 = top.
#pragma once
#include <string>

#include "image/image_io.h"

namespace lsc {

// channels: 1 or 3.
bool ReadPfm(const std::string &path, Image *out, std::string *error);
// Writes "PF" for 3+ channels (extra channels dropped) or "Pf" for 1 channel
// (2 channels: grey, alpha dropped); little endian, scale -1, like pbrt-v3.
// Atomic.
bool WritePfm(const std::string &path, const Image &image, std::string *error);

}  // namespace lsc
