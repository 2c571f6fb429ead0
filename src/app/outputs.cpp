#include "app/outputs.h"

#include <cstdio>

#include "image/image_io.h"
#include "image/light_group_exr.h"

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

bool WriteRenderOutput(const std::string &path, const LightGroupImage &image, const CommandLine &cl,
                       std::string *error) {
  if (EndsWith(path, ".exr")) {
    ExrWriteOptions eo;
    eo.writeGroups = cl.lightGroups;
    return WriteLightGroupExr(path, image, error, eo);
  }
  Image beauty(image.Width(), image.Height(), 3);
  beauty.pixels = image.Combine();
  beauty.fullWidth = image.fullWidth;
  beauty.fullHeight = image.fullHeight;
  beauty.originX = image.originX;
  beauty.originY = image.originY;
  return WriteImage(path, beauty, error);
}

void PrintRenderStats(const RenderStats &stats, double wallSeconds) {
  double raysPerSecond = stats.seconds > 0 ? double(stats.rays) / stats.seconds : 0;
  std::fprintf(stderr,
               "lsc-pbrt stats: wall %.3f s, build %.3f s, render %.3f s, samples/s %.4g, rays/s %.4g, "
               "rays %lld, peak RSS %.1f MB\n",
               wallSeconds, stats.buildSeconds, stats.seconds, stats.samplesPerSecond, raysPerSecond,
               static_cast<long long>(stats.rays), double(stats.peakRSSBytes) / (1024.0 * 1024.0));
}

}  // namespace lsc
