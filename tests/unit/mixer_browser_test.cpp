// The light mixer end to end in a real headless Chromium (Debian's, driven
// by playwright-core from tests/browser/): the page is written by lsc-pbrt
// (--lsc --mixer), a group is switched off, gains and colours are set
// through the page's controls, with WebGL2 (SwiftShader here) and with the
// CPU fallback; the canvas's pixels are compared with the C++ recomposite
// of the same scales, the page's metrics with src/lsc/metrics.h on the
// page's own images, the LSC preset with the LSC's report; the saved JSON is
// applied with --lsc-apply, the rewritten scene is rendered and compared
// with the recomposite by the LSC's noise-aware estimate. Skipped (with a
// message) when Chromium, node or tests/browser/node_modules is missing.
#include <doctest/doctest.h>

#include "lsc/change_estimate.h"

#include <Imath/half.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "file_test_util.h"
#include "image/light_group_exr.h"
#include "lsc/json_value.h"
#include "lsc/metrics.h"
#include "lsc/mixer_choice.h"
#include "lsc/report.h"
#include "lsc/scale_problem.h"
#include "browser_test_util.h"
#include "mixer_test_util.h"
#include "process_test_util.h"
#include "spectrum/spectrum_conversion.h"

using namespace lsc;
using namespace lsc::test;
namespace fs = std::filesystem;

TEST_CASE("mixer browser: relight in Chromium, save, apply, render: the scene renders what the page showed") {
  std::string skip = BrowserSkipReason();
  if (!skip.empty()) {
    MESSAGE("skipping the light mixer's browser test: " << skip);
    return;
  }
  ScopedTempDir dir("lsc_mixer_browser");
  const fs::path scene = dir.path / "scene.pbrt";
  WriteTextFile(scene, MixerTestScene(16));

  // The buffers (two half-sample sets), then the LSC over them with the
  // page (its answer as a preset): the page holds the buffers as read back
  // from the EXR, as the C++ side below reads them.
  RunResult render = RunLscPbrt("--quiet --nthreads 2 --mixer --outfile " + dir / "buffers.exr" + " --mixer-out " +
                                dir / "first.html " + scene.string());
  REQUIRE_MESSAGE(render.exitCode == 0, render.output);
  // The LSC adds confirmation passes to the given buffers; the page holds
  // all of them, which --outfile writes (lscbuffers.exr).
  RunResult lsc = RunLscPbrt("--quiet --lsc --mixer --lsc-verify off --lsc-buffers " + dir / "buffers.exr" +
                             " --outfile " + dir / "lscbuffers.exr" + " --mixer-out " + dir / "page.html " +
                             scene.string());
  REQUIRE_MESSAGE(lsc.exitCode == 0, lsc.output);
  REQUIRE(fs::exists(dir / "page.html"));
  REQUIRE(fs::exists(dir / "scene.lsc.json"));

  // Two users: WebGL2 and the CPU renderer (both asked for by the page's
  // query), the same actions; a third one picks the LSC's answer. Two more
  // do the same actions and switch renderers half-way through, with the
  // page's renderer menu: from the page's own choice (the CPU on this
  // machine's software GL) to WebGL2, and from WebGL2 back to "auto".
  const std::string
      a1 = R"({"group": "fill", "off": true}, {"group": "key", "gain": 2.5})",
      a2 = R"({"group": "spot", "kelvin": 3200}, {"group": "sky", "rgb": "#ffaa66"}, {"group": "rim", "gain": 0.3})";
  const std::string actions = std::string("[").append(a1).append(", ").append(a2);  // closed by the runs below
  // GL renderer names and the software rasteriser the page should see in
  // them (null: a GPU; it keeps WebGL2).
  const std::vector<std::pair<std::string, std::string>> glNames = {
      {"ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)", "SwiftShader"},
      {"llvmpipe (LLVM 15.0.6, 256 bits)", "llvmpipe"},
      {"softpipe", "softpipe"},
      {"ANGLE (Microsoft, Microsoft Basic Render Driver Direct3D11 vs_5_0 ps_5_0, D3D11)", "Microsoft Basic Render"},
      {"Apple Software Renderer", "Software"},
      {"ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 (0x00002503) Direct3D11 vs_5_0 ps_5_0, D3D11)", ""},
      {"Mesa Intel(R) UHD Graphics 620 (KBL GT2)", ""},
      {"ANGLE (Apple, ANGLE Metal Renderer: Apple M1, Unspecified Version)", ""},
      {"AMD Radeon RX 6700 XT (radeonsi, navi22, LLVM 15.0.7, DRM 3.49, 6.1.0)", ""}};
  // (Streamed: GCC 12 warns falsely on "literal" + std::string.)
  std::ostringstream classify;
  classify << "[";
  for (size_t k = 0; k < glNames.size(); ++k) classify << (k ? ", " : "") << "\"" << glNames[k].first << "\"";
  classify << "]";
  auto switching = [&](const std::string &out, const std::string &renderer, const std::string &to) {
    std::ostringstream o;
    o << "{\"page\": \"" << (dir / "page.html") << "\", \"out\": \"" << (dir / out) << "\", \"renderer\": \""
      << renderer << "\", \"classify\": " << classify.str() << ", \"actions\": [" << a1 << ", {\"renderer\": \"" << to
      << "\"}, " << a2 << "]}";
    return o.str();
  };
  auto incremental = [&](const std::string &out, const std::string &renderer) {
    return "{\"page\": \"" + dir / "page.html" + "\", \"out\": \"" + dir / out + "\", \"renderer\": \"" + renderer +
           "\", \"settle\": false, \"actions\": [{\"group\": \"key\", \"gain\": 1.7}, {\"group\": \"key\", \"gain\": 2.5}, "
           "{\"group\": \"rim\", \"gain\": 0.3}, {\"group\": \"spot\", \"kelvin\": 3200}]}";
  };
  const std::string runs = "[{\"page\": \"" + dir / "page.html" + "\", \"out\": \"" + dir / "gl" +
                           "\", \"renderer\": \"webgl2\", \"actions\": " + actions +
                           "], \"save\": true},\n {\"page\": \"" + dir / "page.html" + "\", \"out\": \"" + dir / "cpu" +
                           "\", \"renderer\": \"cpu\", \"probe\": true, \"actions\": " + actions +
                           ", {\"search\": \"point\"}]},\n {\"page\": \"" + dir / "page.html" + "\", \"out\": \"" +
                           dir / "lsc" + "\", \"renderer\": \"cpu\", \"actions\": [{\"preset\": \"__LSC__\"}]},\n" +
                           // Frames as a drag makes them (one group moves over the sum of the others), no
                           // exact recomposite afterwards: what the page shows while the user moves a control.
                           incremental("gl-drag", "webgl2") + ",\n" + incremental("cpu-drag", "cpu") + ",\n" +
                           switching("default", "", "webgl2") + ",\n" + switching("gl-to-auto", "webgl2", "auto") + "]";
  // The preset's name is the page's: look it up in the page's metadata.
  std::string page = ReadFileBytes(dir / "page.html");
  size_t at = page.find("\"presets\": [{\"name\": \"");
  REQUIRE(at != std::string::npos);
  at += std::string("\"presets\": [{\"name\": \"").size();
  const std::string presetName = page.substr(at, page.find('"', at) - at);
  std::string runsText = runs;
  runsText.replace(runsText.find("__LSC__"), 7, presetName);
  WriteTextFile(dir.path / "runs.json", runsText);
  RunResult drive = RunShell("timeout 300 node " + std::string(LSC_SOURCE_DIR) + "/tests/browser/mixer_drive.mjs --runs " +
                             dir / "runs.json");
  MESSAGE(drive.output);
  REQUIRE_MESSAGE(drive.exitCode == 0, drive.output);
  JsonValue gl = ReadJson(dir.path / "gl/result.json"), cpu = ReadJson(dir.path / "cpu/result.json");
  CHECK(gl.Find("renderer")->string.rfind("WebGL2", 0) == 0);
  CHECK(cpu.Find("renderer")->string.rfind("CPU", 0) == 0);
  CHECK(gl.Find("shownRows")->number == 6);
  CHECK(cpu.Find("shownRows")->number == 3);  // the search "point": key, rim, faint

  // ---- the renderer choice ----
  // What the page says it uses and why: {renderer, why, shown (the page's
  // text), menu (the renderer menu's value)} of a run, when it was ready or
  // at its end.
  auto rendererOf = [&](const std::string &who, const std::string &when) {
    const JsonValue result = ReadJson(dir.path / who / "result.json");
    const JsonValue &r = *result.Find(when);
    MESSAGE(who << " " << when << ": " << r.Find("renderer")->string << "; shown \"" << r.Find("shown")->string
                << "\"; GL "
                << (r.Find("glRenderer")->kind == JsonValue::Kind::String ? r.Find("glRenderer")->string : "-"));
    return std::vector<std::string>{
        r.Find("renderer")->string, r.Find("why")->string, r.Find("shown")->string, r.Find("menu")->string,
        r.Find("glRenderer")->kind == JsonValue::Kind::String ? r.Find("glRenderer")->string : ""};
  };
  {
    // Asked for by the query: that renderer, whatever the GL.
    const auto g = rendererOf("gl", "atReady"), c = rendererOf("cpu", "atReady");
    CHECK(g[1].rfind("asked for: ?renderer=webgl2", 0) == 0);
    CHECK(g[3] == "webgl2");
    CHECK(c[1] == "asked for: ?renderer=cpu");
    CHECK(c[2] == "CPU (asked for: ?renderer=cpu)");
    CHECK(c[3] == "cpu");
  }
  {
    // The page's own choice in this Chromium (tests/browser/chromium.mjs:
    // no GPU, WebGL2 through SwiftShader): the CPU renderer, and it says why.
    const auto d = rendererOf("default", "atReady");
    REQUIRE(d[4].find("SwiftShader") != std::string::npos);
    CHECK(d[0] == "CPU (canvas 2D)");
    CHECK(d[1] == "WebGL2 is software: SwiftShader");
    CHECK(d[2] == "CPU (WebGL2 is software: SwiftShader)");
    CHECK(d[3] == "auto");
    // The menu switches it to WebGL2 (the rest of the actions then draw with it) ...
    const auto dEnd = rendererOf("default", "rendererAtEnd");
    CHECK(dEnd[0].rfind("WebGL2", 0) == 0);
    CHECK(dEnd[2] == "WebGL2 (asked for: the menu; software GL: SwiftShader)");
    CHECK(dEnd[3] == "webgl2");
    // ... and from WebGL2 back to "auto": the CPU again.
    const auto w = rendererOf("gl-to-auto", "atReady"), wEnd = rendererOf("gl-to-auto", "rendererAtEnd");
    CHECK(w[0].rfind("WebGL2", 0) == 0);
    CHECK(wEnd[0] == "CPU (canvas 2D)");
    CHECK(wEnd[2] == "CPU (WebGL2 is software: SwiftShader)");
    CHECK(wEnd[3] == "auto");
    // The page's software-rasteriser test on other machines' GL names.
    const JsonValue result = ReadJson(dir.path / "default/result.json");
    const JsonValue &cl = *result.Find("classified");
    REQUIRE(cl.items.size() == glNames.size());
    for (size_t k = 0; k < glNames.size(); ++k) {
      CAPTURE(glNames[k].first);
      const JsonValue &v = cl.items[k];
      CHECK((v.kind == JsonValue::Kind::String ? v.string : "") == glNames[k].second);
      CHECK((v.kind == JsonValue::Kind::Null) == glNames[k].second.empty());
    }
  }

  // ---- what the page should show: the C++ recomposite of the buffers ----
  LightGroupImage buffers;
  std::string err;
  REQUIRE(ReadLightGroupExr(dir / "lscbuffers.exr", &buffers, &err));
  const int W = buffers.Width(), H = buffers.Height();
  std::vector<Spectrum> s(size_t(buffers.NumGroups()), Spectrum(1.f));
  s[GroupIndex(buffers, "fill")] = Spectrum(0.f);
  s[GroupIndex(buffers, "key")] = Spectrum(2.5f);
  s[GroupIndex(buffers, "spot")] = BlackbodyNormalized(3200);
  s[GroupIndex(buffers, "sky")] = Spectrum(1.f, SrgbDecode(0xaa / 255.f), SrgbDecode(0x66 / 255.f));
  s[GroupIndex(buffers, "rim")] = Spectrum(0.3f);
  const std::vector<float> expected = RecompositeRgb(buffers, s), original = RecompositeRgb(buffers, {});
  const std::vector<unsigned char> shown = ToDisplayBytes(expected, 1.f);
  const std::vector<unsigned char> heat = DeltaEHeatMap(original, expected, 1.f, 2 * 2.3f);
  for (const std::string who : {"gl", "cpu", "default", "gl-to-auto"}) {
    CAPTURE(who);
    std::string rgba = ReadFileBytes(dir.path / who / "canvas.rgba");
    CanvasDiff img = CompareHalf(rgba, W, H, 0, shown, 1);
    CanvasDiff hm = CompareHalf(rgba, W, H, 1, heat, 1);
    MESSAGE(who << ": image max |canvas - C++| = " << img.maxDiff << " (" << img.over
                << " values over 1), heat map max " << hm.maxDiff << " (" << hm.over << " over 1); worst at value "
                << img.worst << ": C++ " << expected[img.worst] << " -> " << int(shown[img.worst]) << ", page's "
                << ReadFloats(dir.path / who / "composite.f32")[img.worst]);
    CHECK(img.maxDiff <= 1);  // within one 8-bit step, every pixel
    // The heat map's colour ramp is steep (3 x 255 per heatMax of deltaE):
    // the GPU's pow()-based Lab may differ from the C++ one by a step at a
    // few pixels; none by more than 2.
    CHECK(hm.maxDiff <= 2);
    CHECK(hm.over <= size_t(W) * H * 3 / 1000);
  }
  // While a control moves (no exact recomposite yet): within one step too.
  {
    std::vector<Spectrum> sd(size_t(buffers.NumGroups()), Spectrum(1.f));
    sd[GroupIndex(buffers, "key")] = Spectrum(2.5f);
    sd[GroupIndex(buffers, "rim")] = Spectrum(0.3f);
    sd[GroupIndex(buffers, "spot")] = BlackbodyNormalized(3200);
    const std::vector<unsigned char> dragShown = ToDisplayBytes(RecompositeRgb(buffers, sd), 1.f);
    for (const std::string who : {"gl-drag", "cpu-drag"}) {
      CAPTURE(who);
      CanvasDiff img = CompareHalf(ReadFileBytes(dir.path / who / "canvas.rgba"), W, H, 0, dragShown, 1);
      MESSAGE(who << ": image max |canvas - C++| = " << img.maxDiff);
      CHECK(img.maxDiff <= 1);
    }
  }
  // A wrong mix is seen as such: the canvas is far from the original's display.
  {
    CanvasDiff far = CompareHalf(ReadFileBytes(dir.path / "gl/canvas.rgba"), W, H, 0, ToDisplayBytes(original, 1.f), 1);
    CHECK(far.maxDiff > 20);
  }

  // ---- the page's metrics are the LSC's (src/lsc/metrics.h) ----
  for (const std::string who : {"gl", "cpu", "lsc", "gl-drag", "cpu-drag", "default", "gl-to-auto"}) {
    CAPTURE(who);
    std::vector<float> comp = ReadFloats(dir.path / who / "composite.f32"), orig = ReadFloats(dir.path / who / "original.f32");
    REQUIRE(comp.size() == size_t(W) * H * 3);
    REQUIRE(orig.size() == comp.size());
    MetricValues m = EvaluateImages(W, H, orig.data(), comp.data(), 1.f);
    const JsonValue result = ReadJson(dir.path / who / "result.json");
    const JsonValue &jm = *result.Find("metrics");
    double jsMean = jm.Find("meanDeltaE")->number, jsP99 = jm.Find("p99DeltaE")->number,
           jsRel = jm.Find("relL1")->number;
    MESSAGE(who << ": page mean " << jsMean << " p99 " << jsP99 << " relL1 " << jsRel << "; C++ " << m.meanDeltaE
                << " / " << m.p99DeltaE << " / " << m.relL1);
    // Same float32 operations; only the order of the double sums differs
    // (and a fused multiply-add where the compiler makes one).
    CHECK(std::fabs(jsMean - m.meanDeltaE) <= 1e-5 * std::max(1.0, m.meanDeltaE));
    CHECK(std::fabs(jsP99 - m.p99DeltaE) <= 1e-4);
    CHECK(std::fabs(jsRel - m.relL1) <= 1e-6 * std::max(1.0, m.relL1));
    // The page's images are the half-float buffers recomposited in float,
    // group by group, as RecompositeRgb does.
    LightGroupImage q = HalfQuantized(buffers);
    std::vector<float> qo = RecompositeRgb(q, {});
    size_t same = 0, worst = 0;
    for (size_t i = 0; i < qo.size(); ++i) {
      same += qo[i] == orig[i];
      if (std::fabs(qo[i] - orig[i]) > std::fabs(qo[worst] - orig[worst])) worst = i;
    }
    MESSAGE("original: " << same << " of " << qo.size() << " bit-identical to the C++ recomposite of the half floats; worst "
                         << worst << ": " << qo[worst] << " vs the page's " << orig[worst]);
    CHECK(same == qo.size());
  }
  // Clipped, negative, black and tiny values: the same metrics too.
  {
    std::vector<float> probe = ReadFloats(dir.path / "cpu/probe.f32"), orig = ReadFloats(dir.path / "cpu/original.f32");
    REQUIRE(probe.size() == orig.size());
    MetricValues m = EvaluateImages(W, H, orig.data(), probe.data(), 1.f);
    const JsonValue &pm = *cpu.Find("probeMetrics");
    MESSAGE("probe: page mean " << pm.Find("meanDeltaE")->number << " p99 " << pm.Find("p99DeltaE")->number << " relL1 "
                                << pm.Find("relL1")->number << "; C++ " << m.meanDeltaE << " / " << m.p99DeltaE << " / "
                                << m.relL1);
    CHECK(std::fabs(pm.Find("meanDeltaE")->number - m.meanDeltaE) <= 1e-5 * std::max(1.0, m.meanDeltaE));
    CHECK(std::fabs(pm.Find("p99DeltaE")->number - m.p99DeltaE) <= 1e-4);
    CHECK(std::fabs(pm.Find("maxDeltaE")->number - m.maxDeltaE) <= 1e-4);
    CHECK(std::fabs(pm.Find("relL1")->number - m.relL1) <= 1e-6 * std::max(1.0, m.relL1));
  }
  // The LSC preset: the page's metrics match the LSC's merged-image metrics
  // (the LSC works on float buffers, the page on half floats).
  {
    JsonValue report = ReadJson(dir.path / "scene.lsc.json");
    const JsonValue &full = *report.Find("metrics")->Find("full");
    const JsonValue result = ReadJson(dir.path / "lsc/result.json");
    const JsonValue &jm = *result.Find("metrics");
    MESSAGE("LSC preset: page mean " << jm.Find("meanDeltaE")->number << ", LSC " << full.Find("meanDeltaE")->number);
    CHECK(std::fabs(jm.Find("meanDeltaE")->number - full.Find("meanDeltaE")->number) <= 0.01);
    CHECK(std::fabs(jm.Find("relL1")->number - full.Find("relL1")->number) <= 1e-3);
  }

  // ---- the saved choice ----
  MixerChoice choice = ReadMixerChoice(dir / "gl/choice.json");
  std::vector<Spectrum> cs = ChoiceGroupScales(choice, buffers.Groups());
  for (size_t g = 0; g < cs.size(); ++g) {
    CAPTURE(buffers.Groups()[g].name);
    for (int c = 0; c < 3; ++c) CHECK(cs[g][c] == doctest::Approx(s[g][c]).epsilon(1e-6));
  }

  // ---- apply it, with the CLI's own verification ----
  RunResult apply = RunLscPbrt("--nthreads 2 --lsc-apply " + dir / "gl/choice.json" + " --lsc-buffers " +
                               dir / "buffers.exr" + " --lsc-out " + dir / "applied.pbrt " + scene.string());
  MESSAGE(apply.output);
  REQUIRE_MESSAGE(apply.exitCode == 0, apply.output);
  CHECK(apply.output.find("verification: passed") != std::string::npos);
  // Only light statements changed: the original minus its light lines
  // equals the rewritten file minus its light lines.
  auto withoutLights = [](const std::string &text) {
    std::string out, line;
    std::istringstream in(text);
    bool light = false;  // inside a light statement (its continuation lines start with a quote)
    while (std::getline(in, line)) {
      size_t first = line.find_first_not_of(" \t");
      std::string t = first == std::string::npos ? "" : line.substr(first);
      light = t.rfind("LightSource", 0) == 0 || t.rfind("AreaLightSource", 0) == 0 || (light && t.rfind("\"", 0) == 0);
      if (!light) out += line + "\n";
    }
    return out;
  };
  const std::string applied = ReadFileBytes(dir / "applied.pbrt");
  CHECK(withoutLights(applied) == withoutLights(ReadFileBytes(scene)));
  CHECK(applied.find("\"lightgroup\" \"fill\"") == std::string::npos);  // gain 0: removed
  CHECK(applied.find("\"blackbody scale\" [3200 1]") != std::string::npos);

  // ---- render the result and compare it with the recomposite ----
  RunResult rr = RunLscPbrt("--quiet --nthreads 2 --seed 99 --mixer --outfile " + dir / "applied.exr" +
                            " --mixer-out " + dir / "applied.html " + dir / "applied.pbrt");
  REQUIRE_MESSAGE(rr.exitCode == 0, rr.output);
  LightGroupImage rendered;
  REQUIRE(ReadLightGroupExr(dir / "applied.exr", &rendered, &err));
  REQUIRE(rendered.NumHalves() == 2);
  REQUIRE(buffers.NumHalves() == 2);
  // The LSC's noise-aware estimate of the true change (change_estimate.h,
  // as the LSC's verification): D_h = render_h - recomposite_h of two
  // independent renders, one per half-sample set; the verdict is on its
  // lower confidence bounds (confidently outside fails).
  auto cross = [&](const std::vector<Spectrum> &scales) {
    std::vector<Spectrum> ones(size_t(rendered.NumGroups()), Spectrum(1.f));
    const std::vector<float> t = RecompositeRgb(buffers, scales, -1);
    return EstimateChange(W, H, t, RecompositeRgb(rendered, ones, 0), RecompositeRgb(rendered, ones, 1),
                          RecompositeRgb(buffers, scales, 0), RecompositeRgb(buffers, scales, 1), 2.13).lower;
  };
  MetricValues right = cross(s);
  MESSAGE("rendered vs recomposite (noise-aware lower bounds): mean " << right.meanDeltaE << " p99 " << right.p99DeltaE << " relL1 "
                                                         << right.relL1);
  CHECK(right.Within(Bounds{}));
  // ... and a mix that is not the one applied (the key light 30 % brighter)
  // is told apart by the same estimate.
  std::vector<Spectrum> wrong = s;
  wrong[GroupIndex(buffers, "key")] = Spectrum(2.5f * 1.3f);
  MetricValues w = cross(wrong);
  MESSAGE("rendered vs a wrong recomposite: mean " << w.meanDeltaE << " p99 " << w.p99DeltaE << " relL1 " << w.relL1);
  CHECK(!w.Within(Bounds{}));
}
