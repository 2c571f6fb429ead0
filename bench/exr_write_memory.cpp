// Peak extra memory and time of writing / reading a light-group EXR.
//   bench_exr_write_memory [groups=100] [width=1920] [height=1080] [halves=1] [compression=zips]
// Prints the film's own size and the peak resident memory added by
// WriteLightGroupExr and ReadLightGroupExr (Linux: VmHWM reset through
// /proc/self/clear_refs).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

#include "image/light_group_exr.h"

namespace {

long StatusKiB(const char *key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::atol(line.c_str() + std::string(key).size());
  return -1;
}

void ResetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }

}  // namespace

int main(int argc, char **argv) {
  int groups = argc > 1 ? std::atoi(argv[1]) : 100;
  int w = argc > 2 ? std::atoi(argv[2]) : 1920, h = argc > 3 ? std::atoi(argv[3]) : 1080;
  int halves = argc > 4 ? std::atoi(argv[4]) : 1;
  std::string compression = argc > 5 ? argv[5] : lsc::ExrWriteOptions().compression;
  std::vector<lsc::LightGroup> g(static_cast<size_t>(groups));
  for (int i = 0; i < groups; ++i) g[size_t(i)] = {"light" + std::to_string(i), {i}};
  lsc::LightGroupImage img(w, h, g, halves);
  for (int hf = 0; hf < halves; ++hf) {
    for (int p = 0; p < img.NumPixels(); ++p) img.Weight(hf)[p] = 4.f;
    for (int gi = 0; gi < groups; ++gi) {
      float *s = img.Sum(hf, gi);
      for (size_t i = 0; i < size_t(img.NumPixels()) * 3; ++i) s[i] = float((i * 2654435761u + size_t(gi)) % 1000) * 0.01f;
    }
  }
  img.samplesPerPixel = 8;
  std::string path = "/tmp/lsc_bench_exr_" + std::to_string(getpid()) + ".exr";
  std::printf("film: %d groups x %dx%d x %d halves = %.1f MiB\n", groups, w, h, halves, double(img.MemoryBytes()) / (1 << 20));

  ResetPeak();
  long before = StatusKiB("VmRSS:");
  auto t0 = std::chrono::steady_clock::now();
  std::string err;
  lsc::ExrWriteOptions opt;
  opt.compression = compression;
  if (!lsc::WriteLightGroupExr(path, img, &err, opt)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  double tw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  long peak = StatusKiB("VmHWM:");
  std::printf("write: %.2f s, peak extra %.1f MiB, file %.1f MiB\n", tw, double(peak - before) / 1024,
              double(std::ifstream(path, std::ios::ate | std::ios::binary).tellg()) / (1 << 20));

  img = lsc::LightGroupImage();  // free the film
  ResetPeak();
  before = StatusKiB("VmRSS:");
  t0 = std::chrono::steady_clock::now();
  lsc::LightGroupImage back;
  if (!lsc::ReadLightGroupExr(path, &back, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  double tr = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  peak = StatusKiB("VmHWM:");
  std::printf("read: %.2f s, peak %.1f MiB for a %.1f MiB image (extra %.1f MiB)\n", tr, double(peak - before) / 1024,
              double(back.MemoryBytes()) / (1 << 20), double(peak - before) / 1024 - double(back.MemoryBytes()) / (1 << 20));
  std::remove(path.c_str());
  return 0;
}
