// The light mixer page: its size and its speed in headless Chromium.
//   bench_mixer [--scene scenes/fish100/fish100.pbrt] [--width 640] [--height 480] [--spp 16]
//               [--frames 120] [--loads 3] [--reuse-buffers 1]
// Renders the scene's light groups at the given resolution (the scene's
// own 100 lights: one group each) or reuses bench/results/mixer/<stem>_<w>x<h>_<spp>.exr,
// writes the page, prints its size (the whole page, the deflated pixel
// data, the same as raw half and float buffers, the share of group pixels
// that hold light), then runs tests/browser/mixer_bench.mjs: per pass (the
// page's own renderer choice, "default": the CPU where WebGL2 is software;
// WebGL2 asked for, SwiftShader here; the CPU canvas asked for) the
// renderer used and why, the load time from navigation start to the first
// recomposited frame, the frame time of a gain drag on the group with the
// largest share, a full recomposite (solo), the main thread's busy time,
// and a screenshot (bench/results/mixer/mixer_default.png, mixer_webgl2.png,
// mixer_cpu.png).
// The machine is shared: wall times vary with its load (printed).
#include <zlib.h>

#include "bench_common.h"
#include "lsc/json_value.h"
#include "lsc/mixer_page.h"

using namespace lsc;
using namespace lsc::bench;

int main(int argc, char **argv) {
  Flags flags("bench_mixer", "The light mixer page: size, load time and frame time in headless Chromium");
  flags.Declare("scene", "scenes/fish100/fish100.pbrt", "scene (relative to the repository)");
  flags.Declare("width", "640", "image width");
  flags.Declare("height", "480", "image height");
  flags.Declare("spp", "16", "samples per pixel of the buffers");
  flags.Declare("frames", "120", "frames of the gain drag");
  flags.Declare("loads", "3", "page loads per renderer (the best is reported; the first pays the cold cache)");
  flags.Declare("reuse-buffers", "1", "1: reuse the rendered buffers when present");
  flags.Declare("zlib", "0", "zlib level of the page's pixel data (0: raw, the default of lsc-pbrt --mixer)");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come
  try {
    const fs::path root = RepoRoot(), out = root / "bench/results/mixer";
    fs::create_directories(out);
    const fs::path scenePath = root / flags.Str("scene");
    std::unique_ptr<SceneDescription> scene = LoadScene(scenePath);
    const int W = flags.Int("width"), H = flags.Int("height"), spp = flags.Int("spp");
    SetIntParam(scene->film.params, "xresolution", W);
    SetIntParam(scene->film.params, "yresolution", H);
    const std::string stem = scenePath.stem().string();
    const fs::path exr = out / (stem + "_" + std::to_string(W) + "x" + std::to_string(H) + "_" + std::to_string(spp) + ".exr");
    std::printf("%s\n", MachineLine().c_str());
    LightGroupImage buffers;
    std::string err;
    if (!(flags.Int("reuse-buffers") && fs::exists(exr) && ReadLightGroupExr(exr.string(), &buffers, &err))) {
      RenderOptions ro;
      ro.sppOverride = spp;
      ro.quiet = true;
      double t0 = WallSeconds();
      buffers = Render(*scene, ro);
      std::printf("rendered %s at %dx%d, %d spp: %.1f s\n", flags.Str("scene").c_str(), W, H, spp, WallSeconds() - t0);
      if (!WriteLightGroupExr(exr.string(), buffers, &err)) throw std::runtime_error(err);
    } else {
      std::printf("buffers: %s (reused)\n", exr.string().c_str());
    }

    MixerPageInput in;
    in.title = stem + " " + std::to_string(W) + "x" + std::to_string(H);
    in.scenePath = scenePath.string();
    in.width = W;
    in.height = H;
    in.groups = MixerGroupsFor(*scene, buffers);
    in.buffers = &buffers;
    MixerPageOptions po;
    po.zlibLevel = flags.Int("zlib");
    MixerPageStats st;
    const std::string html = MixerPageHtml(in, po, &st);
    const fs::path page = out / (stem + ".mixer.html");
    if (!WriteMixerPage(page.string(), html, &err)) throw std::runtime_error(err);
    auto mib = [](size_t b) { return double(b) / 1048576.0; };
    // The page as a web server would send it (gzip -6).
    uLongf gz = compressBound(uLong(html.size()));
    std::vector<unsigned char> gzBuf(gz);
    compress2(gzBuf.data(), &gz, reinterpret_cast<const Bytef *>(html.data()), uLong(html.size()), 6);
    std::printf("page %s: %d groups, %dx%d, %.2f MiB, %.2f MiB gzipped (pixel data: %.2f MiB as sparse half floats, "
                "%d of %d groups deflated; %.1f%% of the group pixels lit; dense: %.1f MiB as half floats, %.1f MiB "
                "as float); written in %.2f s\n",
                page.string().c_str(), buffers.NumGroups(), W, H, mib(st.htmlBytes), mib(gz), mib(st.dataBytes),
                st.deflatedGroups, buffers.NumGroups(), 100.0 * double(st.runPixels) / double(std::max<size_t>(1, st.halfBytes / 6)),
                mib(st.halfBytes), mib(st.floatBytes), st.encodeSeconds);

    // The group to drag: the largest share.
    size_t drag = 0;
    for (size_t g = 0; g < in.groups.size(); ++g)
      if (in.groups[g].share > in.groups[drag].share) drag = g;
    const fs::path browser = root / "tests/browser";
    if (!fs::exists(browser / "node_modules/playwright-core") || !fs::exists("/usr/bin/chromium")) {
      std::printf("skipping the browser part: needs /usr/bin/chromium and tests/browser/node_modules "
                  "(LSC_WITH_CHROMIUM=1 scripts/install-deps.sh)\n");
      return 0;
    }
    const std::string cmd = "node " + (browser / "mixer_bench.mjs").string() + " --page " + page.string() + " --out " +
                            out.string() + " --group " + in.groups[drag].name + " --frames " + flags.Str("frames") +
                            " --loads " + flags.Str("loads") + " > " + (out / "browser.log").string() + " 2>&1";
    std::printf("load %s; dragging the gain of %s (share %.1f%%)\n", LoadAverage().c_str(), in.groups[drag].name.c_str(),
                100 * in.groups[drag].share);
    if (std::system(cmd.c_str()) != 0) {
      std::printf("the browser benchmark failed: see %s\n", (out / "browser.log").string().c_str());
      return 1;
    }
    JsonValue res = ParseJson(ReadCommand("cat " + (out / "browser.json").string()), "browser.json");
    std::printf(
        "\nWall times are what this shared machine gave; CPU times (user + system, /proc) are what the page\n"
        "cost: the renderer's main thread (the page's script), the GPU process (SwiftShader), all of Chromium.\n\n"
        "| pass | renderer (why) | load, wall (best of %s) | load CPU: main / GPU / all | drag frame wall median / p90 "
        "| fps | frame CPU: main / GPU | full recomposite (wall) |\n|---|---|---|---|---|---|---|---|\n",
        flags.Str("loads").c_str());
    for (const JsonValue &r : res.items) {
      const JsonValue *best = nullptr;
      for (const JsonValue &l : r.Find("loads")->items)
        if (!best || l.Find("loadMs")->number < best->Find("loadMs")->number) best = &l;
      const JsonValue &c = *best->Find("cpuMs"), &fc = *r.Find("cpuMsPerFrame");
      std::printf("| %s | %s | %.2f s | %.2f / %.2f / %.2f s | %.1f / %.1f ms | %.0f | %.1f / %.1f ms | %.0f ms |\n",
                  r.Find("renderer")->string.c_str(), r.Find("shown")->string.c_str(),
                  best->Find("loadMs")->number / 1000, c.Find("main")->number / 1000, c.Find("gpu")->number / 1000,
                  c.Find("total")->number / 1000, r.Find("frameMs")->Find("median")->number,
                  r.Find("frameMs")->Find("p90")->number, r.Find("fps")->number, fc.Find("main")->number,
                  fc.Find("gpu")->number, r.Find("fullMs")->Find("median")->number);
    }
    std::printf("renderers: %s\n", [&] {
      std::string names;
      for (const JsonValue &r : res.items) names += (names.empty() ? "" : "; ") + r.Find("name")->string;
      return names;
    }().c_str());
    std::printf("\nload %s after the run; screenshots %s, %s, %s; details %s\n", LoadAverage().c_str(),
                (out / "mixer_default.png").string().c_str(), (out / "mixer_webgl2.png").string().c_str(),
                (out / "mixer_cpu.png").string().c_str(), (out / "browser.json").string().c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_mixer: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
