#include "lsc/ga_optimizer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cstdlib>
#include <stdexcept>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include "lsc/gram.h"
#include "lsc/nnls.h"

namespace lsc {

namespace {

// Fitness on the downsampled display luminance. Owns the target, the basis
// and the fixed groups' contribution.
class LuminanceFitness {
 public:
  LuminanceFitness(const ScaleProblem &problem, const GeneticOptions &o, const std::vector<int> &genes)
      : o_(o), genes_(genes) {
    GroupImageView view(*problem.buffers, problem.FitHalf());
    int f = DownsampledBasis::FactorFor(view.Width(), view.Height(), o.fitnessMaxPixels);
    basis_ = DownsampledBasis(view, f, DownsampledBasis::Channels::Luminance);
    const size_t n = basis_.Stride();
    exposure_ = problem.exposure;
    base_.assign(n, 0.f);
    std::vector<float> all(size_t(basis_.NumGroups()), 1.f), fixed(size_t(basis_.NumGroups()), 0.f);
    for (int g = 0; g < basis_.NumGroups(); ++g)
      if (problem.IsFixed(g)) fixed[size_t(g)] = 1.f;
    std::vector<float> t(n);
    basis_.Combine(all.data(), t.data());
    basis_.Combine(fixed.data(), base_.data());
    targetY_.resize(n);
    for (size_t i = 0; i < n; ++i) targetY_[i] = Display(t[i]);
  }

  size_t Entries() const { return basis_.Stride(); }
  const DownsampledBasis &Basis() const { return basis_; }

  // Difference for gene values x (scratch: Entries() floats).
  double Difference(const std::vector<float> &x, std::vector<float> &scratch) const {
    const size_t n = basis_.Stride();
    std::copy(base_.begin(), base_.end(), scratch.begin());
    for (size_t k = 0; k < genes_.size(); ++k) {
      float s = x[k];
      if (s == 0) continue;
      const float *src = basis_.Group(genes_[k]);
      float *o = scratch.data();
      for (size_t i = 0; i < n; ++i) o[i] += s * src[i];
    }
    double sum = 0;
    const bool mse = o_.difference == GeneticOptions::Difference::MeanSquared;
    for (size_t i = 0; i < n; ++i) {
      double d = double(targetY_[i]) - Display(scratch[i]);
      sum += mse ? d * d : std::fabs(d);
    }
    return sum / double(n);
  }

  double Fitness(const std::vector<float> &x, std::vector<float> &scratch, double *diff) const {
    double d = Difference(x, scratch);
    if (diff) *diff = d;
    if (!(d < o_.threshold)) return DBL_MAX;
    int on = 0;
    for (float v : x) on += v != 0;
    return o_.weightLightcount * on + o_.weightDifference * d;
  }

 private:
  float Display(float y) const {
    y *= exposure_;
    return SrgbEncodeFast(y < 0 ? 0.f : (y > 1 ? 1.f : y));
  }
  const GeneticOptions &o_;
  const std::vector<int> &genes_;
  DownsampledBasis basis_;
  std::vector<float> base_, targetY_;
  float exposure_ = 1;
};

}  // namespace

ScaleSolution GeneticScaleOptimizer::Solve(const ScaleProblem &problem) const {
  auto t0 = std::chrono::steady_clock::now();
  const GeneticOptions &o = options_;
  ScaleSolution sol;
  const int G = problem.NumGroups();
  std::vector<int> genes;
  for (int g = 0; g < G; ++g)
    if (!problem.IsFixed(g)) genes.push_back(g);
  const int n = int(genes.size());
  const bool binary = o.mode == GeneticOptions::Mode::Binary;
  const int N = std::max(1, o.populationSize);

  BoundsChecker checker(problem);
  auto toScales = [&](const std::vector<float> &x) {
    std::vector<float> s(size_t(G), 1.f);
    for (int k = 0; k < n; ++k) s[size_t(genes[size_t(k)])] = RoundScale(x[size_t(k)]);
    return s;
  };
  auto finish = [&](const std::vector<float> &x) {
    sol.scales = toScales(x);
    BoundsChecker::Result r = checker.Check(sol.scales, false);
    sol.withinBounds = r.within;
    sol.checkMetrics = r.check;
    sol.estimateMetrics = r.change.estimate;
    sol.fullMetrics = r.full;
    sol.trueEvaluations = checker.Evaluations();
    sol.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sol;
  };
  std::vector<float> ones(size_t(n), 1.f);
  if (n == 0) {
    sol.notes = "no removable light group";
    return finish(ones);
  }

  LuminanceFitness fit(problem, o, genes);
  std::vector<std::vector<float>> scratch(size_t(N) + 1, std::vector<float>(fit.Entries()));

  // ---- the thesis's speed-up: genes that can never be switched off ----
  std::vector<char> essential(static_cast<size_t>(n), 0);
  if (o.skipEssentialLights) {
    GramSystem sys;
    if (!binary) {
      sys = BuildLabWeightedGram(fit.Basis(), genes, problem.fixedGroups, problem.exposure);
    }
    tbb::parallel_for(0, n, [&](int k) {
      std::vector<float> x = ones, buf(fit.Entries());
      x[size_t(k)] = 0;
      if (fit.Difference(x, buf) < o.threshold) return;
      if (!binary) {
        std::vector<int> allowed;
        for (int i = 0; i < n; ++i)
          if (i != k) allowed.push_back(i);
        std::vector<double> xd(size_t(n), 1.0);
        xd[size_t(k)] = 0;
        SolveNNLS(sys, allowed, xd);
        std::vector<float> xf(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) xf[size_t(i)] = float(xd[size_t(i)]);
        if (fit.Difference(xf, buf) < o.threshold) return;
      }
      essential[size_t(k)] = 1;
    });
    for (int k = 0; k < n; ++k)
      if (essential[size_t(k)]) sol.essentialGroups.push_back(genes[size_t(k)]);
  }
  std::vector<int> mutable_;
  for (int k = 0; k < n; ++k)
    if (!essential[size_t(k)]) mutable_.push_back(k);

  // ---- initial population ----
  std::mt19937_64 rng(o.seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto randInt = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  std::vector<std::vector<float>> pop(size_t(N), ones);
  if (o.randomEvery5th)
    for (int i = 4; i < N; i += 5)
      for (int k : mutable_) pop[size_t(i)][size_t(k)] = binary ? float(randInt(0, 1)) : float(uni(0, 1));
  std::vector<double> fitness(static_cast<size_t>(N)), diffs(static_cast<size_t>(N));
  std::vector<char> dirty(size_t(N), 1);
  auto evaluate = [&]() {
    tbb::parallel_for(0, N, [&](int i) {
      if (!dirty[size_t(i)]) return;
      fitness[size_t(i)] = fit.Fitness(pop[size_t(i)], scratch[size_t(i)], &diffs[size_t(i)]);
      dirty[size_t(i)] = 0;
    });
  };

  auto mutate = [&](std::vector<float> &x) {
    if (mutable_.empty()) return;
    int k = mutable_[size_t(randInt(0, int(mutable_.size()) - 1))];
    float &v = x[size_t(k)];
    if (binary) {
      v = v != 0 ? 0.f : 1.f;
      return;
    }
    double step = uni(0, o.maxMutationStep);
    double nv = randInt(0, 1) ? v + step : v - step;
    if (v < 0.8f) nv = std::min(nv, 1.0);
    if (nv < o.snapToZero) nv = 0;
    v = float(nv);
  };
  auto crossover = [&](const std::vector<float> &a, const std::vector<float> &b) {
    std::vector<float> c = a;
    if (n < 2) return c;
    int cut = randInt(1, n - 1);
    for (int k = cut; k < n; ++k) c[size_t(k)] = b[size_t(k)];
    return c;
  };

  std::vector<int> order(static_cast<size_t>(N));
  auto tournament = [&]() {
    int a = randInt(0, N - 1), b = randInt(0, N - 1);
    return fitness[size_t(a)] <= fitness[size_t(b)] ? a : b;
  };
  evaluate();
  for (int gen = 1; gen <= o.generations; ++gen) {
    // Sort (stable: ties keep their order, deterministic).
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fitness[size_t(a)] < fitness[size_t(b)]; });
    std::vector<std::vector<float>> sorted(static_cast<size_t>(N));
    std::vector<double> sf(static_cast<size_t>(N)), sd(static_cast<size_t>(N));
    for (int i = 0; i < N; ++i) {
      sorted[size_t(i)] = pop[size_t(order[size_t(i)])];
      sf[size_t(i)] = fitness[size_t(order[size_t(i)])];
      sd[size_t(i)] = diffs[size_t(order[size_t(i)])];
    }
    pop.swap(sorted);
    fitness.swap(sf);
    diffs.swap(sd);
    // Build the next generation from the sorted one.
    std::vector<std::vector<float>> next = pop;
    for (int i = 1; i < N; ++i) {
      if (uni(0, 1) >= o.alteredFraction) continue;
      if (uni(0, 1) < o.mutationProbability) {
        next[size_t(i)] = pop[size_t(tournament())];
        mutate(next[size_t(i)]);
      } else {
        int a = tournament(), b = tournament();
        next[size_t(i)] = crossover(pop[size_t(a)], pop[size_t(b)]);
      }
      dirty[size_t(i)] = 1;
    }
    pop.swap(next);
    evaluate();
    int best = 0;
    for (int i = 1; i < N; ++i)
      if (fitness[size_t(i)] < fitness[size_t(best)]) best = i;
    int on = 0;
    for (float v : pop[size_t(best)]) on += v != 0;
    on += G - n;
    sol.trace.push_back({gen, fitness[size_t(best)], on, diffs[size_t(best)]});
    if (o.progress && !o.progress(gen, o.generations, fitness[size_t(best)], on)) {
      sol.notes += "cancelled at generation " + std::to_string(gen) + "; ";
      break;
    }
  }
  int best = 0;
  for (int i = 1; i < N; ++i)
    if (fitness[size_t(i)] < fitness[size_t(best)]) best = i;
  return finish(pop[size_t(best)]);
}

namespace {

float GaFloat(const std::string &name, const std::string &v) {
  char *end = nullptr;
  errno = 0;
  const float x = std::strtof(v.c_str(), &end);
  if (v.empty() || errno || *end || !std::isfinite(x))
    throw std::invalid_argument("lsc setting '" + name + "' expects a number, got '" + v + "'");
  return x;
}
long long GaInt(const std::string &name, const std::string &v, long long lo, long long hi) {
  char *end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || errno || *end || x < lo || x > hi)
    throw std::invalid_argument("lsc setting '" + name + "' expects an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got '" + v + "'");
  return x;
}
bool GaBool(const std::string &name, const std::string &v) {
  if (v == "on" || v == "true" || v == "1" || v == "yes") return true;
  if (v == "off" || v == "false" || v == "0" || v == "no") return false;
  throw std::invalid_argument("lsc setting '" + name + "' expects on or off, got '" + v + "'");
}

const std::vector<OptimizerSetting> &GaSettings() {
  static const std::vector<OptimizerSetting> s = {
      {"ga-mode", "binary | float (default float: the thesis's 'include light-group scales')"},
      {"ga-population", "chromosomes per generation (default 15)"},
      {"ga-generations", "generations (default 1000)"},
      {"ga-seed", "the GA's random seed (default 1)"},
      {"ga-weight-lightcount", "fitness weight of the number of lights on"},
      {"ga-weight-difference", "fitness weight of the difference"},
      {"ga-threshold", "mean per-pixel luminance error above which a chromosome is unfit"},
      {"ga-difference", "simple | mse: the thesis's difference measure"},
      {"ga-max-mutation-step", "largest change of a scale by one mutation"},
      {"ga-random-every-5th", "random initial values for every 5th chromosome (default off)"},
  };
  return s;
}

}  // namespace

void GeneticOptions::Apply(const std::string &n, const std::string &v) {
  if (n == "ga-mode") {
    if (v == "binary") mode = Mode::Binary;
    else if (v == "float") mode = Mode::Float;
    else throw std::invalid_argument("lsc setting '" + n + "' expects binary or float, got '" + v + "'");
  } else if (n == "ga-population") {
    populationSize = int(GaInt(n, v, 2, 100000));
  } else if (n == "ga-generations") {
    generations = int(GaInt(n, v, 1, 100000000));
  } else if (n == "ga-seed") {
    seed = uint64_t(GaInt(n, v, 0, (1LL << 62)));
  } else if (n == "ga-weight-lightcount") {
    weightLightcount = GaFloat(n, v);
  } else if (n == "ga-weight-difference") {
    weightDifference = GaFloat(n, v);
  } else if (n == "ga-threshold") {
    threshold = GaFloat(n, v);
  } else if (n == "ga-difference") {
    if (v == "simple") difference = Difference::Simple;
    else if (v == "mse") difference = Difference::MeanSquared;
    else throw std::invalid_argument("lsc setting '" + n + "' expects simple or mse, got '" + v + "'");
  } else if (n == "ga-max-mutation-step") {
    maxMutationStep = GaFloat(n, v);
  } else if (n == "ga-random-every-5th") {
    randomEvery5th = GaBool(n, v);
  } else {
    throw std::invalid_argument("unknown GA setting '" + n + "'");
  }
}

LSC_REGISTER_PLUGIN(ScaleOptimizerRegistry, "ga",
                    (ScaleOptimizerEntry{"the thesis's genetic algorithm (fitness: light count + luminance difference)",
                                         GaSettings(),
                                         [](const SettingValues &values, const ProgressCallback &progress) {
                                           GeneticOptions o;
                                           for (const auto &[name, value] : values) o.Apply(name, value);
                                           o.progress = progress;
                                           return std::unique_ptr<ScaleOptimizer>(new GeneticScaleOptimizer(o));
                                         },
                                         "generation", "best fitness"}));

}  // namespace lsc
