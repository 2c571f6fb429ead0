// Opens the LSC's HTML report in headless Chromium: its embedded images
// really render, and the light mixer's viewer it embeds opens on the LSC's
// answer, recomposited as the C++ side does, with A/B against the original
// (skipped when Debian's chromium, node or tests/browser's packages are
// absent).
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "browser_test_util.h"
#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "image/png_io.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/metrics.h"
#include "lsc/mixer_choice.h"
#include "lsc/report.h"
#include "mixer_test_util.h"

using namespace lsc;
namespace fs = std::filesystem;

namespace {
std::string FindChromium() {
  for (const char *p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return "";
}
// Pixels of the screenshot within `tol` of an 8-bit colour.
int CountColour(const Image &img, float r, float g, float b, float tol) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float pr = LinearToSrgb(img.At(x, y, 0)) * 255, pg = LinearToSrgb(img.At(x, y, 1)) * 255,
            pb = LinearToSrgb(img.At(x, y, 2)) * 255;
      n += std::fabs(pr - r) < tol && std::fabs(pg - g) < tol && std::fabs(pb - b) < tol;
    }
  return n;
}
}  // namespace

TEST_CASE("lsc report: the HTML page renders its images in headless Chromium") {
  std::string chromium = FindChromium();
  if (chromium.empty()) {
    MESSAGE("chromium not installed (apt-get install chromium): skipping the browser test of the LSC report");
    return;
  }
  LscResult r;
  r.optimizer = "sparse";
  r.width = 96;
  r.height = 64;
  r.lightsBefore = 3;
  r.lightsAfter = 2;
  r.originalImage.assign(size_t(r.width) * r.height * 3, 0.f);
  for (size_t p = 0; p < r.originalImage.size(); p += 3) { r.originalImage[p] = 1.f; r.originalImage[p + 1] = 0.2f; }
  r.reducedImage = r.originalImage;
  for (size_t p = 0; p < r.reducedImage.size() / 2; p += 3) r.reducedImage[p + 1] = 0.f;  // top half differs
  r.trace = {{0, 1.0, 3, 1.0}, {1, 0.5, 2, 0.5}};
  fs::path dir = fs::temp_directory_path() / ("lsc_browser_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string err;
  REQUIRE(WriteLscReport(r, (dir / "r.json").string(), (dir / "r.html").string(), &err));
  fs::path shot = dir / "shot.png";
  std::string cmd = "timeout 120 " + chromium +
                    " --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,900 --screenshot=" +
                    shot.string() + " file://" + (dir / "r.html").string() + " > " + (dir / "log.txt").string() + " 2>&1";
  int rc = std::system(cmd.c_str());
  REQUIRE_MESSAGE(rc == 0, "chromium failed: see " << (dir / "log.txt").string());
  Image img;
  REQUIRE(ReadImage(shot.string(), &img, &err, true));
  // The original image is display (255, 124, 0); the heat map's bottom half
  // is black and its top half shows the error colour.
  int orange = CountColour(img, 255, 124, 0, 6);
  MESSAGE("screenshot " << img.width << "x" << img.height << ": " << orange << " orange pixels");
  CHECK(orange >= r.width * r.height);  // the original and half of the reduced image
  fs::remove_all(dir);
}

TEST_CASE("lsc report browser: the report embeds the light mixer viewer, opens on the LSC answer as recomposited in C++, A/B shows the original") {
  using namespace lsc::test;
  std::string skip = BrowserSkipReason();
  if (!skip.empty()) {
    MESSAGE("skipping the browser test of the LSC report's viewer: " << skip);
    return;
  }
  ScopedTempDir dir("lsc_report_viewer");
  const fs::path scene = dir.path / "scene.pbrt";
  WriteTextFile(scene, MixerTestScene(16));
  // The LSC renders its own buffers (one search pass and one confirmation
  // of 16 spp; the fewest lights: the faint light goes) and writes them
  // with --outfile (read below for the groups' order).
  RunResult lsc = RunLscPbrt(std::string("--quiet --nthreads 2 --lsc --lsc-spp 16 --lsc-objective lights --lsc-verify off "
                                         "--outfile ") + (dir / "buffers.exr ") + scene.string());
  REQUIRE_MESSAGE(lsc.exitCode == 0, lsc.output);
  const fs::path html = dir.path / "scene.lsc.html";
  REQUIRE(fs::exists(html));
  const JsonValue report = ReadJson(dir.path / "scene.lsc.json");
  REQUIRE(report.Find("reduced")->boolean);
  CHECK(report.Find("viewer")->Find("embedded")->boolean);
  const std::string page = ReadFileBytes(html);
  MESSAGE("report: " << page.size() << " bytes, of which the viewer " << report.Find("viewer")->Find("bytes")->number);
  // Self-contained: no script, style or image from elsewhere.
  CHECK(page.find("<script src") == std::string::npos);
  CHECK(page.find("<link") == std::string::npos);
  CHECK(page.find("src=\"http") == std::string::npos);
  CHECK(page.find("url(") == std::string::npos);
  // The report's own contents stay: the still images, the trace, the tables.
  CHECK(page.find("data:image/png;base64,iVBOR") != std::string::npos);
  CHECK(page.find("<svg") != std::string::npos);
  CHECK(page.find("<h2>Metrics</h2>") != std::string::npos);
  CHECK(page.find("<h2>Lights</h2>") != std::string::npos);
  // The preset the viewer opens on (the page's metadata names it).
  const std::string key = "\"initialPreset\": \"";
  size_t at = page.find(key);
  REQUIRE(at != std::string::npos);
  at += key.size();
  const std::string presetName = page.substr(at, page.find('"', at) - at);
  CHECK(presetName.rfind("LSC answer (", 0) == 0);

  // WebGL2 and the CPU renderer (each asked for by the query: the page's
  // own choice here would be the CPU for both), as the report opens; then
  // A/B (the button) on both.
  // (Streamed: GCC 12 warns falsely on "literal" + std::string.)
  auto run = [&](const std::string &out, const std::string &renderer, bool ab) {
    std::ostringstream o;
    o << "{\"page\": \"" << html.string() << "\", \"out\": \"" << (dir.path / out).string() << "\", \"renderer\": \""
      << renderer << "\", \"actions\": [" << (ab ? "{\"ab\": true}" : "") << "]}";
    return o.str();
  };
  {
    std::ostringstream runs;
    runs << "[" << run("gl", "webgl2", false) << ",\n"
         << run("cpu", "cpu", false) << ",\n"
         << run("gl-b", "webgl2", true) << ",\n"
         << run("cpu-b", "cpu", true) << "]";
    WriteTextFile(dir.path / "runs.json", runs.str());
  }
  RunResult drive = RunShell(std::string("timeout 300 node ") + LSC_SOURCE_DIR + "/tests/browser/mixer_drive.mjs --runs " +
                             (dir / "runs.json"));
  MESSAGE(drive.output);
  REQUIRE_MESSAGE(drive.exitCode == 0, drive.output);

  // ---- what the viewer should show: the LSC's own C++ recomposite ----
  // The report's still images are the LSC's recomposite of its buffers in
  // memory (the search data: every pass, float; the viewer holds the same
  // as half floats), through report.cpp's ToDisplayBytes and DeltaEHeatMap:
  // the original, the answer ("reduced") and the heat map of the two.
  auto still = [&](const std::string &alt) {
    const std::string tag = "<img alt=\"" + alt + "\" src=\"data:image/png;base64,";
    size_t at = page.find(tag);
    REQUIRE_MESSAGE(at != std::string::npos, alt);
    at += tag.size();
    const fs::path png = dir.path / (alt + ".png");
    std::ofstream(png, std::ios::binary) << Base64Decode(page.substr(at, page.find('"', at) - at));
    Image img;
    int alpha = -1;
    std::string why;
    REQUIRE_MESSAGE(ReadPng(png.string(), &img, &alpha, &why), why);
    REQUIRE(img.channels == 3);
    std::vector<unsigned char> bytes(img.pixels.size());
    for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = (unsigned char)std::lround(255.f * img.pixels[i]);
    return std::make_pair(img.width, bytes);
  };
  const auto [W, shown] = still("reduced");
  const std::vector<unsigned char> shownOriginal = still("original").second, heat = still("error").second;
  const int H = int(shown.size() / 3 / size_t(W));
  CHECK(W == 160);
  CHECK(H == 120);
  // The answer is imperceptibly different by design: a few display steps
  // at most; the float images and the metrics below tell it apart.
  size_t stepsApart = 0;
  for (size_t i = 0; i < shown.size(); ++i) stepsApart += shown[i] != shownOriginal[i];
  MESSAGE("the answer's display differs from the original's at " << stepsApart << " of " << shown.size() << " values");
  CHECK(stepsApart > 0);
  // The answer's scales (the report's), and the buffers --outfile wrote.
  LightGroupImage buffers;
  std::string err;
  REQUIRE(ReadLightGroupExr(dir / "buffers.exr", &buffers, &err));
  const JsonValue &gs = *report.Find("groupScales");
  REQUIRE(gs.items.size() == size_t(buffers.NumGroups()));
  int changed = 0;
  for (const JsonValue &v : gs.items) changed += float(v.number) != 1.f;
  CHECK(changed >= 1);
  CHECK(gs.items[GroupIndex(buffers, "faint")].number == 0);
  for (const std::string who : {"gl", "cpu", "gl-b", "cpu-b"}) {
    CAPTURE(who);
    const bool b = who.size() > 2 && who.substr(who.size() - 2) == "-b";
    const JsonValue result = ReadJson(dir.path / who / "result.json");
    CHECK(result.Find("renderer")->string.rfind(who.rfind("gl", 0) == 0 ? "WebGL2" : "CPU", 0) == 0);
    CHECK(result.Find("embedded")->boolean);
    CHECK(result.Find("preset")->string == presetName);  // the menu shows the answer
    CHECK(result.Find("ab")->string == (b ? "B: original" : "A: mix"));
    std::vector<std::string> headings;
    for (const JsonValue &h : result.Find("headings")->items) headings.push_back(h.string);
    CHECK(std::find(headings.begin(), headings.end(), "Light Source Cleaner") != headings.end());
    CHECK(std::find(headings.begin(), headings.end(), "Original and reduced") != headings.end());
    for (const JsonValue &l : result.Find("logs")->items) {
      MESSAGE("page log: " << l.string);
      CHECK(l.string.rfind("pageerror", 0) != 0);
    }
    const std::string rgba = ReadFileBytes(dir.path / who / "canvas.rgba");
    // The image: the answer (A) or the original (B), within one 8-bit step
    // of the C++ recomposite; the heat map: the answer against the original
    // in both (A/B flips the image only).
    CanvasDiff img = CompareHalf(rgba, W, H, 0, b ? shownOriginal : shown, 1);
    CanvasDiff hm = CompareHalf(rgba, W, H, 1, heat, 1);
    MESSAGE(who << ": image max |canvas - C++| = " << img.maxDiff << " (" << img.over << " over 1), heat map max "
                << hm.maxDiff << " (" << hm.over << " over 1)");
    CHECK(img.maxDiff <= 1);
    CHECK(hm.maxDiff <= 2);
    CHECK(hm.over <= size_t(W) * H * 3 / 1000);
    // The page's float images: its recomposite is not the original's (the
    // preset is applied, B or not), and they are what its metrics measure.
    const std::vector<float> comp = ReadFloats(dir.path / who / "composite.f32"),
                             orig = ReadFloats(dir.path / who / "original.f32");
    REQUIRE(comp.size() == size_t(W) * H * 3);
    REQUIRE(orig.size() == comp.size());
    size_t asOriginal = 0;
    for (size_t i = 0; i < comp.size(); ++i) asOriginal += comp[i] == orig[i];
    MESSAGE(who << ": composite = original at " << asOriginal << " of " << comp.size() << " values");
    CHECK(asOriginal < comp.size());
    // The page's metrics: the LSC's (metrics.h) on its own images, and the
    // report's "merged buffers" row (float buffers there, half floats here).
    const JsonValue &jm = *result.Find("metrics");
    MetricValues m = EvaluateImages(W, H, orig.data(), comp.data(), 1.f);
    CHECK(std::fabs(jm.Find("meanDeltaE")->number - m.meanDeltaE) <= 1e-5 * std::max(1.0, m.meanDeltaE));
    CHECK(std::fabs(jm.Find("p99DeltaE")->number - m.p99DeltaE) <= 1e-4);
    CHECK(std::fabs(jm.Find("relL1")->number - m.relL1) <= 1e-6 * std::max(1.0, m.relL1));
    const JsonValue &full = *report.Find("metrics")->Find("full");
    MESSAGE(who << ": page mean " << jm.Find("meanDeltaE")->number << " p99 " << jm.Find("p99DeltaE")->number << " relL1 "
                << jm.Find("relL1")->number << "; report " << full.Find("meanDeltaE")->number << " / "
                << full.Find("p99DeltaE")->number << " / " << full.Find("relL1")->number);
    // The same buffers (half floats here, floats there): all but equal.
    CHECK(std::fabs(jm.Find("meanDeltaE")->number - full.Find("meanDeltaE")->number) <= 1e-3);
    CHECK(std::fabs(jm.Find("p99DeltaE")->number - full.Find("p99DeltaE")->number) <= 1e-3);
    CHECK(std::fabs(jm.Find("relL1")->number - full.Find("relL1")->number) <= 1e-4);
  }
}
