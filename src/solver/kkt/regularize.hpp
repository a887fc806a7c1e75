#pragma once
// The regularized factorization of the dense and grouped back ends (the
// block elimination, schur.cpp, keeps its own shift loop on Eigen's LLT,
// and its global variables get the proximal term once). A proximal term,
// `proximal (1 + max_i |H_ii|)` on the diagonal, keeps variables that no
// block determines solvable; near the boundary a matrix can also lose
// definiteness to rounding, and a shift 100 times larger is tried then, up
// to 1e-4 of the diagonal. Refinement (refinement.hpp) works against the
// unshifted system, so the shift changes the work, not the answer.
// Private to the solver.

#include <algorithm>
#include <cmath>

#include "../small_dense.hpp"

namespace grasplmi::solver::detail {

/// L = the Cholesky factor (small_dense.hpp's layout) of the m x m
/// column-major H plus the smallest such shift that factors; false if none
/// does. N > 0 fixes m = N at compile time.
template <int N = 0>
bool regularized_cholesky(const double* H, int m, double proximal, double* L) {
  if (N > 0) m = N;
  double big = 0;
  for (int i = 0; i < m; ++i) big = std::max(big, std::abs(H[i * m + i]));
  for (double shift = proximal; shift > 0 && shift < 1e-4; shift *= 100) {
    std::copy(H, H + m * m, L);
    for (int i = 0; i < m; ++i) L[i * m + i] += shift * (1.0 + big);
    if (cholesky<N>(L, m)) return true;
  }
  return false;
}

}  // namespace grasplmi::solver::detail
