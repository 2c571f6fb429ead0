// Image file I/O for textures, environment maps and rendered output.
//
// Pixels are always linear float, row 0 = top of the image, channels
// interleaved. The core handles itself: EXR (OpenEXR; recognised by its
// magic number), PNG (libpng, png_io.h; by its signature) and PFM (pfm.h,
// pbrt-v3's exact semantics; by extension). Every other format (TGA, JPEG,
// HDR, TIFF, BMP, ...) goes through OpenImageIO, in a module loaded the
// first time one is needed (oiio_module.h); if it cannot be loaded, the
// error names the file, the format and the module paths tried.
//
// Colour handling (pbrt-v3 compatible):
//  - ReadImage(..., srgbToLinear = true) applies the inverse sRGB transfer
//    curve to the colour channels (never to alpha) whatever the file format,
//    exactly as pbrt-v3's ImageTexture does for "bool gamma" "true". The
//    caller picks the default: DefaultTextureGamma() is true for 8-bit
//    formats (.png, .tga, .jpg, ...), false for EXR/PFM/HDR. Note that
//    pbrt-v3 light sources (infinite, projection, goniometric) read images
//    WITHOUT this conversion, even PNGs: pass false there.
//  - WriteImage: 8-bit formats get the sRGB transfer curve, then
//    clamp(255 * v + 0.5) (pbrt-v3's WriteImage for PNG/TGA); EXR, HDR and
//    PFM store linear float. Writes are atomic (util/atomic_file.h).
//  - Malformed or truncated files give an error string "<path>: <reason>";
//    they never crash.
#pragma once
#include <string>
#include <vector>

namespace lsc {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // linear, row 0 = top, width*height*channels

  // Display window (full frame) and position of this image (the data
  // window) inside it. fullWidth/fullHeight == 0 means "same as the image".
  // Only EXR stores these; other formats ignore them on write and read them
  // as 0.
  int fullWidth = 0, fullHeight = 0, originX = 0, originY = 0;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * size_t(h) * size_t(c), 0.f) {}
  float &At(int x, int y, int c) { return pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels) + size_t(c)]; }
  float At(int x, int y, int c) const { return pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels) + size_t(c)]; }
};

// sRGB transfer curve (IEC 61966-2-1), as pbrt-v3's GammaCorrect /
// InverseGammaCorrect.
float LinearToSrgb(float v);
float SrgbToLinear(float v);

// pbrt-v3's default for an image texture's "bool gamma": true for 8-bit
// formats (.png, .tga; also .jpg/.jpeg/.bmp/.gif, which pbrt-v3 cannot read).
bool DefaultTextureGamma(const std::string &path);

// Reads an image. The file's channels are kept (1 grey, 2 grey+alpha, 3 RGB,
// 4 RGBA). Multi-layer files keep their channels without a layer prefix
// (R, G, B, A first, as OpenImageIO lists them, then the others by name; at
// most four), so a light-group EXR reads as its beauty. Integer formats are
// normalised to [0, 1].
bool ReadImage(const std::string &path, Image *out, std::string *error, bool srgbToLinear);
// The image's size and the channels ReadImage would keep, from its header
// only (EXR, PNG, OpenImageIO formats; not PFM): lets a caller check that
// what it builds from the image (a MIP map) fits before decoding it. A small
// file can hold a huge image (a 1.1 MB PNG of 20000x20000).
bool ReadImageSize(const std::string &path, int *width, int *height, int *channels, std::string *error);

// Writes an image; the format is chosen by extension (EXR, PNG, PFM, or
// anything OpenImageIO writes). 8-bit formats: sRGB curve + clamp; float
// formats (EXR, PFM, HDR, TIFF, FITS): linear. EXR: zip compression.
bool WriteImage(const std::string &path, const Image &image, std::string *error);

// Converts to exactly 3 channels: grey is replicated, alpha dropped (what
// pbrt-v3's RGBSpectrum images hold).
Image ToRGB(const Image &image);

}  // namespace lsc
