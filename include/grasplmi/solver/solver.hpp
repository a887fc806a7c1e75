#pragma once
/// \file solver.hpp
/// An interior-point solver for the class of section IV of the paper:
///
///     minimize    c'y + sum_{j in L} w_j log det B_j(y)^-1
///     subject to  A y = b,  B_j(y) >= 0 for every block j,
///
/// each block affine in y and a scalar, an arrow (second-order cone) or a
/// small dense LMI (see cones.hpp). Blocks in L must be strictly positive
/// definite. It knows nothing of grasps.
///
/// Two methods (`Settings::method`):
/// - primal-dual, for problems with no log-det terms (LP, SOCP, SDP): the
///   homogeneous self-dual embedding in Nesterov-Todd scaling with Mehrotra
///   predictor-corrector steps. It needs no start, and it ends optimal, or
///   infeasible or unbounded with the certificate. Its duality gap holds up to
///   residuals of at most `feastol` (relative).
/// - barrier: a primal barrier (path-following) method on
///   `F_mu(y) = c'y + sum_L w_j phi_j + mu sum_{not L} phi_j` with Newton steps
///   on `A y = b`, started by the paper's Phase I (Optimization Problem 5,
///   minimize t with B(y) + t I >= 0) unless a strictly feasible warm start is
///   given. Every Newton step also yields a dual point that satisfies the dual
///   equality exactly; whenever it lies in the dual cones, it certifies a bound
///   on `objective - optimum` (see docs/design.md, "Certificates").
///
/// The barrier method solves its Newton systems by block elimination:
/// variables that only small blocks share form independent groups,
/// eliminated one by one onto a small dense Schur complement of the equality
/// rows, the widely shared variables and the wide blocks, so that one
/// iteration is linear in the number of groups. The primal-dual method picks
/// a dense, grouped or block-elimination KKT back end
/// (`Settings::linear_solver`).

#include "grasplmi/solver/cones.hpp"
#include "grasplmi/solver/problem.hpp"
#include "grasplmi/solver/result.hpp"
#include "grasplmi/solver/settings.hpp"

namespace grasplmi::solver {

/// A solver sized once from a problem; solves reuse its workspace.
class Solver {
 public:
  Solver();
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  /// Allocates everything the settings can run (a margin under the
  /// primal-dual method never needs the barrier method's machinery; a warm
  /// start under `automatic` does). Throws std::invalid_argument on
  /// malformed data.
  void setup(const Problem& problem, const Settings& settings = {});
  /// Replaces `c`, `A`, `b` and block offsets/coefficients of the same shape
  /// (sequences of nearby problems) without allocating.
  void update_linear_cost(const Eigen::Ref<const VecX>& c);
  void update_equality(const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b);
  void update_block(int j, const Eigen::Ref<const MatX>& coef, const Eigen::Ref<const VecX>& offset);
  /// All of them at once: `c`, `A`, `b` and every block's coefficients and
  /// offset from a problem of the structure set up, as the calls above one
  /// by one would leave the solver (the equilibration chosen at setup kept),
  /// in one pass. Throws std::invalid_argument on another structure.
  void update_data(const Problem& problem);
  /// The solver as setup(problem, its settings) would leave it, for a
  /// problem of the structure set up (sizes, blocks' kinds, sizes, variables
  /// and log-det weights): the data are written in place into what setup
  /// allocated (only the equality rows' SVD and the equilibration test
  /// allocate scratch of their own). What depends on the data is decided
  /// again as setup decides it (equilibration first or not, the block
  /// elimination's groups, the rank of A); a problem of another structure,
  /// or one whose data call for equilibration first, is set up anew.
  void update(const Problem& problem);
  /// New settings; a change of method, linear solver or margin_only builds
  /// what they run (and allocates), the others do not.
  void update_settings(const Settings& settings);

  /// Solves from scratch: the primal-dual method where it applies, else Phase I
  /// from the least-norm solution of A y = b and the barrier method.
  const Result& solve();
  /// Solves from a warm start with the barrier method (under `automatic`);
  /// Phase I runs only if the start is not strictly feasible. The
  /// primal-dual method (`primal_dual`, or margin-only problems) has no use
  /// for a start and ignores it.
  const Result& solve(const Eigen::Ref<const VecX>& y_start);

  void set_callback(Callback cb);
  const Result& result() const;
  const Problem& problem() const;
  /// How many times setup has run (update counts where it set up anew).
  int setups() const;

 private:
  struct Impl;
  Impl* impl_;
};

/// One-shot convenience: setup (with Settings::warm_start off) and one
/// solve from scratch.
Result solve(const Problem& problem, const Settings& settings = {});

}  // namespace grasplmi::solver
