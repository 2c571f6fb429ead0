// Hostile input (issue 15): time and memory stay bounded. Each case runs
// under an address-space limit (`ulimit -v`) and a wall-clock limit
// (`timeout`), so a regression fails in seconds instead of taking the
// machine down; the inputs are generated at test time.
#include <doctest/doctest.h>

#include <zlib.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "parser/parser.h"
#include "process_test_util.h"
#include "util/repeat_limiter.h"

namespace fs = std::filesystem;
using namespace lsc;
using namespace lsc::test;

namespace {

void WriteText(const std::string &path, const std::string &text) { std::ofstream(path, std::ios::binary) << text; }
bool Has(const RunResult &r, const std::string &s) { return r.output.find(s) != std::string::npos; }

std::string Scene(const std::string &world, const std::string &options = "") {
  return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 40 ]\n"
         "Film \"image\" \"integer xresolution\" [ 16 ] \"integer yresolution\" [ 16 ]\n"
         "Sampler \"random\" \"integer pixelsamples\" [ 2 ]\n" +
         options + "WorldBegin\nLightSource \"point\" \"point from\" [ 0 0 -3 ]\n" + world + "WorldEnd\n";
}

// `args` for lsc-pbrt under `ulimit -v` (MiB) and `timeout` (seconds);
// `args` must not contain single quotes. Under ASan (kSanitized) without the
// address-space limit, which ASan cannot run under: the timeout still bounds
// the run, and the tests whose verdict depends on the limit are skipped.
RunResult RunBounded(int mib, int seconds, const std::string &args) {
  const std::string limit = kSanitized ? std::string() : std::string("ulimit -v ") + std::to_string(mib * 1024) + "; ";
  return RunShell("timeout " + std::to_string(seconds) + " bash -c '" + limit + "exec " + std::string(LSC_PBRT_EXE) +
                  " " + args + "'");
}

void PutU32(std::string *s, uint32_t v) {
  for (int i = 3; i >= 0; --i) s->push_back(char((v >> (8 * i)) & 0xff));
}
void PutChunk(std::string *png, const char *type, const std::string &data) {
  PutU32(png, uint32_t(data.size()));
  std::string body = std::string(type, 4) + data;
  png->append(body);
  PutU32(png, uint32_t(crc32(0, reinterpret_cast<const Bytef *>(body.data()), uInt(body.size()))));
}

// A valid PNG header claiming width x height RGB 8-bit, with a tiny (short)
// IDAT: what matters is that the size is refused from the header, before a
// byte of the 1.2 GB raster is allocated.
std::string BombPng(uint32_t width, uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  PutU32(&ihdr, width);
  PutU32(&ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);
  PutChunk(&png, "IHDR", ihdr);
  unsigned char zeros[64] = {0}, packed[128];
  uLongf n = sizeof packed;
  compress(packed, &n, zeros, sizeof zeros);
  PutChunk(&png, "IDAT", std::string(reinterpret_cast<char *>(packed), n));
  PutChunk(&png, "IEND", "");
  return png;
}

}  // namespace

TEST_CASE("hostile: one statement with 80,000 parameters parses in linear time") {
  // ParamSet::Add looked for a duplicate in every parameter before it:
  // 40,000 parameters took 3.8 s, 80,000 took 21.5 s. Linear: 4x the
  // parameters take about 4x the time (quadratic: 16x).
  double t[2] = {0, 0};
  int k = 0;
  for (int n : {20000, 80000}) {
    std::string text = "WorldBegin\nShape \"sphere\"";
    for (int i = 0; i < n; ++i) text += " \"float p" + std::to_string(i) + "\" 1";
    text += "\nWorldEnd\n";
    auto t0 = std::chrono::steady_clock::now();
    auto scene = ParseString(text, "many.pbrt", "");
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE(n << " parameters: " << seconds << " s");
    REQUIRE(scene->shapes.size() == 1);
    CHECK(scene->shapes[0].params.Items().size() == size_t(n));
    t[k++] = seconds;
  }
  CHECK(t[1] < 15.0);  // 0.6 s on a quiet machine, 2.3 s on a loaded one
  CHECK(t[1] < 9 * t[0] + 0.5);
}

TEST_CASE("hostile: ParamSet::AddAll keeps what the same Add calls keep, in the same order") {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Param> params;
    const int n = 1 + int(rng() % 40);
    for (int i = 0; i < n; ++i) {
      Param p;
      p.name = "p";  // (not "p" + ...: g++ 12 -O3 warns falsely, -Wrestrict, GCC bug 105329)
      p.name += std::to_string(rng() % 8);
      const ParamType types[] = {ParamType::Float, ParamType::Integer, ParamType::RGB, ParamType::Blackbody};
      p.type = types[rng() % 4];
      p.numbers = {double(i)};
      params.push_back(p);
    }
    ParamSet a, b;
    Param first;
    first.name = "p3";
    first.numbers = {-1};
    a.Add(first);
    b.Add(first);
    for (const Param &p : params) a.Add(p);
    b.AddAll(params);
    REQUIRE(a.Items().size() == b.Items().size());
    for (size_t i = 0; i < a.Items().size(); ++i) {
      CHECK(a.Items()[i].name == b.Items()[i].name);
      CHECK(a.Items()[i].type == b.Items()[i].type);
      CHECK(a.Items()[i].numbers == b.Items()[i].numbers);
    }
  }
}

TEST_CASE("hostile: RepeatLimiter prints each message 3 times and counts the rest once") {
  RepeatLimiter r;
  int printed = 0;
  for (int i = 0; i < 200000; ++i) printed += r.Admit("warning: same");
  printed += r.Admit("warning: other");
  CHECK(printed == 4);
  auto s = r.TakeSuppressed();
  REQUIRE(s.size() == 1);
  CHECK(s[0].first == "warning: same");
  CHECK(s[0].second == 199997);
  CHECK(r.TakeSuppressed().empty());  // summed up once
  CHECK(WithThousands(199997) == "199,997");
  CHECK(WithThousands(999) == "999");
  CHECK(WithThousands(1000000) == "1,000,000");
}

TEST_CASE("hostile: --cat of 100,000 nested AttributeBegin stays small") {
  // The indentation grew with the depth: 2 * 10^10 spaces, bad_alloc at 2.1 GB.
  ScopedTempDir d("lsc_hostile_nest");
  std::string text = "WorldBegin\n";
  for (int i = 0; i < 100000; ++i) text += "AttributeBegin\n";
  for (int i = 0; i < 100000; ++i) text += "AttributeEnd\n";
  text += "WorldEnd\n";
  WriteText(d / "nest.pbrt", text);
  RunResult r = RunBounded(1024, 60, "--cat " + d / "nest.pbrt" + " > " + d / "out.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::file_size(d.path / "out.pbrt") < 20u << 20);
  // It still round-trips.
  auto a = ParseFiles({d / "nest.pbrt"}), b = ParseFiles({d / "out.pbrt"});
  std::string why;
  CHECK_MESSAGE(EquivalentScenes(*a, *b, &why), why);
}

TEST_CASE("hostile: endless or non-regular inputs end at once with a message") {
  ScopedTempDir d("lsc_hostile_dev");
  // Standard input from /dev/zero grew without limit.
  RunResult r = RunShell("timeout 20 " + std::string(LSC_PBRT_EXE) + " < /dev/zero");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "<stdin>: error: input is not a text scene file (a NUL byte at offset 0)"), r.output);
  // /dev/zero as an image map hung.
  WriteText(d / "tex.pbrt", Scene("Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"/dev/zero\"\n"
                                  "Material \"matte\" \"texture Kd\" \"t\"\nShape \"sphere\"\n"));
  r = RunBounded(2048, 20, "--quiet --outfile " + d / "out.pfm" + " " + d / "tex.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "tex.pbrt:7:1: error: unable to read image texture \"/dev/zero\": /dev/zero: not a regular file"),
                r.output);
  // And as a PLY mesh, a spectrum file, an environment map.
  WriteText(d / "ply.pbrt", Scene("Shape \"plymesh\" \"string filename\" \"/dev/zero\"\n"));
  r = RunBounded(2048, 20, "--quiet --outfile " + d / "out.pfm" + " " + d / "ply.pbrt");
  CHECK(r.exitCode == 1);
  CHECK(Has(r, "not a regular file"));
  WriteText(d / "env.pbrt", Scene("LightSource \"infinite\" \"string mapname\" \"/dev/zero\"\n"));
  r = RunBounded(2048, 20, "--quiet --outfile " + d / "out.pfm" + " " + d / "env.pbrt");
  CHECK(r.exitCode == 1);
  CHECK(Has(r, "not a regular file"));
}

// The refusal depends on the memory limit (2 GiB here): not under ASan.
TEST_CASE("hostile: a 20000x20000 PNG of a few bytes is refused from its header" * doctest::skip(kSanitized)) {
  ScopedTempDir d("lsc_hostile_bomb");
  WriteText(d / "bomb.png", BombPng(20000, 20000));
  WriteText(d / "tex.pbrt", Scene("Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"bomb.png\"\n"
                                  "Material \"matte\" \"texture Kd\" \"t\"\nShape \"sphere\"\n"));
  RunResult r = RunBounded(2048, 30, "--quiet --outfile " + d / "out.pfm" + " " + d / "tex.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "tex.pbrt:7:1: error: image texture \"" + d / "bomb.png" + "\" is too large"), r.output);
  CHECK(Has(r, "the 20000x20000 image's MIP map needs"));
  CHECK_FALSE(Has(r, "bad_alloc"));
}

TEST_CASE("hostile: huge maxdepth and filter widths are bounded at the parameter") {
  ScopedTempDir d("lsc_hostile_depth");
  // directlighting maxdepth 1e9 took 3.4 GB (sample arrays per depth);
  // bdpt and mlt with 2^31 - 1 ended in bad_alloc.
  struct Case {
    const char *name, *integrator;
  } cases[] = {
      {"directlighting", "Integrator \"directlighting\" \"integer maxdepth\" 1000000000\n"},
      {"whitted", "Integrator \"whitted\" \"integer maxdepth\" 1000000000\n"},
      {"bdpt", "Integrator \"bdpt\" \"integer maxdepth\" 2147483647\n"},
      {"mlt", "Integrator \"mlt\" \"integer maxdepth\" 2147483647 \"integer bootstrapsamples\" 64 "
              "\"integer chains\" 4 \"integer mutationsperpixel\" 1\n"},
  };
  for (const Case &c : cases) {
    CAPTURE(c.name);
    WriteText(d / "scene.pbrt", Scene("Material \"mirror\"\nShape \"sphere\"\n", c.integrator));
    RunResult r = RunBounded(2048, 120, "--outfile " + d / "out.pfm" + " " + d / "scene.pbrt");
    CHECK_MESSAGE(r.exitCode == 0, r.output);
    CHECK(Has(r, "scene.pbrt:5:"));
    CHECK(Has(r, std::string(c.name) + ": \"maxdepth\""));
    CHECK(Has(r, "is over its limit of 256"));
  }
}
