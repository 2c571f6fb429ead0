// Non-negative least squares on the normal equations (Gram form):
//   minimise  E(x) = x^T G x - 2 b^T x + c   subject to x >= 0,
//   x_i = 0 for variables not allowed,
// by Lawson and Hanson's active-set method. The optimizers' problems are
// small (one variable per light group, k <= a few hundred) while the pixels
// are many, so everything after the Gram matrix costs O(k^2)..O(k^3) and no
// pixel is touched.
//
// Robust to exactly dependent columns (coincident duplicate lights):
// variables enter the passive set one at a time and only when their gradient
// is significant, so a duplicate of a passive column never enters; the
// passive-set systems are solved by Cholesky with a tiny ridge as a guard.
#pragma once
#include <cstddef>
#include <vector>

namespace lsc {

// Symmetric positive semi-definite k x k matrix in row-major doubles.
struct GramSystem {
  int n = 0;
  std::vector<double> G;  // n*n
  std::vector<double> b;  // n
  double c = 0;           // t^T W t: E(0)
  double At(int i, int j) const { return G[size_t(i) * size_t(n) + size_t(j)]; }
  // E(x) for a full-length x.
  double Error(const std::vector<double> &x) const;
};

// Solves the NNLS over `allowed` (indices into the system). x: on input, a
// feasible warm start (x >= 0, zero outside `allowed`; may be all zero); on
// output the solution (zero outside `allowed`). Returns E(x).
double SolveNNLS(const GramSystem &sys, const std::vector<int> &allowed, std::vector<double> &x);

// Cholesky factorisation of the sub-matrix G[idx, idx] + ridge * I in place
// (lower triangle, row-major m x m). Returns false if not positive definite.
bool CholeskyFactor(std::vector<double> &A, int m);
// Solves L L^T z = rhs in place.
void CholeskySolve(const std::vector<double> &L, int m, std::vector<double> &rhs);

}  // namespace lsc
