// The lsc_truth / bench_truth command line (truth_cli.h): the LSC tested
// against the truth (tests/lsc_truth/README.md).
//
// For each scene: the per-light ground truth (rendered once, cached), the
// exact optimum on it, then `lsc-pbrt --lsc --seed S --lsc-out DIR/out.pbrt
// [flags] scene.pbrt` for every seed and run configuration, each answer judged
// on the ground truth. Prints one table per scene and configuration and writes
// <work>/results/<scene>.tsv; `--summary 1` reads those files and asserts the
// overall coverage. Exit 0: pass; 1: a coverage or optimum assertion failed or
// a run errored; 77: only scenes listed in --known-failing failed (ctest shows
// them as skipped, with the reason in the output); 2: bad arguments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "truth_cli.h"
#include "truth_harness.h"

namespace lsc::truth {

namespace {

#ifndef LSC_TRUTH_SCENES
#define LSC_TRUTH_SCENES "tests/lsc_truth/scenes"
#endif
#ifndef LSC_PBRT_EXE
#define LSC_PBRT_EXE "lsc-pbrt"
#endif

// The scenes and their ground-truth sample counts per light group (one render
// per group, truth_harness.h; chosen so that the ground truth's noise is small
// against the bounds within the CI budget; README.md gives the figures).
struct SceneInfo {
  const char *name;
  int gtSpp;
};
const SceneInfo kScenes[] = {{"twins", 128},   {"hidden", 128},   {"offscreen", 512},
                             {"dimfill", 128}, {"areagrid", 128}, {"caustic", 128}};

struct Args {
  std::vector<std::string> scenes;
  fs::path scenesDir = LSC_TRUTH_SCENES, work = "lsc_truth", exe = LSC_PBRT_EXE;
  std::vector<uint64_t> seeds;
  struct Config {
    std::string name, flags;
    std::vector<uint64_t> seeds;  // the configuration's own (name@seeds=flags) or --seeds
  };
  std::vector<Config> configs;
  std::map<std::string, int> gtSpp;
  int gtSppAll = 0;
  uint64_t gtSeed = 7;
  int threads = 0, lscThreads = 0;
  bool gtPerGroup = true, noiseReport = false;
  std::string gtSampler = "sobol";
  std::string compare;  // an image of the scene to compare with its ground truth
  std::string answer;   // group scales ("2,0,0,..." or "repeat:2,0,0") to judge on the ground truth
  double minRate = 0.95, sceneMinRate = 0.9;
  std::vector<std::string> knownFailing;
  int optimumMargin = -1;
  // The configurations the margin applies to: the fewest-lights objective
  // (the time objective may keep more lights when that renders faster).
  std::vector<std::string> optimumConfigs = {"lights"};
  bool summary = false, optimum = true, quiet = false, table = false;
};

std::vector<std::string> Split(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

bool Contains(const std::vector<std::string> &v, const std::string &x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// "1-10", "1,3,7", "1-5,9".
std::vector<uint64_t> ParseSeeds(const std::string &s) {
  std::vector<uint64_t> out;
  if (s == "none") return out;
  for (const std::string &part : Split(s, ',')) {
    size_t dash = part.find('-');
    uint64_t a = std::stoull(part.substr(0, dash)), b = dash == std::string::npos ? a : std::stoull(part.substr(dash + 1));
    for (uint64_t x = a; x <= b; ++x) out.push_back(x);
  }
  return out;
}

const char *kUsage = R"(usage: lsc_truth [options]
  --scenes a,b,...      scenes to run (default: all: twins,hidden,offscreen,dimfill,areagrid,caustic)
  --scenes-dir DIR      where <scene>.pbrt are (default: the source tree's tests/lsc_truth/scenes)
  --work DIR            ground-truth cache, runs and results
  --lsc-pbrt PATH       the lsc-pbrt to test (default: the build's)
  --seeds LIST          LSC seeds, e.g. 1-10 or 1,4,9
  --configs LIST        run configurations "name=flags|name=flags" (e.g. "default=|lights=--lsc-objective lights");
                        "name@1-5=flags" runs that configuration on its own seeds instead of --seeds
                        a configuration whose flags lsc-pbrt does not know is skipped with a message
  --gt-spp N|a=N,...    ground-truth spp for all scenes or per scene (default: the scene table)
  --gt-seed S           ground-truth seed (default 7)
  --gt-per-group 0|1    1: one render per light group, common random numbers (default); 0: one render
  --gt-sampler NAME     the ground truth's sampler (default sobol; "scene": the scene's own)
  --noise-report 0|1    print each group's ground-truth noise and contribution
  --threads N           ground-truth render threads (default 0 = all)
  --lsc-threads N       pass --nthreads N to lsc-pbrt (default: none, as a user)
  --min-rate R          overall coverage required (default 0.95)
  --scene-min-rate R    coverage required per scene and configuration (default 0.9)
  --known-failing LIST  scenes (or "summary") whose coverage failure exits 77 (skipped) instead of 1
  --optimum-margin K    require answers to keep at most optimum + K lights (default -1: print only)
  --optimum-configs L   the configurations --optimum-margin applies to (default: lights)
  --optimum 0|1         compute the exact optimum (default 1)
  --summary 0|1         only read <work>/results/*.tsv and assert the overall coverage
  --quiet 0|1           no per-run lines
  --compare IMAGE       (one scene) compare an image of it, e.g. stock pbrt-v3's render, with its ground truth
  --answer SCALES       (one scene) judge light-group scales on its ground truth: "2,0,0,1" (one per group),
                        or "repeat:2,0,0" (the pattern repeated over the groups), e.g. a scene's known answer
  --table 0|1           after the runs (or with --summary), the full table from the result files
)";

bool ParseArgs(int argc, char **argv, const TruthCliDefaults &d, Args *a) {
  std::string seeds = d.seeds, configs = d.configs;
  a->work = d.work;
  a->table = d.table;
  for (int i = 1; i < argc; ++i) {
    std::string f = argv[i], v;
    if (f == "--help" || f == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (size_t eq = f.find('='); f.rfind("--", 0) == 0 && eq != std::string::npos) {
      v = f.substr(eq + 1);  // --flag=value
      f = f.substr(0, eq);
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "lsc_truth: %s needs a value\n%s", f.c_str(), kUsage);
      return false;
    } else {
      v = argv[++i];
    }
    if (f == "--scenes") a->scenes = v == "all" ? std::vector<std::string>{} : Split(v, ',');
    else if (f == "--scenes-dir") a->scenesDir = v;
    else if (f == "--work") a->work = v;
    else if (f == "--lsc-pbrt") a->exe = v;
    else if (f == "--seeds") seeds = v;
    else if (f == "--configs") configs = v;
    else if (f == "--gt-spp") {
      if (v.find('=') == std::string::npos) a->gtSppAll = std::stoi(v);
      else
        for (const std::string &kv : Split(v, ',')) a->gtSpp[kv.substr(0, kv.find('='))] = std::stoi(kv.substr(kv.find('=') + 1));
    } else if (f == "--gt-seed") a->gtSeed = std::stoull(v);
    else if (f == "--threads") a->threads = std::stoi(v);
    else if (f == "--gt-per-group") a->gtPerGroup = v == "1";
    else if (f == "--gt-sampler") a->gtSampler = v == "scene" ? "" : v;
    else if (f == "--noise-report") a->noiseReport = v == "1";
    else if (f == "--lsc-threads") a->lscThreads = std::stoi(v);
    else if (f == "--min-rate") a->minRate = std::stod(v);
    else if (f == "--scene-min-rate") a->sceneMinRate = std::stod(v);
    else if (f == "--known-failing") a->knownFailing = Split(v, ',');
    else if (f == "--optimum-margin") a->optimumMargin = std::stoi(v);
    else if (f == "--optimum-configs") a->optimumConfigs = Split(v, ',');
    else if (f == "--optimum") a->optimum = v == "1";
    else if (f == "--summary") a->summary = v == "1";
    else if (f == "--quiet") a->quiet = v == "1";
    else if (f == "--table") a->table = v == "1";
    else if (f == "--compare") a->compare = v;
    else if (f == "--answer") a->answer = v;
    else {
      std::fprintf(stderr, "lsc_truth: unknown option %s\n%s", f.c_str(), kUsage);
      return false;
    }
  }
  if (a->scenes.empty())
    for (const SceneInfo &s : kScenes) a->scenes.push_back(s.name);
  a->seeds = ParseSeeds(seeds);
  for (const std::string &c : Split(configs, '|')) {
    const size_t eq = c.find('=');
    Args::Config config{c.substr(0, eq), eq == std::string::npos ? "" : c.substr(eq + 1), a->seeds};
    if (const size_t at = config.name.find('@'); at != std::string::npos) {
      config.seeds = ParseSeeds(config.name.substr(at + 1));
      config.name.resize(at);
    }
    a->configs.push_back(config);
  }
  return true;
}

// The bounds and exposure a configuration's flags give the LSC.
TruthBounds BoundsOf(const std::string &flags) {
  TruthBounds b;
  std::vector<std::string> w = Split(flags, ' ');
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    std::string f = w[i], v = w[i + 1];
    if (f == "--lsc-max-mean-deltae") b.maxMeanDeltaE = std::stod(v);
    else if (f == "--lsc-max-p99-deltae") b.maxP99DeltaE = std::stod(v);
    else if (f == "--lsc-max-rel-l1") b.maxRelL1 = std::stod(v);
    else if (f == "--lsc-exposure") b.exposure = std::stof(v);
  }
  return b;
}

std::string M3(const MetricValues &m) {
  char b[96];
  std::snprintf(b, sizeof b, "%5.2f %5.2f %6.4f", m.meanDeltaE, m.p99DeltaE, m.relL1);
  return b;
}

// One result row of <work>/results/<scene>.tsv (one run).
struct Row {
  std::string scene, config;
  uint64_t seed = 0;
  std::string kind;
  int kept = 0, lights = 0, optimum = -1;
  int holds = 0, uncertain = 0;
  MetricValues truth, noise, estimate, upper;  // estimate, upper: NaN when the report had none
  int spp = -1;                                // the LSC's samples per pixel (report-2), -1 unknown
  double speedup = NAN;                        // its measured speed-up (report-2)
  int rejectedKept = -1, rejectedWouldHold = -1;  // -1: not a rejection with an answer
  double seconds = 0;
};

const char *kRowHeader =
    "scene\tconfig\tseed\tkind\tkept\tlights\toptimum\tholds\tuncertain\ttrue_mean\ttrue_p99\ttrue_relL1"
    "\tnoise_mean\tnoise_p99\tnoise_relL1\test_mean\test_p99\test_relL1\tupper_mean\tupper_p99\tupper_relL1"
    "\trejected_kept\trejected_would_hold\tseconds\tspp\tspeedup";

void WriteRows(const fs::path &p, const std::vector<Row> &rows) {
  fs::create_directories(p.parent_path());
  std::string tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f.precision(6);
    f << kRowHeader << "\n";
    for (const Row &r : rows) {
      f << r.scene << "\t" << r.config << "\t" << r.seed << "\t" << r.kind << "\t" << r.kept << "\t" << r.lights << "\t"
        << r.optimum << "\t" << r.holds << "\t" << r.uncertain;
      for (const MetricValues *m : {&r.truth, &r.noise, &r.estimate, &r.upper})
        f << "\t" << m->meanDeltaE << "\t" << m->p99DeltaE << "\t" << m->relL1;
      f << "\t" << r.rejectedKept << "\t" << r.rejectedWouldHold << "\t" << r.seconds << "\t" << r.spp << "\t"
        << r.speedup << "\n";
    }
  }
  fs::rename(tmp, p);
}

std::vector<Row> ReadRows(const fs::path &p) {
  std::vector<Row> rows;
  std::ifstream f(p);
  std::string line;
  if (!std::getline(f, line) || line != kRowHeader) return rows;  // another version's file: no rows
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, '\t')) c.push_back(x);
    if (c.size() < 26) continue;
    Row r;
    r.scene = c[0];
    r.config = c[1];
    r.seed = std::stoull(c[2]);
    r.kind = c[3];
    r.kept = std::stoi(c[4]);
    r.lights = std::stoi(c[5]);
    r.optimum = std::stoi(c[6]);
    r.holds = std::stoi(c[7]);
    r.uncertain = std::stoi(c[8]);
    size_t k = 9;
    for (MetricValues *m : {&r.truth, &r.noise, &r.estimate, &r.upper}) {
      m->meanDeltaE = std::strtod(c[k++].c_str(), nullptr);
      m->p99DeltaE = std::strtod(c[k++].c_str(), nullptr);
      m->relL1 = std::strtod(c[k++].c_str(), nullptr);
    }
    r.rejectedKept = std::stoi(c[k++]);
    r.rejectedWouldHold = std::stoi(c[k++]);
    r.seconds = std::strtod(c[k++].c_str(), nullptr);
    r.spp = std::stoi(c[k++]);
    r.speedup = std::strtod(c[k++].c_str(), nullptr);
    rows.push_back(r);
  }
  return rows;
}

// Reads <work>/results/<scene>.tsv of every scene, prints the coverage per
// scene and configuration (with --table: the full table) and asserts the
// overall coverage.
int Summary(const Args &a) {
  int total = 0, held = 0;
  std::vector<std::string> below;
  std::printf("LSC against the truth: summary of %s/results\n", a.work.string().c_str());
  if (a.table)
    std::printf("  %-10s %-8s %4s %4s %6s | %4s %7s %4s %3s | %-11s %3s | %-22s | %-22s | %s\n", "scene", "config", "runs",
                "hold", "rate", "answ", "rej(wr)", "orig", "err", "kept min/med/max", "opt",
                "true mean p99 relL1 (avg)", "LSC est. (avg)", "worst true-est p99 relL1");
  else
    std::printf("  %-10s %-10s %5s %5s %7s\n", "scene", "config", "runs", "hold", "rate");
  for (const std::string &s : a.scenes) {
    fs::path p = a.work / "results" / (s + ".tsv");
    if (!fs::exists(p)) {
      std::printf("FAIL: no results for scene %s (%s): run the truth.%s test first\n", s.c_str(), p.string().c_str(), s.c_str());
      return 1;
    }
    std::map<std::string, std::vector<Row>> byConfig;
    for (const Row &r : ReadRows(p)) byConfig[r.config].push_back(r);
    if (byConfig.empty()) {
      std::printf("FAIL: %s holds no runs (was it written by another version, or with --seeds none?)\n",
                  p.string().c_str());
      return 1;
    }
    for (const auto &[config, rows] : byConfig) {
      int n = int(rows.size()), h = 0, answers = 0, rejected = 0, wrong = 0, original = 0, errors = 0, optimum = -1;
      std::vector<int> kept;
      double tm = 0, tp = 0, tr = 0, em = 0, ep = 0, er = 0, worstP99 = -1e9, worstRel = -1e9;
      int withEstimate = 0;
      for (const Row &r : rows) {
        h += r.holds;
        optimum = r.optimum;
        if (r.kind == "error") {
          ++errors;
          continue;
        }
        kept.push_back(r.kept);
        if (r.kind == "rejected") {
          ++rejected;
          wrong += r.rejectedWouldHold == 1;
        } else if (r.kind == "original") {
          ++original;
        } else {
          ++answers;
          tm += r.truth.meanDeltaE, tp += r.truth.p99DeltaE, tr += r.truth.relL1;
          if (std::isfinite(r.estimate.p99DeltaE)) {
            ++withEstimate;
            em += r.estimate.meanDeltaE, ep += r.estimate.p99DeltaE, er += r.estimate.relL1;
            worstP99 = std::max(worstP99, r.truth.p99DeltaE - r.estimate.p99DeltaE);
            worstRel = std::max(worstRel, r.truth.relL1 - r.estimate.relL1);
          }
        }
      }
      std::sort(kept.begin(), kept.end());
      double rate = n ? double(h) / n : 0;
      if (a.table) {
        char k[32] = "-", t[64] = "-", e[64] = "-", w[48] = "-";
        if (!kept.empty()) std::snprintf(k, sizeof k, "%d/%d/%d", kept.front(), kept[kept.size() / 2], kept.back());
        if (answers) std::snprintf(t, sizeof t, "%5.2f %5.2f %6.4f", tm / answers, tp / answers, tr / answers);
        if (withEstimate) {
          std::snprintf(e, sizeof e, "%5.2f %5.2f %6.4f", em / withEstimate, ep / withEstimate, er / withEstimate);
          std::snprintf(w, sizeof w, "%+5.2f %+7.4f", worstP99, worstRel);
        }
        std::printf("  %-10s %-8s %4d %4d %5.1f%% | %4d %3d(%2d) %4d %3d | %-11s %3d | %-22s | %-22s | %s%s\n", s.c_str(),
                    config.c_str(), n, h, 100 * rate, answers, rejected, wrong, original, errors, k, optimum, t, e, w,
                    rate < a.minRate ? "  <-- below" : "");
      } else {
        std::printf("  %-10s %-10s %5d %5d %6.1f%%%s\n", s.c_str(), config.c_str(), n, h, 100 * rate,
                    rate < a.minRate ? "   <-- below the required rate" : "");
      }
      if (rate < a.minRate) below.push_back(s + "/" + config);
      total += n;
      held += h;
    }
  }
  double rate = total ? double(held) / total : 0;
  std::printf("overall: %d of %d runs hold on the ground truth: %.1f%% (required %.0f%%)\n", held, total, 100 * rate,
              100 * a.minRate);
  if (total == 0) {
    std::printf("FAIL: no runs\n");
    return 1;
  }
  if (rate >= a.minRate) return 0;
  std::printf("FAIL: overall coverage %.1f%% < %.0f%%; scenes below it:", 100 * rate, 100 * a.minRate);
  for (const std::string &b : below) std::printf(" %s", b.c_str());
  std::printf("\n");
  if (Contains(a.knownFailing, "summary")) {
    std::printf("KNOWN FAILURE (listed in --known-failing: issue 11 items 1-4 pending): reported as skipped\n");
    return 77;
  }
  return 1;
}

std::string ScaleList(const std::vector<double> &s) {
  std::string out;
  char b[48];
  for (size_t g = 0; g < s.size(); ++g)
    if (s[g] > 0) {
      std::snprintf(b, sizeof b, "%s#%zu:%.3g", out.empty() ? "" : " ", g, s[g]);
      out += b;
    }
  return out.empty() ? "(none)" : out;
}

// The exact optimum, cached beside the ground truth (keyed by it and the bounds).
Optimum CachedOptimum(const GroundTruth &gt, const TruthBounds &b) {
  char key[160];
  std::snprintf(key, sizeof key, "optimum-3 %s %.9g %.9g %.9g %.9g", gt.key.c_str(), b.maxMeanDeltaE, b.maxP99DeltaE,
                b.maxRelL1, double(b.exposure));
  fs::path p = gt.exrPath;
  std::string ext = ".";  // appended, not "." + ...: g++ 12 -O3 warns falsely on that (GCC bug 105329)
  ext += HashHex(key);
  ext += ".optimum";
  p.replace_extension(ext);
  Optimum o;
  {
    std::ifstream f(p);
    std::string k;
    if (f && std::getline(f, k) && k == key) {
      size_t n = 0;
      f >> o.fewest >> o.feasibleAtFewest >> o.subsets >> o.searched >> o.seconds >> o.nearestBelowRatio >> n;
      o.scales.resize(n);
      for (double &x : o.scales) f >> x;
      size_t nb = 0;
      f >> nb;
      o.nearestBelowScales.resize(nb);
      for (double &x : o.nearestBelowScales) f >> x;
      if (f && int(n) == gt.NumGroups()) {
        o.metrics = EvaluateAnswer(gt, o.scales, b.exposure).truth;
        return o;
      }
    }
  }
  o = FindOptimum(gt, b);
  std::string tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f.precision(17);
    f << key << "\n" << o.fewest << " " << o.feasibleAtFewest << " " << o.subsets << " " << o.searched << " " << o.seconds
      << " " << o.nearestBelowRatio << " " << o.scales.size() << "\n";
    for (double x : o.scales) f << x << " ";
    f << "\n" << o.nearestBelowScales.size() << "\n";
    for (double x : o.nearestBelowScales) f << x << " ";
    f << "\n";
  }
  fs::rename(tmp, p);
  return o;
}

// Runs one scene; returns 0 / 1 / 77 as main().
int RunScene(const Args &a, const std::string &name) {
  fs::path scene = a.scenesDir / (name + ".pbrt");
  if (!fs::exists(scene)) {
    std::printf("FAIL: scene %s not found at %s\n", name.c_str(), scene.string().c_str());
    return 1;
  }
  int spp = a.gtSppAll;
  if (a.gtSpp.count(name)) spp = a.gtSpp.at(name);
  if (spp <= 0)
    for (const SceneInfo &s : kScenes)
      if (name == s.name) spp = s.gtSpp;
  if (spp <= 0) spp = 4096;
  GroundTruthOptions go;
  go.spp = spp;
  go.seed = a.gtSeed;
  go.threads = a.threads;
  go.cacheDir = a.work / "gt";
  go.perGroup = a.gtPerGroup;
  go.sampler = a.gtSampler;
  GroundTruth gt = LoadOrRenderGroundTruth(scene, go);
  std::string title = ReadFile(scene);
  title = title.substr(0, title.find('\n'));
  std::printf("== %s  %s\n", name.c_str(), title.c_str());
  std::printf("ground truth: %d spp, seed %llu, %dx%d, %d lights in %d groups, %s (%s)\n", gt.spp,
              (unsigned long long)a.gtSeed, gt.width, gt.height, gt.numLights, gt.NumGroups(),
              gt.fromCache ? "from the cache" : ("rendered in " + std::to_string(gt.renderSeconds) + " s, CPU " + std::to_string(gt.renderCpuSeconds) + " s").c_str(),
              gt.exrPath.string().c_str());

  if (!a.answer.empty()) {
    // A given answer (a scene's known one, or another tool's) judged as the
    // LSC's are: its true change and the ground truth's noise in it.
    const bool repeat = a.answer.rfind("repeat:", 0) == 0;
    std::vector<double> pattern;
    for (const std::string &x : Split(repeat ? a.answer.substr(7) : a.answer, ',')) pattern.push_back(std::stod(x));
    if (pattern.empty() || (!repeat && int(pattern.size()) != gt.NumGroups()))
      throw std::runtime_error("--answer: " + std::to_string(pattern.size()) + " scales for " +
                               std::to_string(gt.NumGroups()) + " light groups");
    std::vector<double> scales(size_t(gt.NumGroups()));
    for (size_t g = 0; g < scales.size(); ++g) scales[g] = pattern[g % pattern.size()];
    int kept = 0;
    for (double x : scales) kept += x != 0;
    TruthBounds bounds = BoundsOf("");
    TrueEvaluation e = EvaluateAnswer(gt, scales, bounds.exposure);
    std::printf("answer %s: %d of %d lights; true %s (%.2fx the bounds), gt noise %s\n", ScaleList(scales).c_str(),
                kept, gt.numLights, M3(e.truth).c_str(), bounds.Ratio(e.truth), M3(e.noise).c_str());
    return 0;
  }

  if (!a.compare.empty()) {
    // Another renderer's image of the scene against the ground truth: the
    // LSC's metrics and relMSE (../shared/refs' formula); the ground truth's
    // own noise beside them.
    Image img;
    std::string error;
    if (!ReadImage(a.compare, &img, &error, false)) throw std::runtime_error(error);
    img = ToRGB(img);
    if (img.width != gt.width || img.height != gt.height) throw std::runtime_error(a.compare + ": not the scene's resolution");
    MetricValues m = EvaluateImages(gt.width, gt.height, gt.target.data(), img.pixels.data());
    double rel = 0;
    for (size_t i = 0; i < gt.target.size(); ++i) {
      double d = double(img.pixels[i]) - gt.target[i];
      rel += d * d / (double(gt.target[i]) * gt.target[i] + 1e-2);
    }
    rel /= double(gt.target.size());
    double sumT = 0, sumI = 0;
    for (size_t i = 0; i < gt.target.size(); ++i) sumT += gt.target[i], sumI += img.pixels[i];
    MetricValues n = GroundTruthImageNoise(gt, 1.f);
    std::printf("compare %s with the ground truth: mean dE %.3f  p99 dE %.3f  relL1 %.5f  relMSE %.6f  mean ratio %.4f"
                "  (ground truth's own noise: %.3f %.3f %.5f)\n",
                a.compare.c_str(), m.meanDeltaE, m.p99DeltaE, m.relL1, rel, sumI / sumT, n.meanDeltaE, n.p99DeltaE, n.relL1);
  }
  if (a.noiseReport) {
    // Each group removed alone: its true change and the ground truth's noise in it.
    std::printf("  group  removed alone: true mean p99 relL1 | gt noise mean p99 relL1\n");
    for (int g = 0; g < gt.NumGroups(); ++g) {
      std::vector<double> s(size_t(gt.NumGroups()), 1.0);
      s[size_t(g)] = 0;
      TrueEvaluation e = EvaluateAnswer(gt, s, 1.f);
      std::printf("  %5d  %s | %s   %s\n", g, M3(e.truth).c_str(), M3(e.noise).c_str(), gt.groupNames[size_t(g)].c_str());
    }
  }
  int status = 0;
  bool anyKnownFailing = false;
  std::vector<Row> rows;
  std::map<std::string, Optimum> optima;  // per bounds: computed (and printed) once per scene
  for (const auto &[config, flags, seeds] : a.configs) {
    TruthBounds bounds = BoundsOf(flags);
    auto runOne = [&](uint64_t seed) {
      LscRunOptions ro;
      ro.exe = a.exe;
      ro.flags = flags;
      ro.threads = a.lscThreads;
      ro.workDir = a.work / "runs" / name / config / ("seed" + std::to_string(seed));
      return RunLsc(scene, seed, ro, gt, bounds);
    };
    // The first run tells whether lsc-pbrt knows the configuration's flags.
    std::vector<LscRun> first;
    if (!seeds.empty()) {
      first.push_back(runOne(seeds[0]));
      const LscRun &r = first[0];
      if (r.kind == LscRun::Kind::Error &&
          (r.message.find("unknown lsc setting") != std::string::npos || r.message.find("unknown option") != std::string::npos)) {
        std::printf("-- SKIPPED configuration %s (%s): lsc-pbrt does not know its flags (%s)\n", config.c_str(),
                    flags.c_str(), r.message.c_str());
        continue;
      }
    }
    char boundsKey[128];
    std::snprintf(boundsKey, sizeof boundsKey, "%.9g %.9g %.9g %.9g", bounds.maxMeanDeltaE, bounds.maxP99DeltaE,
                  bounds.maxRelL1, double(bounds.exposure));
    if (!optima.count(boundsKey)) {
      MetricValues imgNoise = GroundTruthImageNoise(gt, bounds.exposure);
      std::printf("bounds mean dE %.2f, p99 dE %.2f, relL1 %.3f (exposure %g): the ground truth's own noise in its whole "
                  "image ((T_A - T_B)/2): %.3f %.3f %.5f\n",
                  bounds.maxMeanDeltaE, bounds.maxP99DeltaE, bounds.maxRelL1, double(bounds.exposure), imgNoise.meanDeltaE,
                  imgNoise.p99DeltaE, imgNoise.relL1);
      Optimum o;
      if (a.optimum) {
        o = CachedOptimum(gt, bounds);
        TrueEvaluation oe = EvaluateAnswer(gt, o.scales, bounds.exposure);
        std::printf("exact optimum: %d of %d lights (%d subsets of that size feasible; %lld subsets, %lld searched, %.2f s)\n",
                    o.fewest, gt.numLights, o.feasibleAtFewest, (long long)o.subsets, (long long)o.searched, o.seconds);
        std::printf("  one optimum: %s; true %s, gt noise %s\n", ScaleList(o.scales).c_str(), M3(oe.truth).c_str(),
                    M3(oe.noise).c_str());
        if (!o.nearestBelowScales.empty()) {
          TrueEvaluation ne = EvaluateAnswer(gt, o.nearestBelowScales, bounds.exposure);
          std::printf("  nearest with one light fewer: %s; true %s (%.2fx the bounds), gt noise %s\n",
                      ScaleList(o.nearestBelowScales).c_str(), M3(ne.truth).c_str(), o.nearestBelowRatio,
                      M3(ne.noise).c_str());
        }
      }
      optima[boundsKey] = o;
    }
    const Optimum &opt = optima[boundsKey];
    std::printf("-- %s/%s: lsc-pbrt --lsc --seed S --lsc-out DIR/out.pbrt %s %s\n", name.c_str(), config.c_str(),
                flags.c_str(), scene.filename().string().c_str());
    if (!a.quiet)
      std::printf("  seed exit kind      kept | true: mean   p99  relL1 | gt noise: mean p99 relL1 | LSC estimate: mean p99 relL1"
                  " | LSC upper bound     |  spp | holds\n");
    int runs = 0, held = 0, rejected = 0, rejectedWouldHold = 0, errors = 0, overMargin = 0, uncertain = 0;
    std::vector<int> kept;
    double seconds = 0, worstNoiseRatio = 0;
    for (size_t si = 0; si < seeds.size(); ++si) {
      uint64_t seed = seeds[si];
      LscRun r = si == 0 ? first[0] : runOne(seed);
      ++runs;
      seconds += r.seconds;
      held += r.holds;
      uncertain += r.uncertain;
      if (r.kind == LscRun::Kind::Rejected) {
        ++rejected;
        rejectedWouldHold += r.haveRejectedAnswer && r.rejectedWouldHold;
      }
      if (r.kind == LscRun::Kind::Error) ++errors;
      else kept.push_back(r.keptLights);
      if (r.kind == LscRun::Kind::Answer) worstNoiseRatio = std::max(worstNoiseRatio, bounds.Ratio(r.eval.noise));
      if (a.optimumMargin >= 0 && Contains(a.optimumConfigs, config) && opt.fewest >= 0 && r.kind == LscRun::Kind::Answer &&
          r.keptLights > opt.fewest + a.optimumMargin)
        ++overMargin;
      Row row;
      row.scene = name;
      row.config = config;
      row.seed = seed;
      row.kind = KindName(r.kind);
      row.kept = r.keptLights;
      row.lights = gt.numLights;
      row.optimum = opt.fewest;
      row.holds = r.holds;
      row.uncertain = r.uncertain;
      row.truth = r.eval.truth;
      row.noise = r.eval.noise;
      row.estimate.meanDeltaE = row.estimate.p99DeltaE = row.estimate.relL1 = NAN;
      row.upper = row.estimate;
      if (r.haveEstimate) row.estimate = r.estimate;
      if (r.haveUpper) row.upper = r.upper;
      row.spp = r.totalSpp;
      row.speedup = r.measuredSpeedup;
      if (r.haveRejectedAnswer) row.rejectedKept = r.rejectedKept, row.rejectedWouldHold = r.rejectedWouldHold;
      row.seconds = r.seconds;
      rows.push_back(row);
      if (!a.quiet) {
        const char *none = "    -     -      -";
        std::printf("  %4llu %4d %-9s %4d | %s | %s | %s | %s | %4d | %s%s%s\n", (unsigned long long)seed, r.exitCode,
                    KindName(r.kind), r.keptLights, r.kind == LscRun::Kind::Error ? none : M3(r.eval.truth).c_str(),
                    r.kind == LscRun::Kind::Error ? none : M3(r.eval.noise).c_str(),
                    r.haveEstimate ? M3(r.estimate).c_str() : none, r.haveUpper ? M3(r.upper).c_str() : none, r.totalSpp,
                    r.holds ? "yes" : r.uncertain ? "NO (within gt noise)" : "NO", r.message.empty() ? "" : "  ",
                    r.message.c_str());
        if (r.haveRejectedAnswer)
          std::printf("       rejected answer: %d lights, true %s -> %s\n", r.rejectedKept, M3(r.rejectedEval.truth).c_str(),
                      r.rejectedWouldHold ? "would have held (a false rejection)" : "would have broken the bounds (rightly rejected)");
      }
    }
    std::sort(kept.begin(), kept.end());
    double rate = runs ? double(held) / runs : 0;
    std::printf("  %s/%s: %d of %d runs hold on the ground truth (%.0f%%; %d more break a bound only within the ground "
                "truth's noise); rejected %d (%d of them wrongly); errors %d\n",
                name.c_str(), config.c_str(), held, runs, 100 * rate, uncertain, rejected, rejectedWouldHold, errors);
    if (!kept.empty())
      std::printf("  kept lights: min %d, median %d, max %d of %d; exact optimum %d; %.1f s per run; "
                  "largest gt-noise/bound ratio of an answer %.2f\n",
                  kept.front(), kept[kept.size() / 2], kept.back(), gt.numLights, opt.fewest, seconds / std::max(1, runs),
                  worstNoiseRatio);
    bool fail = false;
    if (errors > 0) {
      std::printf("FAIL %s/%s: %d runs ended in an error\n", name.c_str(), config.c_str(), errors);
      status = 1;
    }
    if (rate < a.minRate)
      std::printf("BELOW %s/%s: coverage %.0f%% < %.0f%% (the overall requirement)\n", name.c_str(), config.c_str(), 100 * rate,
                  100 * a.minRate);
    if (rate < a.sceneMinRate) {
      std::printf("FAIL %s/%s: coverage %.0f%% < %.0f%% required per scene\n", name.c_str(), config.c_str(), 100 * rate,
                  100 * a.sceneMinRate);
      fail = true;
    }
    if (overMargin > 0) {
      std::printf("FAIL %s/%s: %d answers keep more than optimum %d + %d lights\n", name.c_str(), config.c_str(), overMargin,
                  opt.fewest, a.optimumMargin);
      fail = true;
    }
    if (fail) {
      if (Contains(a.knownFailing, name)) {
        std::printf("KNOWN FAILURE %s (listed in --known-failing: issue 11 items 1-4 pending)\n", name.c_str());
        anyKnownFailing = true;
      } else {
        status = 1;
      }
    } else if (Contains(a.knownFailing, name) && errors == 0) {
      std::printf("NOTE %s/%s passes: remove %s from the known-failing list\n", name.c_str(), config.c_str(), name.c_str());
    }
  }
  WriteRows(a.work / "results" / (name + ".tsv"), rows);
  if (status == 0 && anyKnownFailing) return 77;
  return status;
}

}  // namespace

int TruthCli(int argc, char **argv, const TruthCliDefaults &defaults) {
  Args a;
  if (!ParseArgs(argc, argv, defaults, &a)) return 2;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  try {
    if (a.summary) return Summary(a);
    if (!fs::exists(a.exe)) {
      std::printf("FAIL: lsc-pbrt not found at %s\n", a.exe.string().c_str());
      return 1;
    }
    int status = 0;
    bool known = false;
    for (const std::string &s : a.scenes) {
      int r = RunScene(a, s);
      if (r == 77) known = true;
      else if (r != 0) status = 1;
    }
    if (a.table) {
      std::printf("\n");
      int r = Summary(a);
      if (r == 77) known = true;
      else if (r != 0) status = 1;
    }
    return status ? status : (known ? 77 : 0);
  } catch (const std::exception &e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
}

}  // namespace lsc::truth
