#include "truth_harness.h"

#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "image/light_group_exr.h"
#include "lsc/gram.h"
#include "lsc/nnls.h"
#include "mini_json.h"
#include "parser/parser.h"
#include "render/render.h"

namespace lsc::truth {

namespace {

// Bump when the ground truth's meaning changes (what is rendered, how it is
// stored), so that old cache entries are not reused.
constexpr const char *kGroundTruthVersion = "truth-gt-1";

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::unique_ptr<SceneDescription> ParseScene(const fs::path &file) {
  std::unique_ptr<SceneDescription> s = ParseFiles({file.string()});
  for (const Diagnostic &d : s->diagnostics)
    if (d.severity == Diagnostic::Severity::Error) throw std::runtime_error(s->Location(d.span) + ": " + d.message);
  return s;
}

void FillFromImage(const LightGroupImage &img, GroundTruth *gt) {
  if (img.NumHalves() != 2) throw std::runtime_error(gt->exrPath.string() + ": ground truth without two halves");
  gt->width = img.Width();
  gt->height = img.Height();
  gt->group.clear();
  gt->groupA.clear();
  gt->groupB.clear();
  gt->groupLights.clear();
  gt->groupNames.clear();
  int maxLight = -1;
  for (int g = 0; g < img.NumGroups(); ++g) {
    gt->group.push_back(img.GroupRGB(g, -1));
    gt->groupA.push_back(img.GroupRGB(g, 0));
    gt->groupB.push_back(img.GroupRGB(g, 1));
    gt->groupLights.push_back(img.Groups()[g].lights);
    gt->groupNames.push_back(img.Groups()[g].name);
    for (int l : img.Groups()[g].lights) maxLight = std::max(maxLight, l);
  }
  gt->numLights = maxLight + 1;
  gt->lightGroup.assign(size_t(gt->numLights), -1);
  for (int g = 0; g < img.NumGroups(); ++g)
    for (int l : img.Groups()[g].lights) gt->lightGroup[size_t(l)] = g;
  for (int l = 0; l < gt->numLights; ++l)
    if (gt->lightGroup[size_t(l)] < 0)
      throw std::runtime_error(gt->exrPath.string() + ": light " + std::to_string(l) + " is in no group");
  gt->target.assign(size_t(gt->NumPixels()) * 3, 0.f);
  for (const auto &g : gt->group)
    for (size_t i = 0; i < g.size(); ++i) gt->target[i] += g[i];
}

// C = base + sum_g w_g * images[g] (groups with w_g = 0 skipped).
void WeightedSum(const std::vector<std::vector<float>> &images, const std::vector<double> &w,
                 const std::vector<float> *base, std::vector<float> *out) {
  size_t n = images.empty() ? 0 : images[0].size();
  if (base) *out = *base;
  else out->assign(n, 0.f);
  for (size_t g = 0; g < images.size(); ++g) {
    if (w[g] == 0) continue;
    float s = float(w[g]);
    const float *src = images[g].data();
    float *dst = out->data();
    for (size_t i = 0; i < n; ++i) dst[i] += s * src[i];
  }
}

std::string Tail(const std::string &log, size_t lines) {
  size_t pos = log.size();
  while (pos > 0 && log[pos - 1] == '\n') --pos;
  for (size_t k = 0; k < lines && pos != std::string::npos && pos > 0; ++k) pos = log.rfind('\n', pos - 1);
  return log.substr(pos == std::string::npos ? 0 : pos + 1);
}

std::string ShellQuote(const std::string &s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'') r += "'\\''";
    else r += c;
  }
  return r + "'";
}

MetricValues MetricsFromJson(const JsonValue &v) {
  MetricValues m;
  if (const JsonValue *x = v.Find("meanDeltaE")) m.meanDeltaE = x->NumberOr(NAN);
  if (const JsonValue *x = v.Find("p99DeltaE")) m.p99DeltaE = x->NumberOr(NAN);
  if (const JsonValue *x = v.Find("relL1")) m.relL1 = x->NumberOr(NAN);
  if (const JsonValue *x = v.Find("maxDeltaE")) m.maxDeltaE = x->NumberOr(NAN);
  return m;
}

// Per-light scales of the report (kept ? scale : 0) -> per-group scales.
// Returns "" or what is wrong.
std::string GroupScalesFromReport(const JsonValue &report, const GroundTruth &gt, std::vector<double> *groupScales,
                                  int *kept) {
  const JsonValue *lights = report.Find("lights");
  if (!lights || lights->type != JsonValue::Type::Array) return "report has no \"lights\" array";
  std::vector<double> lightScale(size_t(gt.numLights), NAN);
  for (const JsonValue &l : lights->array) {
    const JsonValue *id = l.Find("id"), *scale = l.Find("scale"), *k = l.Find("kept");
    if (!id || !scale) return "a report light without id or scale";
    int i = int(id->NumberOr(-1));
    if (i < 0 || i >= gt.numLights) return "report light id " + std::to_string(i) + " outside the scene's lights";
    bool isKept = !k || k->type != JsonValue::Type::Bool || k->boolean;
    lightScale[size_t(i)] = isKept ? scale->NumberOr(NAN) : 0.0;
  }
  *kept = 0;
  for (int i = 0; i < gt.numLights; ++i) {
    if (!std::isfinite(lightScale[size_t(i)]) || lightScale[size_t(i)] < 0)
      return "report gives light " + std::to_string(i) + " no valid scale";
    if (lightScale[size_t(i)] > 0) ++*kept;
  }
  groupScales->assign(size_t(gt.NumGroups()), 0.0);
  for (int g = 0; g < gt.NumGroups(); ++g) {
    const auto &ls = gt.groupLights[size_t(g)];
    double s = ls.empty() ? 1.0 : lightScale[size_t(ls[0])];
    for (int l : ls)
      if (std::abs(lightScale[size_t(l)] - s) > 1e-6 * std::max(1.0, s))
        return "lights of group " + gt.groupNames[size_t(g)] + " have different scales";
    (*groupScales)[size_t(g)] = s;
  }
  return "";
}

}  // namespace

double TruthBounds::Ratio(const MetricValues &m) const {
  double r = 0;
  r = std::max(r, m.meanDeltaE / maxMeanDeltaE);
  r = std::max(r, m.p99DeltaE / maxP99DeltaE);
  r = std::max(r, m.relL1 / maxRelL1);
  return std::isfinite(r) ? r : 1e30;
}

bool TruthBounds::BrokenOnlyWithinNoise(const MetricValues &m, const MetricValues &n) const {
  bool broken = false, beyondNoise = false;
  auto check = [&](double v, double noise, double bound) {
    if (v > bound) {
      broken = true;
      if (v - noise > bound) beyondNoise = true;
    }
  };
  check(m.meanDeltaE, n.meanDeltaE, maxMeanDeltaE);
  check(m.p99DeltaE, n.p99DeltaE, maxP99DeltaE);
  check(m.relL1, n.relL1, maxRelL1);
  return broken && !beyondNoise;
}

std::string HashHex(const std::string &bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)h);
  return b;
}

std::string ReadFile(const fs::path &p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return "";
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------- ground truth

GroundTruth LoadOrRenderGroundTruth(const fs::path &scene, const GroundTruthOptions &o) {
  GroundTruth gt;
  gt.scene = scene;
  gt.spp = o.spp;
  std::string bytes = ReadFile(scene);
  if (bytes.empty()) throw std::runtime_error(scene.string() + ": cannot read the scene");
  gt.key = HashHex(std::string(kGroundTruthVersion) + (o.perGroup ? "\nper group" : "\none render") + "\nsampler " + o.sampler + "\nspp " +
                   std::to_string(o.spp) + "\nseed " + std::to_string(o.seed) + "\n" + bytes);
  fs::create_directories(o.cacheDir);
  gt.exrPath = o.cacheDir / (scene.stem().string() + "-" + gt.key + ".exr");
  LightGroupImage img;
  std::string error;
  if (fs::exists(gt.exrPath) && ReadLightGroupExr(gt.exrPath.string(), &img, &error)) {
    gt.fromCache = true;
  } else {
    std::unique_ptr<SceneDescription> desc = ParseScene(scene);
    if (!o.sampler.empty()) {
      desc->sampler.type = o.sampler;  // the count comes from sppOverride
      desc->sampler.params = ParamSet();
    }
    RenderOptions ro;
    ro.nThreads = o.threads;
    ro.sppOverride = o.spp;
    ro.seed = o.seed;
    ro.halves = true;
    ro.quiet = o.quiet;
    ro.filmMemoryBytes = 0;
    RenderStats stats;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = CpuSeconds();
    if (o.perGroup) ro.sppOverride = 2;  // only the image's shape and groups
    img = Render(*desc, ro, &stats);
    ro.sppOverride = o.spp;
    if (img.NumPixels() == 0 || stats.errors > 0) throw std::runtime_error(scene.string() + ": ground-truth render failed");
    if (o.perGroup) {
      // img (all lights) gives the shape; each group's buffers come from a
      // render with only its lights on, all with the same seed.
      for (int g = 0; g < img.NumGroups(); ++g) {
        ro.lightScale.assign(desc->lights.size(), 0.f);
        for (int l : img.Groups()[size_t(g)].lights) ro.lightScale[size_t(l)] = 1.f;
        LightGroupImage one = Render(*desc, ro, &stats);
        if (one.NumPixels() != img.NumPixels() || one.NumGroups() != img.NumGroups() || stats.errors > 0)
          throw std::runtime_error(scene.string() + ": ground-truth render of group " + std::to_string(g) + " failed");
        for (int h = 0; h < 2; ++h) img.SetNormalized(h, g, one.GroupRGB(g, h));
      }
      for (int h = 0; h < 2; ++h) img.SetUnitWeights(h);
      img.samplesPerPixel = o.spp;
    }
    gt.renderSeconds = Seconds(t0);
    gt.renderCpuSeconds = CpuSeconds() - c0;
    ExrWriteOptions wo;
    wo.sceneHash = gt.key;
    if (!WriteLightGroupExr(gt.exrPath.string(), img, &error, wo))
      throw std::runtime_error("cannot cache the ground truth: " + error);
  }
  FillFromImage(img, &gt);
  return gt;
}

// ---------------------------------------------------------------- true metrics

TrueEvaluation EvaluateAnswer(const GroundTruth &gt, const std::vector<double> &s, float exposure) {
  if (int(s.size()) != gt.NumGroups()) throw std::invalid_argument("EvaluateAnswer: one scale per group expected");
  TrueEvaluation e;
  std::vector<float> cand;
  WeightedSum(gt.group, s, nullptr, &cand);
  PerceptualMetrics pm(gt.width, gt.height, gt.target.data(), exposure);
  e.truth = pm.Evaluate(cand.data());
  // T + (D_A - D_B)/2 with D_h = sum (s_l - 1) GT_l,h.
  std::vector<double> w(s.size());
  for (size_t g = 0; g < s.size(); ++g) w[g] = 0.5 * (s[g] - 1.0);
  std::vector<float> noisy;
  WeightedSum(gt.groupA, w, &gt.target, &noisy);
  for (double &x : w) x = -x;
  std::vector<float> tmp;
  WeightedSum(gt.groupB, w, &noisy, &tmp);
  e.noise = pm.Evaluate(tmp.data());
  return e;
}

MetricValues GroundTruthImageNoise(const GroundTruth &gt, float exposure) {
  std::vector<double> s(size_t(gt.NumGroups()), 0.0);  // every light removed: D = -T
  return EvaluateAnswer(gt, s, exposure).noise;
}

// ---------------------------------------------------------------- exact optimum

namespace {

struct Surrogate {
  GramSystem sys;
};

// G = B^T W B, b = B^T W t, c = t^T W t with per-entry weights w.
GramSystem BuildGram(const GroundTruth &gt, const std::vector<double> &w) {
  int n = gt.NumGroups();
  size_t N = gt.target.size();
  GramSystem s;
  s.n = n;
  s.G.assign(size_t(n) * size_t(n), 0.0);
  s.b.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const float *gi = gt.group[size_t(i)].data();
    for (int j = i; j < n; ++j) {
      const float *gj = gt.group[size_t(j)].data();
      double acc = 0;
      for (size_t k = 0; k < N; ++k) acc += w[k] * double(gi[k]) * double(gj[k]);
      s.G[size_t(i) * size_t(n) + size_t(j)] = s.G[size_t(j) * size_t(n) + size_t(i)] = acc;
    }
    double acc = 0;
    for (size_t k = 0; k < N; ++k) acc += w[k] * double(gi[k]) * double(gt.target[k]);
    s.b[size_t(i)] = acc;
  }
  for (size_t k = 0; k < N; ++k) s.c += w[k] * double(gt.target[k]) * double(gt.target[k]);
  return s;
}

class SubsetEvaluator {
 public:
  SubsetEvaluator(const GroundTruth &gt, const TruthBounds &b)
      : gt_(gt), b_(b), pm_(gt.width, gt.height, gt.target.data(), b.exposure) {}
  double Ratio(const std::vector<double> &s, MetricValues *m = nullptr) {
    ++evals;
    WeightedSum(gt_.group, s, nullptr, &cand_);
    MetricValues v = pm_.Evaluate(cand_.data());
    if (m) *m = v;
    return b_.Ratio(v);
  }
  int64_t evals = 0;

 private:
  const GroundTruth &gt_;
  const TruthBounds &b_;
  PerceptualMetrics pm_;
  std::vector<float> cand_;
};

// Coordinate search on the largest bound ratio, from s (the subset's scales),
// until it is within the bounds or the step is below 1/1000.
double CoordinateSearch(SubsetEvaluator &ev, const std::vector<int> &subset, std::vector<double> &s, double f,
                        int maxEvals) {
  double step = 0.25;
  int64_t start = ev.evals;
  double mean = 0;
  for (int g : subset) mean += s[size_t(g)];
  mean = subset.empty() ? 1 : std::max(mean / double(subset.size()), 0.05);
  while (f > 1.0 && step > 1e-3 && ev.evals - start < maxEvals) {
    bool improved = false;
    // One coordinate at a time, then all scales together (trades the
    // mean/p99 against relL1 when the brightness is off).
    for (size_t j = 0; j <= subset.size() && f > 1.0; ++j) {
      for (int dir : {+1, -1}) {
        std::vector<double> t = s;
        if (j < subset.size()) {
          double &x = t[size_t(subset[j])];
          x = x > 0 ? x * (1 + dir * step) : (dir > 0 ? step * mean : 0);
        } else {
          for (int g : subset) t[size_t(g)] *= 1 + dir * step;
        }
        double ft = ev.Ratio(t);
        if (ft < f) {
          f = ft;
          s = t;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
  return f;
}

}  // namespace

Optimum FindOptimum(const GroundTruth &gt, const TruthBounds &b, const OptimumOptions &o) {
  auto t0 = std::chrono::steady_clock::now();
  const int n = gt.NumGroups();
  if (n > 24) throw std::runtime_error("FindOptimum: " + std::to_string(n) + " groups is too many to enumerate");
  size_t N = gt.target.size();
  // Surrogate 1: squared error in linearised CIELAB lightness (lsc/gram.h's weight).
  std::vector<double> wLab(N), wOne(N, 1.0);
  for (size_t p = 0; p < N / 3; ++p) {
    double Y = Rec709Luminance(gt.target[3 * p], gt.target[3 * p + 1], gt.target[3 * p + 2]);
    double w = LabLightnessWeight(Y, b.exposure);
    wLab[3 * p] = wLab[3 * p + 1] = wLab[3 * p + 2] = w;
  }
  // Surrogate 2: plain HDR squared error (close to what relL1 measures).
  std::vector<GramSystem> surrogates = {BuildGram(gt, wLab), BuildGram(gt, wOne)};
  SubsetEvaluator ev(gt, b);
  Optimum best;
  for (int k = 0; k <= n; ++k) {
    // All subsets of size k (Gosper's hack over n-bit masks).
    struct Candidate {
      uint32_t mask;
      double ratio;
      std::vector<double> s;
    };
    std::vector<Candidate> near;
    int feasible = 0;
    double sizeBest = 1e300;  // this size's smallest bound ratio (after the searches)
    std::vector<double> sizeBestScales;
    auto consider = [&](uint32_t mask) {
      std::vector<int> subset;
      for (int g = 0; g < n; ++g)
        if (mask >> g & 1u) subset.push_back(g);
      ++best.subsets;
      Candidate c{mask, 1e300, {}};
      auto tryStart = [&](const std::vector<double> &x) {
        double r = ev.Ratio(x);
        if (r < c.ratio) c.ratio = r, c.s = x;
      };
      for (const GramSystem &sys : surrogates) {
        std::vector<double> x(size_t(n), 0.0);
        if (!subset.empty()) SolveNNLS(sys, subset, x);
        tryStart(x);
      }
      if (!subset.empty()) {
        // The removed lights simply gone (kept ones at 1), and each removed
        // light's image handed to the kept light most like it (its
        // least-squares share on the plain surrogate: a twin takes exactly
        // its twin's scale); the NNLS fits trade that for brighter errors elsewhere.
        std::vector<double> x(size_t(n), 0.0);
        for (int g : subset) x[size_t(g)] = 1.0;
        tryStart(x);
        const GramSystem &plain = surrogates[1];
        for (int r = 0; r < n; ++r) {
          if (mask >> r & 1u) continue;
          int bestK = -1;
          double bestCos = 0, share = 0;
          for (int k : subset) {
            double gkk = plain.At(k, k), grr = plain.At(r, r), grk = plain.At(r, k);
            if (gkk <= 0 || grr <= 0) continue;
            double cosine = grk / std::sqrt(gkk * grr);
            if (cosine > bestCos) bestCos = cosine, bestK = k, share = grk / gkk;
          }
          if (bestK >= 0) x[size_t(bestK)] += share;
        }
        tryStart(x);
      }
      if (c.ratio < sizeBest) sizeBest = c.ratio, sizeBestScales = c.s;
      if (c.ratio <= 1.0) {
        if (feasible++ == 0) best.scales = c.s;
      } else if (c.ratio <= o.searchRatio) {
        near.push_back(std::move(c));
      }
    };
    if (k == 0) {
      consider(0);
    } else {
      uint32_t mask = (1u << k) - 1u, limit = 1u << n;
      while (mask < limit) {
        consider(mask);
        uint32_t c = mask & (~mask + 1u), r = mask + c;
        mask = (((r ^ mask) >> 2) / c) | r;
      }
    }
    // The near misses, best first, get a coordinate search on the true metrics.
    std::sort(near.begin(), near.end(), [](const Candidate &a, const Candidate &c) { return a.ratio < c.ratio; });
    for (Candidate &c : near) {
      if (feasible > 0) break;  // the size is settled
      std::vector<int> subset;
      for (int g = 0; g < n; ++g)
        if (c.mask >> g & 1u) subset.push_back(g);
      ++best.searched;
      double f = CoordinateSearch(ev, subset, c.s, c.ratio, o.maxSearchEvals);
      if (f < sizeBest) sizeBest = f, sizeBestScales = c.s;
      if (f <= 1.0 && feasible++ == 0) best.scales = c.s;
    }
    if (feasible == 0) {
      best.nearestBelowRatio = sizeBest;
      best.nearestBelowScales = sizeBestScales;
    }
    if (feasible > 0) {
      best.fewest = k;
      best.feasibleAtFewest = feasible;
      ev.Ratio(best.scales, &best.metrics);
      break;
    }
  }
  best.seconds = Seconds(t0);
  return best;
}

// ---------------------------------------------------------------- the LSC run

const char *KindName(LscRun::Kind k) {
  switch (k) {
    case LscRun::Kind::Answer: return "answer";
    case LscRun::Kind::Original: return "original";
    case LscRun::Kind::Rejected: return "rejected";
    case LscRun::Kind::Error: return "error";
  }
  return "?";
}

LscRun RunLsc(const fs::path &scene, uint64_t seed, const LscRunOptions &o, const GroundTruth &gt,
              const TruthBounds &bounds) {
  LscRun r;
  r.seed = seed;
  fs::create_directories(o.workDir);
  const fs::path out = o.workDir / "out.pbrt", json = o.workDir / "out.json", log = o.workDir / "log.txt";
  const fs::path rejectedScene = o.workDir / "out.rejected.pbrt";
  for (const fs::path &p : {out, json, o.workDir / "out.html", rejectedScene, o.workDir / "out.rejected.json"})
    fs::remove(p);
  std::string cmd = ShellQuote(o.exe.string()) + " --lsc --seed " + std::to_string(seed) + " --lsc-out " +
                    ShellQuote(out.string());
  if (o.threads > 0) cmd += " --nthreads " + std::to_string(o.threads);
  if (!o.flags.empty()) cmd += " " + o.flags;
  cmd += " " + ShellQuote(scene.string()) + " > " + ShellQuote(log.string()) + " 2>&1";
  auto t0 = std::chrono::steady_clock::now();
  int status = std::system(cmd.c_str());
  r.seconds = Seconds(t0);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  const std::string text = ReadFile(log);
  const bool verificationFailed = text.find("verification failed") != std::string::npos || fs::exists(rejectedScene);

  // The report, when there is one: the answer's scales and the LSC's estimate.
  std::vector<double> answer;
  int answerKept = 0;
  std::string reportError = "no report " + json.string();
  if (fs::exists(json)) {
    try {
      JsonValue rep = ParseJson(ReadFile(json));
      reportError = GroupScalesFromReport(rep, gt, &answer, &answerKept);
      if (const JsonValue *est = rep.Path("metrics.check")) {  // lsc-report-1
        r.haveEstimate = est->type == JsonValue::Type::Object;
        if (r.haveEstimate) r.estimate = MetricsFromJson(*est);
      }
      const JsonValue *cands = rep.Path("decision.candidates"), *chosen = rep.Path("decision.chosen");
      if (cands && chosen && cands->type == JsonValue::Type::Array) {  // lsc-report-2
        int c = int(chosen->NumberOr(-1));
        if (c >= 0 && c < int(cands->array.size())) {
          if (const JsonValue *e = cands->array[size_t(c)].Path("change.estimate"); e && e->type == JsonValue::Type::Object)
            r.haveEstimate = true, r.estimate = MetricsFromJson(*e);
          if (const JsonValue *u = cands->array[size_t(c)].Path("change.upper"); u && u->type == JsonValue::Type::Object)
            r.haveUpper = true, r.upper = MetricsFromJson(*u);
        }
      }
      if (const JsonValue *spp = rep.Path("decision.totalSpp")) r.totalSpp = int(spp->NumberOr(-1));
      if (const JsonValue *m = rep.Path("speedup.measured")) r.measuredSpeedup = m->NumberOr(NAN);
    } catch (const std::exception &e) {
      reportError = json.string() + ": " + e.what();
    }
  }
  std::vector<double> original(size_t(gt.NumGroups()), 1.0);
  if (r.exitCode == 0 && fs::exists(out)) {
    if (!reportError.empty()) {
      r.kind = LscRun::Kind::Error;
      r.message = reportError;
    } else {
      r.kind = LscRun::Kind::Answer;
      r.groupScales = answer;
      r.keptLights = answerKept;
      // The user renders out.pbrt: it must hold exactly the kept lights.
      try {
        std::unique_ptr<SceneDescription> reduced = ParseScene(out);
        if (int(reduced->lights.size()) != answerKept) {
          r.kind = LscRun::Kind::Error;
          r.message = out.string() + " has " + std::to_string(reduced->lights.size()) + " lights, the report keeps " +
                      std::to_string(answerKept);
        }
      } catch (const std::exception &e) {
        r.kind = LscRun::Kind::Error;
        r.message = std::string("the reduced scene does not parse: ") + e.what();
      }
    }
  } else if (r.exitCode == 0) {
    r.kind = LscRun::Kind::Original;
    r.groupScales = original;
    r.keptLights = gt.numLights;
  } else if (r.exitCode == 1 && verificationFailed) {
    r.kind = LscRun::Kind::Rejected;
    r.groupScales = original;
    r.keptLights = gt.numLights;
    r.leftUnderOutputName = fs::exists(out);
    if (reportError.empty()) {
      r.haveRejectedAnswer = true;
      r.rejectedKept = answerKept;
      r.rejectedEval = EvaluateAnswer(gt, answer, bounds.exposure);
      r.rejectedWouldHold = bounds.Within(r.rejectedEval.truth);
    }
    if (r.leftUnderOutputName) r.message = "verification failed but the rejected answer was left under the output name";
  } else {
    r.kind = LscRun::Kind::Error;
    r.message = "exit " + std::to_string(r.exitCode) + ": " + Tail(text, 3);
    while (!r.message.empty() && r.message.back() == '\n') r.message.pop_back();
    for (char &c : r.message)
      if (c == '\n') c = ' ';
  }
  if (r.kind != LscRun::Kind::Error) {
    r.eval = EvaluateAnswer(gt, r.groupScales, bounds.exposure);
    r.holds = bounds.Within(r.eval.truth);
    r.uncertain = !r.holds && bounds.BrokenOnlyWithinNoise(r.eval.truth, r.eval.noise);
  }
  return r;
}

}  // namespace lsc::truth
