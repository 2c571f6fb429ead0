#include "app/outputs.h"

#include <cstdio>

#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "parser/scene_hash.h"

namespace lsc {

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
  if (!stats.renderable)  // no camera, sampler or integrator: rendering anyway is no option
    return "nothing rendered: the scene has " + std::to_string(stats.errors) + " error" + (stats.errors == 1 ? "" : "s") +
           " (listed above)";
  return "nothing rendered: the scene has " + std::to_string(stats.errors) + " error" + (stats.errors == 1 ? "" : "s") +
         " (listed above; --permissive renders anyway, as pbrt-v3 does)";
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
