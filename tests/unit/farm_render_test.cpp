// Rendering on a farm with the real renderer: parts rendered with
// --sample-range (RenderOptions::sampleRange) add up to the whole render.
//
// What "add up" means, per integrator (film/render_part.h, light_group_exr.h):
//  * path (any sampler, any filter) and bdpt split by sample index. Parts
//    split at the halves' boundary (0:N/2, N/2:N) give every accumulator of
//    the whole render exactly (each half's sums are one part's, in the same
//    order): bit for bit. Other splits sum the same float terms in another
//    order: every accumulator within the float summation bound
//        |merged - whole| <= 2 n u max(|merged|, |whole|),  u = 2^-24,
//    n = terms per accumulator (samples reaching the pixel + tiles), for
//    non-negative terms (radiance, box and gaussian filters). Different
//    samples would differ by noise, ~1e-2 relative, 10^4 x the bound.
//  * mlt splits by chains: within the same bound (n = mutations splatted).
//  * sppm splits by iterations but each part has its own radius schedule:
//    one part covering everything is the whole render bit for bit; a split
//    is not (tested: it differs by more than rounding) and is only
//    checked structurally (weights = iterations per half).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "file_test_util.h"
#include "image/exr_file.h"
#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "process_test_util.h"
#include "render_test_util.h"

using namespace lsc;
using lsc::test::SameBits;

namespace {

std::string Scene(const std::string &sampler, const std::string &filter, const std::string &integrator) {
  return R"(
LookAt 0 2 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" [45]
)" + sampler + "\n" + filter + R"(
Film "image" "integer xresolution" [40] "integer yresolution" [30]
)" + integrator + R"(
WorldBegin
LightSource "point" "point from" [1 3 -1] "rgb I" [3 3 3]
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

RenderOptions Opts(uint64_t seed = 3) {
  RenderOptions o;
  o.seed = seed;
  o.quiet = true;
  o.nThreads = 2;
  return o;
}

LightGroupImage RenderPartOf(const std::string &scene, SampleRange r, RenderOptions o = Opts()) {
  o.sampleRange.active = true;
  o.sampleRange.range = r;
  return test::RenderText(scene, o);
}

LightGroupImage RenderWhole(const std::string &scene, RenderOptions o = Opts()) {
  o.halves = true;
  return test::RenderText(scene, o);
}

// What MergePartialExrs computes, in memory: accumulators summed in double in
// range order, rounded once; splats folded with the merged weights.
LightGroupImage MergeInMemory(const std::vector<LightGroupImage> &parts) {
  LightGroupImage m = parts[0].EmptyLike(parts[0].Height());
  m.part = RenderPart();
  const size_t np = size_t(m.NumPixels());
  for (int h = 0; h < m.NumHalves(); ++h) {
    for (size_t i = 0; i < np; ++i) {
      double w = 0;
      for (const auto &p : parts) w += p.Weight(h)[i];
      m.Weight(h)[i] = float(w);
    }
    for (int g = 0; g < m.NumGroups(); ++g)
      for (size_t i = 0; i < np * 3; ++i) {
        double s = 0, sp = 0;
        for (const auto &p : parts) {
          s += p.Sum(h, g)[i];
          if (p.HasSplats()) sp += p.Splat(h, g)[i];
        }
        m.Sum(h, g)[i] = float(s);
        if (m.HasSplats()) m.Splat(h, g)[i] = float(sp);
      }
  }
  m.FoldSplats();
  return m;
}

// Largest |a - b| / max(|a|, |b|) over every accumulator (0 where both are 0).
double MaxRelDiff(const LightGroupImage &a, const LightGroupImage &b) {
  REQUIRE(a.NumHalves() == b.NumHalves());
  REQUIRE(a.NumGroups() == b.NumGroups());
  REQUIRE(a.NumPixels() == b.NumPixels());
  double worst = 0;
  auto one = [&](float x, float y) {
    double m = std::max(std::abs(double(x)), std::abs(double(y)));
    if (m > 0) worst = std::max(worst, std::abs(double(x) - double(y)) / m);
  };
  for (int h = 0; h < a.NumHalves(); ++h) {
    for (int i = 0; i < a.NumPixels(); ++i) one(a.Weight(h)[i], b.Weight(h)[i]);
    for (int g = 0; g < a.NumGroups(); ++g)
      for (int i = 0; i < a.NumPixels() * 3; ++i) one(a.Sum(h, g)[i], b.Sum(h, g)[i]);
  }
  return worst;
}

constexpr double kU = 1.0 / (1 << 24);

std::vector<LightGroupImage> RenderParts(const std::string &scene, const std::vector<SampleRange> &ranges,
                                         RenderOptions o = Opts()) {
  std::vector<LightGroupImage> parts;
  for (const SampleRange &r : ranges) parts.push_back(RenderPartOf(scene, r, o));
  return parts;
}

}  // namespace

TEST_CASE("farm: path parts at the halves' boundary are the whole render bit for bit, others within rounding") {
  const int spp = 16;
  for (const char *sampler : {"halton", "random", "stratified", "sobol"}) {
    for (const char *filter : {"PixelFilter \"box\"", "PixelFilter \"gaussian\" \"float xwidth\" 1.5 \"float ywidth\" 1.5"}) {
      CAPTURE(sampler);
      CAPTURE(filter);
      std::string s = std::string("Sampler \"") + sampler + "\" \"integer pixelsamples\" [16]";
      if (std::string(sampler) == "stratified") s = "Sampler \"stratified\" \"integer xsamples\" 4 \"integer ysamples\" 4";
      const std::string scene = Scene(s, filter, "Integrator \"path\" \"integer maxdepth\" [3]");
      LightGroupImage whole = RenderWhole(scene);
      REQUIRE(whole.NumHalves() == 2);

      std::vector<LightGroupImage> halves = RenderParts(scene, {{0, spp / 2}, {spp / 2, spp}});
      CHECK(halves[0].part.ranges == std::vector<SampleRange>{{0, 8}});
      CHECK(halves[0].part.unit == "samples");
      CHECK(halves[0].part.total == spp);
      CHECK(halves[0].samplesPerPixel == spp);  // the whole render's
      CHECK(SameBits(MergeInMemory(halves), whole));

      std::vector<LightGroupImage> four = RenderParts(scene, {{0, 3}, {3, 8}, {8, 9}, {9, 16}});
      LightGroupImage merged = MergeInMemory(four);
      CHECK_FALSE(SameBits(merged, whole));  // rounding differs somewhere: the bound below is not vacuous
      // n: samples of a half reaching a pixel (filter footprint 1 or 3x3 pixels) plus tiles.
      const double n = double(spp) * 9 + 4;
      double d = MaxRelDiff(merged, whole);
      CHECK(d > 0);
      CHECK(d <= 2 * n * kU);
    }
  }
}

TEST_CASE("farm: a part is its samples only: an empty range is black, ranges past the end are an error") {
  const std::string scene = Scene("Sampler \"halton\" \"integer pixelsamples\" [8]", "", "");
  LightGroupImage empty = RenderPartOf(scene, {5, 5});
  REQUIRE(empty.NumPixels() > 0);
  for (int h = 0; h < 2; ++h)
    for (int i = 0; i < empty.NumPixels(); ++i) CHECK(empty.Weight(h)[i] == 0.f);
  // Part 0:4 of 8 feeds half A only; 4:8 half B only.
  LightGroupImage a = RenderPartOf(scene, {0, 4});
  double wa = 0, wb = 0;
  for (int i = 0; i < a.NumPixels(); ++i) wa += a.Weight(0)[i], wb += a.Weight(1)[i];
  CHECK(wa > 0);
  CHECK(wb == 0);
  // i/n resolves against the sampler's count.
  RenderOptions o = Opts();
  o.sampleRange.active = true;
  o.sampleRange.byPart = true;
  o.sampleRange.index = 1;
  o.sampleRange.count = 3;
  LightGroupImage p = test::RenderText(scene, o);
  CHECK(p.part.ranges == std::vector<SampleRange>{{2, 5}});
  o.sampleRange.byPart = false;
  o.sampleRange.range = {4, 9};
  RenderStats stats;
  auto desc = test::ParseScene(scene);
  LightGroupImage past = Render(*desc, o, &stats);
  CHECK(past.NumPixels() == 0);
  CHECK(stats.errors == 1);
}

TEST_CASE("farm: bdpt parts keep their splats apart, merged they are the whole render") {
  const std::string scene =
      Scene("Sampler \"random\" \"integer pixelsamples\" [8]", "", "Integrator \"bdpt\" \"integer maxdepth\" [3]");
  LightGroupImage whole = RenderWhole(scene);
  std::vector<LightGroupImage> halves = RenderParts(scene, {{0, 4}, {4, 8}});
  REQUIRE(halves[0].HasSplats());
  CHECK(halves[0].splatScale.size() == 2);
  CHECK(SameBits(MergeInMemory(halves), whole));
  std::vector<LightGroupImage> three = RenderParts(scene, {{0, 1}, {1, 6}, {6, 8}});
  LightGroupImage merged = MergeInMemory(three);
  CHECK_FALSE(SameBits(merged, whole));
  CHECK(MaxRelDiff(merged, whole) <= 2 * (8.0 * 4 + 4) * kU * 4);  // x4: the fold multiplies two rounded sums
}

TEST_CASE("farm: mlt splits by chains, within rounding of the whole render") {
  const std::string scene = Scene("", "",
                                  "Integrator \"mlt\" \"integer maxdepth\" [3] \"integer bootstrapsamples\" [2000] "
                                  "\"integer chains\" [16] \"integer mutationsperpixel\" [4]");
  LightGroupImage whole = RenderWhole(scene);
  std::vector<LightGroupImage> parts = RenderParts(scene, {{0, 5}, {5, 11}, {11, 16}});
  CHECK(parts[0].part.unit == "chains");
  CHECK(parts[0].part.total == 16);
  LightGroupImage merged = MergeInMemory(parts);
  // n: every mutation of a half's chains can splat into one pixel.
  const double n = 4.0 * 40 * 30;
  double d = MaxRelDiff(merged, whole);
  CHECK(d <= 2 * n * kU);
  CHECK(d < 1e-3);  // and in practice far below it
}

TEST_CASE("farm: sppm splits by iterations, a split is not the whole render (own radius schedule per part)") {
  const std::string scene = Scene("", "", "Integrator \"sppm\" \"integer maxdepth\" [3] \"integer iterations\" [6] \"float radius\" [0.5] \"integer photonsperiteration\" [20000]");
  LightGroupImage whole = RenderWhole(scene);
  std::vector<LightGroupImage> one = RenderParts(scene, {{0, 6}});
  CHECK(one[0].part.unit == "iterations");
  CHECK(SameBits(MergeInMemory(one), whole));
  std::vector<LightGroupImage> parts = RenderParts(scene, {{0, 3}, {3, 6}});
  // Half A gets the even iterations, half B the odd ones, in every part.
  CHECK(parts[0].Weight(0)[0] == 2.f);  // iterations 0, 2
  CHECK(parts[0].Weight(1)[0] == 1.f);  // iteration 1
  CHECK(parts[1].Weight(0)[0] == 1.f);  // iteration 4
  CHECK(parts[1].Weight(1)[0] == 2.f);  // iterations 3, 5
  LightGroupImage merged = MergeInMemory(parts);
  CHECK(MaxRelDiff(merged, whole) > 1e-3);  // not rounding: other radii
}

TEST_CASE("cli: --sample-range parts, --merge, and --lsc-buffers on the merged file") {
  test::ScopedTempDir dir("lsc_farm_cli_test");
  const std::string scenePath = dir / "scene.pbrt";
  {
    std::ofstream f(scenePath);
    // A third light under the floor adds nothing the camera sees: the LSC on
    // the merged buffers must find it.
    std::string scene = Scene("Sampler \"halton\" \"integer pixelsamples\" [8]", "", "");
    const std::string light = "LightSource \"point\" \"point from\" [1 3 -1]";
    scene.replace(scene.find(light), 0, "LightSource \"point\" \"point from\" [0 -3 0] \"rgb I\" [3 3 3]\n");
    f << scene;
  }
  auto run = [&](const std::string &args) { return test::RunLscPbrt("--quiet --nthreads 2 " + args); };
  // Parts, one of them banded (a film budget of 0.001 MiB streams it row band by row band).
  for (int i = 0; i < 3; ++i) {
    test::RunResult r = run("--sample-range " + std::to_string(i) + "/3 --outfile " + (dir / "p") + std::to_string(i) +
                            ".exr " + (i == 1 ? "--film-memory 1 " : "") + scenePath);
    REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  }
  test::RunResult r = run("--halves on --outfile " + (dir / "whole.exr") + " " + scenePath);
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  r = run("--merge " + (dir / "m.exr") + " " + (dir / "p2.exr") + " " + (dir / "p0.exr") + " " + (dir / "p1.exr"));
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  LightGroupImage m, w;
  std::string err;
  LightGroupExrInfo mi, wi;
  REQUIRE_MESSAGE(ReadLightGroupExr(dir / "m.exr", &m, &err, {}, &mi), err);
  REQUIRE_MESSAGE(ReadLightGroupExr(dir / "whole.exr", &w, &err, {}, &wi), err);
  CHECK(mi.sceneHash == wi.sceneHash);
  CHECK(mi.sceneHash.size() == 16);
  for (int g = 0; g < w.NumGroups(); ++g) {
    std::vector<float> a = m.GroupRGB(g), b = w.GroupRGB(g);
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i]) worst = std::max(worst, std::abs(double(a[i]) - b[i]) / std::max(std::abs(a[i]), std::abs(b[i])));
    CHECK(worst <= 4 * (8.0 + 4) * kU);  // sums and weights of a value, each 2 n u
  }
  // A gap and a part used as buffers: clear errors.
  r = run("--merge " + (dir / "gap.exr") + " " + (dir / "p0.exr") + " " + (dir / "p2.exr"));
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(r.output.find("missing samples 2:5 of 0:8") != std::string::npos, r.output);
  r = run("--merge-incomplete --merge " + (dir / "gap.exr") + " " + (dir / "p0.exr") + " " + (dir / "p2.exr"));
  CHECK(r.exitCode == 0);
  r = test::RunLscPbrt("--nthreads 2 --lsc-buffers " + (dir / "gap.exr") + " " + scenePath);
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(r.output.find("--merge") != std::string::npos, r.output);
  // Errors of --sample-range itself.
  r = run("--sample-range 4:9 --outfile " + (dir / "x.exr") + " " + scenePath);
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(r.output.find("reaches past the render's 8 samples") != std::string::npos, r.output);
  r = run("--sample-range 0/2 --outfile " + (dir / "x.png") + " " + scenePath);
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(r.output.find("needs an .exr output") != std::string::npos, r.output);
  r = run("--sample-range 2 " + scenePath);
  CHECK(r.exitCode == 1);
  // --lightgroups off: the merge writes the beauty alone, as the single render does; parts split
  // at the halves' boundary give it bit for bit.
  for (int i = 0; i < 2; ++i) {
    r = run("--lightgroups off --sample-range " + std::to_string(i) + "/2 --outfile " + (dir / "b") +
            std::to_string(i) + ".exr " + scenePath);
    REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  }
  r = run("--lightgroups off --halves on --outfile " + (dir / "bwhole.exr") + " " + scenePath);
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  r = run("--merge " + (dir / "bm.exr") + " " + (dir / "b0.exr") + " " + (dir / "b1.exr"));
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  {
    std::unique_ptr<Imf::InputFile> f;
    REQUIRE(OpenExrInput(dir / "bm.exr", &f, &err));
    CHECK(ExrChannelNames(f->header()) == std::vector<std::string>{"B", "G", "R"});
    Image bm, bw;
    REQUIRE(ReadImage(dir / "bm.exr", &bm, &err, false));
    REQUIRE(ReadImage(dir / "bwhole.exr", &bw, &err, false));
    CHECK(bm.pixels == bw.pixels);
  }
  // A scene that asks for the LSC (Integrator "lsc") renders parts of its inner integrator.
  {
    std::ofstream f(dir / "lscscene.pbrt");
    f << Scene("Sampler \"halton\" \"integer pixelsamples\" [4]", "",
               "Integrator \"lsc\" \"string integrator\" \"path\" \"integer maxdepth\" [2]");
  }
  r = run("--sample-range 1/2 --outfile " + (dir / "lp.exr") + " " + (dir / "lscscene.pbrt"));
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  {
    std::unique_ptr<Imf::InputFile> f;
    REQUIRE(OpenExrInput(dir / "lp.exr", &f, &err));
    CHECK(ExrString(f->header(), "lsc:integrator") == "path");
    CHECK(ExrString(f->header(), "lsc:sampleRanges") == "2:4");
  }
  // The LSC runs on the merged buffers.
  r = test::RunLscPbrt("--quiet --nthreads 2 --lsc-verify off --lsc-objective lights --lsc-buffers " + (dir / "m.exr") +
                       " --lsc-out " + (dir / "reduced.pbrt") + " " + scenePath);
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  REQUIRE(std::filesystem::exists(dir / "reduced.pbrt"));
  auto reduced = test::ParseScene(test::ReadFileBytes(dir / "reduced.pbrt"));
  CHECK(reduced->lights.size() == 2);
  CHECK_FALSE(dir.HasTempFiles());
}
