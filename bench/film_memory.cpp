// Peak memory and wall time of a render whose film is large: a synthetic
// scene with many point lights (each its own light group) at full HD, few
// spp, rendered by lsc-pbrt with and without a film memory budget.
//   bench_film_memory [lights=100] [width=1920] [height=1080] [spp=1] [threads=2] [budgets MiB...]
// Default budgets: 0 (unlimited: the whole film), 1024 (the default), 256, 64.
// Each case runs lsc-pbrt (next to this program) in a child process writing
// a light-group EXR to /tmp; peak RSS is the child's (wait4 ru_maxrss), so
// cases do not see each other's peaks. Also checks that every banded EXR
// holds the same pixels as the unbanded one (bit for bit).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "image/light_group_exr.h"

namespace fs = std::filesystem;

namespace {

std::string SceneText(int lights, int w, int h, int spp) {
  std::string s = "LookAt 0 6 -9  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [50]\n";
  s += "Sampler \"halton\" \"integer pixelsamples\" [" + std::to_string(spp) + "]\n";
  s += "Film \"image\" \"integer xresolution\" [" + std::to_string(w) + "] \"integer yresolution\" [" +
       std::to_string(h) + "]\nIntegrator \"path\" \"integer maxdepth\" [2]\nWorldBegin\n";
  int side = 1;
  while (side * side < lights) ++side;
  for (int i = 0; i < lights; ++i) {  // a grid of small coloured point lights over the floor
    float x = -8 + 16.f * float(i % side + 0.5f) / float(side), z = -8 + 16.f * float(i / side + 0.5f) / float(side);
    char b[200];
    std::snprintf(b, sizeof b, "LightSource \"point\" \"point from\" [%g 1.5 %g] \"rgb I\" [%g %g %g]\n", x, z,
                  0.5 + (i % 3 == 0), 0.5 + (i % 3 == 1), 0.5 + (i % 3 == 2));
    s += b;
  }
  s += "Material \"matte\" \"rgb Kd\" [0.6 0.6 0.6]\n"
       "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point P\" [-20 0 -20  20 0 -20  20 0 20  -20 0 20]\n"
       "Material \"plastic\" \"rgb Kd\" [0.3 0.3 0.6]\n"
       "AttributeBegin Translate -2 1 0 Shape \"sphere\" \"float radius\" [1] AttributeEnd\n"
       "AttributeBegin Translate 2.5 0.7 1 Shape \"sphere\" \"float radius\" [0.7] AttributeEnd\n"
       "WorldEnd\n";
  return s;
}

struct Result {
  double seconds = 0;
  double peakMiB = 0;
  int status = -1;
  std::string filmLine;
};

Result RunChild(const std::vector<std::string> &args, const std::string &log) {
  Result r;
  auto t0 = std::chrono::steady_clock::now();
  pid_t pid = fork();
  if (pid == 0) {
    FILE *f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    std::vector<char *> argv;
    for (const std::string &a : args) argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peakMiB = double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("lsc-pbrt film:", 0) == 0) r.filmLine = line;
  return r;
}

}  // namespace

int main(int argc, char **argv) {
  int lights = argc > 1 ? std::atoi(argv[1]) : 100;
  int w = argc > 2 ? std::atoi(argv[2]) : 1920, h = argc > 3 ? std::atoi(argv[3]) : 1080;
  int spp = argc > 4 ? std::atoi(argv[4]) : 1, threads = argc > 5 ? std::atoi(argv[5]) : 2;
  std::vector<long> budgets;
  for (int i = 6; i < argc; ++i) budgets.push_back(std::atol(argv[i]));
  if (budgets.empty()) budgets = {0, 1024, 256, 64};

  const fs::path exe = fs::canonical("/proc/self/exe").parent_path() / "lsc-pbrt";
  if (!fs::exists(exe)) {
    std::fprintf(stderr, "%s not found (build the lsc-pbrt target)\n", exe.c_str());
    return 1;
  }
  const fs::path dir = fs::temp_directory_path() / ("lsc_bench_film_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path scene = dir / "lights.pbrt";
  std::ofstream(scene) << SceneText(lights, w, h, spp);
  std::printf("scene: %d point lights (one group each), %dx%d, %d spp, %d threads; lsc-pbrt -> EXR (zips)\n", lights,
              w, h, spp, threads);
  std::printf("%-12s %9s %13s  %s\n", "budget", "wall s", "peak RSS MiB", "film");
  std::string reference;
  int failures = 0;
  for (long b : budgets) {
    const std::string out = (dir / ("out_" + std::to_string(b) + ".exr")).string();
    Result r = RunChild({exe.string(), "--nthreads", std::to_string(threads), "--film-memory", std::to_string(b),
                         "--outfile", out, scene.string()},
                        (dir / "log.txt").string());
    std::string film = r.filmLine.empty() ? "(no film line)" : r.filmLine.substr(std::strlen("lsc-pbrt film: "));
    std::printf("%-12s %9.2f %13.1f  %s\n", (b == 0 ? std::string("unlimited") : std::to_string(b) + " MiB").c_str(),
                r.seconds, r.peakMiB, film.c_str());
    std::fflush(stdout);
    if (r.status != 0) {
      std::printf("  lsc-pbrt failed (exit %d), see %s\n", r.status, (dir / "log.txt").c_str());
      ++failures;
      continue;
    }
    if (reference.empty()) {
      reference = out;
      continue;
    }
    lsc::LightGroupImage a, c;
    std::string err;
    if (!lsc::ReadLightGroupExr(reference, &a, &err) || !lsc::ReadLightGroupExr(out, &c, &err)) {
      std::printf("  cannot read back: %s\n", err.c_str());
      ++failures;
      continue;
    }
    bool same = a.NumGroups() == c.NumGroups() && a.NumPixels() == c.NumPixels();
    for (int g = 0; same && g < a.NumGroups(); ++g)
      same = std::memcmp(a.Sum(0, g), c.Sum(0, g), sizeof(float) * 3 * size_t(a.NumPixels())) == 0;
    std::printf("  pixels identical to the first case: %s\n", same ? "yes" : "NO");
    failures += !same;
    fs::remove(out);
  }
  fs::remove_all(dir);
  return failures ? 1 : 0;
}
