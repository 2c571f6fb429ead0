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


// Removal of j from x where only the groups in `partners` are refit (NNLS on
// that small subset, every other kept group keeps its scale): the reduced
// system is G_SS y = b_S - G_SF x_F. Returns E of the result.
double LocalRefitWithout(const GramSystem &sys, const std::vector<double> &x, int j, const std::vector<int> &partners,
                         std::vector<double> &out) {
  out = x;
  out[size_t(j)] = 0;
  const int m = int(partners.size());
  if (m == 0) return sys.Error(out);
  GramSystem sub;
  sub.n = m;
  sub.G.resize(size_t(m) * m);
  sub.b.resize(size_t(m));
  for (int r = 0; r < m; ++r) {
    int pr = partners[size_t(r)];
    for (int c = 0; c < m; ++c) sub.G[size_t(r) * m + c] = sys.At(pr, partners[size_t(c)]);
    double rhs = sys.b[size_t(pr)];
    for (int i = 0; i < sys.n; ++i)
      if (out[size_t(i)] > 0 && std::find(partners.begin(), partners.end(), i) == partners.end())
        rhs -= sys.At(pr, i) * out[size_t(i)];
    sub.b[size_t(r)] = rhs;
  }
  std::vector<int> all(static_cast<size_t>(m));
  std::iota(all.begin(), all.end(), 0);
  std::vector<double> y(static_cast<size_t>(m));
  for (int r = 0; r < m; ++r) y[size_t(r)] = out[size_t(partners[size_t(r)])];
  SolveNNLS(sub, all, y);
  for (int r = 0; r < m; ++r) out[size_t(partners[size_t(r)])] = y[size_t(r)];
  return sys.Error(out);
}

// Local removal candidates for j (see SparseSolverOptions::localRemovalChecks):
// partners chosen by forward selection on the surrogate, one to `maxPartners`,
// plus the runner-up single partners. Appends (surrogate error, j, state).
struct LocalCandidate {
  double error;
  int removed;
  std::vector<double> x;
};
void LocalRemovals(const GramSystem &sys, const std::vector<double> &x, int j, int maxPartners,
                   std::vector<LocalCandidate> &out) {
  std::vector<int> K;
  for (int i : Support(x))
    if (i != j) K.push_back(i);
  std::vector<int> chosen;
  std::vector<double> trial;
  for (int m = 1; m <= maxPartners && m <= int(K.size()); ++m) {
    std::vector<std::pair<double, int>> ranked;
    for (int i : K) {
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      std::vector<int> S = chosen;
      S.push_back(i);
      ranked.push_back({LocalRefitWithout(sys, x, j, S, trial), i});
    }
    if (ranked.empty()) break;
    std::sort(ranked.begin(), ranked.end());
    // The runner-up single partners too: the surrogate's best partner is not
    // always the one that keeps p99 (the metrics are per pixel, it is not).
    const int singles = m == 1 ? std::min<int>(3, int(ranked.size())) : 1;
    for (int r = 0; r < singles; ++r) {
      std::vector<int> S = chosen;
      S.push_back(ranked[size_t(r)].second);
      LocalCandidate c{0, j, {}};
      c.error = LocalRefitWithout(sys, x, j, S, c.x);
      out.push_back(std::move(c));
    }
    chosen.push_back(ranked[0].second);
  }
}


}  // namespace

double BoundsRatio(const MetricValues &m, const Bounds &b) {
  double r = 0;
  if (b.useMeanDeltaE) r = std::max(r, m.meanDeltaE / std::max(1e-9f, b.maxMeanDeltaE));
  if (b.useP99DeltaE) r = std::max(r, m.p99DeltaE / std::max(1e-9f, b.maxP99DeltaE));
  if (b.useRelL1) r = std::max(r, m.relL1 / std::max(1e-9f, b.maxRelL1));
  return r;
}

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
  // Its inverse: the free groups' scales of a full scale vector.
  auto toFree = [&](const std::vector<float> &scales) {
    std::vector<double> x(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) x[size_t(i)] = scales[size_t(freeGroups[size_t(i)])];
    return x;
  };
  auto finishWith = [&](const std::vector<float> &scales, const BoundsChecker::Result &r) {
    sol.scales = scales;
    sol.withinBounds = r.within;
    sol.checkMetrics = r.check;
    sol.fullMetrics = r.full;
    sol.trueEvaluations = checker.Evaluations();
    sol.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sol;
  };
  auto finish = [&](const std::vector<float> &scales) { return finishWith(scales, checker.Check(scales, false)); };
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
  // Local removals: remove one light and let only a few partners take over
  // its light (every other kept light keeps its scale, usually the whole
  // number just snapped to). A full NNLS refit spreads the change over every
  // kept light, which keeps the least-squares error low but not the p99 of
  // per-pixel deltaE; a GA finds answers like "drop light 5, raise light 4
  // to 1.28" that no full refit reaches. Candidates are ranked on the
  // surrogate, at most localRemovalChecks true checks in all.
  // The answer so far, checked before the local moves below: the checker
  // builds each candidate from the last one, so after other candidates the
  // same scales can differ by rounding, which decides at bounds of zero (a
  // removed twin: 2 x A vs A + A). Without a local removal this stays the
  // final check, as it was without the local moves.
  const std::vector<float> beforeLocal = scales;
  const BoundsChecker::Result beforeLocalCheck = checker.Check(scales, false);
  int removedLocal = 0;
  {
    auto tLocal = std::chrono::steady_clock::now();
    const int evalsBefore = checker.Evaluations();
    // A check costs about its pixel count: the budget is set for 640x480
    // and grows on smaller images (at most 8x); the search runs only below
    // 640x480 (all of localSearchChecks from 320x192 down).
    const double pixelRatio = 640.0 * 480.0 / std::max(1.0, double(problem.buffers->NumPixels()));
    int budget = int(options_.localRemovalChecks * std::clamp(pixelRatio, 1.0, 8.0));
    int searchBudget = int(options_.localSearchChecks * std::clamp((pixelRatio - 1) / 4, 0.0, 1.0));
    bool removedOne = false;
    auto accept = [&](const std::vector<float> &trial, std::vector<double> state) {
      scales = trial;
      accepted.push_back(std::move(state));
      removedOne = true;
      ++removedLocal;
    };
    while (budget > 0) {
      const std::vector<double> xs = toFree(scales);
      std::vector<LocalCandidate> cand;
      for (int j : Support(xs)) LocalRemovals(sys, xs, j, options_.localRefitPartners, cand);
      std::stable_sort(cand.begin(), cand.end(), [](const LocalCandidate &a, const LocalCandidate &b) {
        return a.error < b.error || (a.error == b.error && a.removed < b.removed);
      });
      removedOne = false;
      std::vector<std::vector<float>> tried;
      std::vector<std::pair<double, std::vector<float>>> near;  // failed candidates: (bounds ratio, scales)
      for (const LocalCandidate &c : cand) {
        if (budget <= 0) break;
        std::vector<float> trial = toScales(c.x);
        if (std::find(tried.begin(), tried.end(), trial) != tried.end()) continue;
        tried.push_back(trial);
        --budget;
        BoundsChecker::Result r0 = checker.Check(trial, false, false);
        if (r0.within) {
          accept(trial, c.x);
          break;
        }
        near.push_back({BoundsRatio(r0.check, problem.bounds), trial});
      }
      // None passes: polish the nearest few on the true metrics, moving
      // only the scales they changed (coordinate search, steps 0.1 -> 0.025).
      std::stable_sort(near.begin(), near.end(),
                       [](const auto &a, const auto &b) { return a.first < b.first; });
      for (size_t t = 0; t < near.size() && t < size_t(options_.localSearchStarts) && !removedOne &&
                         near[t].first <= options_.localSearchMaxRatio;
           ++t) {
        std::vector<float> cur = near[t].second;
        double ratio = near[t].first;
        std::vector<int> moved;
        for (int g = 0; g < G; ++g)
          if (cur[size_t(g)] > 0 && cur[size_t(g)] != scales[size_t(g)]) moved.push_back(g);
        for (float step = 0.1f; step > 0.02f && searchBudget > 0 && !removedOne; step *= 0.5f) {
          bool better = true;
          while (better && searchBudget > 0 && !removedOne) {
            better = false;
            for (int g : moved) {
              for (float dir : {1.f, -1.f}) {
                if (searchBudget <= 0 || removedOne) break;
                std::vector<float> trial = cur;
                trial[size_t(g)] = RoundScale(std::max(0.05f, cur[size_t(g)] + dir * step));
                if (trial == cur) continue;
                --searchBudget;
                BoundsChecker::Result r = checker.Check(trial, false, false);
                if (r.within) {
                  accept(trial, toFree(trial));
                  break;
                }
                double q = BoundsRatio(r.check, problem.bounds);
                if (q < ratio) {
                  ratio = q;
                  cur = trial;
                  better = true;
                  break;
                }
              }
            }
          }
        }
      }
      if (!removedOne) break;
    }
    std::snprintf(buf, sizeof(buf), "local removals: %d lights, %d true evaluations in %.2f s; ", removedLocal,
                  checker.Evaluations() - evalsBefore, since(tLocal));
    sol.notes += buf;
  }
  BoundsChecker::Result finalCheck = beforeLocalCheck;
  if (removedLocal > 0) {
    // Accepted on the check half alone; with the merged image too, or undone.
    finalCheck = checker.Check(scales, false);
    if (!finalCheck.within && beforeLocalCheck.within) {
      scales = beforeLocal;
      finalCheck = beforeLocalCheck;
      sol.notes += "local removals undone (failed with the merged image); ";
    }
  }
  // The search accepted on the check half alone; the answer must also pass
  // on the merged image. Walk back through the accepted states if not.
  bool steppedBack = false;
  if (problem.buffers->NumHalves() >= 2 && !problem.noiseAware && !finalCheck.within) {
    steppedBack = true;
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
  ScaleSolution out = steppedBack ? finish(scales) : finishWith(scales, finalCheck);
  if (!out.withinBounds && best < 0) {
    // Nothing removable passes: the original scales are the trivial answer.
    out.notes += "no removal keeps the bounds; ";
  }
  return out;
}

}  // namespace lsc
