#include "lsc/sparse_solver.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>

#include "lsc/gram.h"
#include "lsc/nnls.h"

namespace lsc {

namespace {

struct PathState {
  std::vector<double> x;  // per free group (local index)
  double error = 0;
  int removed = -1;       // local index removed at this step (-1: initial fit)
};

std::vector<int> Support(const std::vector<double> &x) {
  std::vector<int> s;
  for (int i = 0; i < int(x.size()); ++i)
    if (x[size_t(i)] > 0) s.push_back(i);
  return s;
}

// Exact NNLS refit on support \ {j}, warm-started from x.
double RefitWithout(const GramSystem &sys, const std::vector<double> &x, const std::vector<int> &support, int j,
                    std::vector<double> &out) {
  std::vector<int> allowed;
  allowed.reserve(support.size());
  for (int i : support)
    if (i != j) allowed.push_back(i);
  out = x;
  out[size_t(j)] = 0;
  return SolveNNLS(sys, allowed, out);
}

// Best single removal from x's support (excluding `exclude`), by the cheap
// downdate score then exact refits of the best `exact` candidates.
bool BestRemoval(const GramSystem &sys, const std::vector<double> &x, int exact, int exclude,
                 std::vector<double> &bestX, double &bestErr, int &bestJ) {
  std::vector<int> P = Support(x);
  if (P.empty()) return false;
  const int k = int(P.size());
  // Inverse of G_PP (ridge-guarded) for the downdate scores x_j^2 / Ginv_jj.
  std::vector<double> L(size_t(k) * k);
  double maxDiag = 0;
  for (int i : P) maxDiag = std::max(maxDiag, sys.At(i, i));
  double ridge = 1e-12 * std::max(maxDiag, 1e-300);
  bool ok = false;
  for (int attempt = 0; attempt < 8 && !ok; ++attempt, ridge *= 100) {
    for (int r = 0; r < k; ++r)
      for (int c = 0; c <= r; ++c) L[size_t(r) * k + c] = sys.At(P[size_t(r)], P[size_t(c)]) + (r == c ? ridge : 0);
    ok = CholeskyFactor(L, k);
  }
  std::vector<std::pair<double, int>> scores;
  std::vector<double> e(static_cast<size_t>(k));
  for (int r = 0; r < k; ++r) {
    if (P[size_t(r)] == exclude) continue;
    double inv = 1;
    if (ok) {
      std::fill(e.begin(), e.end(), 0.0);
      e[size_t(r)] = 1;
      CholeskySolve(L, k, e);
      inv = e[size_t(r)];
    }
    double xj = x[size_t(P[size_t(r)])];
    scores.push_back({inv > 0 ? xj * xj / inv : 0.0, P[size_t(r)]});
  }
  if (scores.empty()) return false;
  std::sort(scores.begin(), scores.end());
  bestErr = INFINITY;
  bestJ = -1;
  std::vector<double> trial;
  for (int c = 0; c < std::min<int>(exact, int(scores.size())); ++c) {
    int j = scores[size_t(c)].second;
    double err = RefitWithout(sys, x, P, j, trial);
    if (err < bestErr || (err == bestErr && j < bestJ)) {
      bestErr = err;
      bestJ = j;
      bestX = trial;
    }
  }
  return bestJ >= 0;
}

}  // namespace

ScaleSolution SparseScaleSolver::Solve(const ScaleProblem &problem) const {
  auto t0 = std::chrono::steady_clock::now();
  ScaleSolution sol;
  const int G = problem.NumGroups();
  sol.scales.assign(size_t(G), 1.f);
  BoundsChecker checker(problem);

  std::vector<int> freeGroups;
  for (int g = 0; g < G; ++g)
    if (!problem.IsFixed(g)) freeGroups.push_back(g);
  const int n = int(freeGroups.size());

  auto toScales = [&](const std::vector<double> &x) {
    std::vector<float> s(size_t(G), 1.f);
    for (int i = 0; i < n; ++i) s[size_t(freeGroups[size_t(i)])] = RoundScale(float(x[size_t(i)]));
    return s;
  };
  auto finish = [&](const std::vector<float> &scales) {
    sol.scales = scales;
    BoundsChecker::Result r = checker.Check(scales, false);
    sol.withinBounds = r.within;
    sol.checkMetrics = r.check;
    sol.fullMetrics = r.full;
    sol.trueEvaluations = checker.Evaluations();
    sol.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sol;
  };
  if (n == 0) {
    sol.notes = "no removable light group";
    return finish(sol.scales);
  }

  // ---- surrogate ----
  GroupImageView fitView(*problem.buffers, problem.FitHalf());
  int factor = DownsampledBasis::FactorFor(fitView.Width(), fitView.Height(), options_.gramMaxPixels);
  DownsampledBasis basis(fitView, factor, DownsampledBasis::Channels::RGB);
  // The plain Gram of the fit half, not the cross-half one (gram.h): that
  // one is unbiased but indefinite, and NNLS on it finds "exact" fits that
  // are not (measured on dragon50 at 256 spp: an initial fit with 16 of 50
  // lights at surrogate error 0, far outside the true bounds). The plain
  // Gram's noise only shrinks noisy groups' scales a little; the true checks
  // are noise-aware.
  GramSystem sys = BuildLabWeightedGram(basis, freeGroups, problem.fixedGroups, problem.exposure);
  auto since = [&](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  char buf[160];
  std::snprintf(buf, sizeof(buf), "surrogate %dx%d (1/%d) ready after %.2f s; ", basis.Width(), basis.Height(),
                factor, since(t0));
  sol.notes += buf;
  auto tPath = std::chrono::steady_clock::now();
  const double entries = double(basis.Stride());
  auto rms = [&](double err) { return std::sqrt(std::max(0.0, err) / entries); };

  // ---- elimination path ----
  std::vector<PathState> path;
  {
    PathState s0;
    s0.x.assign(size_t(n), 0.0);
    std::vector<int> all(static_cast<size_t>(n));
    std::iota(all.begin(), all.end(), 0);
    s0.error = SolveNNLS(sys, all, s0.x);
    path.push_back(s0);
  }
  sol.trace.push_back({0, rms(path[0].error), int(Support(path[0].x).size()) + (G - n), rms(path[0].error)});
  const double stopRms = 50.0;  // far beyond any acceptable state (50 dL* RMS)
  for (int step = 1; step <= n; ++step) {
    PathState next;
    int j = -1;
    if (!BestRemoval(sys, path.back().x, options_.exactRefitsPerStep, -1, next.x, next.error, j)) break;
    next.removed = j;
    path.push_back(next);
    int on = int(Support(next.x).size()) + (G - n);
    sol.trace.push_back({step, rms(next.error), on, rms(next.error)});
    if (options_.progress && !options_.progress(step, n, rms(next.error), on)) {
      sol.notes += "cancelled; ";
      break;
    }
    if (rms(next.error) > stopRms) break;
  }

  std::snprintf(buf, sizeof(buf), "path of %zu states in %.2f s; ", path.size(), since(tPath));
  sol.notes += buf;
  auto tChecks = std::chrono::steady_clock::now();
  // ---- true bounds along the path ----
  std::vector<char> tested(path.size(), 0), passed(path.size(), 0);
  auto test = [&](int i) {
    if (!tested[size_t(i)]) {
      tested[size_t(i)] = 1;
      passed[size_t(i)] = checker.Check(toScales(path[size_t(i)].x), true, false).within;
    }
    return bool(passed[size_t(i)]);
  };
  int best = -1;
  if (test(0)) {
    int lo = 0, hi = int(path.size()) - 1;  // invariant: lo passes
    while (lo < hi) {
      int mid = (lo + hi + 1) / 2;
      if (test(mid)) lo = mid;
      else hi = mid - 1;
    }
    best = lo;
    // Probe a little past the first failure in case the error is not monotone.
    for (int probe = best + 1; probe < int(path.size()) && probe <= best + 3; ++probe)
      if (test(probe)) best = probe;
  }
  std::vector<double> x;
  std::vector<std::vector<double>> accepted;  // states that passed the check half, in order
  if (best >= 0) {
    x = path[size_t(best)].x;
    accepted.push_back(x);
  } else {
    // Even the full refit fails (e.g. the fit half's noise): start from the
    // original scales and remove with true checks only.
    x.assign(size_t(n), 1.0);
    sol.notes += "initial refit failed the bounds, started from the original scales; ";
  }

  // ---- greedy continuation with true checks ----
  std::vector<char> notRemovable(static_cast<size_t>(n), 0);
  for (;;) {
    std::vector<int> P = Support(x);
    std::vector<std::pair<double, int>> cand;
    std::vector<std::vector<double>> xs(static_cast<size_t>(n));
    for (int j : P) {
      if (notRemovable[size_t(j)]) continue;
      double err = RefitWithout(sys, x, P, j, xs[size_t(j)]);
      cand.push_back({err, j});
    }
    std::sort(cand.begin(), cand.end());
    bool removedOne = false;
    for (int c = 0; c < std::min<int>(options_.trueChecksPerStep, int(cand.size())); ++c) {
      int j = cand[size_t(c)].second;
      if (checker.Check(toScales(xs[size_t(j)]), true, false).within) {
        x = xs[size_t(j)];
        accepted.push_back(x);
        removedOne = true;
        break;
      }
      notRemovable[size_t(j)] = 1;
    }
    if (!removedOne) break;
  }

  // ---- swap refinement: +1 removed group, -2 kept groups ----
  for (int round = 0; round < options_.swapRounds; ++round) {
    std::vector<int> K = Support(x);
    if (K.size() < 2) break;
    std::vector<std::pair<double, int>> grad;
    for (int j = 0; j < n; ++j) {
      if (x[size_t(j)] > 0) continue;
      double w = sys.b[size_t(j)];
      for (int i : K) w -= sys.At(j, i) * x[size_t(i)];
      if (w > 0) grad.push_back({-w, j});
    }
    std::sort(grad.begin(), grad.end());
    bool improved = false;
    for (int c = 0; c < std::min<int>(options_.swapCandidates, int(grad.size())) && !improved; ++c) {
      int j = grad[size_t(c)].second;
      std::vector<int> allowed = K;
      allowed.push_back(j);
      std::vector<double> y = x;
      SolveNNLS(sys, allowed, y);
      if (!(y[size_t(j)] > 0)) continue;
      double err;
      int r1, r2;
      std::vector<double> y1, y2;
      if (!BestRemoval(sys, y, options_.exactRefitsPerStep, j, y1, err, r1)) continue;
      if (!BestRemoval(sys, y1, options_.exactRefitsPerStep, j, y2, err, r2)) continue;
      if (Support(y2).size() >= K.size()) continue;
      if (checker.Check(toScales(y2), true, false).within) {
        x = y2;
        accepted.push_back(x);
        improved = true;
      }
    }
    if (!improved) break;
  }

  std::snprintf(buf, sizeof(buf), "%d true evaluations in %.2f s; ", checker.Evaluations(), since(tChecks));
  sol.notes += buf;
  // Simplest scales: a kept light whose scale can be its nearest whole
  // number (1 = statement untouched, 2 = replaces a twin) without breaking
  // the bounds gets it. Least-squares refits spread small changes over every
  // kept light; on noisy buffers those changes are mostly noise.
  std::vector<float> scales = toScales(x);
  {
    std::vector<std::pair<float, int>> order;
    for (int g = 0; g < G; ++g)
      if (scales[size_t(g)] > 0 && !problem.IsFixed(g)) {
        float nice = std::max(1.f, std::round(scales[size_t(g)]));
        if (nice != scales[size_t(g)]) order.push_back({std::fabs(nice - scales[size_t(g)]), g});
      }
    std::sort(order.begin(), order.end());
    int snapped = 0;
    // All at once first (the usual outcome), one by one otherwise.
    std::vector<float> all = scales;
    for (auto [dist, g] : order) all[size_t(g)] = std::max(1.f, std::round(scales[size_t(g)]));
    if (order.size() > 1 && checker.Check(all, true, false).within) {
      scales = all;
      snapped = int(order.size());
      order.clear();
    }
    for (auto [dist, g] : order) {
      std::vector<float> trial = scales;
      trial[size_t(g)] = std::max(1.f, std::round(scales[size_t(g)]));
      if (checker.Check(trial, true, false).within) {
        scales = trial;
        ++snapped;
      }
    }
    if (snapped) sol.notes += std::to_string(snapped) + " scales snapped to whole numbers; ";
  }
  // The search accepted on the check half alone; the answer must also pass
  // on the merged image. Walk back through the accepted states if not.
  if (problem.buffers->NumHalves() >= 2 && !problem.noiseAware && !checker.Check(scales, false).within) {
    scales.assign(size_t(G), 1.f);
    for (auto it = accepted.rbegin(); it != accepted.rend(); ++it) {
      std::vector<float> c = toScales(*it);
      if (checker.Check(c, false).within) {
        scales = c;
        break;
      }
    }
    sol.notes += "sparsest state failed on the merged image, stepped back; ";
  }
  ScaleSolution out = finish(scales);
  if (!out.withinBounds && best < 0) {
    // Nothing removable passes: the original scales are the trivial answer.
    out.notes += "no removal keeps the bounds; ";
  }
  return out;
}

}  // namespace lsc
