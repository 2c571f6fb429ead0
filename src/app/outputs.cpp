#include "app/outputs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "lsc/light_source_cleaner.h"
#include "parser/scene_hash.h"

namespace lsc {

namespace fs = std::filesystem;

RenderOptions MakeRenderOptions(const CommandLine &cl) {
  RenderOptions ro;
  ro.nThreads = cl.nThreads;
  ro.sppOverride = cl.spp;
  ro.seed = cl.seed;
  ro.quick = cl.quick;
  ro.quiet = cl.quiet;
  ro.haveCrop = cl.haveCrop;
  for (int i = 0; i < 4; ++i) ro.crop[i] = cl.crop[i];
  ro.filmMemoryBytes = size_t(cl.filmMemoryMiB) << 20;
  ro.halves = cl.halves;
  ro.sampleRange = cl.sampleRange;
  ro.permissive = cl.permissive;
  return ro;
}

std::string OutputFileName(const SceneDescription &scene, const CommandLine &cl) {
  if (!cl.outFile.empty()) {
    if (scene.film.params.Has("filename") && !cl.quiet)
      std::fprintf(stderr,
                   "warning: output filename supplied on command line, \"%s\" is overriding filename "
                   "provided in scene description file\n",
                   cl.outFile.c_str());
    return cl.outFile;
  }
  std::string f = scene.film.params.GetString("filename", "");
  return f.empty() ? "pbrt.exr" : f;
}

static bool EndsWith(const std::string &s, const std::string &suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

// Every EXR says which scene, integrator and settings made it, so that
// parts of a render can be checked to belong together (--merge) and
// buffers to the scene they are used with (--lsc-buffers).
static ExrWriteOptions OutputExrOptions(const CommandLine &cl, const SceneDescription &scene) {
  ExrWriteOptions eo;
  eo.writeGroups = cl.lightGroups;
  eo.sceneHash = SceneHashString(scene);
  eo.integrator = scene.integrator.type.empty() ? "path" : scene.integrator.type;
  eo.settings = RenderSettingsText(cl);
  return eo;
}

// The beauty's image with the film's windows; pixels left to the caller.
static Image BeautyShape(const LightGroupImage &image, int height) {
  Image beauty(image.Width(), height, 3);
  beauty.fullWidth = image.fullWidth;
  beauty.fullHeight = image.fullHeight;
  beauty.originX = image.originX;
  beauty.originY = image.originY;
  return beauty;
}

std::string RenderSettingsText(const CommandLine &cl) {
  return std::string("quick=") + (cl.quick ? "1" : "0") + " lightgroups=" + (cl.lightGroups ? "on" : "off");
}

bool WriteRenderOutput(const std::string &path, const LightGroupImage &image, const SceneDescription &scene,
                       const CommandLine &cl, std::string *error) {
  if (EndsWith(path, ".exr")) return WriteLightGroupExr(path, image, error, OutputExrOptions(cl, scene));
  if (image.part.IsPartial()) {
    *error = path + ": a partial render (--sample-range) is written as EXR only (its sums are what --merge adds)";
    return false;
  }
  Image beauty = BeautyShape(image, image.Height());
  beauty.pixels = image.Combine();
  return WriteImage(path, beauty, error);
}

namespace {

// Where a banded render's rows go: into the EXR as they complete, or, for
// other formats, into the beauty, written when the render is done.
class OutputRowSink : public FilmRowSink {
 public:
  OutputRowSink(const std::string &path, const SceneDescription &scene, const CommandLine &cl)
      : path_(path), scene_(scene), cl_(cl), exr_(EndsWith(path, ".exr")) {}
  bool Begin(const LightGroupImage &shape, int height, std::string *error) override {
    if (exr_) return stream_.Open(path_, shape, height, error, OutputExrOptions(cl_, scene_));
    beauty_ = BeautyShape(shape, height);
    return true;
  }
  bool Rows(const LightGroupImage &window, int windowRow, int y, int n, std::string *error) override {
    if (exr_) return stream_.Append(window, windowRow, n, error);
    window.CombineRows(windowRow, windowRow + n, &beauty_.pixels[size_t(y) * size_t(beauty_.width) * 3]);
    return true;
  }
  bool Finish(std::string *error) { return exr_ ? stream_.Commit(error) : WriteImage(path_, beauty_, error); }

 private:
  std::string path_;
  const SceneDescription &scene_;
  const CommandLine &cl_;
  bool exr_;
  LightGroupExrStream stream_;
  Image beauty_;
};

}  // namespace

bool RenderToOutput(const SceneDescription &scene, const std::string &path, const CommandLine &cl,
                    const RenderOptions &options, RenderStats *stats, std::string *error) {
  error->clear();
  if (cl.sampleRange.active && !EndsWith(path, ".exr")) {
    *error = path + ": --sample-range writes a partial render, which needs an .exr output (--outfile part.exr)";
    return false;
  }
  OutputRowSink sink(path, scene, cl);
  LightGroupImage image = Render(scene, options, stats, &sink);
  if (!stats->rendered) {
    *error = NotRenderedMessage(*stats);
    return false;
  }
  if (stats->banded) {
    if (!stats->sinkError.empty()) return false;  // the render stopped; its error diagnostic said why
    return sink.Finish(error);
  }
  if (stats->errors > 0 && image.NumPixels() == 0) return false;
  return WriteRenderOutput(path, image, scene, cl, error);
}

std::string NotRenderedMessage(const RenderStats &stats) {
  if (stats.errors == 0) return "nothing rendered";
  if (!stats.renderable)  // no camera, sampler or integrator, or no memory: --permissive is no option
    return "nothing rendered: the scene has " + std::to_string(stats.errors) + " error" + (stats.errors == 1 ? "" : "s") +
           " (listed above)";
  return "nothing rendered: the scene has " + std::to_string(stats.errors) + " error" + (stats.errors == 1 ? "" : "s") +
         " (listed above; --permissive renders anyway, as pbrt-v3 does)";
}

static bool OutFromCommandLine(const CommandLine &cl) {
  return cl.lscSettings.count("out") || cl.lscSettings.count("outfile") || cl.lscSettings.count("in-place");
}

static bool SceneNamesLscOut(const Entity &integrator) {
  for (const Param &p : integrator.params.Items())
    if ((p.name == "lsc.out" || p.name == "lsc.outfile") && !p.strings.empty()) return true;
  return false;
}

// The scene asked for the LSC, and the command line neither asked for it nor
// named its output: the default output's name is the scene's choice.
static bool SceneChoosesDefaultLscOut(const Entity &integrator, const CommandLine &cl) {
  return integrator.type == "lsc" && !cl.lsc && cl.lscApply.empty() && !OutFromCommandLine(cl) &&
         !SceneNamesLscOut(integrator);
}

bool LscOutputsMustBeNew(const Entity &integrator, const CommandLine &cl) {
  if (integrator.type != "lsc" || cl.lscOverwrite || OutFromCommandLine(cl)) return false;
  return SceneNamesLscOut(integrator) || SceneChoosesDefaultLscOut(integrator, cl);
}

// The first of `out` and the files the LSC writes beside it that exists, or "".
static std::string ExistingLscOutput(const std::string &out) {
  const fs::path path(out);
  const std::string base = (path.parent_path() / path.stem()).string();
  for (const std::string &f : {out, base + ".json", base + ".html", base + ".rejected.pbrt"}) {
    std::error_code ec;
    if (fs::exists(fs::symlink_status(f, ec))) return f;  // a dangling link too
  }
  return "";
}

bool CheckSceneNamedLscOutputs(const Entity &integrator, const SceneDescription &scene, const CommandLine &cl,
                               std::string *error) {
  if (integrator.type != "lsc") return true;
  const bool outFromCommandLine = OutFromCommandLine(cl);
  if (SceneChoosesDefaultLscOut(integrator, cl) && !cl.lscOverwrite) {
    const std::string out = DefaultLscOutputPath(scene);
    const std::string f = ExistingLscOutput(out);
    if (!f.empty()) {
      *error = scene.Location(integrator.span) + ": error: Integrator \"lsc\" writes its answer as " + out +
               " (the default output), but " + f +
               " exists; a scene may not replace files (remove it, or on the "
               "command line name the output with --lsc-out, or allow replacing with --lsc-overwrite)";
      return false;
    }
  }
  for (const Param &p : integrator.params.Items()) {
    const std::string where = scene.Location(p.span) + ": error: \"" + p.name + "\"";
    if (p.name == "lsc.in-place" && !cl.lscSettings.count("in-place")) {
      const bool off = (!p.bools.empty() && !p.bools[0]) ||
                       (!p.strings.empty() && (p.strings[0] == "off" || p.strings[0] == "false" ||
                                               p.strings[0] == "0" || p.strings[0] == "no"));
      if (!off) {
        *error = where + ": a scene cannot ask to rewrite its own files (they may be someone else's, or Include "
                         "files elsewhere); in-place rewriting is only from the command line (--lsc-in-place)";
        return false;
      }
    }
    if ((p.name == "lsc.out" || p.name == "lsc.outfile") && !outFromCommandLine && !p.strings.empty()) {
      const std::string &out = p.strings[0];
      const fs::path path(out);
      if (path.extension() != ".pbrt") {
        *error = where + " \"" + out + "\": a scene may name only a new .pbrt file as the LSC's output "
                 "(--lsc-out on the command line may name any)";
        return false;
      }
      const std::string f = cl.lscOverwrite ? std::string() : ExistingLscOutput(out);
      if (!f.empty()) {
        *error = where + " \"" + out + "\": " + f +
                 " exists; a scene may not replace files (name another "
                 "output, remove it, or on the command line name the output with --lsc-out, or allow replacing "
                 "with --lsc-overwrite)";
        return false;
      }
    }
  }
  return true;
}

bool CheckBuffersForScene(const LightGroupImage &b, const SceneDescription &scene, const CommandLine &cl,
                          std::string *error) {
  auto size = [](int w, int h) { return std::to_string(w) + "x" + std::to_string(h); };
  int w = scene.film.params.GetInt("xresolution", 1280), h = scene.film.params.GetInt("yresolution", 720);
  if (cl.quick) w = std::max(1, w / 4), h = std::max(1, h / 4);  // as the scene builder
  if (b.fullWidth > 0 && b.fullHeight > 0 && (b.fullWidth != w || b.fullHeight != h)) {
    *error = cl.lscBuffers + ": the buffers are a " + size(b.fullWidth, b.fullHeight) + " render, the scene's film is " +
             size(w, h) + (cl.quick ? " (with --quick)" : "") +
             ": buffers of another resolution, or of another scene";
    return false;
  }
  // Sums in double: a 4K film's totals lose nothing that matters here.
  const size_t n = size_t(b.NumPixels());
  for (int half = 0; half < b.NumHalves(); ++half) {
    const std::string where = b.NumHalves() > 1 ? " in half " + std::to_string(half) : "";
    double weight = 0;
    for (size_t p = 0; p < n; ++p) weight += double(b.Weight(half)[p]);
    if (weight < 0) {
      *error = cl.lscBuffers + ": the filter weights" + where + " sum to " + std::to_string(weight) +
               " < 0: no render gives that (were the values negated?)";
      return false;
    }
    for (int g = 0; g < b.NumGroups(); ++g) {
      double total[3] = {0, 0, 0};
      const float *sum = b.Sum(half, g);
      for (size_t p = 0; p < n; ++p)
        for (int c = 0; c < 3; ++c) total[c] += double(sum[3 * p + c]);
      for (int c = 0; c < 3; ++c)
        if (total[c] < 0) {
          *error = cl.lscBuffers + ": light group '" + b.Groups()[size_t(g)].name + "' has a negative " + "RGB"[c] +
                   " total" + where + " (" + std::to_string(total[c]) +
                   "): light is never negative (were the values negated?)";
          return false;
        }
    }
  }
  return true;
}

void PrintRenderStats(const RenderStats &stats, double wallSeconds) {
  double raysPerSecond = stats.seconds > 0 ? double(stats.rays) / stats.seconds : 0;
  std::fprintf(stderr,
               "lsc-pbrt stats: wall %.3f s, build %.3f s, render %.3f s, samples/s %.4g, rays/s %.4g, "
               "rays %lld, peak RSS %.1f MB\n",
               wallSeconds, stats.buildSeconds, stats.seconds, stats.samplesPerSecond, raysPerSecond,
               static_cast<long long>(stats.rays), double(stats.peakRSSBytes) / (1024.0 * 1024.0));
  if (stats.filmWidth > 0) std::fprintf(stderr, "lsc-pbrt %s\n", FilmMemoryReport(stats).c_str());
}

}  // namespace lsc
