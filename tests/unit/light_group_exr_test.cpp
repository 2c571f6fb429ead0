// Light-group EXR: exact round trips (groups, halves, crop window,
// metadata), channel names as other tools see them, plain multi-layer EXRs,
// merging independent renders, and errors.
#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "file_test_util.h"

namespace fs = std::filesystem;
namespace OIIO = OIIO_NAMESPACE;
using namespace lsc;

namespace {

struct TempDir : test::ScopedTempDir {
  TempDir() : ScopedTempDir("lsc_lgexr_test") {}
};

// A film-like image: random filter-weighted sums and weights per half, one
// pixel with zero weight (no sample landed there).
LightGroupImage MakeImage(int w, int h, int halves, unsigned seed, float scale = 1.f) {
  std::vector<LightGroup> groups = {{"key", {0}}, {"fill", {1, 3}}, {"sky", {}}};
  LightGroupImage img(w, h, groups, halves);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int hf = 0; hf < halves; ++hf) {
    for (int p = 0; p < img.NumPixels(); ++p) img.Weight(hf)[p] = 2.f + 6.f * u(rng);
    img.Weight(hf)[0] = 0.f;
    for (int g = 0; g < img.NumGroups(); ++g)
      for (int i = 0; i < img.NumPixels() * 3; ++i) img.Sum(hf, g)[i] = scale * (g + 1) * 10.f * u(rng);
  }
  img.samplesPerPixel = 16;
  img.seed = 1234567890123ull;
  return img;
}

// All channels of an EXR as OIIO reads them, by name.
std::map<std::string, std::vector<float>> ReadChannels(const std::string &path, OIIO::ImageSpec *specOut) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  OIIO::ImageSpec spec = in->spec();
  std::vector<float> all(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()));
  std::map<std::string, std::vector<float>> out;
  for (int c = 0; c < spec.nchannels; ++c)
    for (size_t p = 0; p < size_t(spec.width) * size_t(spec.height); ++p)
      out[spec.channelnames[size_t(c)]].push_back(all[p * size_t(spec.nchannels) + size_t(c)]);
  if (specOut) *specOut = spec;
  return out;
}

std::vector<float> Channel(const std::vector<float> &rgb, int c) {
  std::vector<float> out;
  for (size_t i = size_t(c); i < rgb.size(); i += 3) out.push_back(rgb[i]);
  return out;
}

}  // namespace

TEST_CASE("light-group EXR: file contents as OIIO sees them") {
  TempDir dir;
  LightGroupImage img = MakeImage(7, 5, 2, 1);
  img.fullWidth = 20;
  img.fullHeight = 12;
  img.originX = 3;
  img.originY = 4;
  ExrWriteOptions opt;
  opt.sceneHash = "abc123";
  std::string path = dir / "lg.exr", err;
  REQUIRE_MESSAGE(WriteLightGroupExr(path, img, &err, opt), err);

  OIIO::ImageSpec spec;
  auto ch = ReadChannels(path, &spec);
  std::set<std::string> names;
  for (auto &kv : ch) names.insert(kv.first);
  std::set<std::string> expect = {"R", "G", "B"};
  for (std::string g : {"key", "fill", "sky"})
    for (std::string c : {"R", "G", "B"}) {
      expect.insert(g + "." + c);
      expect.insert("halfA." + g + "." + c);
      expect.insert("halfB." + g + "." + c);
    }
  CHECK(names == expect);
  // OIIO lists the beauty first.
  CHECK(spec.channelnames[0] == "R");
  CHECK(spec.channelnames[1] == "G");
  CHECK(spec.channelnames[2] == "B");
  CHECK(spec.format == OIIO::TypeDesc::FLOAT);
  // Data window = crop inside the display window.
  CHECK(spec.x == 3);
  CHECK(spec.y == 4);
  CHECK(spec.width == 7);
  CHECK(spec.height == 5);
  CHECK(spec.full_width == 20);
  CHECK(spec.full_height == 12);
  CHECK(spec.get_int_attribute("lsc:spp") == 16);
  CHECK(spec.get_int_attribute("lsc:halves") == 2);
  CHECK(spec.get_string_attribute("lsc:seed") == "1234567890123");
  CHECK(spec.get_string_attribute("lsc:sceneHash") == "abc123");

  // Values: exactly the film's normalised values.
  for (int g = 0; g < 3; ++g) {
    std::string name = img.Groups()[size_t(g)].name;
    std::vector<float> full = img.GroupRGB(g);
    for (int c = 0; c < 3; ++c) {
      const char *cn[3] = {"R", "G", "B"};
      CHECK(ch[name + "." + cn[c]] == Channel(full, c));
      CHECK(ch["halfA." + name + "." + cn[c]] == Channel(img.GroupRGB(g, 0), c));
      CHECK(ch["halfB." + name + "." + cn[c]] == Channel(img.GroupRGB(g, 1), c));
    }
  }
  std::vector<float> beauty = img.Combine();
  CHECK(ch["R"] == Channel(beauty, 0));
  CHECK(ch["B"] == Channel(beauty, 2));
  // Zero-weight pixel is black, not NaN.
  CHECK(ch["key.R"][0] == 0.f);
  // ReadImage sees the beauty as an ordinary RGB image.
  Image beautyImg;
  REQUIRE(ReadImage(path, &beautyImg, &err, false));
  CHECK(beautyImg.channels == 3);
  CHECK(beautyImg.pixels == beauty);
  CHECK(beautyImg.originX == 3);
}

TEST_CASE("light-group EXR: read back what was written") {
  TempDir dir;
  std::string err;
  LightGroupImage img = MakeImage(6, 4, 2, 2);
  img.fullWidth = 10;
  img.fullHeight = 9;
  img.originX = 1;
  img.originY = 5;
  std::string path = dir / "lg.exr";
  ExrWriteOptions opt;
  opt.sceneHash = "h1";
  REQUIRE_MESSAGE(WriteLightGroupExr(path, img, &err, opt), err);

  LightGroupImage back;
  LightGroupExrInfo info;
  REQUIRE_MESSAGE(ReadLightGroupExr(path, &back, &err, {}, &info), err);
  CHECK(info.writtenByLsc);
  CHECK(info.sceneHash == "h1");
  REQUIRE(back.NumGroups() == 3);
  REQUIRE(back.NumHalves() == 2);
  CHECK(back.Width() == 6);
  CHECK(back.Height() == 4);
  CHECK(back.fullWidth == 10);
  CHECK(back.fullHeight == 9);
  CHECK(back.originX == 1);
  CHECK(back.originY == 5);
  CHECK(back.samplesPerPixel == 16);
  CHECK(back.seed == 1234567890123ull);
  for (int g = 0; g < 3; ++g) {
    CHECK(back.Groups()[size_t(g)].name == img.Groups()[size_t(g)].name);
    CHECK(back.Groups()[size_t(g)].lights == img.Groups()[size_t(g)].lights);
    // Halves have equal spp (8 + 8): values come back bit-exact.
    CHECK(back.GroupRGB(g, 0) == img.GroupRGB(g, 0));
    CHECK(back.GroupRGB(g, 1) == img.GroupRGB(g, 1));
    // The full group is rebuilt from the halves (spp-weighted mean).
    std::vector<float> a = img.GroupRGB(g, 0), b = img.GroupRGB(g, 1), full = back.GroupRGB(g);
    for (size_t i = 0; i < full.size(); ++i) CHECK(full[i] == doctest::Approx(0.5f * (a[i] + b[i])).epsilon(1e-6));
  }

  // readHalves = false: the full-group layers, exactly.
  ExrReadOptions ro;
  ro.readHalves = false;
  REQUIRE(ReadLightGroupExr(path, &back, &err, ro, nullptr));
  CHECK(back.NumHalves() == 1);
  for (int g = 0; g < 3; ++g) CHECK(back.GroupRGB(g) == img.GroupRGB(g));
  CHECK(back.Combine() == img.Combine());

  // Unequal halves: weights follow lsc:halfSpp.
  opt.halfSamples = {12, 4};
  REQUIRE(WriteLightGroupExr(path, img, &err, opt));
  REQUIRE(ReadLightGroupExr(path, &back, &err, {}, &info));
  CHECK(info.halfSamples == std::vector<int64_t>{12, 4});
  for (int g = 0; g < 3; ++g) {
    std::vector<float> a = img.GroupRGB(g, 0), b = img.GroupRGB(g, 1), full = back.GroupRGB(g),
                       ha = back.GroupRGB(g, 0);
    for (size_t i = 0; i < full.size(); ++i) {
      CHECK(ha[i] == doctest::Approx(a[i]).epsilon(1e-6));
      CHECK(full[i] == doctest::Approx((12 * a[i] + 4 * b[i]) / 16).epsilon(1e-6));
    }
  }
}

TEST_CASE("light-group EXR: options (no halves, half floats, beauty only)") {
  TempDir dir;
  std::string err;
  LightGroupImage img = MakeImage(5, 3, 2, 3);
  ExrWriteOptions opt;
  opt.writeHalves = false;
  REQUIRE(WriteLightGroupExr(dir / "nohalves.exr", img, &err, opt));
  OIIO::ImageSpec spec;
  auto ch = ReadChannels(dir / "nohalves.exr", &spec);
  CHECK(spec.nchannels == 12);
  LightGroupImage back;
  REQUIRE(ReadLightGroupExr(dir / "nohalves.exr", &back, &err));
  CHECK(back.NumHalves() == 1);
  for (int g = 0; g < 3; ++g) CHECK(back.GroupRGB(g) == img.GroupRGB(g));

  opt.writeHalves = true;
  opt.halfFloatGroups = true;
  REQUIRE(WriteLightGroupExr(dir / "half.exr", img, &err, opt));
  ch = ReadChannels(dir / "half.exr", &spec);
  REQUIRE(spec.channelformats.size() == size_t(spec.nchannels));
  for (int c = 0; c < spec.nchannels; ++c)
    CHECK(spec.channelformats[size_t(c)] == (c < 3 ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF));
  std::vector<float> key = img.GroupRGB(0);
  for (size_t p = 0; p < key.size() / 3; ++p) CHECK(ch["key.G"][p] == doctest::Approx(key[p * 3 + 1]).epsilon(1e-3));

  opt.writeGroups = false;  // --lightgroups off
  REQUIRE(WriteLightGroupExr(dir / "beauty.exr", img, &err, opt));
  ch = ReadChannels(dir / "beauty.exr", &spec);
  CHECK(spec.nchannels == 3);
  CHECK(ch["R"] == Channel(img.Combine(), 0));
  CHECK_FALSE(ReadLightGroupExr(dir / "beauty.exr", &back, &err));
  CHECK(err.find("no light-group layers") != std::string::npos);

  // Group names that would collide as channel names are refused.
  LightGroupImage clash(2, 2, {{"a", {}}, {"a", {}}}, 1);
  CHECK_FALSE(WriteLightGroupExr(dir / "clash.exr", clash, &err));
  CHECK(err.find("duplicate") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "clash.exr"));
}

TEST_CASE("light-group EXR: automatic compression (zips:1 when it saves a fifth, else none)") {
  TempDir dir;
  std::string err;
  // Render-like noise: every bit of the floats varies (a many-sample
  // render's mantissas), lossless compression saves little.
  LightGroupImage noisy = MakeImage(64, 40, 2, 5);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> e(-30.f, 30.f);
  for (int hf = 0; hf < 2; ++hf)
    for (int g = 0; g < noisy.NumGroups(); ++g)
      for (int i = 0; i < noisy.NumPixels() * 3; ++i) noisy.Sum(hf, g)[i] = std::exp(e(rng));
  REQUIRE_MESSAGE(WriteLightGroupExr(dir / "noisy.exr", noisy, &err), err);
  OIIO::ImageSpec spec;
  auto noisyChannels = ReadChannels(dir / "noisy.exr", &spec);
  CHECK(spec.get_string_attribute("compression") == "none");
  ExrWriteOptions zips;
  zips.compression = kExrCompression;
  REQUIRE(WriteLightGroupExr(dir / "noisy_zips.exr", noisy, &err, zips));
  CHECK(ReadChannels(dir / "noisy_zips.exr", nullptr) == noisyChannels);
  CHECK(double(fs::file_size(dir / "noisy_zips.exr")) >
        (1 - kExrAutoMinSaving) * double(fs::file_size(dir / "noisy.exr")));

  // Groups dark in most pixels (local lights) compress: zips.
  LightGroupImage dark = noisy;
  for (int hf = 0; hf < 2; ++hf)
    for (int g = 1; g < dark.NumGroups(); ++g)
      for (int i = 0; i < dark.NumPixels() * 3; ++i)
        if (i % (64 * 3) > 3 * 8) dark.Sum(hf, g)[i] = 0.f;
  REQUIRE(WriteLightGroupExr(dir / "dark.exr", dark, &err));
  auto darkChannels = ReadChannels(dir / "dark.exr", &spec);
  CHECK(spec.get_string_attribute("compression") == "zips");
  ExrWriteOptions none;
  none.compression = "none";
  REQUIRE(WriteLightGroupExr(dir / "dark_none.exr", dark, &err, none));
  CHECK(ReadChannels(dir / "dark_none.exr", nullptr) == darkChannels);
  CHECK(double(fs::file_size(dir / "dark.exr")) <
        (1 - kExrAutoMinSaving) * double(fs::file_size(dir / "dark_none.exr")));
  LightGroupImage back;
  REQUIRE(ReadLightGroupExr(dir / "dark.exr", &back, &err));
  CHECK(back.NumGroups() == 3);

  // A stream (banded render) chooses from its first rows appended; the
  // pixels are the same whichever it chose.
  LightGroupImage mixed = dark;
  for (int hf = 0; hf < 2; ++hf)
    for (int g = 0; g < mixed.NumGroups(); ++g)
      std::copy_n(noisy.Sum(hf, g), 64 * 8 * 3, mixed.Sum(hf, g));  // rows 0-7 noisy
  REQUIRE(WriteLightGroupExr(dir / "mixed.exr", mixed, &err));
  CHECK(OIIO::ImageInput::open(dir / "mixed.exr")->spec().get_string_attribute("compression") == "zips");
  LightGroupExrStream stream;
  REQUIRE(stream.Open(dir / "band.exr", mixed, 40, &err));
  REQUIRE(stream.Append(mixed, 0, 8, &err));
  REQUIRE(stream.Append(mixed, 8, 32, &err));
  REQUIRE(stream.Commit(&err));
  CHECK(ReadChannels(dir / "band.exr", &spec) == ReadChannels(dir / "mixed.exr", nullptr));
  CHECK(spec.get_string_attribute("compression") == "none");

  // Merges choose the same way.
  REQUIRE_MESSAGE(MergeLightGroupExrs({dir / "noisy.exr", dir / "noisy_zips.exr"}, dir / "m.exr", &err), err);
  CHECK(OIIO::ImageInput::open(dir / "m.exr")->spec().get_string_attribute("compression") == "none");
  CHECK(ReadChannels(dir / "m.exr", nullptr) == noisyChannels);
}

TEST_CASE("light-group EXR: plain multi-layer EXR from another tool") {
  TempDir dir;
  std::string err;
  const int W = 4, H = 3;
  OIIO::ImageSpec spec(W, H, 10, OIIO::TypeDesc::HALF);
  spec.channelnames = {"R", "G", "B", "diffuse.R", "diffuse.G", "diffuse.B", "spec.R", "spec.G", "spec.B", "depth.Z"};
  std::vector<float> px(size_t(W * H * 10));
  for (size_t i = 0; i < px.size(); ++i) px[i] = float(i % 97) * 0.25f;  // exact in half
  {
    auto out = OIIO::ImageOutput::create("openexr");
    REQUIRE(out->open(dir / "plain.exr", spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
  }
  LightGroupImage back;
  LightGroupExrInfo info;
  REQUIRE_MESSAGE(ReadLightGroupExr(dir / "plain.exr", &back, &err, {}, &info), err);
  CHECK_FALSE(info.writtenByLsc);
  REQUIRE(back.NumGroups() == 2);
  CHECK(back.Groups()[0].name == "diffuse");
  CHECK(back.Groups()[1].name == "spec");
  std::vector<float> d = back.GroupRGB(0), s = back.GroupRGB(1);
  for (int p = 0; p < W * H; ++p)
    for (int c = 0; c < 3; ++c) {
      CHECK(d[size_t(p * 3 + c)] == px[size_t(p * 10 + 3 + c)]);
      CHECK(s[size_t(p * 3 + c)] == px[size_t(p * 10 + 6 + c)]);
    }

  // A layer missing a channel is an error naming it.
  spec.channelnames = {"R", "G", "B", "diffuse.R", "diffuse.G", "diffuse.X", "spec.R", "spec.G", "spec.B", "depth.Z"};
  {
    auto out = OIIO::ImageOutput::create("openexr");
    REQUIRE(out->open(dir / "broken.exr", spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
  }
  CHECK_FALSE(ReadLightGroupExr(dir / "broken.exr", &back, &err));
  CHECK(err.find("diffuse") != std::string::npos);
  CHECK(err.find("diffuse.B") != std::string::npos);
}

TEST_CASE("light-group EXR: NaN/Inf values and damaged files") {
  TempDir dir;
  std::string err;
  LightGroupImage img = MakeImage(8, 8, 1, 4);
  img.Sum(0, 1)[5] = NAN;
  img.Sum(0, 1)[9] = INFINITY;
  REQUIRE(WriteLightGroupExr(dir / "nan.exr", img, &err));
  LightGroupImage back;
  CHECK_FALSE(ReadLightGroupExr(dir / "nan.exr", &back, &err));
  CHECK(err.find("\"fill\"") != std::string::npos);
  CHECK(err.find("2 NaN/Inf") != std::string::npos);
  ExrReadOptions ro;
  ro.replaceNonFinite = true;
  LightGroupExrInfo info;
  REQUIRE(ReadLightGroupExr(dir / "nan.exr", &back, &err, ro, &info));
  CHECK(info.nonFiniteReplaced == 2);
  for (float v : back.GroupRGB(1)) CHECK(std::isfinite(v));

  CHECK_FALSE(ReadLightGroupExr(dir / "missing.exr", &back, &err));
  CHECK(err.find("missing.exr") != std::string::npos);

  Image png(4, 4, 3);
  REQUIRE(WriteImage(dir / "x.png", png, &err));
  CHECK_FALSE(ReadLightGroupExr(dir / "x.png", &back, &err));
  CHECK(err.find("not an OpenEXR") != std::string::npos);

  LightGroupImage big = MakeImage(64, 64, 2, 5);
  for (double frac : {0.9, 0.5, 0.1, 0.01}) {
    REQUIRE(WriteLightGroupExr(dir / "t.exr", big, &err));
    fs::resize_file(dir / "t.exr", uintmax_t(double(fs::file_size(dir / "t.exr")) * frac));
    CHECK_FALSE(ReadLightGroupExr(dir / "t.exr", &back, &err));
    CHECK(err.find("t.exr") != std::string::npos);
  }
  {
    std::ofstream f(dir / "garbage.exr", std::ios::binary);
    f << "v/1\x01" << std::string(1000, 'z');
  }
  CHECK_FALSE(ReadLightGroupExr(dir / "garbage.exr", &back, &err));
}

TEST_CASE("light-group EXR: merging independent renders") {
  TempDir dir;
  std::string err;
  LightGroupImage a = MakeImage(5, 4, 2, 10), b = MakeImage(5, 4, 2, 11, 3.f);
  a.samplesPerPixel = 4;
  b.samplesPerPixel = 12;
  b.seed = 7;
  ExrWriteOptions opt;
  opt.sceneHash = "same";
  REQUIRE(WriteLightGroupExr(dir / "a.exr", a, &err, opt));
  REQUIRE(WriteLightGroupExr(dir / "b.exr", b, &err, opt));
  REQUIRE_MESSAGE(MergeLightGroupExrs({dir / "a.exr", dir / "b.exr"}, dir / "m.exr", &err), err);

  OIIO::ImageSpec spec;
  auto ch = ReadChannels(dir / "m.exr", &spec);
  CHECK(spec.get_int_attribute("lsc:spp") == 16);
  CHECK(spec.get_string_attribute("lsc:sceneHash") == "same");
  CHECK(spec.get_string_attribute("lsc:seed") == "1234567890123+7");
  LightGroupImage m;
  LightGroupExrInfo info;
  REQUIRE(ReadLightGroupExr(dir / "m.exr", &m, &err, {}, &info));
  CHECK(info.halfSamples == std::vector<int64_t>{2 + 6, 2 + 6});
  CHECK(m.samplesPerPixel == 16);
  for (int g = 0; g < 3; ++g)
    for (int h = 0; h < 2; ++h) {
      std::vector<float> va = a.GroupRGB(g, h), vb = b.GroupRGB(g, h), vm = m.GroupRGB(g, h);
      for (size_t i = 0; i < vm.size(); ++i)
        CHECK(vm[i] == doctest::Approx((2.0 * va[i] + 6.0 * vb[i]) / 8.0).epsilon(1e-6));
    }
  std::vector<float> ba = a.Combine(), bb = b.Combine();
  for (size_t p = 0; p < ba.size() / 3; ++p)
    CHECK(ch["G"][p] == doctest::Approx((4.0 * ba[p * 3 + 1] + 12.0 * bb[p * 3 + 1]) / 16.0).epsilon(1e-6));

  // Different scenes or groups refuse to merge.
  ExrWriteOptions other = opt;
  other.sceneHash = "different";
  REQUIRE(WriteLightGroupExr(dir / "c.exr", b, &err, other));
  CHECK_FALSE(MergeLightGroupExrs({dir / "a.exr", dir / "c.exr"}, dir / "bad.exr", &err));
  CHECK(err.find("scene hash") != std::string::npos);
  LightGroupImage d(5, 4, {{"key", {}}, {"fill", {}}, {"moon", {}}}, 2);
  REQUIRE(WriteLightGroupExr(dir / "d.exr", d, &err, opt));
  CHECK_FALSE(MergeLightGroupExrs({dir / "a.exr", dir / "d.exr"}, dir / "bad.exr", &err));
  LightGroupImage e = MakeImage(6, 4, 2, 12);
  REQUIRE(WriteLightGroupExr(dir / "e.exr", e, &err, opt));
  CHECK_FALSE(MergeLightGroupExrs({dir / "a.exr", dir / "e.exr"}, dir / "bad.exr", &err));
  CHECK_FALSE(fs::exists(dir / "bad.exr"));
  CHECK_FALSE(MergeLightGroupExrs({dir / "a.exr", dir / "nope.exr"}, dir / "bad.exr", &err));
  CHECK(err.find("nope.exr") != std::string::npos);
}
