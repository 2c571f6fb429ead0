#include "lsc/nnls.h"

#include <algorithm>
#include <cmath>

namespace lsc {

double GramSystem::Error(const std::vector<double> &x) const {
  double e = c;
  for (int i = 0; i < n; ++i) {
    if (x[size_t(i)] == 0) continue;
    double gx = 0;
    const double *row = &G[size_t(i) * size_t(n)];
    for (int j = 0; j < n; ++j) gx += row[j] * x[size_t(j)];
    e += x[size_t(i)] * (gx - 2 * b[size_t(i)]);
  }
  return std::max(0.0, e);
}

bool CholeskyFactor(std::vector<double> &A, int m) {
  for (int j = 0; j < m; ++j) {
    double d = A[size_t(j) * m + j];
    for (int k = 0; k < j; ++k) d -= A[size_t(j) * m + k] * A[size_t(j) * m + k];
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    A[size_t(j) * m + j] = d;
    for (int i = j + 1; i < m; ++i) {
      double s = A[size_t(i) * m + j];
      for (int k = 0; k < j; ++k) s -= A[size_t(i) * m + k] * A[size_t(j) * m + k];
      A[size_t(i) * m + j] = s / d;
    }
  }
  return true;
}

void CholeskySolve(const std::vector<double> &L, int m, std::vector<double> &rhs) {
  for (int i = 0; i < m; ++i) {
    double s = rhs[size_t(i)];
    for (int k = 0; k < i; ++k) s -= L[size_t(i) * m + k] * rhs[size_t(k)];
    rhs[size_t(i)] = s / L[size_t(i) * m + i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = rhs[size_t(i)];
    for (int k = i + 1; k < m; ++k) s -= L[size_t(k) * m + i] * rhs[size_t(k)];
    rhs[size_t(i)] = s / L[size_t(i) * m + i];
  }
}

namespace {

// z = argmin on the passive set (unconstrained), with a ridge guard that
// grows until the factorisation succeeds.
void SolvePassive(const GramSystem &sys, const std::vector<int> &P, std::vector<double> &z) {
  const int m = int(P.size());
  double maxDiag = 0;
  for (int i : P) maxDiag = std::max(maxDiag, sys.At(i, i));
  double ridge = 1e-13 * std::max(maxDiag, 1e-300);
  std::vector<double> A(size_t(m) * m);
  for (int attempt = 0; attempt < 8; ++attempt, ridge *= 100) {
    for (int r = 0; r < m; ++r)
      for (int c = 0; c <= r; ++c) A[size_t(r) * m + c] = sys.At(P[size_t(r)], P[size_t(c)]) + (r == c ? ridge : 0);
    if (CholeskyFactor(A, m)) break;
  }
  z.assign(size_t(m), 0);
  for (int r = 0; r < m; ++r) z[size_t(r)] = sys.b[size_t(P[size_t(r)])];
  CholeskySolve(A, m, z);
  for (double &v : z)
    if (!std::isfinite(v)) v = 0;
}

}  // namespace

double SolveNNLS(const GramSystem &sys, const std::vector<int> &allowed, std::vector<double> &x) {
  const int n = sys.n;
  x.resize(size_t(n), 0.0);
  std::vector<char> ok(static_cast<size_t>(n), 0), inP(size_t(n), 0), blocked(size_t(n), 0);
  for (int i : allowed) ok[size_t(i)] = 1;
  double maxB = 0, maxDiag = 0;
  for (int i = 0; i < n; ++i) {
    if (!ok[size_t(i)] || !(x[size_t(i)] > 0)) x[size_t(i)] = 0;
    if (ok[size_t(i)]) {
      maxB = std::max(maxB, std::fabs(sys.b[size_t(i)]));
      maxDiag = std::max(maxDiag, sys.At(i, i));
    }
  }
  if (maxB == 0 || maxDiag == 0) {
    std::fill(x.begin(), x.end(), 0.0);
    return sys.c;
  }
  const double tol = 1e-10 * maxB;
  std::vector<int> P;
  for (int i = 0; i < n; ++i)
    if (x[size_t(i)] > 0) { P.push_back(i); inP[size_t(i)] = 1; }

  std::vector<double> z;
  auto inner = [&]() {
    for (int guard = 0; guard < 4 * n + 8 && !P.empty(); ++guard) {
      SolvePassive(sys, P, z);
      bool allPos = true;
      for (double v : z) allPos = allPos && v > 0;
      if (allPos) {
        for (size_t r = 0; r < P.size(); ++r) x[size_t(P[r])] = z[r];
        return;
      }
      double alpha = 1;
      for (size_t r = 0; r < P.size(); ++r) {
        if (z[r] <= 0) {
          double xi = x[size_t(P[r])];
          alpha = std::min(alpha, xi / (xi - z[r]));
        }
      }
      std::vector<int> keep;
      for (size_t r = 0; r < P.size(); ++r) {
        double &xi = x[size_t(P[r])];
        xi += alpha * (z[r] - xi);
        if (xi <= 1e-12) {  // scales are O(1): the blocking variable lands on ~0
          xi = 0;
          inP[size_t(P[r])] = 0;
        } else {
          keep.push_back(P[r]);
        }
      }
      P.swap(keep);
    }
  };

  inner();
  for (int iter = 0; iter < 3 * n + 8; ++iter) {
    int best = -1;
    double bestW = tol;
    for (int j = 0; j < n; ++j) {
      if (!ok[size_t(j)] || inP[size_t(j)] || blocked[size_t(j)]) continue;
      double w = sys.b[size_t(j)];
      const double *row = &sys.G[size_t(j) * size_t(n)];
      for (int i : P) w -= row[i] * x[size_t(i)];
      if (w > bestW) { bestW = w; best = j; }
    }
    if (best < 0) break;
    P.push_back(best);
    inP[size_t(best)] = 1;
    inner();
    if (x[size_t(best)] <= 0) blocked[size_t(best)] = 1;  // numerically dependent: never retry
  }
  return sys.Error(x);
}

}  // namespace lsc
