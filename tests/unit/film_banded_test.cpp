// Bounded film memory: a render whose film exceeds RenderOptions::
// filmMemoryBytes keeps only a rolling window of rows and streams finished
// rows to a FilmRowSink. Its rows must be bit-identical to the whole-film
// render with the same seed (same tiles, sampler seeds, merge order), with
// narrow and wide filters, crop windows, one or two halves; each row must
// arrive exactly once, in order. Integrators with their own Render() keep
// the whole film. The streaming EXR writer writes what WriteLightGroupExr
// writes and leaves no file unless committed.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "process_test_util.h"
#include "render_test_util.h"

using namespace lsc;
using lsc::test::SameBits;
namespace fs = std::filesystem;

namespace {

// Three lights, each its own group, so that every group buffer is exercised.
std::string Scene(const std::string &filter, const std::string &extra = "", const std::string &integrator = "path",
                  int width = 37, int height = 71) {
  return R"(
LookAt 0 2 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" [45]
Sampler "random" "integer pixelsamples" [4]
)" + filter + R"(
Film "image" "integer xresolution" [)" + std::to_string(width) + R"(] "integer yresolution" [)" +
         std::to_string(height) + "] " + extra + R"(
Integrator ")" + integrator + R"(" "integer maxdepth" [3]
WorldBegin
LightSource "point" "point from" [1 3 -1] "rgb I" [3 3 3]
LightSource "point" "point from" [-2 1 -2] "rgb I" [1 2 1]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate 0 3 0
  Shape "sphere" "float radius" [0.3]
AttributeEnd
Material "plastic" "rgb Kd" [0.5 0.2 0.2]
Shape "sphere" "float radius" [0.7]
Material "matte"
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 -0.7 -5  5 -0.7 -5  5 -0.7 5  -5 -0.7 5]
WorldEnd
)";
}

// Collects the sink's rows into a whole image and checks their order.
struct CollectRows : FilmRowSink {
  LightGroupImage image;
  int nextRow = 0, calls = 0;
  bool inOrder = true;
  bool Begin(const LightGroupImage &shape, int height, std::string *) override {
    image = shape.EmptyLike(height);
    return true;
  }
  bool Rows(const LightGroupImage &w, int wr, int y, int n, std::string *) override {
    inOrder &= y == nextRow && n > 0 && wr + n <= w.Height();
    nextRow = y + n;
    ++calls;
    const size_t W = size_t(w.Width());
    for (int h = 0; h < w.NumHalves(); ++h) {
      std::memcpy(image.Weight(h) + size_t(y) * W, w.Weight(h) + size_t(wr) * W, sizeof(float) * W * size_t(n));
      for (int g = 0; g < w.NumGroups(); ++g)
        std::memcpy(image.Sum(h, g) + size_t(y) * W * 3, w.Sum(h, g) + size_t(wr) * W * 3,
                    sizeof(float) * W * 3 * size_t(n));
    }
    return true;
  }
};

double SumOf(const LightGroupImage &img) {
  double s = 0;
  for (int g = 0; g < img.NumGroups(); ++g)
    for (size_t i = 0; i < size_t(img.NumPixels()) * 3; ++i) s += img.Sum(0, g)[i];
  return s;
}

}  // namespace

TEST_CASE("film: a banded render (tiny budget, many bands) is bit-identical to the whole-film render") {
  const char *filters[] = {
      R"(PixelFilter "box")",
      R"(PixelFilter "gaussian" "float xwidth" [4] "float ywidth" [4])",  // reaches past a whole tile
      R"(PixelFilter "mitchell" "float xwidth" [3] "float ywidth" [2.5])",
      R"(PixelFilter "triangle" "float xwidth" [1.5] "float ywidth" [3.5])",
  };
  const char *crops[] = {"", R"("float cropwindow" [0.1 0.8 0.23 0.9])"};
  for (std::string filter : filters)
    for (std::string crop : crops)
      for (bool halves : {false, true}) {
        CAPTURE(filter);
        CAPTURE(crop);
        CAPTURE(halves);
        auto desc = test::ParseScene(Scene(filter, crop));
        RenderOptions o;
        o.quiet = true;
        o.seed = 11;
        o.halves = halves;
        o.nThreads = 2;
        RenderStats whole;
        LightGroupImage ref = Render(*desc, o, &whole);
        REQUIRE(ref.NumPixels() > 0);
        CHECK_FALSE(whole.banded);
        CHECK(whole.fullFilmBytes == ref.MemoryBytes());
        REQUIRE(SumOf(ref) > 0);

        o.filmMemoryBytes = 1;  // below the smallest window: the minimum window
        CollectRows sink;
        RenderStats banded;
        LightGroupImage rest = Render(*desc, o, &banded, &sink);
        CHECK(banded.banded);
        CHECK(rest.NumPixels() == 0);
        CHECK(banded.windowRows < ref.Height());
        CHECK(banded.filmBytes < banded.fullFilmBytes);
        CHECK(banded.bandFlushes == sink.calls);
        CHECK(sink.calls >= 3);
        CHECK(sink.inOrder);
        CHECK(sink.nextRow == ref.Height());
        CHECK(banded.cameraSamples == whole.cameraSamples);  // every sample once, no re-rendered borders
        CHECK(SameBits(sink.image, ref));
        CHECK(sink.image.originX == ref.originX);
        CHECK(sink.image.originY == ref.originY);
        CHECK(sink.image.samplesPerPixel == ref.samplesPerPixel);

        // A budget of 20 more rows: no more (larger) bands, same bits.
        o.filmMemoryBytes = banded.filmBytes / size_t(banded.windowRows) * size_t(banded.windowRows + 20);
        CollectRows sink3;
        RenderStats banded3;
        Render(*desc, o, &banded3, &sink3);
        CHECK(banded3.banded);
        CHECK(banded3.windowRows > banded.windowRows);
        CHECK(banded3.filmBytes <= o.filmMemoryBytes);
        CHECK(sink3.calls <= sink.calls);
        CHECK(SameBits(sink3.image, ref));

        // 1 thread, banded: still the same bits.
        o.nThreads = 1;
        o.filmMemoryBytes = 1;
        CollectRows sink1;
        Render(*desc, o, nullptr, &sink1);
        CHECK(SameBits(sink1.image, ref));
      }
}

TEST_CASE("film: within the budget, or with no sink, the film stays whole") {
  auto desc = test::ParseScene(Scene(R"(PixelFilter "gaussian")"));
  RenderOptions o;
  o.quiet = true;
  CollectRows sink;
  RenderStats s;
  LightGroupImage img = Render(*desc, o, &s, &sink);  // default budget: 1 GiB
  CHECK_FALSE(s.banded);
  CHECK(sink.calls == 0);
  CHECK(img.Height() == 71);
  CHECK(s.filmGroups == 3);
  CHECK(s.filmBytes == s.fullFilmBytes);
  CHECK(s.fullFilmBytes == LightGroupImage::BytesFor(37, 71, 3, 1));
  CHECK(FilmMemoryReport(s).find("whole in memory") != std::string::npos);

  o.filmMemoryBytes = 1;
  RenderStats s2;
  LightGroupImage img2 = Render(*desc, o, &s2);  // over budget, but nowhere to stream to
  CHECK_FALSE(s2.banded);
  CHECK(s2.warnings == s.warnings + 1);
  CHECK(SameBits(img, img2));
}

TEST_CASE("film: integrators with their own Render() keep the whole film over the budget, with a warning") {
  auto desc = test::ParseScene(Scene(R"(PixelFilter "box")", "", "bdpt"));
  RenderOptions o;
  o.quiet = true;
  o.sppOverride = 1;
  RenderStats s0;
  Render(*desc, o, &s0);
  o.filmMemoryBytes = 1;
  CollectRows sink;
  RenderStats s;
  LightGroupImage img = Render(*desc, o, &s, &sink);
  CHECK_FALSE(s.banded);
  CHECK(sink.calls == 0);
  CHECK(img.Height() == 71);
  CHECK(s.warnings == s0.warnings + 1);
  CHECK(s.filmBytes == s.fullFilmBytes);
}

TEST_CASE("film: ShiftRowsUp keeps the rows below and zeroes the freed rows") {
  LightGroupImage img(3, 4, {{"a", {0}}, {"b", {1}}}, 2);
  for (int h = 0; h < 2; ++h) {
    for (int p = 0; p < 12; ++p) img.Weight(h)[p] = float(100 * h + p);
    for (int g = 0; g < 2; ++g)
      for (int i = 0; i < 36; ++i) img.Sum(h, g)[i] = float(1000 * h + 100 * g + i);
  }
  img.ShiftRowsUp(3);
  for (int h = 0; h < 2; ++h) {
    for (int p = 0; p < 12; ++p) CHECK(img.Weight(h)[p] == (p < 3 ? float(100 * h + 9 + p) : 0.f));
    for (int g = 0; g < 2; ++g)
      for (int i = 0; i < 36; ++i) CHECK(img.Sum(h, g)[i] == (i < 9 ? float(1000 * h + 100 * g + 27 + i) : 0.f));
  }
}

TEST_CASE("exr: a streamed light-group EXR reads back as the image, uncommitted streams leave no file") {
  auto desc = test::ParseScene(Scene(R"(PixelFilter "mitchell")", R"("float cropwindow" [0 1 0.1 0.7])"));
  RenderOptions o;
  o.quiet = true;
  o.halves = true;
  LightGroupImage ref = Render(*desc, o);
  fs::path d = fs::temp_directory_path() / ("lsc_film_stream_" + std::to_string(getpid()));
  fs::create_directories(d);
  const std::string path = (d / "stream.exr").string(), whole = (d / "whole.exr").string();
  std::string err;
  {
    LightGroupExrStream s;
    REQUIRE_MESSAGE(s.Open(path, ref, ref.Height(), &err), err);
    for (int y = 0; y < ref.Height(); y += 5) REQUIRE_MESSAGE(s.Append(ref, y, std::min(5, ref.Height() - y), &err), err);
    CHECK(s.NextRow() == ref.Height());
    CHECK_FALSE(s.Append(ref, 0, 1, &err));  // past the last row
  }
  CHECK_FALSE(fs::exists(path));  // the failed append closed the stream: nothing committed
  {
    LightGroupExrStream s;
    REQUIRE(s.Open(path, ref, ref.Height(), &err));
    REQUIRE(s.Append(ref, 0, ref.Height() - 1, &err));
    CHECK_FALSE(s.Commit(&err));  // one row short
    CHECK(err.find("rows") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(path));
  {
    LightGroupExrStream s;
    REQUIRE(s.Open(path, ref, ref.Height(), &err));
    for (int y = 0; y < ref.Height(); y += 7) REQUIRE(s.Append(ref, y, std::min(7, ref.Height() - y), &err));
    REQUIRE_MESSAGE(s.Commit(&err), err);
  }
  REQUIRE(WriteLightGroupExr(whole, ref, &err));
  LightGroupImage a, b;
  REQUIRE_MESSAGE(ReadLightGroupExr(path, &a, &err), err);
  REQUIRE_MESSAGE(ReadLightGroupExr(whole, &b, &err), err);
  CHECK(SameBits(a, b));
  CHECK(a.NumHalves() == 2);
  CHECK(a.originY == ref.originY);
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 2);  // no temporaries left
  fs::remove_all(d);
}

TEST_CASE("cli: --film-memory bands the render into the EXR and the PNG with the same pixels as the whole film") {
  fs::path d = fs::temp_directory_path() / ("lsc_film_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  const fs::path scene = d / "scene.pbrt";
  // 256x160 px, 3 groups, 2 halves off: 1.6 MiB of film, over a 1 MiB budget.
  std::ofstream(scene) << Scene(R"(PixelFilter "gaussian" "float xwidth" [3] "float ywidth" [3])", "", "path", 256, 160);
  auto run = [&](const std::string &args, std::string *out) {
    test::RunResult r = test::RunLscPbrt("--spp 1 --seed 3 " + args + " " + scene.string());
    *out = r.output;
    return r.exitCode;
  };
  std::string out;
  const std::string whole = (d / "whole.exr").string(), banded = (d / "banded.exr").string();
  REQUIRE_MESSAGE(run("--film-memory 0 --outfile " + whole, &out) == 0, out);
  CHECK_MESSAGE(out.find("lsc-pbrt film: 3 groups x 1 half x 256x160 px") != std::string::npos, out);
  CHECK_MESSAGE(out.find("whole in memory (no budget)") != std::string::npos, out);
  REQUIRE_MESSAGE(run("--film-memory 1 --outfile " + banded, &out) == 0, out);
  CHECK_MESSAGE(out.find("banded: a window of") != std::string::npos, out);
  CHECK_MESSAGE(out.find("peak RSS") != std::string::npos, out);
  LightGroupImage a, b;
  std::string err;
  REQUIRE_MESSAGE(ReadLightGroupExr(whole, &a, &err), err);
  REQUIRE_MESSAGE(ReadLightGroupExr(banded, &b, &err), err);
  CHECK(SameBits(a, b));
  CHECK(SumOf(a) > 0);

  const std::string wpng = (d / "whole.pfm").string(), bpng = (d / "banded.pfm").string();
  REQUIRE_MESSAGE(run("--quiet --film-memory 0 --outfile " + wpng, &out) == 0, out);
  CHECK(out.empty());
  REQUIRE_MESSAGE(run("--quiet --film-memory 1 --outfile " + bpng, &out) == 0, out);
  Image ia, ib;
  REQUIRE_MESSAGE(ReadImage(wpng, &ia, &err, false), err);
  REQUIRE_MESSAGE(ReadImage(bpng, &ib, &err, false), err);
  CHECK(ia.pixels == ib.pixels);
  CHECK(ia.width == 256);

  // A write that fails mid-stream (file-size limit, as a full disk): an
  // error naming the file, the old file untouched, no temporary left.
  {
    const std::string before = test::ReadFileBytes(banded);
    test::RunResult r = test::RunLscPbrtWithFileSizeLimit(
        200, "--quiet --spp 1 --seed 9 --film-memory 1 --outfile " + banded + " " + scene.string());
    CHECK(r.exitCode != 0);
    CHECK_MESSAGE(r.output.find(banded) != std::string::npos, r.output);
    CHECK(test::ReadFileBytes(banded) == before);
    CHECK(test::CountAtomicTempFiles(d) == 0);
  }
  CHECK(run("--film-memory lots --outfile " + banded, &out) != 0);
  CHECK(out.find("--film-memory expects") != std::string::npos);
  fs::remove_all(d);
}
