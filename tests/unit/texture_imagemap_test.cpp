// imagemap texture and MIPMap: lookups on small generated images (t = 0 is
// the bottom row, as pbrt-v3), wrap modes, scale, invert, gamma, float
// (luminance) textures, power-of-two resampling, filtering footprints, and
// errors for missing files.
#include <doctest/doctest.h>

#include <filesystem>
#include <random>

#include "image/image_io.h"
#include "material_test_util.h"
#include "texture/mipmap.h"

using namespace lsc;
using namespace lsc::test;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("lsc-imagemap-test-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// 4x4 RGB image, pixel (x, y) (row 0 = top) = (x/4 + 0.1, y/4 + 0.1, 0.5).
Image Grid() {
  Image img(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      img.At(x, y, 0) = x / 4.f + 0.1f;
      img.At(x, y, 1) = y / 4.f + 0.1f;
      img.At(x, y, 2) = 0.5f;
    }
  return img;
}

// (s, t) of the centre of file pixel (x, y) of a w x h image.
Vec2f Centre(int x, int y, int w = 4, int h = 4) { return {(x + .5f) / w, 1 - (y + .5f) / h}; }

SurfaceInteraction AtUV(Vec2f uv) { return FlatInteraction(uv); }

void CheckSpectrum(const Spectrum &a, const Spectrum &b, float eps = 1e-4f) {
  for (int c = 0; c < 3; ++c) CHECK(a[c] == doctest::Approx(b[c]).epsilon(eps));
}

}  // namespace

TEST_CASE("imagemap: texel centres, row flip, wrap modes, scale and invert") {
  TempDir dir;
  std::string err;
  REQUIRE(WriteImage((dir.path / "grid.exr").string(), Grid(), &err));
  MiniScene scene(
      "Texture \"rep\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\"\n"
      "Texture \"clamp\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\" \"string wrap\" \"clamp\"\n"
      "Texture \"black\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\" \"string wrap\" \"black\"\n"
      "Texture \"scaled\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\" \"float scale\" [2]\n"
      "Texture \"inv\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\" \"bool invert\" \"true\"\n"
      "Texture \"lum\" \"float\" \"imagemap\" \"string filename\" \"grid.exr\"\n",
      dir.path.string());
  REQUIRE(scene.Errors() == 0);
  auto rep = scene.SpectrumTex("rep"), clamp = scene.SpectrumTex("clamp"), black = scene.SpectrumTex("black");
  auto scaled = scene.SpectrumTex("scaled"), inv = scene.SpectrumTex("inv");
  auto lum = scene.FloatTex("lum");
  REQUIRE(rep);
  REQUIRE(clamp);
  REQUIRE(black);
  REQUIRE(scaled);
  REQUIRE(inv);
  REQUIRE(lum);
  Image g = Grid();
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      Spectrum v(g.At(x, y, 0), g.At(x, y, 1), g.At(x, y, 2));
      Vec2f st = Centre(x, y);
      CAPTURE(x);
      CAPTURE(y);
      CheckSpectrum(rep->Evaluate(AtUV(st)), v);
      CheckSpectrum(clamp->Evaluate(AtUV(st)), v);
      CheckSpectrum(black->Evaluate(AtUV(st)), v);
      CheckSpectrum(scaled->Evaluate(AtUV(st)), 2.f * v);
      CheckSpectrum(inv->Evaluate(AtUV(st)), ClampZero(Spectrum(1.f) - v));
      CHECK(lum->Evaluate(AtUV(st)) == doctest::Approx(v.Luminance()).epsilon(1e-4));
      // Repeat: one period over.
      CheckSpectrum(rep->Evaluate(AtUV(st + Vec2f(1, -2))), v);
    }
  // uv (0, 0) is the bottom-left: file row 3.
  CheckSpectrum(rep->Evaluate(AtUV(Centre(0, 3))), Spectrum(0.1f, 0.85f, 0.5f));
  // Beyond the right edge: clamp gives the last column, black gives 0.
  Vec2f far(1.6f, Centre(1, 2).y);
  CheckSpectrum(clamp->Evaluate(AtUV(far)), Spectrum(g.At(3, 2, 0), g.At(3, 2, 1), g.At(3, 2, 2)));
  CheckSpectrum(black->Evaluate(AtUV(far)), Spectrum(0.f));
  CheckSpectrum(black->Evaluate(AtUV(Vec2f(-0.7f, 0.5f))), Spectrum(0.f));
  // Halfway between two texels: the average (bilinear).
  Vec2f mid((Centre(1, 1).x + Centre(2, 1).x) / 2, Centre(1, 1).y);
  CHECK(rep->Evaluate(AtUV(mid)).r == doctest::Approx((g.At(1, 1, 0) + g.At(2, 1, 0)) / 2));
}

TEST_CASE("imagemap: filtering footprints (trilinear and EWA) reach the image average") {
  TempDir dir;
  std::string err;
  REQUIRE(WriteImage((dir.path / "grid.exr").string(), Grid(), &err));
  MiniScene scene("Texture \"tri\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\" \"bool trilinear\" \"true\"\n"
                  "Texture \"ewa\" \"spectrum\" \"imagemap\" \"string filename\" \"grid.exr\"\n",
                  dir.path.string());
  auto tri = scene.SpectrumTex("tri"), ewa = scene.SpectrumTex("ewa");
  REQUIRE(tri);
  REQUIRE(ewa);
  SurfaceInteraction si = AtUV(Vec2f(0.3f, 0.6f));
  si.dudx = 3;
  si.dvdy = 3;
  Spectrum avg(0.1f + 1.5f / 4, 0.1f + 1.5f / 4, 0.5f);
  CheckSpectrum(tri->Evaluate(si), avg);
  CheckSpectrum(ewa->Evaluate(si), avg);
  // A moderate footprint stays between the texel values.
  si.dudx = 0.3f;
  si.dvdy = 0.1f;
  Spectrum e = ewa->Evaluate(si);
  CHECK(e.r >= 0.1f);
  CHECK(e.r <= 0.85f);
}

TEST_CASE("imagemap: PNG gamma defaults to sRGB decoding, \"bool gamma\" false keeps the encoded values") {
  TempDir dir;
  Image img(2, 2, 3);
  for (float &v : img.pixels) v = 0.2f;  // linear; the PNG stores sRGB(0.2)
  std::string err;
  REQUIRE(WriteImage((dir.path / "c.png").string(), img, &err));
  MiniScene scene("Texture \"lin\" \"spectrum\" \"imagemap\" \"string filename\" \"c.png\"\n"
                  "Texture \"raw\" \"spectrum\" \"imagemap\" \"string filename\" \"c.png\" \"bool gamma\" \"false\"\n",
                  dir.path.string());
  auto lin = scene.SpectrumTex("lin"), raw = scene.SpectrumTex("raw");
  REQUIRE(lin);
  REQUIRE(raw);
  float encoded = std::round(LinearToSrgb(0.2f) * 255) / 255;
  CHECK(lin->Evaluate(AtUV(Vec2f(0.5f, 0.5f))).g == doctest::Approx(SrgbToLinear(encoded)).epsilon(1e-4));
  CHECK(raw->Evaluate(AtUV(Vec2f(0.5f, 0.5f))).g == doctest::Approx(encoded).epsilon(1e-4));
}

TEST_CASE("mipmap: non-power-of-two images are resampled without changing a constant") {
  std::vector<Spectrum> data(3 * 5, Spectrum(0.7f, 0.2f, 0.4f));
  for (ImageWrap w : {ImageWrap::Repeat, ImageWrap::Clamp}) {
    MIPMap<Spectrum> m(3, 5, data.data(), false, 8.f, w);
    CHECK(m.Width() == 4);
    CHECK(m.Height() == 8);
    CHECK(m.Levels() == 4);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    for (int i = 0; i < 200; ++i) {
      Vec2f st(U(rng), U(rng));
      Spectrum v = m.Lookup(st, Vec2f(0.01f * U(rng), 0), Vec2f(0, 0.05f * U(rng)));
      CheckSpectrum(v, Spectrum(0.7f, 0.2f, 0.4f), 1e-3f);
    }
  }
  // Black wrap: the resampling sees zeros beyond the border, so the border
  // darkens but nothing goes negative.
  MIPMap<Spectrum> b(3, 5, data.data(), false, 8.f, ImageWrap::Black);
  for (int t = 0; t < b.Height(); ++t)
    for (int s = 0; s < b.Width(); ++s) CHECK(b.Texel(0, s, t).r >= 0.f);
}

TEST_CASE("mipmap: the pyramid averages 2x2 blocks, degenerate footprints are safe") {
  float data[16];
  for (int i = 0; i < 16; ++i) data[i] = float(i);
  MIPMap<float> m(4, 4, data);
  REQUIRE(m.Levels() == 3);
  CHECK(m.Texel(1, 0, 0) == doctest::Approx((0 + 1 + 4 + 5) / 4.f));
  CHECK(m.Texel(2, 0, 0) == doctest::Approx(7.5f));
  CHECK(std::isfinite(m.Lookup(Vec2f(0.5f, 0.5f), Vec2f(NAN, 0), Vec2f(0, 1e30f))));
  CHECK(std::isfinite(m.Lookup(Vec2f(1e20f, -1e20f), Vec2f(1e-3f, 0), Vec2f(0, 1e-3f))));
  CHECK(std::isfinite(m.Lookup(Vec2f(INFINITY, 0.5f), 0.1f)));
}

TEST_CASE("imagemap: a missing file is an error and gives a constant texture of value \"scale\"") {
  TempDir dir;
  MiniScene scene("Texture \"nofile\" \"spectrum\" \"imagemap\" \"string filename\" \"missing.png\" \"float scale\" [0.5]",
                  dir.path.string());
  CHECK(scene.Errors() == 1);
  auto t = scene.SpectrumTex("nofile");
  REQUIRE(t);
  CheckSpectrum(t->Evaluate(AtUV(Vec2f(0.3f, 0.3f))), Spectrum(0.5f));
}
