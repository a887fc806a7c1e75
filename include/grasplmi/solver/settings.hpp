#pragma once
/// \file settings.hpp
/// The solver's settings: the method, the KKT back end, every tolerance and
/// constant, each with its default and why.

#include <string_view>

namespace grasplmi::solver {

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
  /// are tried, up to 1e-4 (dense and grouped back ends; the block
  /// elimination's groups keep their own shifts).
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
  /// Time each phase of the iterations into Info::phase_times. Off by
  /// default: a clock reading costs some 25 ns, and at ten an iteration a
  /// third of a paper-sized solve's time.
  bool time_phases = false;
  /// Setup prepares for warm starts: under Method::automatic, solve(y_start)
  /// runs the barrier method, whose block elimination and Phase I problem
  /// setup then builds, so that a warm solve allocates nothing. False leaves
  /// them out (they cost more than a small grasp's solve: a one-shot solve
  /// from scratch wants it false, and solver::solve() sets it so), and
  /// solve(y_start) then throws std::invalid_argument. A solve that falls
  /// back to the barrier method still builds them, on that rare path.
  bool warm_start = true;
  void validate() const;
  bool operator==(const Settings&) const = default;
};

}  // namespace grasplmi::solver
