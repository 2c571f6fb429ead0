// bench/lsc_thesis: the thesis's LSC experiments (its Figures 18-20) on every
// bundled many-light scene, and issue 4's claim that "sparse" beats "ga" at
// the thesis's settings (fewer lights at equal or smaller error).
//
// Per scene the light-group buffers are rendered ONCE (two half-sample sets,
// the scene's own integrator; by default 256 spp at half resolution, because
// at the scenes' own 16-32 spp the two halves differ by more than the LSC's
// bounds) and written as a light-group EXR;
// every optimizer run then works on those buffers, exactly what
//   lsc-pbrt --lsc --lsc-buffers <scene>.exr --lsc-optimizer ga
//            --lsc-ga-generations N --lsc-ga-population 15 --lsc-ga-seed S
//            --lsc-verify off <scene>.pbrt
// does, through the library (LightSourceCleaner::Run, no scene written).
// The GA runs in float mode ("include light-group scales") with 15
// chromosomes for 100, 500 and 1000 generations, each for several seeds
// (median and range of lights kept); "sparse" runs once at lsc's default
// bounds (deterministic).
//
// The comparison. The GA works to its own threshold (the thesis's simple
// difference), so its answers land at various errors; sparse at the default
// bounds may keep fewer lights at a larger error. So for EVERY GA result,
// sparse runs again with its bounds tightened to that result's achieved
// error (mean dE, p99 dE and relL1 of the GA's answer, the same noise-aware
// decision metric, bounds rounded down to float): the claim holds for that
// result when sparse keeps fewer lights there, at <= the GA's error on all
// three. A scene's verdict: every GA result beaten.
//
// Optimality check (--optimality-check 1, off by default): for every tie
// (sparse@ga keeps as many lights as the GA result), enumerate EVERY subset
// of one light fewer among the free groups, fit each by NNLS on the sparse
// solver's surrogate (the same Lab-weighted Gram of half A), and check the
// best --optimality-top of them on the true, noise-aware bounds at that GA
// result's error, with their NNLS scales and, within 2x of the bounds, a
// coordinate search on the true metrics over all their scales. Evidence, not
// proof: a subset ranked below the top N on the surrogate is not checked.
//
//   bench_lsc_thesis [--scenes a,b --seeds 1,2,3 --generations 100,500,1000 --res-scale 0.5]
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>


#include "bench_common.h"
#include "lsc/gram.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/scene_rewriter.h"
#include "lsc/sparse_solver.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

// Every bundled scene with many lights (scenes/README.md): the thesis's
// three, the README demo and the render-time study scenes with their 17
// unnecessary lights.
constexpr const char *kDefaultScenes =
    "luxballs33,dragon50,fish100,demo,balls_extra,dragon_extra,corridor_extra,cherry_extra,watch_extra";

struct ThesisFigure {
  const char *scene;
  int before, g100, g500, g1000;
};
constexpr ThesisFigure kThesis[] = {{"luxballs33", 33, 29, 11, 12}, {"dragon50", 50, 41, 26, 24}, {"fish100", 100, 95, 70, 58}};

int ThesisLights(const std::string &scene, int gens) {
  for (const ThesisFigure &f : kThesis)
    if (scene == f.scene) return gens == 100 ? f.g100 : gens == 500 ? f.g500 : gens == 1000 ? f.g1000 : -1;
  return -1;
}

// scenes/<name>/<name>.pbrt, or scenes/<base>/<name>.pbrt for a variant
// "<base>_<variant>" (balls_extra -> scenes/balls/balls_extra.pbrt).
fs::path SceneFile(const std::string &name) {
  fs::path root = RepoRoot() / "scenes";
  fs::path f = root / name / (name + ".pbrt");
  if (fs::exists(f)) return f;
  size_t us = name.rfind('_');
  if (us != std::string::npos) {
    fs::path v = root / name.substr(0, us) / (name + ".pbrt");
    if (fs::exists(v)) return v;
  }
  throw std::runtime_error("no scene \"" + name + "\": expected " + f.string() + " (or scenes/<base>/" + name +
                           ".pbrt for a variant <base>_<variant>)");
}

struct Run {
  int lights = 0;
  bool within = false;
  MetricValues m, merged;
  double seconds = 0;
  std::vector<float> scales;  // per group
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string scene, optimizer;
  int gens = 0, before = 0, thesis = -1;
  std::vector<Run> runs;
  std::vector<Run> sparseAt;  // ga rows: sparse at each run's achieved error (same order as runs)
};

// The largest float <= v (bounds must not be looser than the GA's value),
// and > 0 (Bounds::Validate): an error of exactly 0 becomes the smallest
// normal float, which only "keep everything" meets.
float BoundAt(double v) {
  float f = float(v);
  if (double(f) > v) f = std::nextafter(f, 0.f);
  return std::max(f, std::numeric_limits<float>::min());
}

// sparse (at the GA's error) vs the GA's result: -1 loses, 0 ties (same
// lights, <= error), 1 wins (fewer lights, <= error).
int Compare(const Run &sparse, const Run &ga) {
  bool le = sparse.m.meanDeltaE <= ga.m.meanDeltaE && sparse.m.p99DeltaE <= ga.m.p99DeltaE && sparse.m.relL1 <= ga.m.relL1;
  if (!le) return -1;
  return sparse.lights < ga.lights ? 1 : sparse.lights == ga.lights ? 0 : -1;
}

std::string LightsCell(const std::vector<Run> &runs, int before) {
  std::vector<double> l;
  for (const Run &x : runs) l.push_back(x.lights);
  double lo = *std::min_element(l.begin(), l.end()), hi = *std::max_element(l.begin(), l.end());
  return std::to_string(before) + " -> " + Fmt("%g", Median(l)) +
         (runs.size() > 1 ? " [" + Fmt("%g", lo) + "-" + Fmt("%g", hi) + "]" : "");
}


// The ScaleProblem LightSourceCleaner::Run builds (its fixed groups: no
// light, or a light the rewriter cannot edit), at the given bounds.
ScaleProblem ProblemFor(const SceneDescription &scene, const LightGroupImage &buffers, const Bounds &bounds,
                        const std::vector<std::vector<int>> &groupLights) {
  ScaleProblem P;
  P.buffers = &buffers;
  P.bounds = bounds;
  SceneRewriter rewriter(scene);
  const std::vector<LightEditability> &ed = rewriter.Editability();
  P.fixedGroups.assign(size_t(buffers.NumGroups()), false);
  for (int g = 0; g < buffers.NumGroups(); ++g) {
    if (groupLights[size_t(g)].empty()) P.fixedGroups[size_t(g)] = true;
    for (int l : groupLights[size_t(g)])
      if (!ed[size_t(l)].removable || !ed[size_t(l)].scalable) P.fixedGroups[size_t(g)] = true;
  }
  return P;
}

struct SubsetFit {
  double error;
  std::vector<int> subset;  // local indices into the free groups, ascending
  std::vector<double> x;    // NNLS scales (full length, zero outside the subset)
  bool operator<(const SubsetFit &o) const { return error < o.error || (error == o.error && subset < o.subset); }
};

struct OptimalityResult {
  long long enumerated = 0;
  int checked = 0, searched = 0, passed = 0, trueChecks = 0;
  double bestRatio = INFINITY, seconds = 0, enumSeconds = 0;
  // Surrogate RMS (dL*) of the best and the last true-checked subset, and of
  // the reference answer (the tie's scales) for scale.
  double firstRms = 0, lastRms = 0, referenceRms = 0;
  MetricValues best;
  std::vector<float> bestScales;
};

// Every k-subset of the free groups on the sparse solver's surrogate, the
// best `top` of them on the true bounds (see the file comment).
OptimalityResult SearchOneFewer(const ScaleProblem &P, int k, int top, int searchChecks,
                                const std::vector<float> &reference) {
  const double t0 = WallSeconds();
  OptimalityResult R;
  const int G = P.NumGroups();
  std::vector<int> freeGroups;
  for (int g = 0; g < G; ++g)
    if (!P.IsFixed(g)) freeGroups.push_back(g);
  const int n = int(freeGroups.size());
  if (k < 1 || k > n) return R;
  // The surrogate exactly as SparseScaleSolver::Solve builds it (default options).
  GroupImageView fitView(*P.buffers, P.FitHalf());
  const int factor = DownsampledBasis::FactorFor(fitView.Width(), fitView.Height(), SparseSolverOptions{}.gramMaxPixels);
  DownsampledBasis basis(fitView, factor, DownsampledBasis::Channels::RGB);
  const GramSystem sys = BuildLabWeightedGram(basis, freeGroups, P.fixedGroups, P.exposure);
  // One task per (first, second) index pair; each keeps its own best `top`
  // under the total order SubsetFit::operator<, so the merge is deterministic.
  std::vector<std::pair<int, int>> heads;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) heads.push_back({a, b});
  if (k == 1) heads = {};
  std::vector<std::vector<SubsetFit>> local(heads.size());
  std::vector<long long> counts(heads.size(), 0);
  auto keep = [top](std::vector<SubsetFit> &best, SubsetFit &&f) {
    if (int(best.size()) < top) {
      best.push_back(std::move(f));
      std::push_heap(best.begin(), best.end());
    } else if (f < best.front()) {
      std::pop_heap(best.begin(), best.end());
      best.back() = std::move(f);
      std::push_heap(best.begin(), best.end());
    }
  };
  tbb::parallel_for(size_t(0), heads.size(), [&](size_t h) {
    std::vector<int> idx(static_cast<size_t>(k));
    idx[0] = heads[h].first;
    idx[1] = heads[h].second;
    for (int r = 2; r < k; ++r) idx[size_t(r)] = idx[size_t(r) - 1] + 1;
    if (idx[size_t(k) - 1] >= n) return;
    std::vector<double> x(static_cast<size_t>(n));
    for (;;) {
      std::fill(x.begin(), x.end(), 0.0);
      double e = SolveNNLS(sys, idx, x);
      ++counts[h];
      if (int(local[h].size()) < top || e <= local[h].front().error) keep(local[h], SubsetFit{e, idx, x});
      // Next combination of the tail (positions 2..k-1).
      int r = k - 1;
      while (r >= 2 && idx[size_t(r)] == n - k + r) --r;
      if (r < 2) break;
      ++idx[size_t(r)];
      for (int q = r + 1; q < k; ++q) idx[size_t(q)] = idx[size_t(q) - 1] + 1;
    }
  });
  if (k == 1)
    for (int a = 0; a < n; ++a) {
      local.emplace_back();
      std::vector<double> x(size_t(n), 0.0);
      double e = SolveNNLS(sys, {a}, x);
      local.back().push_back({e, {a}, x});
      counts.push_back(1);
    }
  std::vector<SubsetFit> all;
  for (auto &l : local)
    for (auto &f : l) all.push_back(std::move(f));
  for (long long c : counts) R.enumerated += c;
  std::sort(all.begin(), all.end());
  if (int(all.size()) > top) all.resize(size_t(top));
  R.enumSeconds = WallSeconds() - t0;
  auto rms = [&](double e) { return std::sqrt(std::max(0.0, e) / double(basis.Stride())); };
  if (!all.empty()) R.firstRms = rms(all.front().error), R.lastRms = rms(all.back().error);
  {
    std::vector<double> xr(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) xr[size_t(i)] = reference[size_t(freeGroups[size_t(i)])];
    R.referenceRms = rms(sys.Error(xr));
  }

  // True checks: the NNLS scales, then a coordinate search on the nearest.
  BoundsChecker checker(P);
  auto toScales = [&](const std::vector<double> &x) {
    std::vector<float> s(size_t(G), 1.f);
    for (int i = 0; i < n; ++i) s[size_t(freeGroups[size_t(i)])] = RoundScale(float(x[size_t(i)]));
    return s;
  };
  auto note = [&](const std::vector<float> &s, const BoundsChecker::Result &r) {
    double q = BoundsRatio(r.check, P.bounds);
    if (r.within) ++R.passed;
    if (q < R.bestRatio) {
      R.bestRatio = q;
      R.best = r.check;
      R.bestScales = s;
    }
    return q;
  };
  std::vector<std::pair<double, size_t>> near;
  for (size_t i = 0; i < all.size(); ++i) {
    std::vector<float> s = toScales(all[i].x);
    BoundsChecker::Result r = checker.Check(s, false, false);
    ++R.checked;
    double q = note(s, r);
    if (q <= SparseSolverOptions{}.localSearchMaxRatio) near.push_back({q, i});
  }
  std::stable_sort(near.begin(), near.end());
  // Coordinate search (as in the solver's step 7, steps 0.1 -> 0.025) over
  // the subset's scales, on the nearest candidates, searchChecks in all.
  int budget = searchChecks;
  for (size_t t = 0; t < near.size() && budget > 0 && R.passed == 0; ++t) {
    ++R.searched;
    std::vector<float> cur = toScales(all[near[t].second].x);
    double ratio = near[t].first;
    std::vector<int> moved;
    for (int i : all[near[t].second].subset) moved.push_back(freeGroups[size_t(i)]);
    // The budget shared by the nearest (at most 4) starts.
    const int startBudget = budget, perStart = std::max(20, searchChecks / int(std::min<size_t>(near.size(), 4)));
    for (float step = 0.1f; step > 0.02f && budget > 0 && R.passed == 0; step *= 0.5f) {
      bool better = true;
      while (better && budget > 0 && startBudget - budget < perStart && R.passed == 0) {
        better = false;
        for (int g : moved) {
          for (float dir : {1.f, -1.f}) {
            std::vector<float> trial = cur;
            trial[size_t(g)] = RoundScale(std::max(0.05f, cur[size_t(g)] + dir * step));
            if (trial == cur || budget <= 0) continue;
            --budget;
            BoundsChecker::Result r = checker.Check(trial, false, false);
            double q = note(trial, r);
            if (r.within || q < ratio) {
              ratio = q;
              cur = trial;
              better = true;
              break;
            }
          }
          if (better) break;
        }
      }
    }
  }
  if (R.passed > 0) {
    // Accepted on the check alone; the final answer also with the merged image, as the solver does.
    BoundsChecker::Result r = checker.Check(R.bestScales, false);
    if (!r.within) R.passed = 0;
  }
  R.trueChecks = checker.Evaluations();
  R.seconds = WallSeconds() - t0;
  return R;
}

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_lsc_thesis", "The thesis's LSC experiments: ga (float, 15 chromosomes) vs sparse on the bundled "
                                  "many-light scenes, and sparse at each GA result's error.");
  flags.Declare("scenes", kDefaultScenes, "scenes (scenes/<name>/<name>.pbrt or scenes/<base>/<base>_<variant>.pbrt)");
  flags.Declare("generations", "100,500,1000", "GA generation counts");
  flags.Declare("seeds", "1,2,3", "GA seeds (median and range over them)");
  flags.Declare("population", "15", "GA chromosomes");
  flags.Declare("spp", "256", "buffer samples per pixel (-1: the scene's sampler)");
  flags.Declare("res-scale", "0.5", "film resolution scale (the scenes are 320x240 or 400x300)");
  flags.Declare("nthreads", "2", "threads");
  flags.Declare("seed", "1", "buffer render seed");
  flags.Declare("reuse-buffers", "0", "1: reuse <out>/<scene>.exr when its .key (scene, spp, scale, seed) matches");
  flags.Declare("optimality-check", "0",
                "1: for each sparse@ga tie, enumerate every subset with one light fewer on the sparse surrogate and "
                "true-check the best --optimality-top (opt-in; slow)");
  flags.Declare("optimality-top", "300", "optimality check: subsets (best on the surrogate) checked on the true bounds");
  flags.Declare("optimality-search-checks", "400", "optimality check: true checks for the coordinate search per tie");
  flags.Declare("out", (RepoRoot() / "bench/results/lsc_thesis").string(), "output folder");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  try {
    const int threads = flags.Int("nthreads");
    fs::path out = flags.Str("out");
    fs::create_directories(out);
    const double t0 = WallSeconds();
    std::printf("bench_lsc_thesis: %s\n", MachineLine().c_str());
    std::printf("ga: float mode, %d chromosomes, seeds %s; bounds: lsc defaults (mean dE <= 1, p99 dE <= 2.3, "
                "relL1 <= 0.02) for sparse, the GA's own threshold (simple difference < 0.01) for ga; "
                "sparse@ga: sparse with the bounds set to each GA result's mean dE / p99 dE / relL1\n\n",
                flags.Int("population"), flags.Str("seeds").c_str());
    std::vector<Row> rows;
    Csv csv(out / "lsc_thesis.csv");
    csv.Row({"scene", "optimizer", "generations", "seed", "lights_before", "lights_after", "thesis_lights",
             "within_bounds", "mean_dE", "p99_dE", "relL1", "simple_difference", "merged_mean_dE", "seconds"});
    std::vector<std::string> scenes = flags.List("scenes");

    for (const std::string &name : scenes) {
      fs::path file = SceneFile(name);
      auto scene = LoadScene(file);
      ScaleResolution(scene.get(), flags.Num("res-scale"));
      int spp = flags.Int("spp");
      if (spp <= 0) spp = IntParam(scene->sampler.params, "pixelsamples", 16);
      fs::path exr = out / (name + ".exr"), keyFile = out / (name + ".key");
      const std::string key = "lsc_thesis v1 " + file.string() + " spp " + std::to_string(spp) + " res-scale " +
                              flags.Str("res-scale") + " seed " + flags.Str("seed");
      LightGroupImage buffers;
      std::string err;
      bool reused = false;
      if (flags.Int("reuse-buffers")) {
        std::ifstream k(keyFile);
        std::string have((std::istreambuf_iterator<char>(k)), std::istreambuf_iterator<char>());
        reused = have == key && fs::exists(exr) && ReadLightGroupExr(exr.string(), &buffers, &err);
      }
      TimedRender buf;
      if (!reused) {
        buf = RenderScene(*scene, spp, uint64_t(flags.Int("seed")), threads, /*halves=*/true);
        if (!WriteLightGroupExr(exr.string(), buf.image, &err)) std::printf("warning: %s\n", err.c_str());
        else std::ofstream(keyFile) << key;
        buf.image = LightGroupImage();
        // Read back, as --lsc-buffers would: the runs below use the file's buffers.
        if (!ReadLightGroupExr(exr.string(), &buffers, &err)) throw std::runtime_error(err);
      }
      const std::vector<std::vector<int>> groupLights = CheckBuffersMatchScene(*scene, buffers);
      const int before = int(scene->lights.size());
      if (reused)
        std::printf("%s: %d lights, buffers %dx%d %d spp (2 halves) reused from %s\n", name.c_str(), before,
                    buffers.Width(), buffers.Height(), spp, exr.c_str());
      else
        std::printf("%s: %d lights, buffers %dx%d %d spp (2 halves) in %.1f s wall / %.1f CPU s -> %s\n", name.c_str(),
                    before, buffers.Width(), buffers.Height(), spp, buf.wall, buf.cpu, exr.c_str());
      std::fflush(stdout);

      std::map<std::string, bool> said;
      auto runOnce = [&](const std::string &opt, int gens, uint64_t gaSeed, const Bounds *bounds) {
        LscOptions o;
        o.optimizer = opt;
        o.writeScene = false;
        o.verify = false;
        o.writeReport = false;
        // The thesis's protocol: the optimizer on the given buffers, judged by
        // the bounds on them (no confirmation pass, no objective).
        o.objective = LscObjective::Lights;
        o.optimizerSettings = {{"ga-mode", "float"},
                               {"ga-population", std::to_string(flags.Int("population"))},
                               {"ga-generations", std::to_string(std::max(1, gens))},
                               {"ga-seed", std::to_string(gaSeed)}};
        if (opt != "ga") o.optimizerSettings.clear();
        if (bounds) o.bounds = *bounds;
        double w0 = WallSeconds();
        LscResult r = LightSourceCleaner(o).Run(*scene, buffers);
        // Say what the LSC said (e.g. "spp too low for the bounds"), once per scene and optimizer.
        const std::string label = bounds ? "sparse@ga" : opt;
        if (!said[label]) {
          said[label] = true;
          for (const std::string &w : r.warnings) std::printf("  %s %s: warning: %s\n", name.c_str(), label.c_str(), w.c_str());
          if (!r.optimizerNotes.empty())
            std::printf("  %s %s: %s\n", name.c_str(), opt.c_str(), r.optimizerNotes.c_str());
          if (r.hasNoiseFloor && opt == "sparse" && !bounds)
            std::printf("  %s: noise floor (half A vs B) mean dE %.3f, p99 dE %.3f, relL1 %.4f\n", name.c_str(),
                        r.noiseFloor.meanDeltaE, r.noiseFloor.p99DeltaE, r.noiseFloor.relL1);
        }
        Run run;
        run.lights = r.lightsAfter;
        run.within = r.withinBounds;
        run.m = r.Chosen().change.estimate;  // the noise-aware estimate of the true change
        run.merged = r.fullMetrics;
        run.seconds = WallSeconds() - w0;
        run.scales = r.groupScales;
        csv.Row({name, label, std::to_string(gens), std::to_string(gaSeed), std::to_string(before),
                 std::to_string(run.lights), std::to_string(ThesisLights(name, gens)), run.within ? "1" : "0",
                 Fmt("%.4f", run.m.meanDeltaE), Fmt("%.4f", run.m.p99DeltaE), Fmt("%.5f", run.m.relL1),
                 Fmt("%.6f", run.m.simpleDifference), Fmt("%.4f", run.merged.meanDeltaE), Fmt("%.3f", run.seconds)});
        return run;
      };

      Row sparse{name, "sparse", 0, before, -1, {}, {}};
      sparse.runs.push_back(runOnce("sparse", 0, 0, nullptr));
      rows.push_back(sparse);
      for (const std::string &g : flags.List("generations")) {
        int gens = std::stoi(g);
        Row row{name, "ga", gens, before, ThesisLights(name, gens), {}, {}};
        for (const std::string &s : flags.List("seeds")) {
          Run ga = runOnce("ga", gens, std::stoull(s), nullptr);
          Bounds at;
          at.maxMeanDeltaE = BoundAt(ga.m.meanDeltaE);
          at.maxP99DeltaE = BoundAt(ga.m.p99DeltaE);
          at.maxRelL1 = BoundAt(ga.m.relL1);
          Run sp = runOnce("sparse", gens, std::stoull(s), &at);
          std::printf("  ga %4d gen. seed %s: %3d lights (mean dE %.3f, p99 %.2f, relL1 %.4f); sparse there: %3d "
                      "(%.3f, %.2f, %.4f) %s\n",
                      gens, s.c_str(), ga.lights, ga.m.meanDeltaE, ga.m.p99DeltaE, ga.m.relL1, sp.lights,
                      sp.m.meanDeltaE, sp.m.p99DeltaE, sp.m.relL1,
                      Compare(sp, ga) > 0 ? "fewer" : Compare(sp, ga) == 0 ? "TIE" : "NOT FEWER");
          if (flags.Int("optimality-check") && Compare(sp, ga) == 0) {
            ScaleProblem P = ProblemFor(*scene, buffers, at, groupLights);
            int fixedLights = 0;
            bool oneEach = true;
            for (int g = 0; g < P.NumGroups(); ++g)
              if (P.IsFixed(g)) fixedLights += int(groupLights[size_t(g)].size());
              else oneEach = oneEach && groupLights[size_t(g)].size() == 1;
            const int k = sp.lights - 1 - fixedLights;
            if (!oneEach) {
              std::printf("    optimality: skipped (a free group holds several lights)\n");
            } else {
              OptimalityResult o =
                  SearchOneFewer(P, k, flags.Int("optimality-top"), flags.Int("optimality-search-checks"), sp.scales);
              std::string kept;
              for (int g = 0; g < P.NumGroups(); ++g)
                if (!o.bestScales.empty() && o.bestScales[size_t(g)] > 0 && !P.IsFixed(g))
                  kept += " " + buffers.Groups()[size_t(g)].name + "=" + Fmt("%.3g", o.bestScales[size_t(g)]);
              std::printf("    optimality (%d lights: %d free groups + %d fixed): %lld subsets enumerated in %.1f s, "
                          "best %d true-checked, %d coordinate searches, %d true checks; %s; best: mean dE %.3f, p99 "
                          "%.2f, relL1 %.4f (%.2fx the bounds %.3f/%.2f/%.4f) at%s (%.1f s); surrogate RMS dL* of the checked subsets %.3f-%.3f, of the tie's answer %.3f\n",
                          sp.lights - 1, k, fixedLights, o.enumerated, o.enumSeconds, o.checked, o.searched,
                          o.trueChecks, o.passed ? "A PASSING SOLUTION WITH ONE LIGHT FEWER" : "none passes",
                          o.best.meanDeltaE, o.best.p99DeltaE, o.best.relL1, o.bestRatio, at.maxMeanDeltaE,
                          at.maxP99DeltaE, at.maxRelL1, kept.c_str(), o.seconds, o.firstRms, o.lastRms, o.referenceRms);
            }
            std::fflush(stdout);
          }
          row.runs.push_back(ga);
          row.sparseAt.push_back(sp);
        }
        rows.push_back(row);
        std::printf("  ga %4d generations done (%.0f s so far)\n", gens, WallSeconds() - t0);
        std::fflush(stdout);
      }
    }

    std::printf("\n%-14s %-9s %5s %-23s %7s %8s %8s %9s %10s %9s %7s %8s\n", "scene", "optim.", "gens",
                "lights (median [range])", "thesis", "mean dE", "p99 dE", "relL1", "simpleDiff", "merged dE", "bounds",
                "time s");
    auto printRow = [&](const Row &r, const std::string &label, const std::vector<Run> &runs, bool thesis) {
      std::vector<double> mean, p99, rel, sd, sec, merged;
      int within = 0;
      for (const Run &x : runs) {
        mean.push_back(x.m.meanDeltaE);
        p99.push_back(x.m.p99DeltaE);
        rel.push_back(x.m.relL1);
        sd.push_back(x.m.simpleDifference);
        merged.push_back(x.merged.meanDeltaE);
        sec.push_back(x.seconds);
        within += x.within;
      }
      std::string th = thesis && r.thesis >= 0 ? std::to_string(r.before) + "->" + std::to_string(r.thesis) : "-";
      std::printf("%-14s %-9s %5s %-23s %7s %8.3f %8.3f %9.5f %10.6f %9.3f %3d/%-3zu %8.2f\n", r.scene.c_str(),
                  label.c_str(), r.gens ? std::to_string(r.gens).c_str() : "-", LightsCell(runs, r.before).c_str(),
                  th.c_str(), Median(mean), Median(p99), Median(rel), Median(sd), Median(merged), within, runs.size(),
                  Median(sec));
    };
    std::ofstream dat(out / "lsc_thesis.dat");
    for (const Row &r : rows) {
      printRow(r, r.optimizer, r.runs, true);
      if (r.optimizer != "ga") continue;
      printRow(r, "sparse@ga", r.sparseAt, false);
      // Plot rows: thesis (no range), ga median [min, max], sparse at the GA's error [min, max], before.
      auto stats = [](const std::vector<Run> &runs, double *med, double *lo, double *hi) {
        std::vector<double> l;
        for (const Run &x : runs) l.push_back(x.lights);
        *med = Median(l);
        *lo = *std::min_element(l.begin(), l.end());
        *hi = *std::max_element(l.begin(), l.end());
      };
      double med, lo, hi, smed, slo, shi;
      stats(r.runs, &med, &lo, &hi);
      stats(r.sparseAt, &smed, &slo, &shi);
      double t = r.thesis >= 0 ? r.thesis : 0;
      dat << '"' << r.scene << "\\n" << r.gens << "\" " << t << " " << t << " " << t << " " << med << " " << lo << " "
          << hi << " " << smed << " " << slo << " " << shi << " " << r.before << " " << r.before << " " << r.before
          << "\n";
    }
    dat.close();
    std::printf("(metrics: the lsc's noise-aware estimate of the true change from the two half-sample sets, the "
                "decision metric; 'merged dE': plain mean deltaE on the merged buffers, noise included; 'bounds' = runs "
                "within their bounds: lsc's defaults for sparse and ga, the GA result's own error for sparse@ga)\n\n");

    // Verdicts: per GA result, sparse at its error keeps fewer lights (win),
    // as many (tie) or more / a larger error (loss).
    int scenesHold = 0;
    std::printf("claim \"sparse keeps fewer lights than ga at equal or smaller error\" (every GA result, sparse with "
                "the bounds set to that result's error):\n");
    for (const std::string &name : scenes) {
      int wins = 0, ties = 0, losses = 0, gaLights = 0, spLights = 0;
      for (const Row &r : rows)
        if (r.scene == name && r.optimizer == "ga")
          for (size_t i = 0; i < r.runs.size(); ++i) {
            int c = Compare(r.sparseAt[i], r.runs[i]);
            wins += c > 0;
            ties += c == 0;
            losses += c < 0;
            gaLights += r.runs[i].lights;
            spLights += r.sparseAt[i].lights;
          }
      const int total = wins + ties + losses;
      const bool holds = total > 0 && wins == total;
      scenesHold += holds;
      std::printf("  %-14s %s: fewer lights on %d/%d GA results, tie %d, not fewer %d (lights summed over them: sparse "
                  "%d, ga %d)\n",
                  name.c_str(), holds ? "HOLDS      " : "DOES NOT HOLD", wins, total, ties, losses, spLights, gaLights);
    }
    std::printf("claim holds on %d/%zu scenes\n", scenesHold, scenes.size());
    std::printf("total wall %.0f s; CSV %s\n", WallSeconds() - t0, (out / "lsc_thesis.csv").c_str());
    {
      std::ofstream gp(out / "lsc_thesis.gp");
      gp << "set terminal pngcairo size 1600,520 font 'sans,8' noenhanced\n"
         << "set output '" << (out / "lsc_thesis.png").string() << "'\n"
         << "set title \"Lights kept: thesis GA vs our GA (float, 15 chromosomes) vs sparse at each GA result's error "
            "(median, range over seeds)\"\n"
         << "set style data histograms\nset style histogram errorbars gap 2 lw 1\nset style fill solid 0.8 border -1\n"
         << "set ylabel 'lights kept'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset grid ytics\nset key top left\n"
         << "set bmargin 5\nset xtics rotate by -45\n"
         << "plot '" << (out / "lsc_thesis.dat").string()
         << "' using 11:12:13:xtic(1) title 'lights before' lc rgb '#bbbbbb', "
            "'' using 2:3:4 title 'thesis GA' lc rgb '#888888', "
            "'' using 5:6:7 title 'our GA' lc rgb '#d9534f', '' using 8:9:10 title \"sparse at the GA's error\" lc rgb '#3a7dc9'\n";
    }
    Plot(out / "lsc_thesis.gp", out / "lsc_thesis.png");
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_lsc_thesis: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
