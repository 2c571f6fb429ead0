#include "lsc/sparse_solver.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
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
void LocalRemovalCandidates(const GramSystem &sys, const std::vector<double> &x, int j, int maxPartners,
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

namespace {

// One run of the solver: its state, and one method per documented step
// (sparse_solver.h). Solve() calls them in order.
class SparseSolve {
 public:
  SparseSolve(const ScaleProblem &problem, const SparseSolverOptions &options)
      : problem_(problem), o_(options), checker_(problem), t0_(Clock::now()), G_(problem.NumGroups()) {
    for (int g = 0; g < G_; ++g)
      if (!problem.IsFixed(g)) free_.push_back(g);
    n_ = int(free_.size());
    scales_.assign(size_t(G_), 1.f);
  }
  bool HasFreeGroups() const { return n_ > 0; }

  void BuildSurrogate();       // 1
  void EliminationPath();      // 2
  void CheckPath();            // 3
  void GreedyContinuation();   // 4
  void SwapRefinement();       // 5
  void SnapScales();           // 6
  void LocalRemovals();        // 7
  ScaleSolution Finish(const std::string &note = "");

 private:
  using Clock = std::chrono::steady_clock;
  struct Candidate {
    double error;
    int removed;
    std::vector<double> x;
  };
  static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  double Rms(double err) const { return std::sqrt(std::max(0.0, err) / entries_); }
  // Scales of the free groups' state x (rounded, the fixed groups at 1), and back.
  std::vector<float> ToScales(const std::vector<double> &x) const {
    std::vector<float> s(size_t(G_), 1.f);
    for (int i = 0; i < n_; ++i) s[size_t(free_[size_t(i)])] = RoundScale(float(x[size_t(i)]));
    return s;
  }
  std::vector<double> ToFree(const std::vector<float> &scales) const {
    std::vector<double> x(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) x[size_t(i)] = scales[size_t(free_[size_t(i)])];
    return x;
  }
  bool Passes(const std::vector<float> &scales) { return checker_.Check(scales, true, false).within; }
  void Accept(const std::vector<double> &x) {
    x_ = x;
    accepted_.push_back(ToScales(x));
  }
  void Note(const char *fmt, ...) __attribute__((format(printf, 2, 3)));

  const ScaleProblem &problem_;
  const SparseSolverOptions &o_;
  BoundsChecker checker_;
  Clock::time_point t0_;
  int G_, n_ = 0;
  std::vector<int> free_;          // free groups; local index i -> group free_[i]
  GramSystem sys_;                 // the surrogate on the free groups
  double entries_ = 1;             // surrogate entries (for its RMS)
  std::vector<PathState> path_;    // step 2
  int best_ = -1;                  // step 3: the sparsest path state that passed
  std::vector<double> x_;          // the current answer (free groups)
  std::vector<float> scales_;      // the current answer (all groups), from step 6 on
  std::vector<std::vector<float>> accepted_;  // every accepted answer, in order
  ScaleSolution sol_;
};

void SparseSolve::Note(const char *fmt, ...) {
  char buf[200];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  sol_.notes += buf;
}

// 1. The Lab-weighted least-squares surrogate on box-downsampled buffers.
void SparseSolve::BuildSurrogate() {
  GroupImageView fitView(*problem_.buffers, problem_.FitHalf());
  const int factor = DownsampledBasis::FactorFor(fitView.Width(), fitView.Height(), o_.gramMaxPixels);
  DownsampledBasis basis(fitView, factor, DownsampledBasis::Channels::RGB);
  // The plain Gram of the fit half, not the cross-half one (gram.h): that
  // one is unbiased but indefinite, and NNLS on it finds "exact" fits that
  // are not (measured on dragon50 at 256 spp: an initial fit with 16 of 50
  // lights at surrogate error 0, far outside the true bounds). The plain
  // Gram's noise only shrinks noisy groups' scales a little; the checks are
  // noise-aware.
  sys_ = BuildLabWeightedGram(basis, free_, problem_.fixedGroups, problem_.exposure);
  entries_ = double(basis.Stride());
  Note("surrogate %dx%d (1/%d) ready after %.2f s; ", basis.Width(), basis.Height(), factor, Since(t0_));
}

// 2. Backward elimination on the surrogate: a path of ever sparser NNLS fits.
void SparseSolve::EliminationPath() {
  const auto t = Clock::now();
  PathState s0;
  s0.x.assign(size_t(n_), 0.0);
  std::vector<int> all(static_cast<size_t>(n_));
  std::iota(all.begin(), all.end(), 0);
  s0.error = SolveNNLS(sys_, all, s0.x);
  path_.push_back(s0);
  sol_.trace.push_back({0, Rms(s0.error), int(Support(s0.x).size()) + (G_ - n_), Rms(s0.error)});
  const double stopRms = 50.0;  // far beyond any acceptable state (50 dL* RMS)
  for (int step = 1; step <= n_; ++step) {
    PathState next;
    int j = -1;
    if (!BestRemoval(sys_, path_.back().x, o_.exactRefitsPerStep, -1, next.x, next.error, j)) break;
    next.removed = j;
    path_.push_back(next);
    const int on = int(Support(next.x).size()) + (G_ - n_);
    sol_.trace.push_back({step, Rms(next.error), on, Rms(next.error)});
    if (o_.progress && !o_.progress(step, n_, Rms(next.error), on)) {
      Note("cancelled; ");
      break;
    }
    if (Rms(next.error) > stopRms) break;
  }
  Note("path of %zu states in %.2f s; ", path_.size(), Since(t));
}

// 3. The checks along the path: binary search for the sparsest passing
// state (the error grows along the path), then a few states past it.
void SparseSolve::CheckPath() {
  std::vector<char> tested(path_.size(), 0), passed(path_.size(), 0);
  auto test = [&](int i) {
    if (!tested[size_t(i)]) {
      tested[size_t(i)] = 1;
      passed[size_t(i)] = Passes(ToScales(path_[size_t(i)].x));
    }
    return bool(passed[size_t(i)]);
  };
  if (test(0)) {
    int lo = 0, hi = int(path_.size()) - 1;  // invariant: lo passes
    while (lo < hi) {
      int mid = (lo + hi + 1) / 2;
      if (test(mid)) lo = mid;
      else hi = mid - 1;
    }
    best_ = lo;
    for (int probe = best_ + 1; probe < int(path_.size()) && probe <= best_ + 3; ++probe)
      if (test(probe)) best_ = probe;
  }
  if (best_ >= 0) {
    Accept(path_[size_t(best_)].x);
  } else {
    // Even the full refit fails (e.g. the fit half's noise): start from the
    // original scales and remove with checks only.
    x_.assign(size_t(n_), 1.0);
    Note("initial refit failed the bounds, started from the original scales; ");
  }
}

// 4. Greedy continuation: the surrogate's best removals, a few checks each.
// A group that fails is not tried again (the thesis's "skip lights that can
// never be removed", applied lazily where it saves checks).
void SparseSolve::GreedyContinuation() {
  std::vector<char> notRemovable(static_cast<size_t>(n_), 0);
  for (;;) {
    std::vector<int> P = Support(x_);
    std::vector<std::pair<double, int>> cand;
    std::vector<std::vector<double>> xs(static_cast<size_t>(n_));
    for (int j : P) {
      if (notRemovable[size_t(j)]) continue;
      cand.push_back({RefitWithout(sys_, x_, P, j, xs[size_t(j)]), j});
    }
    std::sort(cand.begin(), cand.end());
    bool removedOne = false;
    for (int c = 0; c < std::min<int>(o_.trueChecksPerStep, int(cand.size())); ++c) {
      const int j = cand[size_t(c)].second;
      if (Passes(ToScales(xs[size_t(j)]))) {
        Accept(xs[size_t(j)]);
        removedOne = true;
        break;
      }
      notRemovable[size_t(j)] = 1;
    }
    if (!removedOne) break;
  }
}

// 5. Swaps: add back the removed group with the largest surrogate gradient,
// remove the two best on the surrogate; accepted when the check passes.
void SparseSolve::SwapRefinement() {
  const auto t = Clock::now();
  for (int round = 0; round < o_.swapRounds; ++round) {
    std::vector<int> K = Support(x_);
    if (K.size() < 2) break;
    std::vector<std::pair<double, int>> grad;
    for (int j = 0; j < n_; ++j) {
      if (x_[size_t(j)] > 0) continue;
      double w = sys_.b[size_t(j)];
      for (int i : K) w -= sys_.At(j, i) * x_[size_t(i)];
      if (w > 0) grad.push_back({-w, j});
    }
    std::sort(grad.begin(), grad.end());
    bool improved = false;
    for (int c = 0; c < std::min<int>(o_.swapCandidates, int(grad.size())) && !improved; ++c) {
      const int j = grad[size_t(c)].second;
      std::vector<int> allowed = K;
      allowed.push_back(j);
      std::vector<double> y = x_;
      SolveNNLS(sys_, allowed, y);
      if (!(y[size_t(j)] > 0)) continue;
      double err;
      int r1, r2;
      std::vector<double> y1, y2;
      if (!BestRemoval(sys_, y, o_.exactRefitsPerStep, j, y1, err, r1)) continue;
      if (!BestRemoval(sys_, y1, o_.exactRefitsPerStep, j, y2, err, r2)) continue;
      if (Support(y2).size() >= K.size()) continue;
      if (Passes(ToScales(y2))) {
        Accept(y2);
        improved = true;
      }
    }
    if (!improved) break;
  }
  Note("%d checks in %.2f s; ", checker_.Evaluations(), Since(t));
}

// 6. Simplest scales: each kept light's scale becomes its nearest whole
// number >= 1 when the check still passes (1 = its statement stays
// untouched, 2 = it replaces a twin), closest first; all at once first.
void SparseSolve::SnapScales() {
  scales_ = ToScales(x_);
  std::vector<std::pair<float, int>> order;
  for (int g = 0; g < G_; ++g)
    if (scales_[size_t(g)] > 0 && !problem_.IsFixed(g)) {
      const float nice = std::max(1.f, std::round(scales_[size_t(g)]));
      if (nice != scales_[size_t(g)]) order.push_back({std::fabs(nice - scales_[size_t(g)]), g});
    }
  std::sort(order.begin(), order.end());
  int snapped = 0;
  std::vector<float> all = scales_;
  for (auto [dist, g] : order) all[size_t(g)] = std::max(1.f, std::round(scales_[size_t(g)]));
  if (order.size() > 1 && Passes(all)) {
    scales_ = all;
    snapped = int(order.size());
    order.clear();
  }
  for (auto [dist, g] : order) {
    std::vector<float> trial = scales_;
    trial[size_t(g)] = std::max(1.f, std::round(scales_[size_t(g)]));
    if (Passes(trial)) {
      scales_ = trial;
      ++snapped;
    }
  }
  if (snapped) {
    accepted_.push_back(scales_);
    Note("%d scales snapped to whole numbers; ", snapped);
  }
}

// 7. Local removals: remove one light and refit only the 1-3 partners that
// best take over its light on the surrogate (everyone else keeps its
// scale); when none passes, a coordinate search on the checked metrics over
// the nearest candidates' changed scales. A full NNLS refit spreads the
// change over every kept light, which keeps the least-squares error low but
// not the per-pixel p99; a GA finds answers like "drop light 5, raise light
// 4 to 1.28" that no full refit reaches. Bounded numbers of checks.
void SparseSolve::LocalRemovals() {
  const auto t = Clock::now();
  const int evalsBefore = checker_.Evaluations();
  // A check costs about its pixel count: the budget is set for 640x480 and
  // grows on smaller images (at most 8x); the search runs only below
  // 640x480 (all of localSearchChecks from 320x192 down).
  const double pixelRatio = 640.0 * 480.0 / std::max(1.0, double(problem_.buffers->NumPixels()));
  int budget = int(o_.localRemovalChecks * std::clamp(pixelRatio, 1.0, 8.0));
  int searchBudget = int(o_.localSearchChecks * std::clamp((pixelRatio - 1) / 4, 0.0, 1.0));
  int removedLocal = 0;
  bool removedOne = false;
  auto accept = [&](const std::vector<float> &trial) {
    scales_ = trial;
    accepted_.push_back(trial);
    removedOne = true;
    ++removedLocal;
  };
  while (budget > 0) {
    const std::vector<double> xs = ToFree(scales_);
    std::vector<LocalCandidate> cand;
    for (int j : Support(xs)) LocalRemovalCandidates(sys_, xs, j, o_.localRefitPartners, cand);
    std::stable_sort(cand.begin(), cand.end(), [](const LocalCandidate &a, const LocalCandidate &b) {
      return a.error < b.error || (a.error == b.error && a.removed < b.removed);
    });
    removedOne = false;
    std::vector<std::vector<float>> tried;
    std::vector<std::pair<double, std::vector<float>>> near;  // failed candidates: (bounds ratio, scales)
    for (const LocalCandidate &c : cand) {
      if (budget <= 0) break;
      std::vector<float> trial = ToScales(c.x);
      if (std::find(tried.begin(), tried.end(), trial) != tried.end()) continue;
      tried.push_back(trial);
      --budget;
      const BoundsChecker::Result r0 = checker_.Check(trial, false, false);
      if (r0.within) {
        accept(trial);
        break;
      }
      near.push_back({BoundsRatio(r0.check, problem_.bounds), trial});
    }
    std::stable_sort(near.begin(), near.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
    for (size_t k = 0; k < near.size() && k < size_t(o_.localSearchStarts) && !removedOne &&
                       near[k].first <= o_.localSearchMaxRatio;
         ++k) {
      std::vector<float> cur = near[k].second;
      double ratio = near[k].first;
      std::vector<int> moved;
      for (int g = 0; g < G_; ++g)
        if (cur[size_t(g)] > 0 && cur[size_t(g)] != scales_[size_t(g)]) moved.push_back(g);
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
              const BoundsChecker::Result r = checker_.Check(trial, false, false);
              if (r.within) {
                accept(trial);
                break;
              }
              const double q = BoundsRatio(r.check, problem_.bounds);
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
  Note("local removals: %d lights, %d checks in %.2f s; ", removedLocal, checker_.Evaluations() - evalsBefore,
       Since(t));
}

// The answer's own check (on the merged image too), and the frontier: the
// last accepted answer for each light count, sparsest last.
ScaleSolution SparseSolve::Finish(const std::string &note) {
  if (x_.empty() && n_ > 0) x_.assign(size_t(n_), 1.0);
  BoundsChecker::Result r = checker_.Check(scales_, false);
  if (!r.within) {
    // Rounding differences between chained and fresh combinations can
    // decide at a bound of zero (a removed twin): walk back through the
    // accepted answers.
    for (auto it = accepted_.rbegin(); it != accepted_.rend() && !r.within; ++it)
      if (*it != scales_) {
        BoundsChecker::Result q = checker_.Check(*it, false);
        if (q.within) {
          scales_ = *it;
          r = q;
          Note("final check failed, stepped back to an earlier answer; ");
        }
      }
  }
  if (!r.within && best_ < 0) Note("no removal keeps the bounds; ");
  sol_.notes += note;
  sol_.scales = scales_;
  sol_.withinBounds = r.within;
  sol_.checkMetrics = r.check;
  sol_.estimateMetrics = r.change.estimate;
  sol_.fullMetrics = r.full;
  // Frontier: one answer per light count, fewer lights along it.
  auto on = [](const std::vector<float> &s) {
    int k = 0;
    for (float v : s) k += v != 0;
    return k;
  };
  for (const std::vector<float> &a : accepted_) {
    if (a == scales_ && r.within) continue;
    while (!sol_.frontier.empty() && on(sol_.frontier.back()) <= on(a)) sol_.frontier.pop_back();
    sol_.frontier.push_back(a);
  }
  if (r.within) {
    while (!sol_.frontier.empty() && on(sol_.frontier.back()) <= on(scales_)) sol_.frontier.pop_back();
    sol_.frontier.push_back(scales_);
  }
  sol_.trueEvaluations = checker_.Evaluations();
  sol_.seconds = Since(t0_);
  return sol_;
}

}  // namespace

ScaleSolution SparseScaleSolver::Solve(const ScaleProblem &problem) const {
  SparseSolve run(problem, options_);
  if (!run.HasFreeGroups()) return run.Finish("no removable light group; ");
  run.BuildSurrogate();
  run.EliminationPath();
  run.CheckPath();
  run.GreedyContinuation();
  run.SwapRefinement();
  run.SnapScales();
  run.LocalRemovals();
  return run.Finish();
}

LSC_REGISTER_PLUGIN(ScaleOptimizerRegistry, "sparse",
                    (ScaleOptimizerEntry{"sparse non-negative regression on a perceptual surrogate, checked on the pixels "
                                         "(default)",
                                         {},
                                         [](const SettingValues &, const ProgressCallback &progress) {
                                           SparseSolverOptions o;
                                           o.progress = progress;
                                           return std::unique_ptr<ScaleOptimizer>(new SparseScaleSolver(o));
                                         },
                                         "elimination step", "surrogate RMS error (dL*)"}));

}  // namespace lsc
