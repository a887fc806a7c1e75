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
/// Both solve their Newton systems by block elimination: variables that only
/// small blocks share form independent groups, eliminated one by one onto a
/// small dense Schur complement of the equality rows, the widely shared
/// variables and the wide blocks, so that one iteration is linear in the
/// number of groups.

#include <chrono>
#include <functional>
#include <string_view>
#include <vector>

#include "grasplmi/solver/cones.hpp"

namespace grasplmi::solver {

/// One constraint block `B_j(y) >= 0`, through `w = offset + coef * y[vars]`.
struct Block {
  ConeKind kind = ConeKind::nonnegative;
  int size = 1;                 ///< matrix size q (nonnegative: 1)
  std::vector<int> vars;        ///< the variables it depends on
  MatX coef;                    ///< dim x vars.size()
  VecX offset;                  ///< dim
  bool in_log_det = false;      ///< whether `weight * log det B_j^-1` is in the objective
  double weight = 1.0;          ///< w_j > 0 when in_log_det
};

/// The problem data.
struct Problem {
  int num_variables = 0;
  VecX c;              ///< num_variables
  MatX A;              ///< equality rows x num_variables (may have 0 rows)
  VecX b;
  std::vector<Block> blocks;
};

/// Which interior-point method solves a problem.
enum class Method {
  /// primal-dual for problems without log-det terms solved from scratch;
  /// the barrier method for log-det problems and warm starts
  automatic,
  /// homogeneous self-dual embedding, Nesterov-Todd scaling, Mehrotra steps
  /// (log-det problems fall back to the barrier method)
  primal_dual,
  /// the primal barrier method with Phase I (section IV.D, Remark 4)
  barrier,
};
std::string_view to_string(Method method);

/// How the primal-dual method solves its reduced Newton (KKT) systems. A
/// choice the problem's structure does not allow falls back to the next
/// general one (dense, then grouped, then block elimination);
/// `Info::linear_solver` says which ran.
enum class LinearSolver {
  /// dense for at most 6 variables, or where the equality rows leave at
  /// most 16 free directions (a small grasp's closure or feasibility), else
  /// grouped where the variables fall into groups of at most 16 (a grasp's
  /// contacts), else dense for problems of at most 256 variables (blocks
  /// that touch most of them, as a large grasp's z-form, or a hand's effort
  /// rows tying all contacts together), else block elimination
  automatic,
  /// one dense Cholesky factor (at most 256 variables). With equality rows
  /// that leave at most 16 free directions the method runs in those (x =
  /// x0 + N x~, N an orthonormal basis of A's null space) and maps the
  /// point, the multipliers and any certificate back.
  dense,
  /// each group of variables that blocks tie together eliminated onto the
  /// shared (global) variables and the equality rows (groups of at most 16)
  grouped,
  /// the barrier method's block elimination, for any structure
  block_elimination,
};
std::string_view to_string(LinearSolver linear_solver);

/// Solver settings, each with its default. `validate()` throws
/// std::invalid_argument naming a bad field.
struct Settings {
  double abstol = 1e-9;        ///< stop when the certified gap <= abstol
  double reltol = 1e-9;        ///< ... or gap <= reltol * |objective|
  /// primal-dual method: relative residuals of the equations at most this
  double feastol = 1e-9;
  /// A solve that stops short of abstol/reltol/feastol (rounding jams it)
  /// but whose best point has a certified gap and residuals within this
  /// (relative) ends `optimal_inaccurate` (ECOS's and CVXPY's convention).
  double reduced_tol = 1e-6;
  Method method = Method::automatic;
  LinearSolver linear_solver = LinearSolver::automatic;  ///< primal-dual method only
  int max_iterations = 500;    ///< iterations of either method, Phase I included
  double mu_factor = 30.0;     ///< barrier reduction per centering
  /// Centered enough to reduce mu when the Newton decrement of F_mu / mu is
  /// below this (it is also the radius in which certificates are valid).
  double centering = 0.5;
  /// Phase I only looks for a strictly feasible point (stops at t < 0,
  /// Remark 4); when false, Phase I's optimum t* (the margin) is computed.
  bool phase1_stop_early = true;
  /// Treat y as a Phase I problem only: report the margin -t* and stop.
  bool margin_only = false;
  /// A solve that still stops short (`optimal_inaccurate`, `numerical_error`
  /// or `max_iterations`) after its methods' fallbacks runs them once more on Ruiz-equilibrated data
  /// (variables and blocks rescaled so that their largest entries are near
  /// 1) and reports the better answer, in the user's units.
  bool equilibrate = true;
  /// Print the iteration table on stderr, one row per iteration: the
  /// primal-dual method's pcost, dcost, gap, pres, dres, kappa/tau, mu and
  /// step (as ECOS and Clarabel print theirs), the barrier method's phase,
  /// objective, certified gap and mu.
  bool verbose = false;
  /// Primal-dual method: the proximal term added to the KKT matrix's
  /// diagonal, relative to its largest entry (1 + max_i |M_ii|). It keeps
  /// variables that no block determines solvable; refinement removes its
  /// effect. Of rounding's size: at 1e-13 it swamped the small eigenvalue
  /// of a contact whose cone is active near the end, and refinement
  /// stalled. Where a factorization still fails, shifts 100 times larger
  /// are tried, up to 1e-4.
  double kkt_proximal = 1e-16;
  /// Primal-dual method: a KKT solve is refined while its residual exceeds
  /// this, relative to its right side, and while each pass at least halves
  /// it, for at most kkt_refine_passes passes. (A tenth of the default
  /// tolerances: 1e-12 cost a pass in the middle iterations and saved no
  /// iteration on random grasps.) Once the iterate is within reduced_tol,
  /// solves are also refined until their error is a tenth of what the dual
  /// and equality residuals are, or of what feastol accepts: near the end
  /// r3~ dwarfs r1 in the right side, and an 8-contact margin problem's
  /// dual residual stalled at 4e-9 without it.
  double kkt_refine_tolerance = 1e-10;
  int kkt_refine_passes = 8;
  void validate() const;
};

enum class Status {
  optimal,          ///< certified gap and residuals within the requested tolerances
  /// stopped short of the requested tolerances, within `reduced_tol`
  optimal_inaccurate,
  infeasible,       ///< Farkas certificate in `Result::certificate`
  unbounded,        ///< a primal ray in `Result::ray`
  max_iterations,   ///< iteration limit reached; best point returned
  numerical_error,  ///< the Newton system or line search broke down
  /// feasible, perhaps, but with no strictly feasible point (Phase I's
  /// optimum is 0): a barrier method cannot start; `y` is Phase I's point
  no_interior,
  not_solved,       ///< no solve yet
};
std::string_view to_string(Status status);

/// Iteration data passed to the callback after every Newton step.
struct Iterate {
  int iteration;      ///< counting Phase I steps
  bool phase1;        ///< in Phase I (objective is t)
  const VecX& y;      ///< current point (Phase I: without t)
  double t;           ///< Phase I shift (0 in Phase II)
  double objective;   ///< c'y + log-det terms (Phase I: t)
  double gap;         ///< certified gap at this point, or +inf if none yet
  double mu;          ///< barrier weight
};
using Callback = std::function<void(const Iterate&)>;

/// Time spent in each phase of the iterations, in microseconds, summed
/// over the iterations and over every run of a solve (Phase I, fallbacks).
/// The primal-dual method's phases are Clarabel's: the iterate's residuals,
/// the termination check, the Nesterov-Todd scaling update, the KKT
/// system's update and factorization, the affine (predictor) direction
/// with the tau column, the centering parameter, the combined (corrector)
/// direction, the step length and the update. The barrier method's Newton
/// steps count under residuals (the barrier's gradient and Hessian at y),
/// kkt_factor (the Newton system), termination (the certificate) and
/// step_length (the line search).
struct PhaseTimes {
  double start = 0;  ///< the primal-dual starting point (one factorization, two solves)
  double residuals = 0;
  double termination = 0;
  double scaling = 0;
  double kkt_factor = 0;
  double affine = 0;
  double centering = 0;
  double combined = 0;
  double step_length = 0;
  double update = 0;
};

/// Solve statistics.
struct Info {
  Status status = Status::not_solved;
  int iterations = 0;        ///< all Newton steps
  int phase1_iterations = 0;
  double primal_objective = 0;
  double dual_objective = 0;
  double gap = 0;            ///< certified: primal - dual >= primal - optimum
  double margin = 0;         ///< Phase I: max over y of min_j lambda_min(B_j(y)), when computed
  bool margin_unbounded = false;
  double setup_time_us = 0;
  double solve_time_us = 0;
  Method method = Method::automatic;  ///< the method that ran: primal_dual or barrier
  /// the primal-dual method's linear solver (the barrier method's is always
  /// block_elimination)
  LinearSolver linear_solver = LinearSolver::automatic;
  /// whether the answer came from the equilibrated data (`Settings::equilibrate`)
  bool equilibrated = false;
  /// The primal-dual method's relative residuals of its primal equations
  /// (A x = b, s = h + U x) and dual ones (U'z + A'y_eq = c) at the reported
  /// point (0 where the barrier method or no method answered: its points are
  /// feasible by construction, and its dual's residual is in the certified gap).
  double primal_residual = 0;
  double dual_residual = 0;
  PhaseTimes phase_times;
};

/// A Farkas certificate of infeasibility: `s_j` in the dual cones,
/// `sum_j coef_j' s_j (scattered) + A' y_eq = 0` and
/// `b' y_eq - sum_j offset_j' s_j > 0`.
struct Certificate {
  std::vector<VecX> s;
  VecX y_eq;
};

struct Result {
  VecX y;                     ///< primal solution
  std::vector<VecX> s;        ///< dual variable of every block (vector form of its matrix dual)
  VecX y_eq;                  ///< equality multipliers: c = sum coef' s + A' y_eq
  Certificate certificate;    ///< filled when infeasible
  /// filled when unbounded: A r = 0, B_j's linear part at r in K_j, c'r < 0.
  /// A margin-only solve then also gives in `y` a strictly feasible point
  /// (A y = b, every B_j(y) > 0) reached along the ray.
  VecX ray;
  Info info;
};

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

 private:
  struct Impl;
  Impl* impl_;
};

/// One-shot convenience.
Result solve(const Problem& problem, const Settings& settings = {});

}  // namespace grasplmi::solver
