#pragma once
// Iterative refinement, shared by every KKT solve of both methods: the
// factorizations are of regularized (and, near the end, badly scaled)
// matrices, and a few corrections against the true system recover the
// digits they lose. Private to the solver.

namespace grasplmi::solver::detail {

struct Refinement {
  double tolerance;  ///< enough: the residual at most this, relative to the right side
  int max_passes;
};

/// Runs correct() (solve for the residual with the factorization, add the
/// correction) while residual() (fills it, returns its size) exceeds
/// `enough`, passes remain (r.max_passes), and each pass at least halves it
/// (a factor too far off makes refinement stall, not converge).
template <typename Residual, typename Correct>
void refine(const Refinement& r, double enough, Residual&& residual, Correct&& correct) {
  double last = -1;
  for (int pass = 0; pass < r.max_passes; ++pass) {  // (no residual formed that no pass would use)
    const double res = residual();
    if (!(res > enough) || (last >= 0 && !(res < 0.5 * last))) return;
    last = res;
    correct();
  }
}

}  // namespace grasplmi::solver::detail
