// Shared pieces of the thesis benchmarks (bench/table1.cpp, bench/lsc_thesis.cpp,
// bench/speedup.cpp): flags, scene edits in memory, equal-time renders, the
// image metrics, CSV and gnuplot output.
//
// Equal time on a shared machine. These benchmarks run on a 2-core machine
// that other jobs load heavily, so wall time per render varies by 2-5x from
// one minute to the next. What a render actually got is the CPU time of this
// process (user + system, all threads). A budget of T seconds "at N threads"
// is therefore N*T CPU seconds of the render phase (scene build excluded: the
// build is the same geometry for both variants and is not what the lights
// cost). The render phase's CPU time is the Render() call's CPU time split by
// the wall-clock ratio of its phases (RenderStats: buildSeconds vs seconds).
// Pilot renders measure the fixed and the per-sample cost (RenderForCpuBudget);
// the real render takes the spp that fills the budget. Both times are printed
// so that a reader can see how close to equal they came.
#pragma once
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "image/image_io.h"
#include "image/light_group_exr.h"
#include "integrator/integrator.h"
#include "parser/parser.h"
#include "lsc/light_source_cleaner.h"
#include "render/render.h"

namespace lsc::bench {

namespace fs = std::filesystem;

inline std::string Fmt(const char *f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---------------------------------------------------------------- flags

// "--name value" pairs; every flag a benchmark knows is declared with its
// default and help text, anything else is an error.
class Flags {
 public:
  Flags(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}
  void Declare(const std::string &name, const std::string &def, const std::string &help) {
    values_[name] = def;
    order_.push_back({name, help});
  }
  // Returns false (after printing usage or the error) when the program should exit.
  bool Parse(int argc, char **argv, int *exitCode) {
    for (int i = 1; i < argc; ++i) {
      std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        Usage(stdout);
        *exitCode = 0;
        return false;
      }
      if (a.rfind("--", 0) != 0 || !values_.count(a.substr(2))) {
        std::fprintf(stderr, "%s: error: unknown argument \"%s\"\n", program_.c_str(), a.c_str());
        Usage(stderr);
        *exitCode = 2;
        return false;
      }
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: error: %s needs a value\n", program_.c_str(), a.c_str());
        *exitCode = 2;
        return false;
      }
      values_[a.substr(2)] = argv[++i];
    }
    return true;
  }
  std::string Str(const std::string &n) const { return values_.at(n); }
  double Num(const std::string &n) const {
    const std::string &v = values_.at(n);
    char *end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(d))
      throw std::invalid_argument("--" + n + " expects a number, got \"" + v + "\"");
    return d;
  }
  int Int(const std::string &n) const { return int(std::lround(Num(n))); }
  std::vector<std::string> List(const std::string &n) const {
    std::vector<std::string> out;
    std::stringstream ss(values_.at(n));
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) out.push_back(item);
    return out;
  }
  void Usage(FILE *f) const {
    std::fprintf(f, "%s\n\nusage: %s [--flag value ...]\n", summary_.c_str(), program_.c_str());
    for (const auto &[name, help] : order_)
      std::fprintf(f, "  --%-16s %s (default: %s)\n", name.c_str(), help.c_str(), values_.at(name).c_str());
  }

 private:
  std::string program_, summary_;
  std::map<std::string, std::string> values_;
  std::vector<std::pair<std::string, std::string>> order_;
};

// ---------------------------------------------------------------- machine / paths

// The repository root: bench/ is one level below it (CMake compiles this
// file by absolute path, so __FILE__ names it).
inline fs::path RepoRoot() {
  if (const char *r = std::getenv("LSC_ROOT")) return r;
  fs::path p = fs::path(__FILE__).parent_path().parent_path();
  // With ccache (scripts/build.sh) __FILE__ is relative to the build
  // directory, where the executable lives.
  std::error_code ec;
  if (p.is_relative())
    if (fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec) p = (exe.parent_path() / p).lexically_normal();
  return p;
}

inline double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline std::string ReadCommand(const std::string &cmd) {
  std::string out;
  if (FILE *p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

inline std::string LoadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

// One line naming the machine, the date and the commit, for the tables.
inline std::string MachineLine() {
  std::string cpu = ReadCommand("grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'");
  std::string commit = ReadCommand("git -C '" + RepoRoot().string() + "' rev-parse --short HEAD 2>/dev/null");
  std::string dirty = ReadCommand("git -C '" + RepoRoot().string() + "' status --porcelain --untracked-files=no 2>/dev/null | head -1");
  char date[64];
  std::time_t t = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M %Z", std::localtime(&t));
  return std::string(date) + ", " + cpu + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) +
         " cores, load " + LoadAverage() + ", commit " + commit + (dirty.empty() ? "" : " (+ uncommitted work of others)");
}

// ---------------------------------------------------------------- scene edits

inline std::unique_ptr<SceneDescription> LoadScene(const fs::path &file) {
  std::unique_ptr<SceneDescription> s = ParseFiles({file.string()});
  for (const Diagnostic &d : s->diagnostics)
    if (d.severity == Diagnostic::Severity::Error)
      throw std::runtime_error(s->Location(d.span) + ": " + d.message);
  return s;
}

inline Param *FindParam(ParamSet &ps, const std::string &name) {
  for (Param &p : ps.MutableItems())
    if (p.name == name) return &p;
  return nullptr;
}

inline void SetIntParam(ParamSet &ps, const std::string &name, int v) {
  if (Param *p = FindParam(ps, name)) {
    p->type = ParamType::Integer;
    p->typeName = "integer";
    p->numbers = {double(v)};
    return;
  }
  Param p;
  p.type = ParamType::Integer;
  p.typeName = "integer";
  p.name = name;
  p.numbers = {double(v)};
  ps.Add(p);
}

inline void SetStringParam(ParamSet &ps, const std::string &name, const std::string &v) {
  if (Param *p = FindParam(ps, name)) {
    p->type = ParamType::String;
    p->typeName = "string";
    p->strings = {v};
    p->numbers.clear();
    return;
  }
  Param p;
  p.type = ParamType::String;
  p.typeName = "string";
  p.name = name;
  p.strings = {v};
  ps.Add(p);
}

inline int IntParam(const ParamSet &ps, const std::string &name, int def) {
  for (const Param &p : ps.Items())
    if (p.name == name && !p.numbers.empty()) return int(p.numbers[0]);
  return def;
}

// Film resolution times `scale` (the benchmarks' size knob; the aspect is kept).
inline void ScaleResolution(SceneDescription *s, double scale) {
  if (scale == 1) return;
  int w = IntParam(s->film.params, "xresolution", 1280), h = IntParam(s->film.params, "yresolution", 720);
  SetIntParam(s->film.params, "xresolution", std::max(8, int(std::lround(w * scale))));
  SetIntParam(s->film.params, "yresolution", std::max(8, int(std::lround(h * scale))));
}

inline bool IntegratorAvailable(const std::string &type) {
  return IntegratorRegistry::Instance().Find(type) != nullptr;
}

// Replaces the scene's integrator (keeping its maxdepth) and sets the light
// sampling strategy ("" = the integrator's default).
inline void SetIntegrator(SceneDescription *s, const std::string &type, const std::string &strategy) {
  int maxDepth = IntParam(s->integrator.params, "maxdepth", 5);
  s->integrator.type = type;
  s->integrator.params = ParamSet();
  SetIntParam(s->integrator.params, "maxdepth", maxDepth);
  if (!strategy.empty() && type != "mlt") SetStringParam(s->integrator.params, "lightsamplestrategy", strategy);
}

// ---------------------------------------------------------------- renders

struct TimedRender {
  LightGroupImage image;
  int spp = 0;                 // samples per pixel (MLT: mutations per pixel)
  double wall = 0, cpu = 0;    // whole Render() call
  double renderWall = 0;       // render phase (RenderStats::seconds - buildSeconds)
  double renderCpu = 0;        // render phase, CPU (see the top of this file)
  double samplesPerSecond = 0;
  int warnings = 0, errors = 0;
  double calibrationCpu = 0;   // RenderForCpuBudget: pilots (and a rejected render)
};

// One render. MLT takes its sample count from "mutationsperpixel", the
// others from the sampler (RenderOptions::sppOverride).
inline TimedRender RenderScene(const SceneDescription &desc, int spp, uint64_t seed, int threads, bool halves = false) {
  SceneDescription copy = desc;
  RenderOptions ro;
  ro.nThreads = threads;
  ro.seed = seed;
  ro.quiet = true;
  ro.halves = halves;
  if (copy.integrator.type == "mlt") SetIntParam(copy.integrator.params, "mutationsperpixel", spp);
  else ro.sppOverride = spp;
  RenderStats st;
  double c0 = CpuSeconds(), w0 = WallSeconds();
  TimedRender r;
  r.image = Render(copy, ro, &st);
  r.cpu = CpuSeconds() - c0;
  r.wall = WallSeconds() - w0;
  r.spp = spp;
  r.renderWall = std::max(0.0, st.seconds - st.buildSeconds);
  r.renderCpu = st.seconds > 0 ? r.cpu * r.renderWall / st.seconds : r.cpu;
  r.samplesPerSecond = st.samplesPerSecond;
  r.warnings = st.warnings;
  r.errors = st.errors;
  if (r.image.NumPixels() == 0) throw std::runtime_error("render produced no image");
  return r;
}

// The LSC's renderer for benchmarks: two halves, quiet, `threads` threads,
// the request's light scales and samples (0 = the scene's own).
inline LscRenderer BenchLscRenderer(int threads) {
  return [threads](const LscRenderRequest &req) {
    RenderOptions ro;
    ro.nThreads = threads;
    ro.seed = req.seed;
    ro.quiet = true;
    ro.halves = true;
    ro.lightScale = req.lightScales;
    if (req.spp > 0) ro.sppOverride = req.spp;
    RenderStats st;
    LscRender r;
    r.image = Render(*req.scene, ro, &st);
    r.cpuSeconds = st.renderCpuSeconds;
    r.rays = st.rays;
    r.wallSeconds = std::max(0.0, st.seconds - st.buildSeconds);
    return r;
  };
}

// Equal-time render. The render phase costs a fixed part (light
// distributions, e.g. the spatial one's per-voxel tables, film) plus a part
// per sample: pilots at 1 and 4 spp fit cost(n) = a + c n, the render takes
// the n with cost(n) = budget, and when its measured cost misses the budget
// by more than 20 % the fit is redone through it and the render repeated
// once. Pilots and a repeated render are not part of the image; their CPU
// time is reported as calibrationCpu.
inline TimedRender RenderForCpuBudget(const SceneDescription &desc, double cpuBudget, uint64_t seed, int threads,
                                      bool halves = false, int maxSpp = 1 << 16) {
  TimedRender p1 = RenderScene(desc, 1, seed ^ 0x9e3779b97f4a7c15ull, threads, halves);
  TimedRender p4 = RenderScene(desc, 4, seed ^ 0x7f4a7c159e3779b9ull, threads, halves);
  double calib = p1.cpu + p4.cpu;
  auto fit = [](int n0, double t0, int n1, double t1, double *a, double *c) {
    double upper = t1 / n1;  // all of it per sample
    *c = std::clamp((t1 - t0) / double(n1 - n0), 0.1 * upper, upper);
    *a = std::max(0.0, t1 - *c * n1);
  };
  double a = 0, c = 0;
  fit(1, p1.renderCpu, 4, p4.renderCpu, &a, &c);
  int n = std::clamp(int(std::lround((cpuBudget - a) / c)), 1, maxSpp);
  TimedRender r = RenderScene(desc, n, seed, threads, halves);
  if (n > 8 && (r.renderCpu > 1.2 * cpuBudget || r.renderCpu < 0.8 * cpuBudget)) {
    fit(4, p4.renderCpu, n, r.renderCpu, &a, &c);
    int n2 = std::clamp(int(std::lround((cpuBudget - a) / c)), 1, maxSpp);
    if (n2 != n) {
      calib += r.cpu;
      r = RenderScene(desc, n2, seed, threads, halves);
    }
  }
  r.calibrationCpu = calib;
  return r;
}

// ---------------------------------------------------------------- metrics

// 8-bit sRGB exactly as lsc-pbrt writes a PNG (image_io.h WriteImage: sRGB
// curve, then clamp(255 v + 0.5)), at exposure 1.
inline std::vector<uint8_t> ToSrgb8(const std::vector<float> &rgb) {
  std::vector<uint8_t> out(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    float v = std::isfinite(rgb[i]) ? LinearToSrgb(rgb[i]) : 0.f;
    out[i] = uint8_t(std::clamp(int(std::floor(255.f * v + 0.5f)), 0, 255));
  }
  return out;
}

// ImageMagick's `compare -metric RMSE a.png b.png` on 8-bit RGB images without
// alpha: it prints "Q (r)" where r = sqrt( sum_pixels sum_{c in R,G,B}
// ((a_c - b_c) / 255)^2 / (3 * pixels) ) and Q = r * QuantumRange (65535 for
// the usual Q16 build). This returns r, the value in parentheses.
inline double ImageMagickRmse(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double d = (double(a[i]) - double(b[i])) / 255.0;
    s += d * d;
  }
  return a.empty() ? 0 : std::sqrt(s / double(a.size()));
}

// relMSE on HDR linear RGB, as refs/README.md and bench_relmse:
// mean over pixels and channels of (x - r)^2 / (r^2 + 1e-2).
inline double RelMse(const std::vector<float> &x, const std::vector<float> &r) {
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double d = double(x[i]) - double(r[i]);
    s += d * d / (double(r[i]) * double(r[i]) + 1e-2);
  }
  return x.empty() ? 0 : s / double(x.size());
}

struct ErrorPair {
  double rmse8 = 0, relMse = 0;
};
inline ErrorPair Errors(const std::vector<float> &img, const std::vector<float> &ref) {
  return {ImageMagickRmse(ToSrgb8(img), ToSrgb8(ref)), RelMse(img, ref)};
}

// The beauty of the groups whose lights all satisfy keep(light index).
template <class Keep>
std::vector<float> CombineLights(const LightGroupImage &img, Keep keep, int half = -1) {
  std::vector<float> s(size_t(img.NumGroups()), 0.f);
  for (int g = 0; g < img.NumGroups(); ++g) {
    const auto &lights = img.Groups()[size_t(g)].lights;
    bool all = !lights.empty();
    for (int l : lights) all = all && keep(l);
    s[size_t(g)] = all ? 1.f : 0.f;
  }
  return img.Combine(s, half);
}

inline bool WritePng(const fs::path &path, int w, int h, const std::vector<float> &rgb) {
  Image im(w, h, 3);
  im.pixels = rgb;
  std::string err;
  return WriteImage(path.string(), im, &err);
}

// ---------------------------------------------------------------- ground truth cache

// A long render kept under bench/results/gt/ so that benchmarks (and re-runs)
// share it. `key` names everything the image depends on; a file whose key
// differs is rendered again.
inline LightGroupImage GroundTruth(const SceneDescription &desc, const std::string &name, const std::string &key,
                                   double cpuBudget, int threads, uint64_t seed, double *cpuSpent, bool *cached) {
  fs::path dir = RepoRoot() / "bench/results/gt";
  fs::create_directories(dir);
  fs::path exr = dir / (name + ".exr"), keyFile = dir / (name + ".key");
  *cached = false;
  *cpuSpent = 0;
  {
    std::ifstream k(keyFile);
    std::string have((std::istreambuf_iterator<char>(k)), std::istreambuf_iterator<char>());
    LightGroupImage img;
    std::string err;
    if (have == key && fs::exists(exr) && ReadLightGroupExr(exr.string(), &img, &err)) {
      *cached = true;
      return img;
    }
  }
  TimedRender r = RenderForCpuBudget(desc, cpuBudget, seed, threads, /*halves=*/true);
  *cpuSpent = r.cpu;
  std::string err;
  if (!WriteLightGroupExr(exr.string(), r.image, &err)) std::fprintf(stderr, "warning: %s\n", err.c_str());
  else std::ofstream(keyFile) << key;
  return std::move(r.image);
}

// The ground truth every benchmark uses for a scene: path tracing, power light
// sampling, the scene's maxdepth, at `cpuBudget` CPU seconds. Name and key are
// shared so that bench_table1 and bench_speedup reuse each other's renders.
inline LightGroupImage SceneGroundTruth(const SceneDescription &scene, const std::string &label, double scale,
                                        double cpuBudget, int threads, uint64_t seed, double *cpuSpent, bool *cached) {
  SceneDescription gt = scene;
  SetIntegrator(&gt, "path", "power");
  std::string key = "gt v1 " + label + " scale " + Fmt("%g", scale) + " cpu " + Fmt("%g", cpuBudget) + " seed " +
                    std::to_string(seed) + " maxdepth " + std::to_string(IntParam(gt.integrator.params, "maxdepth", 5)) +
                    " path power";
  return GroundTruth(gt, label + "_x" + Fmt("%g", scale) + "_cpu" + Fmt("%g", cpuBudget), key, cpuBudget, threads, seed, cpuSpent, cached);
}

// ---------------------------------------------------------------- equal-time comparisons

// The flags of a benchmark that renders variants of scenes for the same CPU
// budget against a ground truth (bench_table1, bench_speedup), declared in
// this order after the benchmark's own.
inline void DeclareEqualTimeFlags(Flags *flags, const std::string &resScaleHelp, const std::string &seedHelp,
                                  const std::string &resultsDir) {
  flags->Declare("time", "1.5", "equal render time per image, seconds at --nthreads (= time*nthreads CPU s)");
  flags->Declare("gt-time", "20", "ground-truth render time, seconds at --nthreads");
  flags->Declare("nthreads", "2", "render threads");
  flags->Declare("res-scale", "0.5", resScaleHelp);
  flags->Declare("seed", "1", seedHelp);
  flags->Declare("run-fallbacks", "0", "1: also run integrators lsc lacks (they fall back to path)");
  flags->Declare("out", (RepoRoot() / "bench/results" / resultsDir).string(), "output folder");
}

// Those flags' values; the output folder is created.
struct EqualTimeSetup {
  explicit EqualTimeSetup(const Flags &flags)
      : threads(flags.Int("nthreads")), seconds(flags.Num("time")), budget(seconds * threads),
        gtBudget(flags.Num("gt-time") * threads), scale(flags.Num("res-scale")), seed(uint64_t(flags.Int("seed"))),
        runFallbacks(flags.Int("run-fallbacks") != 0), out(flags.Str("out")), t0(WallSeconds()) {
    fs::create_directories(out);
  }
  int threads;
  double seconds;          // --time, per image at `threads`
  double budget;           // CPU seconds per image
  double gtBudget;         // CPU seconds of a ground truth
  double scale;            // film resolution scale
  uint64_t seed;
  bool runFallbacks;
  fs::path out;
  double t0;               // wall clock at the start
};

// Remembers an integrator this build lacks (Integrator "x" falls back to
// path); true when it is available.
inline bool CheckIntegrator(const std::string &type, std::vector<std::string> *fallbacks) {
  if (IntegratorAvailable(type)) return true;
  if (std::find(fallbacks->begin(), fallbacks->end(), type) == fallbacks->end()) fallbacks->push_back(type);
  return false;
}

// Two variants of a scene rendered with the same integrator for the same
// CPU budget, each compared with its ground truth and written as a PNG.
struct EqualTimePair {
  TimedRender a, b;
  ErrorPair eA, eB;
};
inline EqualTimePair RenderPairForCpuBudget(SceneDescription a, SceneDescription b, const std::string &integrator,
                                            const std::string &strategy, const EqualTimeSetup &setup,
                                            const std::vector<float> &refA, const std::vector<float> &refB,
                                            const fs::path &pngA, const fs::path &pngB) {
  SetIntegrator(&a, integrator, strategy);
  SetIntegrator(&b, integrator, strategy);
  EqualTimePair p;
  p.a = RenderForCpuBudget(a, setup.budget, setup.seed, setup.threads);
  p.b = RenderForCpuBudget(b, setup.budget, setup.seed, setup.threads);
  std::vector<float> imgA = p.a.image.Combine(), imgB = p.b.image.Combine();
  p.eA = Errors(imgA, refA);
  p.eB = Errors(imgB, refB);
  WritePng(pngA, p.a.image.Width(), p.a.image.Height(), imgA);
  WritePng(pngB, p.b.image.Width(), p.b.image.Height(), imgB);
  return p;
}

// The closing note on integrators that fell back to path.
// `what`: what its rows or cells are (path renders, or skipped).
inline void PrintFallbacks(const std::vector<std::string> &fallbacks, const char *rows, const char *what) {
  for (const std::string &f : fallbacks)
    std::printf("note: %s is not in this build (Integrator \"%s\" falls back to path with a warning); its %s are "
                "%s\n",
                f.c_str(), f.c_str(), rows, what);
}

// ---------------------------------------------------------------- output

class Csv {
 public:
  explicit Csv(const fs::path &p) : f_(p) {}
  void Row(const std::vector<std::string> &cells) {
    for (size_t i = 0; i < cells.size(); ++i) f_ << (i ? "," : "") << cells[i];
    f_ << "\n";
    f_.flush();
  }

 private:
  std::ofstream f_;
};

inline bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// Runs a gnuplot script; prints where the PNG is, or why there is none.
inline void Plot(const fs::path &script, const fs::path &png) {
  if (!HaveGnuplot()) {
    std::printf("plot: gnuplot not found (LSC_WITH_BENCH=1 scripts/install-deps.sh installs it); script left at %s\n",
                script.c_str());
    return;
  }
  std::string cmd = "gnuplot '" + script.string() + "' 2>'" + script.string() + ".log'";
  if (std::system(cmd.c_str()) == 0 && fs::exists(png)) std::printf("plot: %s\n", png.c_str());
  else std::printf("plot: gnuplot failed, see %s.log\n", script.c_str());
}

}  // namespace lsc::bench
