#include "image/png_io.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "util/memory_limit.h"

namespace lsc {
namespace {

// libpng reports errors by longjmp; the message is kept here first.
struct PngErrorContext {
  char message[256] = "libpng error";
};

void OnPngError(png_structp png, png_const_charp msg) {
  auto *ctx = static_cast<PngErrorContext *>(png_get_error_ptr(png));
  if (ctx) std::snprintf(ctx->message, sizeof(ctx->message), "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}  // warnings (e.g. bad iCCP) are not errors

void AppendToVector(png_structp png, png_bytep data, png_size_t size) {
  auto *out = static_cast<std::vector<unsigned char> *>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}

void NoFlush(png_structp) {}

constexpr size_t kMaxPngValues = size_t(1) << 31;

// Everything libpng touches between setjmp and a possible longjmp lives in
// this struct (memory, not registers), so its values are well defined after
// the jump.
struct PngReadState {
  FILE *file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::vector<unsigned char> data;
  std::vector<png_bytep> rows;
  png_uint_32 width = 0, height = 0;
  int channels = 0, bitDepth = 0, colorType = 0;
  bool tooLarge = false;
  bool infoOnly = false;  // stop after the header (ReadPngSize)
  std::string tooLargeWhy;
};

// Returns false on a libpng error (message in ctx). Plain C-like code: no
// objects with destructors are created after setjmp.
bool ReadPngRaw(PngReadState *s, PngErrorContext *ctx) {
  s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, ctx, OnPngError, OnPngWarning);
  if (!s->png) return false;
  s->info = png_create_info_struct(s->png);
  if (!s->info) return false;
  if (setjmp(png_jmpbuf(s->png))) return false;
  png_init_io(s->png, s->file);
  png_read_info(s->png, s->info);
  s->bitDepth = png_get_bit_depth(s->png, s->info);
  s->colorType = png_get_color_type(s->png, s->info);
  if (s->colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(s->png);
  if (s->colorType == PNG_COLOR_TYPE_GRAY && s->bitDepth < 8) png_set_expand_gray_1_2_4_to_8(s->png);
  if (png_get_valid(s->png, s->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(s->png);
  if (s->bitDepth == 16) png_set_swap(s->png);  // native (little-endian) uint16
  png_set_interlace_handling(s->png);
  png_read_update_info(s->png, s->info);
  s->width = png_get_image_width(s->png, s->info);
  s->height = png_get_image_height(s->png, s->info);
  s->channels = png_get_channels(s->png, s->info);
  s->bitDepth = png_get_bit_depth(s->png, s->info);
  size_t rowBytes = png_get_rowbytes(s->png, s->info);
  if (s->infoOnly) return true;
  if (size_t(s->width) * size_t(s->height) * size_t(s->channels) > kMaxPngValues) {
    s->tooLarge = true;
    return false;
  }
  // A small file can hold a huge image (a flat 20000x20000 PNG is 1.1 MB):
  // the decoded rows plus the float image must fit before they are made.
  const size_t decoded = rowBytes * size_t(s->height) + size_t(s->width) * size_t(s->height) * size_t(s->channels) * 4;
  if (!CheckFitsInMemory(decoded, "decoding it", &s->tooLargeWhy)) {
    s->tooLarge = true;
    return false;
  }
  s->data.resize(rowBytes * size_t(s->height));
  s->rows.resize(s->height);
  for (png_uint_32 y = 0; y < s->height; ++y) s->rows[y] = s->data.data() + size_t(y) * rowBytes;
  png_read_image(s->png, s->rows.data());
  png_read_end(s->png, nullptr);
  return true;
}

struct PngWriteState {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::vector<unsigned char> out;
  std::vector<png_bytep> rows;
};

bool WritePngRaw(PngWriteState *s, PngErrorContext *ctx, int width, int height, int channels, const uint8_t *pixels) {
  s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, ctx, OnPngError, OnPngWarning);
  if (!s->png) return false;
  s->info = png_create_info_struct(s->png);
  if (!s->info) return false;
  s->rows.resize(size_t(height));
  for (int y = 0; y < height; ++y)
    s->rows[size_t(y)] = const_cast<png_bytep>(pixels + size_t(y) * size_t(width) * size_t(channels));
  if (setjmp(png_jmpbuf(s->png))) return false;
  static const int kColorType[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                    PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_write_fn(s->png, &s->out, AppendToVector, NoFlush);
  png_set_IHDR(s->png, s->info, png_uint_32(width), png_uint_32(height), 8, kColorType[channels],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // No sRGB/gAMA chunk, as OpenImageIO wrote them: with one, some readers
  // (OpenImageIO among them) convert the values on reading.
  png_write_info(s->png, s->info);
  png_write_image(s->png, s->rows.data());
  png_write_end(s->png, nullptr);
  return true;
}

}  // namespace

bool HasPngMagic(const std::string &path) {
  FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char sig[8] = {0};
  size_t n = std::fread(sig, 1, 8, f);
  std::fclose(f);
  return n == 8 && png_sig_cmp(sig, 0, 8) == 0;
}

// Opens path, runs ReadPngRaw and releases libpng and the file; false with
// *why set when the file cannot be opened (*ok then undefined).
bool ReadPngFile(const std::string &path, PngReadState *s, PngErrorContext *ctx, bool *ok, std::string *why) {
  s->file = std::fopen(path.c_str(), "rb");
  if (!s->file) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  *ok = ReadPngRaw(s, ctx);
  png_destroy_read_struct(s->png ? &s->png : nullptr, s->info ? &s->info : nullptr, nullptr);
  std::fclose(s->file);
  return true;
}

bool ReadPng(const std::string &path, Image *out, int *alphaChannel, std::string *why) {
  PngReadState s;
  PngErrorContext ctx;
  bool ok = false;
  if (!ReadPngFile(path, &s, &ctx, &ok, why)) return false;
  if (!ok) {
    *why = s.tooLarge ? "image too large (" + std::to_string(s.width) + "x" + std::to_string(s.height) + ")" +
                            (s.tooLargeWhy.empty() ? "" : ": " + s.tooLargeWhy)
                      : std::string("cannot read PNG: ") + ctx.message;
    return false;
  }
  if (s.width == 0 || s.height == 0 || s.channels < 1 || s.channels > 4) {
    *why = "PNG has no pixels";
    return false;
  }
  Image img(int(s.width), int(s.height), s.channels);
  const size_t n = img.pixels.size();
  if (s.bitDepth == 16) {
    for (size_t i = 0; i < n; ++i) {
      uint16_t v;
      std::memcpy(&v, s.data.data() + 2 * i, 2);
      img.pixels[i] = float(v) * (1.f / 65535.f);
    }
  } else {
    for (size_t i = 0; i < n; ++i) img.pixels[i] = float(s.data[i]) * (1.f / 255.f);
  }
  *alphaChannel = (s.channels == 2 || s.channels == 4) ? s.channels - 1 : -1;
  *out = std::move(img);
  return true;
}

bool ReadPngSize(const std::string &path, int *width, int *height, int *channels, std::string *why) {
  PngReadState s;
  s.infoOnly = true;
  PngErrorContext ctx;
  bool ok = false;
  if (!ReadPngFile(path, &s, &ctx, &ok, why)) return false;
  if (!ok) {
    *why = std::string("cannot read PNG: ") + ctx.message;
    return false;
  }
  *width = int(std::min<png_uint_32>(s.width, INT32_MAX));
  *height = int(std::min<png_uint_32>(s.height, INT32_MAX));
  *channels = s.channels;
  return true;
}

std::vector<unsigned char> EncodePngBytes(int width, int height, int channels, const uint8_t *pixels,
                                          std::string *why) {
  if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || !pixels) {
    if (why) *why = "cannot encode an empty image or " + std::to_string(channels) + " channels as PNG";
    return {};
  }
  PngWriteState s;
  PngErrorContext ctx;
  bool ok = WritePngRaw(&s, &ctx, width, height, channels, pixels);
  png_destroy_write_struct(s.png ? &s.png : nullptr, s.info ? &s.info : nullptr);
  if (!ok) {
    if (why) *why = std::string("cannot encode PNG: ") + ctx.message;
    return {};
  }
  return std::move(s.out);
}

}  // namespace lsc
