// End-to-end tests of the lsc-pbrt command line: exit codes, messages,
// outputs, the LSC run on a bundled scene, bad input.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "parser/parser.h"
#include "process_test_util.h"

namespace fs = std::filesystem;
using namespace lsc;
using namespace lsc::test;

namespace {

RunResult Run(const std::string &args) { return RunLscPbrt(args); }

fs::path TempDir(const std::string &name) {
  fs::path d = fs::temp_directory_path() / ("lsc_cli_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void WriteFile(const fs::path &p, const std::string &text) {
  std::ofstream(p, std::ios::binary) << text;
}

const fs::path kScenes = fs::path(LSC_SOURCE_DIR) / "scenes";

// scenes/demo at half its resolution (160x120), written into dir: the LSC
// tests below run a whole --lsc (buffers, pilots, verification) on it, a
// quarter of the pixels keeps them to a few CPU seconds. The demo reads no
// other file and the edit keeps every line where it is (the tests check
// lights by line).
fs::path HalfResolutionDemo(const fs::path &dir) {
  std::string text = ReadFileBytes(kScenes / "demo/demo.pbrt");
  const std::string film = "\"integer xresolution\" [ 320 ] \"integer yresolution\" [ 240 ]";
  const size_t at = text.find(film);
  REQUIRE(at != std::string::npos);
  text.replace(at, film.size(), "\"integer xresolution\" [ 160 ] \"integer yresolution\" [ 120 ]");
  const fs::path p = dir / "demo.pbrt";
  WriteFile(p, text);
  return p;
}

}  // namespace

TEST_CASE("cli: --help prints pbrt-v3's options and exits 0") {
  RunResult r = Run("--help");
  CHECK(r.exitCode == 0);
  for (const char *opt : {"--nthreads", "--outfile", "--quick", "--quiet", "--verbose", "--cat", "--toply",
                          "--cropwindow", "--spp", "--seed", "--lsc", "--lsc-max-mean-deltae"})
    CHECK_MESSAGE(r.output.find(opt) != std::string::npos, opt);
}

TEST_CASE("cli: unknown option and bad values are errors with exit code 1") {
  CHECK(Run("--frobnicate x.pbrt").exitCode == 1);
  RunResult r = Run("--spp zero x.pbrt");
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("--spp") != std::string::npos);
  CHECK(Run("--cropwindow 0.5 0.2 0 1 x.pbrt").exitCode == 1);
}

TEST_CASE("cli: a malformed scene gives file:line:col and exit code 1, nothing written") {
  fs::path d = TempDir("malformed");
  WriteFile(d / "bad.pbrt", "WorldBegin\nShape \"sphere\" \"float radius\" [ 1\nWorldEnd\n");
  RunResult r = Run("--outfile " + (d / "out.png").string() + " " + (d / "bad.pbrt").string());
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("bad.pbrt:3:1: error:") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "out.png"));
  fs::remove_all(d);
}

TEST_CASE("cli: reads the scene from standard input when no file is given") {
  fs::path d = TempDir("stdin");
  RunResult r = RunShell("printf 'WorldBegin\\nWorldEnd\\n' | " + std::string(LSC_PBRT_EXE) + " --cat");
  CHECK(r.exitCode == 0);
  CHECK(r.output.find("WorldBegin") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("cli: renders a bundled scene to PNG and to a light-group EXR") {
  fs::path d = TempDir("render");
  RunResult r = Run("--quiet --spp 4 --outfile " + (d / "simple.png").string() + " " +
                    (kScenes / "simple/simple.pbrt").string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  Image png;
  std::string error;
  REQUIRE(ReadImage((d / "simple.png").string(), &png, &error, false));
  CHECK(png.width == 160);
  CHECK(png.height == 120);

  r = Run("--quiet --spp 4 --outfile " + (d / "demo.exr").string() + " " + (kScenes / "demo/demo.pbrt").string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  LightGroupImage groups;
  REQUIRE_MESSAGE(ReadLightGroupExr((d / "demo.exr").string(), &groups, &error), error);
  auto scene = ParseFiles({(kScenes / "demo/demo.pbrt").string()});
  CHECK(groups.NumGroups() >= 2);
  CHECK(size_t(groups.NumGroups()) <= scene->lights.size());
  fs::remove_all(d);
}

TEST_CASE("cli: --cropwindow wins over the scene's Film \"cropwindow\" (pbrt-v3: the scene's wins)") {
  // A deliberate difference (README): the command line is the user's latest
  // word, as --outfile over Film "filename" in both renderers. The image's
  // left half is red, its right half blue: the output's size and colour say
  // which window was rendered.
  fs::path d = TempDir("crop");
  WriteFile(d / "halves.pbrt", R"(LookAt 0 0 -5  0 0 0  0 1 0
Camera "orthographic" "float screenwindow" [-1 1 -1 1]
Film "image" "integer xresolution" [20] "integer yresolution" [10] "float cropwindow" [0 0.5 0 1]
Sampler "random" "integer pixelsamples" [1]
Integrator "path" "integer maxdepth" [1]
WorldBegin
AttributeBegin
  Translate -1 0 0
  AreaLightSource "diffuse" "rgb L" [1 0 0]
  Shape "trianglemesh" "integer indices" [0 2 1 0 3 2] "point P" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]
AttributeEnd
AttributeBegin
  Translate 1 0 0
  AreaLightSource "diffuse" "rgb L" [0 0 1]
  Shape "trianglemesh" "integer indices" [0 2 1 0 3 2] "point P" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]
AttributeEnd
WorldEnd
)");
  auto render = [&](const std::string &extra, Image *img) {
    RunResult r = Run("--quiet " + extra + " --outfile " + (d / "out.pfm").string() + " " + (d / "halves.pbrt").string());
    REQUIRE_MESSAGE(r.exitCode == 0, r.output);
    std::string error;
    REQUIRE_MESSAGE(ReadImage((d / "out.pfm").string(), img, &error, false), error);
  };
  auto mean = [](const Image &img, int c) {
    double s = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) s += img.At(x, y, c);
    return s / (img.width * img.height);
  };
  Image scene, cli;
  render("", &scene);  // the scene's crop: its left half
  CHECK(scene.width == 10);
  CHECK(scene.height == 10);
  render("--cropwindow 0.5 1 0 0.5", &cli);  // the command line's: the right half's top
  CHECK(cli.width == 10);
  CHECK(cli.height == 5);
  // Which half is which on screen is the camera's business (pbrt-v3's
  // mirrored x); the two windows must show the two different lights.
  const bool sceneRed = mean(scene, 0) > mean(scene, 2), cliRed = mean(cli, 0) > mean(cli, 2);
  CHECK(sceneRed != cliRed);
  CHECK(std::max(mean(scene, 0), mean(scene, 2)) > 0.9);
  CHECK(std::max(mean(cli, 0), mean(cli, 2)) > 0.9);
  fs::remove_all(d);
}

TEST_CASE("cli: --list-lights lists every light with its location") {
  RunResult r = Run("--quiet --list-lights " + (kScenes / "demo/demo.pbrt").string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  auto scene = ParseFiles({(kScenes / "demo/demo.pbrt").string()});
  for (const LightEntity &l : scene->lights) CHECK(r.output.find(scene->Location(l.span)) != std::string::npos);
}

TEST_CASE("cli: --lsc on the demo scene writes a reduced scene that re-parses and keeps non-light bytes") {
  fs::path d = TempDir("lsc");
  fs::path out = d / "demo.lsc.pbrt";
  // The fewest-lights objective, samples added automatically up to 256 spp.
  // scenes/demo/README.md: the 4 useless lights (lights 8-11: under the
  // floor, into the void, far away, facing up) change nothing and go at any
  // spp; merging the 2 coincident twin pairs (the optimum, 6 lights) needs
  // their per-pixel noise below the p99 bound, about 1024 spp.
  const fs::path scene = HalfResolutionDemo(d);
  RunResult r = Run("--quiet --spp 64 --lsc --lsc-objective lights --lsc-max-spp 256 --lsc-out " + out.string() + " " +
                    scene.string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  REQUIRE(fs::exists(out));
  auto original = ParseFiles({(kScenes / "demo/demo.pbrt").string()});
  auto reduced = ParseFiles({out.string()});
  CHECK(reduced->lights.size() <= 8);
  CHECK(reduced->lights.size() >= 6);
  for (const LightEntity &l : reduced->lights) CHECK(l.span.line < 86);  // lights 8-11 are gone
  CHECK(reduced->shapes.size() == original->shapes.size());  // removed area lights keep their geometry
  CHECK(fs::exists(d / "demo.lsc.json"));
  CHECK(fs::exists(d / "demo.lsc.html"));
  const std::string json = ReadFileBytes(d / "demo.lsc.json");
  CHECK(json.find("\"confirmedOnFreshData\": true") != std::string::npos);
  CHECK(json.find("\"withinBounds\": true") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("cli: --lsc with the time objective measures the speed-up, and Integrator lsc runs the same") {
  fs::path d = TempDir("lsctime");
  fs::path out = d / "demo.lsc.pbrt";
  RunResult r = Run("--spp 32 --lsc --lsc-spp 32 --lsc-out " + out.string() + " " + HalfResolutionDemo(d).string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  CHECK(r.output.find("predicted") != std::string::npos);
  const std::string json = ReadFileBytes(d / "demo.lsc.json");
  CHECK(json.find("\"objective\": \"time\"") != std::string::npos);
  if (fs::exists(out)) {
    // A reduction was chosen: the headline is its measured speed-up.
    CHECK(r.output.find("measured equal-quality speed-up") != std::string::npos);
    CHECK(json.find("\"measured\": null") == std::string::npos);
  } else {
    CHECK(r.output.find("no reduction") != std::string::npos);
  }
  // The same from the scene file: Integrator "lsc" wrapping path (the demo
  // reads no other file, so a copy of it renders anywhere).
  std::string text = ReadFileBytes(d / "demo.pbrt");
  const std::string line = "Integrator \"path\" \"integer maxdepth\" [ 5 ]";
  const size_t at = text.find(line);
  REQUIRE(at != std::string::npos);
  text.replace(at, line.size(),
               "Integrator \"lsc\" \"string integrator\" \"path\" \"integer maxdepth\" [ 5 ] \"string lsc.spp\" \"16\" "
               "\"string lsc.objective\" \"lights\" \"string lsc.outfile\" \"" + (d / "s.lsc.pbrt").string() + "\"");
  WriteFile(d / "scene.pbrt", text);
  r = Run("--quiet " + (d / "scene.pbrt").string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(d / "s.lsc.pbrt"));
  fs::remove_all(d);
}

TEST_CASE("cli: --lsc into a read-only folder fails cleanly without partial files") {
  if (geteuid() == 0) {
    // root ignores directory permissions; use a path below a regular file instead.
    fs::path d = TempDir("ro");
    WriteFile(d / "file", "x");
    RunResult r = Run("--quiet --spp 4 --lsc --lsc-spp 4 --lsc-objective lights --lsc-verify off --lsc-out " +
                      (d / "file" / "out.pbrt").string() +
                      " " + (kScenes / "demo/demo.pbrt").string());
    CHECK(r.exitCode == 1);
    CHECK(r.output.find("error") != std::string::npos);
    fs::remove_all(d);
    return;
  }
  fs::path d = TempDir("ro");
  chmod(d.c_str(), 0555);
  RunResult r = Run("--quiet --spp 4 --lsc --lsc-spp 4 --lsc-objective lights --lsc-verify off --lsc-out " +
                    (d / "out.pbrt").string() + " " + (kScenes / "demo/demo.pbrt").string());
  CHECK(r.exitCode == 1);
  chmod(d.c_str(), 0755);
  CHECK(fs::is_empty(d));
  fs::remove_all(d);
}

TEST_CASE("cli: --lsc-buffers from another scene is a clear error") {
  fs::path d = TempDir("buffers");
  RunResult r = Run("--quiet --spp 2 --outfile " + (d / "simple.exr").string() + " " +
                    (kScenes / "simple/simple.pbrt").string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  r = Run("--quiet --lsc-buffers " + (d / "simple.exr").string() + " --lsc-out " + (d / "x.pbrt").string() + " " +
          (kScenes / "demo/demo.pbrt").string());
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("error") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "x.pbrt"));
  fs::remove_all(d);
}

TEST_CASE("cli: an output cut short by a full disk is an error and the old file stays") {
  // A file-size limit (ulimit -f, 1 KiB blocks in bash) with SIGXFSZ ignored
  // makes every write past it fail with EFBIG, as on a full disk. (OpenEXR
  // reports those from writePixels; the writers' extra isComplete() check
  // covers the one write it cannot report, the offset table that
  // Imf::OutputFile's destructor writes, which a disk limit cannot target.)
  fs::path d = TempDir("diskfull");
  const std::string scene = (kScenes / "simple/simple.pbrt").string();
  for (const char *name : {"beauty.exr", "groups.exr"}) {
    CAPTURE(name);
    const std::string out = (d / name).string();
    const std::string groups = std::string(name) == "beauty.exr" ? " --lightgroups off" : "";
    // --seed 7 writes different pixels from the old file's (seed 0), so a
    // partial overwrite would show; its full size (compressed) sets the limits.
    const std::string args = " --quiet --seed 7 --spp 1" + groups + " " + scene;
    RunResult r = Run("--outfile " + (d / "size.exr").string() + args);
    REQUIRE_MESSAGE(r.exitCode == 0, r.output);
    const auto full = fs::file_size(d / "size.exr");
    r = Run("--quiet --spp 1 --outfile " + out + groups + " " + scene);
    REQUIRE_MESSAGE(r.exitCode == 0, r.output);
    const std::string before = ReadFileBytes(out);
    REQUIRE(before != ReadFileBytes(d / "size.exr"));
    for (uintmax_t kib : {(full - 1) / 1024, full / 2048}) {
      CAPTURE(kib);
      REQUIRE(kib > 0);
      r = RunLscPbrtWithFileSizeLimit(kib, "--outfile " + out + args);
      CHECK_MESSAGE((r.exitCode != 0 && r.exitCode != 128), r.output);
      CHECK_MESSAGE(r.output.find(out) != std::string::npos, r.output);  // names the file
      CHECK(ReadFileBytes(out) == before);
      CHECK(CountAtomicTempFiles(d) == 0);
    }
  }
  fs::remove_all(d);
}
