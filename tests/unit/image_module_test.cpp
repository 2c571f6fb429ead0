// The image formats the core handles itself (EXR, PNG, PFM) and those that
// need the OpenImageIO module: files are interchangeable with OpenImageIO in
// both directions, the module is only needed for other formats, and a
// missing module is a clear error naming the file and the format.
#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "image/oiio_module.h"
#include "image/png_io.h"
#include "process_test_util.h"

namespace fs = std::filesystem;
namespace OIIO = OIIO_NAMESPACE;
using namespace lsc;
using namespace lsc::test;

namespace {

struct TempDir : test::ScopedTempDir {
  TempDir() : ScopedTempDir("lsc_image_module_test") {}
};

RunResult Run(const std::string &env, const std::string &args) { return RunLscPbrt(args, env); }

// A small scene whose quad is textured by `texture`, written as <dir>/s.pbrt.
std::string TexturedScene(const TempDir &dir, const std::string &texture) {
  std::string path = dir / "s.pbrt";
  std::ofstream(path) << "LookAt 0 0 -3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 40 ]\n"
                         "Film \"image\" \"integer xresolution\" [ 8 ] \"integer yresolution\" [ 8 ]\n"
                         "Sampler \"halton\" \"integer pixelsamples\" [ 1 ]\nWorldBegin\n"
                         "LightSource \"point\" \"point from\" [0 0 -2] \"rgb I\" [5 5 5]\n"
                         "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"" +
                             texture +
                             "\"\nMaterial \"matte\" \"texture Kd\" \"t\"\n"
                             "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] "
                             "\"point P\" [-1 -1 0 1 -1 0 1 1 0 -1 1 0] \"float uv\" [0 0 1 0 1 1 0 1]\n"
                             "WorldEnd\n";
  return path;
}

// Writes pixels of `type` with OpenImageIO (another tool's file).
void WriteWithOiio(const std::string &path, const OIIO::ImageSpec &spec, OIIO::TypeDesc type, const void *px) {
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  REQUIRE(out->open(path, spec));
  REQUIRE(out->write_image(type, px));
  REQUIRE(out->close());
}

}  // namespace

TEST_CASE("image module: EXR, PNG and PFM need no OpenImageIO (module made unloadable)") {
  TempDir dir;
  Image tex(4, 4, 3);
  for (float &v : tex.pixels) v = 0.5f;
  std::string err;
  REQUIRE_MESSAGE(WriteImage(dir / "tex.png", tex, &err), err);
  const std::string env = "LSC_OIIO_MODULE=" + (dir / "no_such_module.so");
  for (const char *out : {"o.png", "o.exr", "o.pfm"}) {
    RunResult r = Run(env, "--quiet --outfile " + (dir / out) + " " + TexturedScene(dir, dir / "tex.png"));
    CHECK_MESSAGE(r.exitCode == 0, out, r.output);
    CHECK_MESSAGE(r.output.find("OpenImageIO") == std::string::npos, r.output);
    Image back;
    CHECK_MESSAGE(ReadImage(dir / out, &back, &err, false), err);
    CHECK(back.width == 8);
  }
}

TEST_CASE("image module: a format that needs it, with the module missing, is an error naming file and format") {
  TempDir dir;
  Image tex(4, 4, 3);
  std::string err;
  REQUIRE_MESSAGE(WriteImage(dir / "tex.tga", tex, &err), err);  // through the module, in this process
  CHECK(OiioModuleLoaded());
  const std::string missing = dir / "no_such_module.so";
  // --quiet, as pbrt-v3's, suppresses everything but error messages.
  RunResult r = Run("LSC_OIIO_MODULE=" + missing, "--quiet --outfile " + (dir / "o.exr") + " " +
                                                      TexturedScene(dir, dir / "tex.tga"));
  CHECK_MESSAGE(r.output.find(dir / "tex.tga") != std::string::npos, r.output);
  CHECK_MESSAGE(r.output.find(".tga images needs OpenImageIO") != std::string::npos, r.output);
  CHECK_MESSAGE(r.output.find(missing) != std::string::npos, r.output);

  REQUIRE_MESSAGE(WriteImage(dir / "tex.png", tex, &err), err);  // the core's own format: the scene renders
  r = Run("LSC_OIIO_MODULE=" + missing, "--quiet --outfile " + (dir / "o.tif") + " " +
                                            TexturedScene(dir, dir / "tex.png"));
  CHECK(r.exitCode != 0);
  CHECK_MESSAGE(r.output.find("writing .tif images needs OpenImageIO") != std::string::npos, r.output);
  CHECK_FALSE(fs::exists(dir / "o.tif"));

  // A file that is not a module at all.
  std::ofstream(dir / "bogus.so") << "not a shared object";
  r = Run("LSC_OIIO_MODULE=" + (dir / "bogus.so"), "--outfile " + (dir / "o.exr") + " " +
                                                       TexturedScene(dir, dir / "tex.tga"));
  CHECK_MESSAGE(r.output.find(dir / "bogus.so") != std::string::npos, r.output);

  // With the module (found next to the executable or at its build path).
  r = Run("", "--quiet --outfile " + (dir / "o.tif") + " " + TexturedScene(dir, dir / "tex.tga"));
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(dir / "o.tif"));
}

TEST_CASE("image module: PNG written by the core reads the same in OpenImageIO, and back") {
  TempDir dir;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int channels = 1; channels <= 4; ++channels) {
    Image img(5, 3, channels);
    for (float &v : img.pixels) v = u(rng);
    std::string name = "c";  // appended, not "c" + ...: g++ 12 -O3 warns falsely on that (GCC bug 105329)
    name += std::to_string(channels) + ".png";
    std::string path = dir / name, err;
    REQUIRE_MESSAGE(WriteImage(path, img, &err), err);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // else it premultiplies
    auto in = OIIO::ImageInput::open(path, &config);
    REQUIRE(in);
    CHECK(in->spec().nchannels == channels);
    std::vector<unsigned char> bytes(img.pixels.size());
    REQUIRE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, bytes.data()));
    int alpha = channels == 2 || channels == 4 ? channels - 1 : -1;
    for (size_t i = 0; i < bytes.size(); ++i) {
      int c = int(i % size_t(channels));
      float e = c == alpha ? img.pixels[i] : LinearToSrgb(img.pixels[i]);
      CHECK(int(bytes[i]) == int(std::clamp(255.f * e + 0.5f, 0.f, 255.f)));
    }
  }

  // 16-bit RGBA written by OpenImageIO: values / 65535, alpha straight.
  const int W = 3, H = 2;
  std::vector<uint16_t> px(size_t(W * H * 4));
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint16_t((i * 7919u) % 65536u);
  px[3] = 0;  // a transparent pixel keeps its colour
  OIIO::ImageSpec spec(W, H, 4, OIIO::TypeDesc::UINT16);
  spec.attribute("oiio:UnassociatedAlpha", 1);
  WriteWithOiio(dir / "16.png", spec, OIIO::TypeDesc::UINT16, px.data());
  Image back;
  std::string err;
  REQUIRE_MESSAGE(ReadImage(dir / "16.png", &back, &err, false), err);
  REQUIRE(back.channels == 4);
  for (size_t i = 0; i < px.size(); ++i) CHECK(back.pixels[i] == doctest::Approx(px[i] / 65535.f).epsilon(1e-6));
  // sRGB decoding skips alpha.
  REQUIRE(ReadImage(dir / "16.png", &back, &err, true));
  CHECK(back.pixels[7] == doctest::Approx(px[7] / 65535.f).epsilon(1e-6));
  CHECK(back.pixels[4] == doctest::Approx(SrgbToLinear(px[4] / 65535.f)).epsilon(1e-5));

  // The report's in-memory encoder.
  std::vector<unsigned char> rgb = {255, 0, 0, 0, 255, 0};
  std::vector<unsigned char> enc = EncodePngBytes(2, 1, 3, rgb.data(), &err);
  REQUIRE(enc.size() > 8);
  CHECK(enc[1] == 'P');
  CHECK(EncodePngBytes(0, 1, 3, rgb.data(), &err).empty());
}

TEST_CASE("image module: tiled and offset EXRs from OpenImageIO read in the core") {
  TempDir dir;
  const int W = 37, H = 21;
  OIIO::ImageSpec spec(W, H, 9, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "key.R", "key.G", "key.B", "sky.R", "sky.G", "sky.B"};
  spec.tile_width = 16;
  spec.tile_height = 8;
  spec.x = 5;
  spec.y = 7;
  spec.full_width = 60;
  spec.full_height = 40;
  std::vector<float> px(size_t(W * H * 9));
  for (size_t i = 0; i < px.size(); ++i) px[i] = float(i) * 0.5f;
  WriteWithOiio(dir / "tiled.exr", spec, OIIO::TypeDesc::FLOAT, px.data());
  Image img;
  std::string err;
  REQUIRE_MESSAGE(ReadImage(dir / "tiled.exr", &img, &err, false), err);
  REQUIRE(img.channels == 3);
  CHECK(img.originX == 5);
  CHECK(img.originY == 7);
  CHECK(img.fullWidth == 60);
  for (int y = 0; y < H; y += 5)
    for (int x = 0; x < W; x += 3) CHECK(img.At(x, y, 1) == px[size_t((y * W + x) * 9 + 1)]);

  LightGroupImage lg;
  REQUIRE_MESSAGE(ReadLightGroupExr(dir / "tiled.exr", &lg, &err), err);
  REQUIRE(lg.NumGroups() == 2);
  CHECK(lg.Groups()[0].name == "key");
  CHECK(lg.originX == 5);
  std::vector<float> sky = lg.GroupRGB(1);
  for (int p = 0; p < W * H; p += 11) CHECK(sky[size_t(p * 3 + 2)] == px[size_t(p * 9 + 8)]);
}

TEST_CASE("image module: light-group metadata as OpenImageIO 2.4 wrote it, and compressions") {
  TempDir dir;
  // One group: OpenImageIO writes the string[1] arrays its own way.
  OIIO::ImageSpec spec(2, 2, 9, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "halfA.k.R", "halfA.k.G", "halfA.k.B", "halfB.k.R", "halfB.k.G", "halfB.k.B"};
  OIIO::ustring name("k"), lights("0 2");
  spec.attribute("lsc:format", "lightgroups-1");
  spec.attribute("lsc:groups", OIIO::TypeDesc(OIIO::TypeDesc::STRING, 1), &name);
  spec.attribute("lsc:groupLights", OIIO::TypeDesc(OIIO::TypeDesc::STRING, 1), &lights);
  spec.attribute("lsc:spp", 8);
  spec.attribute("lsc:halves", 2);
  int hs[2] = {6, 2};
  spec.attribute("lsc:halfSpp", OIIO::TypeDesc(OIIO::TypeDesc::INT, 2), hs);
  spec.attribute("lsc:seed", "99");
  std::vector<float> px(2 * 2 * 9, 1.f);
  WriteWithOiio(dir / "old.exr", spec, OIIO::TypeDesc::FLOAT, px.data());
  LightGroupImage lg;
  LightGroupExrInfo info;
  std::string err;
  REQUIRE_MESSAGE(ReadLightGroupExr(dir / "old.exr", &lg, &err, {}, &info), err);
  CHECK(info.writtenByLsc);
  REQUIRE(lg.NumGroups() == 1);
  CHECK(lg.Groups()[0].lights == std::vector<int>{0, 2});
  CHECK(lg.NumHalves() == 2);
  CHECK(info.halfSamples == std::vector<int64_t>{6, 2});
  CHECK(lg.seed == 99);

  // Every compression name round-trips (lossless ones exactly); unknown ones
  // are refused and leave no file.
  for (const char *c : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "dwaa:45"}) {
    ExrWriteOptions opt;
    opt.compression = c;
    REQUIRE_MESSAGE(WriteLightGroupExr(dir / "c.exr", lg, &err, opt), c, err);
    OIIO::ImageSpec s = OIIO::ImageInput::open(dir / "c.exr")->spec();
    std::string expect = std::string(c).substr(0, std::string(c).find(':'));
    CHECK(s.get_string_attribute("compression") == expect);
    const OIIO::ParamValue *p = s.find_attribute("lsc:halfSpp");
    REQUIRE(p);
    CHECK(p->type().basevalues() == 2);
  }
  ExrWriteOptions bad;
  bad.compression = "lzma";
  CHECK_FALSE(WriteLightGroupExr(dir / "bad.exr", lg, &err, bad));
  CHECK(err.find("lzma") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "bad.exr"));
}
