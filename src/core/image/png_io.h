// PNG through libpng, in the core: PNG is the common 8-bit texture format of
// pbrt scenes and the format of --outfile *.png and of the LSC report's
// embedded images, so it must not need the OpenImageIO module.
//
// Values as stored, never gamma-corrected here (image_io.h applies pbrt-v3's
// sRGB curve): 8-bit / 255, 16-bit / 65535. Palette and < 8-bit grey images
// are expanded, tRNS becomes an alpha channel, alpha stays straight.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "image/image_io.h"

namespace lsc {

// True if the file exists and starts with the PNG signature.
bool HasPngMagic(const std::string &path);

// Reads a PNG into 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA) float
// channels. *alphaChannel = index of alpha or -1. Errors without the path.
bool ReadPng(const std::string &path, Image *out, int *alphaChannel, std::string *why);
// The PNG's size and channel count (after palette and tRNS expansion) from
// its header, without decoding the pixels.
bool ReadPngSize(const std::string &path, int *width, int *height, int *channels, std::string *why);

// Encodes 8-bit interleaved pixels (1 to 4 channels, straight alpha) as PNG
// in memory. Empty on failure (*why set).
std::vector<unsigned char> EncodePngBytes(int width, int height, int channels, const uint8_t *pixels,
                                          std::string *why);

}  // namespace lsc
