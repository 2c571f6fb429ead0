#include "image/pfm.h"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "util/atomic_file.h"

namespace lsc {
namespace {

struct FileCloser {
  void operator()(FILE *f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

bool IsSpace(int c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r'; }

// Reads one header token: skips leading whitespace, reads up to the next
// whitespace character, which is consumed (so after the last header token
// exactly one whitespace byte separates header and raster, as in pbrt-v3).
bool ReadToken(FILE *f, std::string *tok) {
  tok->clear();
  int c = std::fgetc(f);
  while (c != EOF && IsSpace(c)) c = std::fgetc(f);
  while (c != EOF && !IsSpace(c)) {
    if (tok->size() >= 80) return false;
    tok->push_back(char(c));
    c = std::fgetc(f);
  }
  return !tok->empty() && c != EOF;
}

bool ParseInt(const std::string &s, long *v) {
  char *end = nullptr;
  errno = 0;
  *v = std::strtol(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

}  // namespace

bool ReadPfm(const std::string &path, Image *out, std::string *error) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) return fail(std::string("cannot open: ") + std::strerror(errno));
  std::fseek(f.get(), 0, SEEK_END);
  long fileSize = std::ftell(f.get());
  std::fseek(f.get(), 0, SEEK_SET);

  std::string tok;
  if (!ReadToken(f.get(), &tok)) return fail("not a PFM file (expected \"PF\" or \"Pf\")");
  int channels;
  if (tok == "PF") channels = 3;
  else if (tok == "Pf") channels = 1;
  else return fail("not a PFM file (expected \"PF\" or \"Pf\", got \"" + tok.substr(0, 16) + "\")");

  long w, h;
  if (!ReadToken(f.get(), &tok) || !ParseInt(tok, &w)) return fail("bad PFM header: expected the width");
  if (!ReadToken(f.get(), &tok) || !ParseInt(tok, &h)) return fail("bad PFM header: expected the height");
  if (w <= 0 || h <= 0 || w > (1 << 20) || h > (1 << 20))
    return fail("bad PFM header: invalid resolution " + std::to_string(w) + "x" + std::to_string(h));
  if (!ReadToken(f.get(), &tok)) return fail("bad PFM header: expected the scale");
  char *end = nullptr;
  float scale = std::strtof(tok.c_str(), &end);
  if (!end || *end != '\0' || !std::isfinite(scale) || scale == 0.f)
    return fail("bad PFM header: expected a finite non-zero scale, got \"" + tok + "\"");

  long dataStart = std::ftell(f.get());
  size_t nFloats = size_t(w) * size_t(h) * size_t(channels);
  size_t need = nFloats * 4;
  if (fileSize < dataStart || size_t(fileSize - dataStart) < need)
    return fail("truncated PFM: " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                std::to_string(channels) + " floats need " + std::to_string(need) + " bytes, file has " +
                std::to_string(fileSize - dataStart) + " after the header");

  Image img(int(w), int(h), channels);
  bool fileLittle = scale < 0.f;
  bool swap = fileLittle != (std::endian::native == std::endian::little);
  size_t rowFloats = size_t(w) * size_t(channels);
  // File rows go bottom-to-top; our row 0 is the top.
  for (long y = h - 1; y >= 0; --y) {
    float *row = &img.pixels[size_t(y) * rowFloats];
    if (std::fread(row, 4, rowFloats, f.get()) != rowFloats) return fail("read error in PFM raster");
    if (swap) {
      for (size_t i = 0; i < rowFloats; ++i) {
        uint32_t u;
        std::memcpy(&u, &row[i], 4);
        u = __builtin_bswap32(u);
        std::memcpy(&row[i], &u, 4);
      }
    }
  }
  float s = std::abs(scale);
  if (s != 1.f)
    for (float &v : img.pixels) v *= s;
  *out = std::move(img);
  return true;
}

bool WritePfm(const std::string &path, const Image &image, std::string *error) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels)) {
    if (error) *error = path + ": cannot write PFM: empty or inconsistent image";
    return false;
  }
  int outC = image.channels >= 3 ? 3 : 1;
  AtomicFile af(path);
  FilePtr f(std::fopen(af.TempPath().c_str(), "wb"));
  if (!f) {
    if (error) *error = path + ": cannot create: " + std::strerror(errno);
    return false;
  }
  bool little = std::endian::native == std::endian::little;
  bool ok = std::fprintf(f.get(), "%s\n%d %d\n%f\n", outC == 3 ? "PF" : "Pf", image.width, image.height,
                         little ? -1.0 : 1.0) > 0;
  std::vector<float> row(size_t(image.width) * size_t(outC));
  for (int y = image.height - 1; ok && y >= 0; --y) {
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < outC; ++c) row[size_t(x) * size_t(outC) + size_t(c)] = image.At(x, y, c);
    ok = std::fwrite(row.data(), 4, row.size(), f.get()) == row.size();
  }
  FILE *raw = f.release();
  if (std::fclose(raw) != 0) ok = false;
  if (!ok) {
    if (error) *error = path + ": write error: " + std::strerror(errno);
    return false;
  }
  return af.Commit(error);
}

}  // namespace lsc
