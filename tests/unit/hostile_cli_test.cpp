// Hostile input (issue 15), end to end through lsc-pbrt: every case gives a
// clear message (file:line where there is a file), a non-zero exit where
// the result would be wrong, and touches no file it was not asked to write.
// Big inputs are generated at test time; memory-hungry cases run under
// `ulimit -v`, so a regression fails fast instead of exhausting the machine.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "process_test_util.h"

namespace fs = std::filesystem;
using namespace lsc;
using namespace lsc::test;

namespace {

void WriteText(const std::string &path, const std::string &text) { std::ofstream(path, std::ios::binary) << text; }

// A 16x16 scene around `world` (the statements between WorldBegin and WorldEnd).
std::string Scene(const std::string &world, const std::string &options = "", int w = 16, int h = 16) {
  return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 40 ]\n"
         "Film \"image\" \"integer xresolution\" [ " +
         std::to_string(w) + " ] \"integer yresolution\" [ " + std::to_string(h) +
         " ]\nSampler \"random\" \"integer pixelsamples\" [ 2 ]\n" + options + "WorldBegin\n" + world + "WorldEnd\n";
}

const std::string kLight = "LightSource \"point\" \"point from\" [ 0 0 -3 ]\n";
const std::string kSphere = "Shape \"sphere\"\n";

bool Has(const RunResult &r, const std::string &s) { return r.output.find(s) != std::string::npos; }

// lsc-pbrt under an address-space limit (MiB): a film or image that does not
// fit must be refused before it is allocated.
RunResult RunLimited(int mib, const std::string &args) {
  return RunShell("bash -c 'ulimit -v " + std::to_string(mib * 1024) + "; exec " + std::string(LSC_PBRT_EXE) + " " +
                  args + "'");
}

}  // namespace

TEST_CASE("hostile: degenerate lights and shapes give a file:line message, never a NaN ray for Embree") {
  ScopedTempDir d("lsc_hostile_nan");
  struct Case {
    const char *name, *world, *message;
    bool error;
  } cases[] = {
      {"spot", "LightSource \"spot\" \"point from\" [0 2 0] \"point to\" [0 2 0]\nShape \"sphere\"\n",
       "spot.pbrt:6:1: error: spot light: \"from\" and \"to\" are the same point", true},
      {"distant", "LightSource \"distant\" \"point from\" [0 2 0] \"point to\" [0 2 0]\nShape \"sphere\"\n",
       "distant.pbrt:6:1: error: distant light: \"from\" and \"to\" are the same point", true},
      {"cone", "LightSource \"point\" \"point from\" [0 0 -3]\nShape \"cone\" \"float height\" 0\n",
       "cone.pbrt:7:1: warning: cone with height 0 has no surface", false},
      {"paraboloid", "LightSource \"point\" \"point from\" [0 0 -3]\nShape \"paraboloid\" \"float radius\" 0\n",
       "paraboloid.pbrt:7:1: warning: paraboloid with radius 0 has no surface", false},
      {"scale0",
       "LightSource \"point\" \"point from\" [0 0 -3]\n"
       "Shape \"trianglemesh\" \"integer indices\" [0 1 2] \"point P\" [-1 -1 0 1 -1 0 0 1 0]\n"
       "AttributeBegin\nScale 0 0 0\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\nAttributeEnd\n",
       "scale0.pbrt:11:1: warning: shape \"sphere\" has a singular transform", false},
  };
  for (const Case &c : cases) {
    CAPTURE(c.name);
    const std::string scene = d / (std::string(c.name) + ".pbrt"), out = d / (std::string(c.name) + ".pfm");
    WriteText(scene, Scene(c.world));
    RunResult r = RunLscPbrt("--outfile " + out + " " + scene);
    CHECK_MESSAGE(Has(r, c.message), r.output);
    CHECK_FALSE(Has(r, "Assertion"));
    CHECK(r.exitCode == (c.error ? 1 : 0));
    CHECK(fs::exists(out) == !c.error);
    if (c.error) {  // pbrt-v3's behaviour: report and render (the light is left out)
      RunResult p = RunLscPbrt("--permissive --outfile " + out + " " + scene);
      CHECK_MESSAGE(p.exitCode == 0, p.output);
      CHECK(Has(p, c.message));
      CHECK(fs::exists(out));
    }
  }
}

TEST_CASE("hostile: rays Embree would abort on are skipped and counted, not passed on") {
  // A camera 1e19 away: every camera ray's origin is beyond Embree's
  // FLT_LARGE (1.844e18), which its ray.valid() assertion rejects.
  ScopedTempDir d("lsc_hostile_far");
  std::string scene = Scene(kLight + kSphere);
  scene.replace(0, scene.find('\n'), "LookAt 1e19 0 -5  0 0 0  0 1 0");
  WriteText(d / "far.pbrt", scene);
  RunResult r = RunLscPbrt("--outfile " + d / "far.pfm" + " " + d / "far.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  // Charged to the Camera statement, with every camera ray counted (16x16, 2 spp).
  CHECK_MESSAGE(Has(r, "far.pbrt:2:1: warning: 512 camera rays with a NaN or infinite origin or direction (or beyond "
                       "Embree's range, 1.8e18) were skipped"),
                r.output);
}

TEST_CASE("hostile: skipped rays name the light responsible, most rays first, repeats collapsed") {
  // Two spheres 1.5e18 away make the world's radius 1.5e18 (Embree drops
  // anything farther): a distant light's shadow rays then end 3e18 away,
  // beyond what Embree takes. Five such lights: three warnings in full,
  // the other two summed up in one line.
  ScopedTempDir d("lsc_hostile_far_light");
  std::string lights;
  for (int i = 0; i < 5; ++i)
    lights += "LightSource \"distant\" \"point from\" [ 0 " + std::to_string(i) +
              " -1 ] \"point to\" [ 0 0 0 ] "
              "\"rgb L\" [ " +
              std::to_string(i + 1) + " 1 1 ]\n";
  const std::string far = "AttributeBegin\nTranslate 1.5e18 0 0\nShape \"sphere\"\nAttributeEnd\n"
                          "AttributeBegin\nTranslate -1.5e18 0 0\nShape \"sphere\"\nAttributeEnd\n";
  WriteText(d / "one.pbrt", Scene(kLight + lights.substr(0, lights.find('\n') + 1) + kSphere + far));
  RunResult r = RunLscPbrt("--outfile " + d / "one.pfm" + " " + d / "one.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK_MESSAGE(Has(r, "one.pbrt:7:1: warning: "), r.output);
  CHECK_MESSAGE(Has(r, " rays to or from this light with a NaN or infinite origin or direction"), r.output);
  CHECK_FALSE(Has(r, "camera rays"));
  CHECK_FALSE(Has(r, "this shape"));

  WriteText(d / "five.pbrt", Scene(kLight + lights + kSphere + far));
  r = RunLscPbrt("--outfile " + d / "five.pfm" + " " + d / "five.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  int full = 0;
  for (int line = 7; line <= 11; ++line) full += Has(r, "five.pbrt:" + std::to_string(line) + ":1: warning: ");
  CHECK_MESSAGE(full == 3, r.output);
  CHECK_MESSAGE(Has(r, "from 2 more statements like the above"), r.output);
}

TEST_CASE("hostile: an error means exit 1 before rendering; --permissive renders as pbrt-v3 does") {
  ScopedTempDir d("lsc_hostile_err");
  // An index out of range: pbrt-v3 reports it and renders without the mesh.
  WriteText(d / "bad.pbrt", Scene(kLight + kSphere +
                                  "Shape \"trianglemesh\" \"integer indices\" [0 1 7] \"point P\" [0 0 0 1 0 0 0 1 0]\n"));
  RunResult r = RunLscPbrt("--outfile " + d / "bad.pfm" + " " + d / "bad.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "bad.pbrt:8:1: error:"), r.output);
  CHECK(Has(r, "nothing rendered: the scene has 1 error"));
  CHECK(Has(r, "--permissive"));
  CHECK_FALSE(Has(r, "Rendering"));  // stopped before the render
  CHECK_FALSE(fs::exists(d / "bad.pfm"));
  r = RunLscPbrt("--quiet --permissive --outfile " + d / "bad.pfm" + " " + d / "bad.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(d / "bad.pfm"));

  // Resolution 0 or -5 was rendered as 1280x720 with exit 0.
  WriteText(d / "res.pbrt", Scene(kLight + kSphere, "", 0, -5));
  r = RunLscPbrt("--quiet --outfile " + d / "res.pfm" + " " + d / "res.pbrt");
  CHECK(r.exitCode == 1);
  CHECK(Has(r, "res.pbrt:3:1: error: film resolution must be positive"));
  CHECK_FALSE(fs::exists(d / "res.pfm"));

  // Inputs that pbrt-v3 reports as errors and renders anyway: a corrupt
  // PLY, a corrupt texture, bad NURBS and curves, a missing lens file.
  WriteText(d / "short.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n");
  WriteText(d / "garbage.png", "garbage");
  struct Bad {
    const char *name, *options, *world, *message, *detail;  // the file names in between are absolute
    bool permissiveRenders;
  } bad[] = {
      {"ply", "", "Shape \"plymesh\" \"string filename\" \"short.ply\"\n",
       "ply.pbrt:8:1: error: Couldn't load PLY file: ", "short.ply: element \"vertex\" declares 3", true},
      {"tex", "",
       "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"garbage.png\"\n"
       "Material \"matte\" \"texture Kd\" \"t\"\n",
       "tex.pbrt:8:1: error: unable to read image texture \"", "garbage.png: not a PNG file", true},
      {"nurbs", "",
       "Shape \"nurbs\" \"integer nu\" 2 \"integer nv\" 2 \"integer uorder\" 3 \"integer vorder\" 2 "
       "\"float uknots\" [0 0 1 1] \"float vknots\" [0 0 1 1] \"point P\" [0 0 0 1 0 0 0 1 0 1 1 0]\n",
       "nurbs.pbrt:8:1: error: NURBS needs at least order control points", "(nu 2, uorder 3", true},
      {"curve", "", "Shape \"curve\" \"point P\" [0 0 0 1 0 0]\n",
       "curve.pbrt:8:1: error: Invalid number of control points 2", "4 + n * 3 are required", true},
      {"lens", "Camera \"realistic\" \"string lensfile\" \"nolens.dat\"\n", "",
       "lens.pbrt:5:1: error: realistic camera: cannot read lens file \"", "nolens.dat\": file not found", false},
  };
  for (const Bad &b : bad) {
    CAPTURE(b.name);
    const std::string scene = d / (std::string(b.name) + ".pbrt"), out = d / (std::string(b.name) + ".pfm");
    WriteText(scene, Scene(kLight + kSphere + b.world, b.options));
    r = RunLscPbrt("--quiet --outfile " + out + " " + scene);
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, b.message), r.output);
    CHECK(Has(r, b.detail));
    CHECK_FALSE(fs::exists(out));
    // A realistic camera without its lens is no camera: --permissive cannot
    // render it either, and the message does not offer it.
    r = RunLscPbrt("--quiet --permissive --outfile " + out + " " + scene);
    CHECK_MESSAGE(r.exitCode == (b.permissiveRenders ? 0 : 1), r.output);
    CHECK(fs::exists(out) == b.permissiveRenders);
    if (!b.permissiveRenders) CHECK_FALSE(Has(r, "--permissive renders anyway"));
  }

  // --list-lights and --toply say exit 1 too.
  CHECK(RunLscPbrt("--quiet --list-lights " + d / "bad.pbrt").exitCode == 1);
  CHECK(RunLscPbrt("--quiet --permissive --list-lights " + d / "bad.pbrt").exitCode == 0);
}

TEST_CASE("hostile: undefined NamedMaterial and ObjectInstance names and an empty scene are errors") {
  ScopedTempDir d("lsc_hostile_undef");
  WriteText(d / "mat.pbrt", Scene(kLight + "NamedMaterial \"nope\"\n" + kSphere));
  RunResult r = RunLscPbrt("--quiet --outfile " + d / "mat.pfm" + " " + d / "mat.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "mat.pbrt:7:1: error: NamedMaterial \"nope\" unknown"), r.output);
  CHECK_FALSE(fs::exists(d / "mat.pfm"));
  WriteText(d / "inst.pbrt", Scene(kLight + "ObjectInstance \"nothere\"\n" + kSphere));
  r = RunLscPbrt("--quiet --outfile " + d / "inst.pfm" + " " + d / "inst.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "inst.pbrt:7:1: error: ObjectInstance: no object named \"nothere\""), r.output);
  CHECK(RunLscPbrt("--quiet --permissive --outfile " + d / "inst.pfm" + " " + d / "inst.pbrt").exitCode == 0);
  WriteText(d / "empty.pbrt", "# nothing but a comment\n");
  r = RunLscPbrt("--quiet --outfile " + d / "empty.pfm" + " " + d / "empty.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "empty.pbrt:1:1: error: the scene is empty"), r.output);
  CHECK_FALSE(fs::exists(d / "empty.pfm"));
}

TEST_CASE("hostile: a warning repeated 2000 times is printed 3 times and summed up") {
  ScopedTempDir d("lsc_hostile_repeat");
  std::string world = kLight;
  for (int i = 0; i < 2000; ++i) world += "Shape \"sphere\" \"float radius\" 0.01 \"float bogus\" 1\n";
  WriteText(d / "many.pbrt", Scene(world));
  RunResult r = RunLscPbrt("--outfile " + d / "many.pfm" + " " + d / "many.pbrt");
  CHECK(r.exitCode == 0);
  size_t lines = 0;
  for (size_t p = r.output.find("warning: parameter \"bogus\" not used"); p != std::string::npos;
       p = r.output.find("warning: parameter \"bogus\" not used", p + 1))
    ++lines;
  CHECK(lines == 4);  // 3 in full + the summary
  CHECK_MESSAGE(Has(r, "warning: parameter \"bogus\" not used ... and 1,997 more like it"), r.output);
}

TEST_CASE("hostile: the cases that printed nothing now say what happens") {
  ScopedTempDir d("lsc_hostile_silent");
  // Not --quiet: some of these are warnings.
  auto run = [&](const std::string &name, const std::string &scene) {
    WriteText(d / (name + ".pbrt"), scene);
    return RunLscPbrt("--outfile " + d / (name + ".exr") + " " + d / (name + ".pbrt"));
  };
  std::string g = Scene(kLight + kSphere);
  g.replace(g.find("Film \"image\""), 12, "Film \"gbuffer\"");
  RunResult r = run("gbuffer", g);
  CHECK(r.exitCode == 0);
  CHECK_MESSAGE(Has(r, "gbuffer.pbrt:3:1: warning: film \"gbuffer\" (pbrt-v4) is rendered as \"image\""), r.output);

  r = run("sinc", Scene(kLight + kSphere, "PixelFilter \"sinc\" \"float tau\" 0\n"));
  CHECK(r.exitCode == 1);  // every weight NaN: an all-NaN image
  CHECK_MESSAGE(Has(r, "sinc.pbrt:5:20: error: sinc filter: \"tau\" must not be 0"), r.output);
  r = run("wide", Scene(kLight + kSphere, "PixelFilter \"gaussian\" \"float xwidth\" 1e6\n"));
  CHECK(r.exitCode == 1);  // each tile was the whole film: bad_alloc
  CHECK_MESSAGE(Has(r, "wide.pbrt:5:24: error: gaussian filter: \"xwidth\" (a radius) must be in (0, 31.5]"), r.output);

  r = run("inf", Scene("LightSource \"point\" \"point from\" [0 0 -3] \"rgb I\" [1e38 1e38 1e38]\n" + kSphere));
  CHECK(r.exitCode == 1);  // all samples infinite, dropped: a black image
  CHECK_MESSAGE(Has(r, "inf.pbrt:6:1: error: the light's power overflows single precision"), r.output);

  // Include reads regular files only: /proc/self/environ stats as a regular
  // file of size 0 and was read as empty; a FIFO would block.
  r = run("environ", Scene("Include \"/proc/self/environ\"\n" + kLight + kSphere));
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "environ.pbrt:6:9: error: cannot Include '/proc/self/environ'"), r.output);
  CHECK(Has(r, "a /proc or /sys pseudo-file"));
  r = run("devzero", Scene("Include \"/dev/zero\"\n" + kLight + kSphere));
  CHECK(r.exitCode == 1);
  CHECK(Has(r, "not a regular file (a character device)"));
  REQUIRE(mkfifo((d / "fifo").c_str(), 0600) == 0);
  r = run("fifo", Scene("Include \"fifo\"\n" + kLight + kSphere));
  CHECK(r.exitCode == 1);
  CHECK(Has(r, "not a regular file (a FIFO)"));

  // "a b", "a_b" and "a.b" were merged into one layer "a_b".
  r = run("groups", Scene("LightSource \"point\" \"point from\" [0 0 -3] \"string lightgroup\" \"a b\"\n"
                          "LightSource \"point\" \"point from\" [1 0 -3] \"string lightgroup\" \"a_b\"\n"
                          "LightSource \"point\" \"point from\" [-1 0 -3] \"string lightgroup\" \"a.b\"\n" + kSphere));
  CHECK(r.exitCode == 0);
  CHECK_MESSAGE(Has(r, "groups.pbrt:7:1: warning: light group \"a_b\" is written as layer \"a_b_2\""), r.output);
  CHECK(Has(r, "groups.pbrt:8:1: warning: light group \"a.b\" is written as layer \"a_b_3\""));
  LightGroupImage img;
  std::string err;
  REQUIRE_MESSAGE(ReadLightGroupExr(d / "groups.exr", &img, &err), err);
  REQUIRE(img.NumGroups() == 3);
  CHECK(img.Groups()[0].name == "a_b");
  CHECK(img.Groups()[1].name == "a_b_2");
  CHECK(img.Groups()[2].name == "a_b_3");

  // --outfile "" fell back to the scene's file name, --lsc-out "" to
  // <scene>.lsc.pbrt; no option takes an empty value.
  for (const char *opt : {"--outfile", "--lsc-out", "--lsc-outfile", "--lsc-buffers", "--mixer-out", "--lsc-mask"}) {
    CAPTURE(opt);
    r = RunLscPbrt(std::string(opt) + " '' " + d / "groups.pbrt");
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, std::string(opt) + " expects a value, got an empty string"), r.output);
    CHECK_FALSE(Has(r, "Rendering"));
  }
  CHECK_FALSE(fs::exists(d / "groups.lsc.pbrt"));
}

// Under a 3 GiB address-space limit, which ASan cannot run under: not with kSanitized.
TEST_CASE("hostile: pixel counts are 64-bit and a film that cannot fit fails fast with the number" *
          doctest::skip(kSanitized)) {
  ScopedTempDir d("lsc_hostile_big");
  // 65537^2 (--film-memory 0) segfaulted in MergeTile (int pixel count);
  // 46341^2 overflowed into a std::vector length error. Under a 3 GiB
  // address-space limit both must stop before rendering, naming the size.
  struct Case {
    int w, h;
    const char *needs;
  } cases[] = {{65537, 65537, "needs 64.0 GiB"}, {46341, 46341, "needs 32.0 GiB"}};
  for (const Case &c : cases) {
    CAPTURE(c.w);
    WriteText(d / "big.pbrt", Scene(kLight + kSphere, "", c.w, c.h));
    auto t0 = std::chrono::steady_clock::now();
    RunResult r = RunLimited(3072, "--quiet --film-memory 0 --outfile " + d / "big.exr" + " " + d / "big.pbrt");
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, "big.pbrt:3:1: error: the film (1 group x 1 half x " + std::to_string(c.w) + "x" +
                             std::to_string(c.h) + " px) " + c.needs),
                  r.output);
    CHECK(Has(r, "ulimit -v"));
    CHECK(seconds < 20);
    CHECK_FALSE(fs::exists(d / "big.exr"));
  }
  // The LSC at 20000^2 printed that it needs 21 GiB and ended in bad_alloc
  // later: its first render stops at the same check, and --permissive is
  // not offered (it cannot help).
  WriteText(d / "lsc.pbrt", Scene(kLight + kSphere, "", 20000, 20000));
  {
    auto t0 = std::chrono::steady_clock::now();
    RunResult r = RunLimited(3072, "--quiet --lsc --lsc-out " + d / "lsc.lsc.pbrt" + " " + d / "lsc.pbrt");
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, "lsc.pbrt:3:1: error: the film (1 group x 2 halves x 20000x20000 px) needs 11.9 GiB"), r.output);
    CHECK_FALSE(Has(r, "--permissive"));
    CHECK_FALSE(Has(r, "bad_alloc"));
    CHECK(seconds < 20);
    CHECK_FALSE(fs::exists(d / "lsc.lsc.pbrt"));
  }
  // 2147483647 x 1: float raster positions cannot address such a film.
  WriteText(d / "wide.pbrt", Scene(kLight + kSphere, "", 2147483647, 1));
  RunResult r = RunLimited(3072, "--quiet --outfile " + d / "wide.exr" + " " + d / "wide.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "wide.pbrt:3:1: error: xresolution 2147483647 is over the limit of 16777216"), r.output);
  // A 2000^3 grid medium said "nx, ny, nz must be positive".
  WriteText(d / "grid.pbrt",
            Scene(kLight + kSphere,
                  "MakeNamedMedium \"g\" \"string type\" \"heterogeneous\" \"integer nx\" 2000 \"integer ny\" 2000 "
                  "\"integer nz\" 2000 \"float density\" [1 1 1 1 1 1 1 1]\n"));
  r = RunLscPbrt("--quiet --outfile " + d / "grid.pfm" + " " + d / "grid.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "has 8 density values; expected nx*ny*nz = 2000*2000*2000 = 8000000000"), r.output);
}

TEST_CASE("hostile: --lsc-buffers of another resolution or with negated values is refused, verification or not") {
  ScopedTempDir d("lsc_hostile_buffers");
  const std::string world = "LightSource \"point\" \"point from\" [0 0 -3] \"string lightgroup\" \"key\"\n"
                            "LightSource \"point\" \"point from\" [1 1 -3] \"string lightgroup\" \"fill\"\n" + kSphere;
  WriteText(d / "scene.pbrt", Scene(world));
  WriteText(d / "wide.pbrt", Scene(world, "", 24, 16));
  RunResult r = RunLscPbrt("--quiet --outfile " + d / "b.exr" + " " + d / "scene.pbrt");
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  // The same groups, another film: accepted before (with verification off
  // nothing re-rendered the scene to notice).
  for (const char *verify : {"off", "on"}) {
    CAPTURE(verify);
    r = RunLscPbrt("--quiet --lsc-verify " + std::string(verify) + " --lsc-buffers " + d / "b.exr" + " --lsc-out " +
                   d / "x.pbrt" + " " + d / "wide.pbrt");
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, "b.exr: the buffers are a 16x16 render, the scene's film is 24x16"), r.output);
    CHECK_FALSE(fs::exists(d / "x.pbrt"));
  }
  // Negated light.
  LightGroupImage img;
  std::string err;
  REQUIRE_MESSAGE(ReadLightGroupExr(d / "b.exr", &img, &err), err);
  for (int h = 0; h < img.NumHalves(); ++h)
    for (int g = 0; g < img.NumGroups(); ++g)
      for (size_t i = 0; i < size_t(img.NumPixels()) * 3; ++i) img.Sum(h, g)[i] = -img.Sum(h, g)[i];
  REQUIRE_MESSAGE(WriteLightGroupExr(d / "neg.exr", img, &err), err);
  r = RunLscPbrt("--quiet --lsc-verify off --lsc-buffers " + d / "neg.exr" + " --lsc-out " + d / "x.pbrt" + " " +
                 d / "scene.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "neg.exr: light group 'key' has a negative R total"), r.output);
  CHECK(Has(r, "were the values negated?"));
  CHECK_FALSE(fs::exists(d / "x.pbrt"));
  // /dev/zero as the mask hung.
  r = RunShell("timeout 20 " + std::string(LSC_PBRT_EXE) + " --quiet --lsc-buffers " + d / "b.exr" +
               " --lsc-mask /dev/zero --lsc-out " + d / "x.pbrt" + " " + d / "scene.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "LSC mask: /dev/zero: not a regular file (a character device)"), r.output);
  CHECK_FALSE(fs::exists(d / "x.pbrt"));
}
