// Image file I/O: PNG (sRGB), EXR (float, windows), PFM (pbrt-v3
// semantics), atomic writes, and errors for damaged files.
#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "image/image_io.h"
#include "image/pfm.h"
#include "file_test_util.h"

namespace fs = std::filesystem;
using namespace lsc;

#if defined(__SANITIZE_ADDRESS__)
// OpenImageIO 2.4's PNG reader leaks its error string when libpng longjmps
// out of a truncated file (PNGInput::PngReadCallback); not ours to fix.
extern "C" const char *__lsan_default_suppressions() { return "leak:PNGInput::PngReadCallback\n"; }
#endif

namespace {

struct TempDir : test::ScopedTempDir {
  TempDir() : ScopedTempDir("lsc_image_io_test") {}
};

Image RandomImage(int w, int h, int c, float lo, float hi, unsigned seed) {
  Image img(w, h, c);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  for (float &v : img.pixels) v = u(rng);
  return img;
}

std::string ReadBytes(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void WriteBytes(const std::string &path, const std::string &bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

void Truncate(const std::string &path, double fraction) {
  auto size = fs::file_size(path);
  fs::resize_file(path, uintmax_t(double(size) * fraction));
}

std::string FloatBytes(float v, bool bigEndian) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[size_t(i)] = char(bigEndian ? (u >> (24 - 8 * i)) & 0xff : (u >> (8 * i)) & 0xff);
  return s;
}

}  // namespace

TEST_CASE("sRGB transfer curve") {
  CHECK(SrgbToLinear(0.f) == 0.f);
  CHECK(SrgbToLinear(1.f) == doctest::Approx(1.f));
  CHECK(SrgbToLinear(0.5f) == doctest::Approx(0.214041f).epsilon(1e-5));
  CHECK(LinearToSrgb(0.214041f) == doctest::Approx(0.5f).epsilon(1e-5));
  CHECK(SrgbToLinear(0.04f) == doctest::Approx(0.04f / 12.92f));  // linear segment
  for (float v = 0; v <= 1.f; v += 0.01f) CHECK(LinearToSrgb(SrgbToLinear(v)) == doctest::Approx(v).epsilon(1e-5));
  CHECK(DefaultTextureGamma("a/b/tex.PNG"));
  CHECK(DefaultTextureGamma("x.tga"));
  CHECK_FALSE(DefaultTextureGamma("x.exr"));
  CHECK_FALSE(DefaultTextureGamma("x.pfm"));
  CHECK_FALSE(DefaultTextureGamma("dir.png/noext"));
}

TEST_CASE("PNG round trip: sRGB curve, clamp, orientation") {
  TempDir dir;
  Image img = RandomImage(5, 4, 3, -0.2f, 1.5f, 1);
  img.At(0, 0, 0) = 1.f; img.At(0, 0, 1) = 0.f; img.At(0, 0, 2) = 0.f;  // top-left red
  img.At(4, 3, 0) = 0.f; img.At(4, 3, 1) = 0.f; img.At(4, 3, 2) = 1.f;  // bottom-right blue
  std::string path = dir / "a.png", err;
  REQUIRE_MESSAGE(WriteImage(path, img, &err), err);
  CHECK_FALSE(dir.HasTempFiles());

  Image raw, lin;
  REQUIRE_MESSAGE(ReadImage(path, &raw, &err, false), err);
  REQUIRE_MESSAGE(ReadImage(path, &lin, &err, true), err);
  REQUIRE(raw.width == 5);
  REQUIRE(raw.height == 4);
  REQUIRE(raw.channels == 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    // Expected byte per pbrt-v3: clamp(255 * srgb(v) + 0.5), truncated.
    float v = img.pixels[i];
    float e = std::clamp(255.f * LinearToSrgb(v) + 0.5f, 0.f, 255.f);
    int byte = int(e);
    CHECK(raw.pixels[i] == doctest::Approx(byte / 255.f).epsilon(1e-6));
    CHECK(lin.pixels[i] == doctest::Approx(SrgbToLinear(byte / 255.f)).epsilon(1e-5));
  }
  CHECK(raw.At(0, 0, 0) == 1.f);
  CHECK(raw.At(0, 0, 1) == 0.f);
  CHECK(raw.At(4, 3, 2) == 1.f);
  CHECK(raw.At(4, 3, 0) == 0.f);
}

TEST_CASE("PNG with alpha: alpha is not gamma-decoded nor premultiplied") {
  TempDir dir;
  Image img(2, 1, 4);
  float px[8] = {0.5f, 0.25f, 1.f, 0.5f, 0.2f, 0.2f, 0.2f, 0.f};
  std::copy(px, px + 8, img.pixels.begin());
  std::string path = dir / "alpha.png", err;
  REQUIRE_MESSAGE(WriteImage(path, img, &err), err);
  Image back;
  REQUIRE_MESSAGE(ReadImage(path, &back, &err, true), err);
  REQUIRE(back.channels == 4);
  CHECK(back.At(0, 0, 3) == doctest::Approx(128 / 255.f));
  CHECK(back.At(1, 0, 3) == 0.f);
  // Colour survives alpha 0 (no premultiplication).
  CHECK(back.At(1, 0, 0) == doctest::Approx(0.2f).epsilon(0.02));
  CHECK(back.At(0, 0, 0) == doctest::Approx(0.5f).epsilon(0.02));
  Image rgb = ToRGB(back);
  CHECK(rgb.channels == 3);
  CHECK(rgb.At(0, 0, 2) == back.At(0, 0, 2));
}

TEST_CASE("EXR round trip is exact for float and keeps the data window") {
  TempDir dir;
  Image img = RandomImage(7, 3, 3, -5.f, 1000.f, 2);
  img.fullWidth = 20;
  img.fullHeight = 10;
  img.originX = 4;
  img.originY = 6;
  std::string path = dir / "a.exr", err;
  REQUIRE_MESSAGE(WriteImage(path, img, &err), err);
  Image back;
  REQUIRE_MESSAGE(ReadImage(path, &back, &err, false), err);
  REQUIRE(back.width == 7);
  REQUIRE(back.height == 3);
  REQUIRE(back.channels == 3);
  CHECK(back.pixels == img.pixels);
  CHECK(back.fullWidth == 20);
  CHECK(back.fullHeight == 10);
  CHECK(back.originX == 4);
  CHECK(back.originY == 6);

  // Grey EXR: one channel.
  Image grey = RandomImage(3, 2, 1, 0.f, 1.f, 3);
  REQUIRE_MESSAGE(WriteImage(dir / "g.exr", grey, &err), err);
  REQUIRE_MESSAGE(ReadImage(dir / "g.exr", &back, &err, false), err);
  CHECK(back.channels == 1);
  CHECK(back.pixels == grey.pixels);
  CHECK(back.fullWidth == 0);  // no window when data == display
}

TEST_CASE("srgbToLinear applies to float files too (pbrt-v3's gamma parameter)") {
  TempDir dir;
  Image img(1, 1, 3);
  img.pixels = {0.5f, 0.25f, 1.f};
  std::string err;
  REQUIRE(WriteImage(dir / "a.exr", img, &err));
  Image back;
  REQUIRE(ReadImage(dir / "a.exr", &back, &err, true));
  CHECK(back.pixels[0] == doctest::Approx(SrgbToLinear(0.5f)));
  CHECK(back.pixels[1] == doctest::Approx(SrgbToLinear(0.25f)));
}

TEST_CASE("PFM: pbrt-v3 layout, orientation and scale") {
  TempDir dir;
  std::string err;
  Image img(3, 2, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) img.At(x, y, c) = float(100 * y + 10 * x + c);
  std::string path = dir / "a.pfm";
  REQUIRE_MESSAGE(WriteImage(path, img, &err), err);
  std::string bytes = ReadBytes(path);
  std::string header = "PF\n3 2\n-1.000000\n";
  REQUIRE(bytes.size() == header.size() + 3 * 2 * 3 * 4);
  CHECK(bytes.substr(0, header.size()) == header);
  // The first row in the file is the BOTTOM row (y = 1) of the image.
  CHECK(bytes.substr(header.size(), 4) == FloatBytes(100.f, false));
  CHECK(bytes.substr(header.size() + 4 * 9, 4) == FloatBytes(0.f, false));
  Image back;
  REQUIRE_MESSAGE(ReadImage(path, &back, &err, false), err);
  CHECK(back.width == 3);
  CHECK(back.height == 2);
  CHECK(back.pixels == img.pixels);

  // Big endian (positive scale) with |scale| != 1: data multiplied by |scale|.
  std::string be = "PF\n2 1\n2.5\n";
  for (float v : {1.f, 2.f, 3.f, -4.f, 0.5f, 8.f}) be += FloatBytes(v, true);
  WriteBytes(dir / "be.pfm", be);
  REQUIRE_MESSAGE(ReadPfm(dir / "be.pfm", &back, &err), err);
  std::vector<float> expectBE = {2.5f, 5.f, 7.5f, -10.f, 1.25f, 20.f};
  CHECK(back.pixels == expectBE);

  // Little endian with scale -4: |scale| = 4 multiplies. Grey "Pf", 1x2:
  // file rows bottom-to-top, so the first stored value is the bottom pixel.
  std::string le = "Pf\n1 2\n-4.0\n" + FloatBytes(1.f, false) + FloatBytes(3.f, false);
  WriteBytes(dir / "le.pfm", le);
  REQUIRE_MESSAGE(ReadImage(dir / "le.pfm", &back, &err, false), err);
  REQUIRE(back.channels == 1);
  CHECK(back.At(0, 0, 0) == 12.f);  // top
  CHECK(back.At(0, 1, 0) == 4.f);   // bottom

  // Grey image writes "Pf".
  REQUIRE(WritePfm(dir / "g.pfm", back, &err));
  CHECK(ReadBytes(dir / "g.pfm").substr(0, 3) == "Pf\n");
}

TEST_CASE("damaged and missing image files give errors, never crashes") {
  TempDir dir;
  std::string err;
  Image img = RandomImage(64, 64, 3, 0.f, 1.f, 4), back;

  CHECK_FALSE(ReadImage(dir / "missing.png", &back, &err, true));
  CHECK(err.find("missing.png") != std::string::npos);

  for (const char *name : {"t.png", "t.exr", "t.pfm", "t.tga"}) {
    std::string path = dir / name;
    REQUIRE(WriteImage(path, img, &err));
    Truncate(path, 0.5);
    err.clear();
    CHECK_MESSAGE(!ReadImage(path, &back, &err, false), name);
    CHECK_MESSAGE(err.find(name) != std::string::npos, err);
  }
  // Header-only / tiny truncations.
  for (const char *name : {"h.png", "h.exr", "h.pfm"}) {
    std::string path = dir / name;
    REQUIRE(WriteImage(path, img, &err));
    fs::resize_file(path, 20);
    CHECK_MESSAGE(!ReadImage(path, &back, &err, false), name);
  }
  // Garbage with image extensions.
  for (const char *name : {"g.png", "g.exr", "g.pfm", "g.hdr"}) {
    WriteBytes(dir / name, std::string("this is not an image at all\n") + std::string(500, '\x07'));
    CHECK_MESSAGE(!ReadImage(dir / name, &back, &err, false), name);
  }
  // PFM header problems.
  for (std::string bad : {std::string("PF\n-3 2\n-1\n"), std::string("PF\n3 2\n0\n"), std::string("PX\n3 2\n-1\n"),
                          std::string("PF\n3\n"), std::string("PF\n99999 99999\n-1\n") + std::string(64, 'x'),
                          std::string("PF\n3 2\nnan\n") + std::string(72, 'x')}) {
    WriteBytes(dir / "bad.pfm", bad);
    CHECK_FALSE(ReadImage(dir / "bad.pfm", &back, &err, false));
    CHECK(err.find("bad.pfm") != std::string::npos);
  }
}

TEST_CASE("writes are atomic and leave nothing behind on failure") {
  TempDir dir;
  std::string err;
  Image img = RandomImage(4, 4, 3, 0.f, 1.f, 5);
  CHECK_FALSE(WriteImage(dir / "no/such/dir/a.png", img, &err));
  CHECK_FALSE(WriteImage(dir / "no/such/dir/a.pfm", img, &err));
  CHECK_FALSE(WriteImage(dir / "a.unknownext", img, &err));
  CHECK(err.find("a.unknownext") != std::string::npos);
  Image empty;
  CHECK_FALSE(WriteImage(dir / "e.exr", empty, &err));
  CHECK_FALSE(fs::exists(dir / "e.exr"));
  CHECK_FALSE(dir.HasTempFiles());

  // Overwriting replaces the old file completely.
  REQUIRE(WriteImage(dir / "o.exr", RandomImage(40, 40, 3, 0.f, 1.f, 6), &err));
  REQUIRE(WriteImage(dir / "o.exr", img, &err));
  Image back;
  REQUIRE(ReadImage(dir / "o.exr", &back, &err, false));
  CHECK(back.width == 4);
  CHECK(back.pixels == img.pixels);
  CHECK_FALSE(dir.HasTempFiles());
}

TEST_CASE("other formats: TGA orientation, HDR linear") {
  TempDir dir;
  std::string err;
  Image img(2, 2, 3);
  img.At(0, 0, 0) = 1.f;  // top-left red
  img.At(1, 1, 2) = 1.f;  // bottom-right blue
  REQUIRE_MESSAGE(WriteImage(dir / "a.tga", img, &err), err);
  Image back;
  REQUIRE_MESSAGE(ReadImage(dir / "a.tga", &back, &err, false), err);
  CHECK(back.At(0, 0, 0) == 1.f);
  CHECK(back.At(1, 1, 2) == 1.f);
  CHECK(back.At(1, 1, 0) == 0.f);

  Image hdr = RandomImage(3, 3, 3, 0.01f, 50.f, 7);
  REQUIRE_MESSAGE(WriteImage(dir / "a.hdr", hdr, &err), err);
  REQUIRE_MESSAGE(ReadImage(dir / "a.hdr", &back, &err, false), err);
  REQUIRE(back.pixels.size() == hdr.pixels.size());
  for (size_t i = 0; i < hdr.pixels.size(); ++i) {
    // RGBE shares one exponent: error relative to the pixel's largest channel.
    size_t p = i / 3 * 3;
    float m = std::max({hdr.pixels[p], hdr.pixels[p + 1], hdr.pixels[p + 2]});
    CHECK(std::abs(back.pixels[i] - hdr.pixels[i]) <= 0.01f * m);
  }
}
