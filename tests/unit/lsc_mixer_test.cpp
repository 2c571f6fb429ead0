// The light mixer without a browser: the choice file (JSON, errors with
// file:line:column), tints through the scene rewriter (the rewritten
// light's spectrum is old x gain x tint, every other byte kept), the page's
// data format (decoded here as the page's script does) and the command line.
#include <doctest/doctest.h>

#include <Imath/half.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>

#include "file_test_util.h"
#include "image/light_group_exr.h"
#include "lsc/json_value.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/mixer_choice.h"
#include "lsc/mixer_page.h"
#include "lsc/report.h"
#include "lsc/scene_rewriter.h"
#include "mixer_test_util.h"
#include "parser/parser.h"
#include "process_test_util.h"
#include "scene/light_groups.h"
#include "spectrum/spectrum_conversion.h"

using namespace lsc;
using namespace lsc::test;
namespace fs = std::filesystem;

namespace {

std::string ErrorOf(const std::string &json) {
  try {
    ParseMixerChoice(json, "c.json");
  } catch (const LscError &e) {
    return e.what();
  }
  return "";
}

// The emitted spectrum of light l: its "L" or "I" times its "scale", as the
// renderer reads them.
Spectrum Emission(const SceneDescription &s, size_t l) {
  const LightEntity &e = s.lights[l];
  Spectrum v(1.f), sc(1.f);
  std::string err;
  const char *name = e.isArea || e.type == "distant" || e.type == "infinite" ? "L" : "I";
  ParamSpectrum(e.params, name, &v, s.searchDirectory, &err);
  ParamSpectrum(e.params, "scale", &sc, s.searchDirectory, &err);
  return v * sc;
}

std::vector<unsigned char> Base64Decode(const std::string &s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<unsigned char> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back((unsigned char)((acc >> bits) & 0xff));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("mixer json: values with positions, errors with file:line:column") {
  JsonValue v = ParseJson("{\"a\": [1, 2.5e1, -3], \"b\": {\"c\": \"x\\u00e9\\n\"}, \"d\": true, \"e\": null}", "t.json");
  REQUIRE(v.IsObject());
  CHECK(v.Find("a")->items[1].number == 25);
  CHECK(v.Find("a")->items[2].number == -3);
  CHECK(v.Find("b")->Find("c")->string == "x\xc3\xa9\n");
  CHECK(v.Find("d")->boolean);
  CHECK(v.Find("e")->IsNull());
  CHECK(v.Find("a")->column == 7);
  auto err = [](const std::string &t) {
    try {
      ParseJson(t, "t.json");
    } catch (const JsonError &e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(err("{\"a\": 1,\n  \"b\" 2}") == "t.json:2:7: error: expected ':' after the member name");
  CHECK(err("[1, 2") == "t.json:1:6: error: expected ',' or ']' in an array");
  CHECK(err("{\"a\": 01}") == "t.json:1:7: error: malformed number (leading zero)");
  CHECK(err("[1] x") == "t.json:1:5: error: unexpected text after the JSON value");
  CHECK(err("\"abc") == "t.json:1:5: error: unterminated string");
}

TEST_CASE("mixer choice: parsing, and every malformed value named with its position") {
  MixerChoice c = ParseMixerChoice(R"({"format": "lsc-mixer-choice-1", "scene": "s.pbrt", "width": 4, "height": 2,
    "groups": [{"name": "a", "gain": 2}, {"name": "b", "gain": 0.5, "tint": [1, 0.5, 0.25]},
               {"name": "c", "gain": 1, "kelvin": 3200, "tint": [9, 9, 9]}, {"name": "d", "gain": 0, "on": false}]})",
                                   "c.json");
  REQUIRE(c.groups.size() == 4);
  CHECK(c.groups[0].Scale() == Spectrum(2.f));
  CHECK(c.groups[1].Scale() == Spectrum(0.5f, 0.25f, 0.125f));
  CHECK(c.groups[2].Scale() == BlackbodyNormalized(3200));  // kelvin wins over the informational tint
  CHECK(c.groups[3].Scale() == Spectrum(0.f));
  CHECK(c.groups[1].line == 2);

  CHECK(ErrorOf("[]") == "c.json:1:1: error: a mixer choice is a JSON object");
  CHECK(ErrorOf(R"({"format": "x", "groups": []})") == "c.json:1:12: error: expected \"format\": \"lsc-mixer-choice-1\"");
  const std::string head = R"({"format": "lsc-mixer-choice-1", "groups": [)";
  CHECK(ErrorOf(head + R"({"name": "a", "gain": -1}]})") == "c.json:1:67: error: \"gain\" must be a number >= 0");
  CHECK(ErrorOf(head + R"({"name": "a", "tint": [1, 2]}]})").find("\"tint\" must be [r, g, b]") != std::string::npos);
  CHECK(ErrorOf(head + R"({"name": "a", "tint": [1, -2, 0]}]})").find("tint components must be numbers >= 0") !=
        std::string::npos);
  CHECK(ErrorOf(head + R"({"name": "a", "kelvin": 50}]})").find("\"kelvin\" must be a temperature") != std::string::npos);
  CHECK(ErrorOf(head + R"({"name": "a"}, {"name": "a"}]})").find("group 'a' is listed twice") != std::string::npos);
  CHECK(ErrorOf(head + R"({"name": "a", "gain": 2, "on": false}]})").find("\"on\": false but has gain") !=
        std::string::npos);
  CHECK(ErrorOf(head + R"({"gain": 2}]})").find("a group needs a \"name\"") != std::string::npos);

  std::vector<LightGroup> groups = {{"a", {0}}, {"b", {1, 2}}};
  MixerChoice u = ParseMixerChoice(head + "\n" + R"({"name": "zz", "gain": 2}]})", "c.json");
  try {
    ChoiceGroupScales(u, groups);
    FAIL("unknown group accepted");
  } catch (const LscError &e) {
    CHECK(std::string(e.what()).find("c.json:2:1: error: group 'zz' is not a light group of the scene (2 groups: a, b)") == 0);
  }
  MixerChoice ab = ParseMixerChoice(head + R"({"name": "b", "gain": 3, "tint": [1, 0.5, 0]}]})", "c.json");
  std::vector<LightChange> ch = ChoiceLightChanges(ab, groups, {{0}, {1, 2}}, 3);
  CHECK(ch[0].scale == 1.f);
  CHECK(!ch[0].HasTint());
  CHECK(ch[1].scale == 3.f);
  CHECK(ch[2].tint[1] == 0.5f);
}

TEST_CASE("mixer rewrite: a tint multiplies the light's spectrum, gain 0 removes it, other bytes stay") {
  ScopedTempDir dir("lsc_mixer_rw");
  const fs::path scene = dir.path / "scene.pbrt";
  WriteTextFile(scene, MixerTestScene(4));
  std::unique_ptr<SceneDescription> before = ParseFiles({scene.string()});
  std::vector<LightGroup> groups = BuildLightGroups(*before);
  REQUIRE(groups.size() == 6);
  std::vector<std::vector<int>> gl;
  for (auto &g : groups) gl.push_back(g.lights);
  const std::string choice = R"({"format": "lsc-mixer-choice-1", "groups": [
      {"name": "key", "gain": 2, "tint": [1, 0.5, 0.25]},
      {"name": "spot", "gain": 1.5, "kelvin": 2700},
      {"name": "fill", "gain": 0},
      {"name": "sky", "gain": 0.5, "tint": [0.5, 1, 1]},
      {"name": "rim", "gain": 3, "tint": [1, 1, 0.5]}]})";
  MixerChoice c = ParseMixerChoice(choice, "c.json");
  SceneRewriter rw(*before);
  RewriteOptions ro;
  ro.outputPath = dir / "out.pbrt";
  RewriteResult r = rw.Rewrite(ChoiceLightChanges(c, groups, gl, before->lights.size()), ro);
  SceneRewriter::Write(r);
  CHECK(r.removedLights == 1);
  CHECK(r.scaledLights == 4);
  std::unique_ptr<SceneDescription> after = ParseFiles({dir / "out.pbrt"});
  REQUIRE(after->lights.size() == 5);
  // Lights in order: key, spot, (fill removed), sky, rim.
  auto near = [](const Spectrum &a, const Spectrum &b) {
    for (int k = 0; k < 3; ++k)
      if (std::fabs(a[k] - b[k]) > 1e-6f * std::max(1.f, std::fabs(b[k]))) return false;
    return true;
  };
  CHECK(near(Emission(*after, 0), Emission(*before, 0) * Spectrum(2.f, 1.f, 0.5f)));  // rgb I, no scale: inserted
  CHECK(near(Emission(*after, 1), Emission(*before, 1) * BlackbodyNormalized(2700) * 1.5f));  // "blackbody scale" [2700 1.5]
  CHECK(near(Emission(*after, 2), Emission(*before, 3) * Spectrum(0.25f, 0.5f, 0.5f)));  // rgb scale multiplied
  CHECK(near(Emission(*after, 3), Emission(*before, 4) * Spectrum(3.f, 3.f, 1.5f)));      // xyz scale -> rgb scale
  const std::string text = ReadFileBytes(dir / "out.pbrt");
  CHECK(text.find("\"blackbody scale\" [2700 1.5]") != std::string::npos);
  CHECK(text.find("\"rgb scale\" [0.2 0.4 0.4]") != std::string::npos);  // [0.8 0.8 0.8] x 0.5 x [0.5 1 1]
  CHECK(text.find("xyz scale") == std::string::npos);
  CHECK(text.find("\"lightgroup\" \"fill\"") == std::string::npos);
  // Everything before the first light is untouched, byte for byte.
  const std::string orig = ReadFileBytes(scene);
  const size_t firstLight = orig.find("LightSource");
  CHECK(text.compare(0, firstLight, orig, 0, firstLight) == 0);
  // Tints of a light that cannot be edited are refused like scales.
  std::vector<LightChange> bad(before->lights.size());
  bad[0].tint[2] = -1;
  CHECK_THROWS_AS(rw.Rewrite(bad, ro), RewriteError);
}

TEST_CASE("mixer page: self-contained, and its data decodes to the buffers' half floats") {
  const int W = 7, H = 5;
  LightGroupImage b(W, H, {{"a", {0}}, {"b<&>", {1}}}, 1);
  std::vector<float> ga(size_t(W) * H * 3, 0.f), gb(ga.size(), 0.f);
  for (int p = 0; p < W * H; ++p) {
    if (p % 5 != 0) {  // runs with short and long gaps
      ga[3 * size_t(p)] = 0.1f * float(p);
      ga[3 * size_t(p) + 2] = 1e-4f;
    }
    if (p > 20) gb[3 * size_t(p) + 1] = 65504.f / float(p);
  }
  b.SetNormalized(0, 0, ga);
  b.SetNormalized(0, 1, gb);
  b.SetUnitWeights(0);
  MixerPageInput in;
  in.title = "t</script>";
  in.scenePath = "s.pbrt";
  in.width = W;
  in.height = H;
  in.groups.resize(2);
  in.groups[0].name = "a";
  in.groups[1].name = "b<&>";
  in.buffers = &b;
  in.presets = {{"LSC answer", {1.f, 0.f}}};
  for (int level : {0, 6}) {
  CAPTURE(level);
  MixerPageOptions po;
  po.zlibLevel = level;
  MixerPageStats st;
  std::string html = MixerPageHtml(in, po, &st);
  CHECK(st.htmlBytes == html.size());
  CHECK(html.find("t</script>") == std::string::npos);  // escaped everywhere
  CHECK(html.find("http://") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
  CHECK(html.find("src=") == std::string::npos);  // nothing loaded from elsewhere
  if (level == 0) CHECK(st.deflatedGroups == 0);
  // Decode each group's block as mixer.js does.
  for (int g = 0; g < 2; ++g) {
    CAPTURE(g);
    std::string tag = "id=\"lsc-g" + std::to_string(g) + "\">";
    size_t a = html.find(tag);
    REQUIRE(a != std::string::npos);
    a += tag.size();
    std::vector<unsigned char> z = Base64Decode(html.substr(a, html.find('<', a) - a));
    std::vector<unsigned char> raw = z;
    const std::string entry = "{\"id\": \"lsc-g" + std::to_string(g) + "\", \"bytes\": " + std::to_string(z.size()) + ", \"deflated\": ";
    size_t e = html.find(entry);
    REQUIRE(e != std::string::npos);
    if (html.compare(e + entry.size(), 4, "true") == 0) {
      raw.resize(1 << 16);
      uLongf len = uLongf(raw.size());
      REQUIRE(uncompress(raw.data(), &len, z.data(), uLong(z.size())) == Z_OK);
      raw.resize(len);
    }
    auto u32 = [&](size_t o) { uint32_t v; std::memcpy(&v, raw.data() + o, 4); return v; };
    const uint32_t runs = u32(0), n = u32(4), rb = u32(8);
    REQUIRE(raw.size() == 12 + size_t(rb) + 6 * size_t(n));
    REQUIRE(rb % 2 == 0);
    size_t at = 12;
    auto leb = [&] {
      size_t v = 0;
      for (int shift = 0;; shift += 7) {
        unsigned char b = raw[at++];
        v |= size_t(b & 0x7f) << shift;
        if (!(b & 0x80)) return v;
      }
    };
    std::vector<float> dec(size_t(W) * H * 3, 0.f);
    const size_t base = 12 + rb;
    size_t k = 0, end = 0;
    for (uint32_t r = 0; r < runs; ++r) {
      size_t start = end + leb(), length = leb();
      for (size_t i = 3 * start; i < 3 * (start + length); ++i, ++k) {
        uint16_t v = uint16_t(raw[base + 2 * k] | (raw[base + 2 * k + 1] << 8));
        dec[i] = float(Imath::half(Imath::half::FromBits, v));
      }
      end = start + length;
    }
    CHECK(k == 3 * size_t(n));
    const std::vector<float> &want = g == 0 ? ga : gb;
    for (size_t i = 0; i < want.size(); ++i) CHECK(dec[i] == float(Imath::half(want[i])));
  }
  CHECK(st.runPixels < size_t(2) * W * H);  // dark pixels are not stored
  }
}

TEST_CASE("mixer cli: --mixer writes and names the page, --lsc-apply errors are clear") {
  ScopedTempDir dir("lsc_mixer_cli");
  const fs::path scene = dir.path / "scene.pbrt";
  WriteTextFile(scene, MixerTestScene(2));
  RunResult r = RunLscPbrt("--quiet --nthreads 2 --mixer --outfile " + dir / "b.exr " + scene.string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  CHECK(r.output.find(dir / "scene.mixer.html") != std::string::npos);
  CHECK(fs::exists(dir / "scene.mixer.html"));
  // From the buffers, elsewhere.
  r = RunLscPbrt("--quiet --mixer --lsc-buffers " + dir / "b.exr" + " --mixer-out " + dir / "x.html " + scene.string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(dir / "x.html"));
  CHECK(!dir.HasTempFiles());
  // Buffers of another scene.
  WriteTextFile(dir.path / "other.pbrt", "WorldBegin\nLightSource \"point\"\nWorldEnd\n");
  r = RunLscPbrt("--quiet --mixer --lsc-buffers " + dir / "b.exr " + dir / "other.pbrt");
  CHECK(r.exitCode == 1);
  // (its 1280x720 film differs first: "buffers of another resolution, or of another scene")
  CHECK_MESSAGE(r.output.find("of another scene") != std::string::npos, r.output);
  // Choices.
  WriteTextFile(dir.path / "bad.json", "{\"format\": \"lsc-mixer-choice-1\",\n \"groups\": [{\"name\": \"nope\"}]}");
  r = RunLscPbrt("--lsc-apply " + dir / "bad.json " + scene.string());
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("bad.json:2:13: error: group 'nope' is not a light group of the scene") != std::string::npos);
  WriteTextFile(dir.path / "bad2.json", "{\"format\": \"lsc-mixer-choice-1\", \"groups\": [}");
  r = RunLscPbrt("--lsc-apply " + dir / "bad2.json " + scene.string());
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("bad2.json:1:45: error: unexpected character '}'") != std::string::npos);
  r = RunLscPbrt("--lsc-apply " + dir / "missing.json " + scene.string());
  CHECK(r.exitCode == 1);
  CHECK(r.output.find("cannot open the mixer choice") != std::string::npos);
  // Without verification: just the rewrite.
  WriteTextFile(dir.path / "ok.json", "{\"format\": \"lsc-mixer-choice-1\", \"groups\": [{\"name\": \"key\", \"gain\": 0}]}");
  r = RunLscPbrt("--lsc-apply " + dir / "ok.json --lsc-verify off " + scene.string());
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(dir / "scene.mixer.pbrt"));
  CHECK(ReadFileBytes(dir / "scene.mixer.pbrt").find("\"lightgroup\" \"key\"") == std::string::npos);
}
