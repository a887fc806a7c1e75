#pragma once
/// \file analysis.hpp
/// The paper's three grasp problems (section IV), connecting the grasp model
/// to the conic solver: force closure (Problem 1), force feasibility
/// (Problem 2) and force optimization (Problem 3) with every objective of
/// the format. Results carry everything the format's output table lists.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grasplmi/problem.hpp"
#include "grasplmi/solver/solver.hpp"

namespace grasplmi {

/// Per-contact summary of a contact wrench `x_i`.
struct ContactForce {
  double normal = 0;       ///< n
  double tangential = 0;   ///< ||(t1, t2)||
  double torsion = 0;      ///< tau (0 for point contacts)
  double weighted_tangential = 0;  ///< ||x_it||_w of eq. (4), in force units
  double cone_margin = 0;  ///< lambda_min(P_i(x_i))
};
std::vector<ContactForce> contact_forces(const std::vector<Contact>& contacts, const Eigen::Ref<const VecX>& x);

/// Why a verdict is "no" (format: `certificate`).
struct Certificate {
  /// Closure: a unit wrench no admissible cone force can produce.
  std::optional<Vec6> wrench;
  /// Feasibility: Farkas multipliers (docs/design.md, "Certificates"). With each
  /// cone piece and limit row written `w = M x + g`, the multipliers satisfy
  /// `sum M' s + G' y = 0` on the admissible forces, so for any admissible x
  /// with G x = F, `sum_j s_j' w_j(x) = -value < 0`; a feasible x would make
  /// every term >= 0.
  VecX y;                           ///< multipliers of the equality rows (G x = F)
  std::vector<VecX> cone_duals;     ///< per contact: its pieces' duals, stacked
  VecX limit_duals;                 ///< per row of T(x)
  double value = 0;                 ///< y'F - sum_j s_j' g_j > 0
};

/// What was analysed.
enum class Analysis { closure, feasibility, optimize };

/// The derivatives of an answer's scalar with respect to the grasp's data:
/// of the margin (closure, feasibility) or of the optimal objective
/// (optimize), from the solve's multipliers alone (the envelope theorem: the
/// value's derivative is its Lagrangian's at the solution; docs/design.md,
/// "Gradients"). Exact cones only. NaN (null in JSON) marks an entry with no
/// such datum: mu of a frictionless contact, an infinite bound.
struct GraspGradient {
  MatX position;    ///< k x 3: d value / d p_i
  /// k x 3: d value / d n_i for a change of the unit normal n_i, which stays
  /// in its tangent plane (each row is orthogonal to n_i; the normal's length
  /// changes nothing), the tangents turned with it by the smallest rotation
  /// (which exact cones do not see; bounds on tangential components do)
  MatX normal;
  VecX mu;          ///< k: d value / d mu_i
  VecX mu_torsion;  ///< k: d value / d mu_torsion_i (models with torsion)
  VecX wrench;      ///< 6: d value / d F (empty for closure, which has no F)
  /// m each: d value / d force_bounds.lower and .upper (empty without bounds)
  VecX force_lower, force_upper;
  /// n each: d value / d tau_min and tau_max of a hand's joints (empty
  /// without a hand)
  VecX tau_min, tau_max;
  /// n: d value / d q of a hand read from a URDF, through J_h(q) and the
  /// gravity torques, the contact points held where they are (empty for a
  /// hand given by its Jacobian, and for closure, whose forces are internal)
  VecX joint_positions;
  /// Whether the value is differentiable there: strict complementarity at
  /// the solution, and a unique solution with unique multipliers (rank
  /// tests on the active cones' faces). Where false, the numbers are the
  /// derivative of the Lagrangian at the solution found: one subgradient,
  /// not a derivative.
  bool differentiable = false;
};

/// The result of any of the three problems (the format's result table and its
/// section "Answers without exceptions"): an empty optional is a value that
/// was not computed (null in JSON), never a placeholder.
struct GraspResult {
  Analysis analysis = Analysis::optimize;
  solver::Status status = solver::Status::not_solved;
  /// The verdicts: empty where no verdict was reached (a solve that failed
  /// without a checked witness). A true one always comes with `x`, checked
  /// against every constraint; a false one with what proves it. (Compare
  /// with `== true` / `== false`: an optional's own bool says only whether
  /// it holds a value.)
  std::optional<bool> feasible;
  std::optional<bool> force_closure;
  int rank = 0;
  std::optional<double> margin;    ///< null where unbounded or not computed
  std::optional<VecX> x;           ///< the force found (null where none was)
  /// unbounded margin: a direction of contact forces along which it grows
  std::optional<VecX> ray;
  std::optional<double> objective; ///< at `x`; null where infeasible or unbounded
  std::optional<double> duality_gap;  ///< certified bound, rounding included
  std::optional<double> equilibrium_residual;  ///< ||G x - F||_inf, with x
  std::optional<VecX> tau;         ///< joint efforts at x when a hand is given
  std::vector<ContactForce> contacts;  ///< per contact at x (empty without x)
  std::optional<Certificate> certificate;
  int iterations = 0;
  double solve_time_us = 0;
  /// the interior-point method that gave the answer (primal_dual or barrier)
  solver::Method method = solver::Method::automatic;
  /// whether that method ran on Ruiz-equilibrated data (badly scaled data,
  /// or a fallback after a solve that stopped short)
  bool equilibrated = false;
  std::optional<ObjectiveType> objective_type;
  /// Where AnalysisOptions::gradient asked and the margin or objective was found.
  std::optional<GraspGradient> gradient;
  /// Where AnalysisOptions::force_cotangent or tau_cotangent asked, with the
  /// gradient: the derivatives of v'x* + w'tau (v, w those cotangents) in
  /// the same data, the force x* moving with them (all NaN, and
  /// `differentiable` false, where x* has no derivative there).
  std::optional<GraspGradient> force_vjp;
  /// Where AnalysisOptions::force_jacobian asked, with the gradient: row i
  /// the derivatives of x*_i (m rows) and of tau_l (one row per joint).
  std::vector<GraspGradient> force_jacobian, tau_jacobian;
};

/// What a trace sees at every interior-point iterate.
struct TraceRow {
  int iteration;
  bool phase1;
  const VecX& x;
  double objective;
  double gap;
};
using TraceCallback = std::function<void(const TraceRow&)>;

/// Options shared by the analyses.
struct AnalysisOptions {
  TraceCallback trace;                 ///< every iterate, Phase I included
  std::optional<solver::Settings> settings;  ///< overrides the problem file's `solver`
  /// The gradient of the answer's margin (closure, feasibility) or optimal
  /// objective (optimize) with the answer (GraspResult::gradient, where the
  /// answer has that value), its solve run to 1e-13 so that the multipliers
  /// are as exact. A ProblemError for linearized cones or an internal_basis,
  /// whose values depend on the frames or on data given apart from the
  /// contacts.
  bool gradient = false;
  /// The sensitivity of the force found, x* (and, with a hand, of tau =
  /// J_h' x* + tau_ext) to the same data, by implicit differentiation of the
  /// optimality conditions at the solution (docs/design.md, "Sensitivity of
  /// the force"): reverse mode for the cotangents v (m, one per force
  /// component) and w (n, one per joint), giving GraspResult::force_vjp;
  /// the whole Jacobian (m + n vector-Jacobian products) with
  /// force_jacobian. Each implies `gradient`. A ProblemError names a
  /// cotangent of the wrong size and refuses an admissible_basis.
  std::optional<VecX> force_cotangent;
  std::optional<VecX> tau_cotangent;
  bool force_jacobian = false;
};

/// Problem 1: force closure. `force_closure` iff rank G = 6 and an
/// admissible strictly internal force exists; `margin` is
/// max lambda_min(P(x)) over admissible internal x with sum n_i = 1.
GraspResult force_closure(const GraspProblem& problem, const AnalysisOptions& options = {});
/// Problem 2: force feasibility; `margin` is max lambda_min(D(x)) over
/// admissible x with G x = F (null where unbounded).
GraspResult force_feasibility(const GraspProblem& problem, const AnalysisOptions& options = {});
/// Problem 3: force optimization with `objective` (default: the problem's).
GraspResult force_optimization(const GraspProblem& problem, const std::optional<Objective>& objective = std::nullopt,
                               const AnalysisOptions& options = {});

/// The conic problem behind an analysis, for benchmarks and cross-checks:
/// contact forces are `x = x0 + V y` (or `x = unit .* y` when `identity`).
struct ConicForm {
  solver::Problem problem;
  bool margin_only = false;  ///< solve Phase I to optimality (the margin)
  bool identity = true;
  VecX x0;
  MatX V;
  int m = 0;
  VecX unit;  ///< identity: x = unit .* y (torsions in units of their mu_torsion)
  VecX force(const Eigen::Ref<const VecX>& y) const {
    return identity ? VecX(y.head(m).cwiseProduct(unit)) : VecX(x0 + V * y.head(V.cols()));
  }
};
ConicForm conic_form(const GraspProblem& problem, Analysis analysis,
                     const std::optional<Objective>& objective = std::nullopt);

/// One analysis (with one objective and options) for many problems of one
/// shape: a planner's candidate grasps, a batch's lines. The solver is set
/// up on the first problem; each later one whose conic problem has the same
/// structure (contact models, bases' sizes, which bounds and limits are
/// finite) updates its data in place, as OSQP's and proxsuite's `update`
/// do, rather than building it again. Answers are those of force_closure,
/// force_feasibility and force_optimization; a problem of another structure
/// is simply set up anew. Not thread-safe: one per thread.
class GraspSolver {
 public:
  explicit GraspSolver(Analysis analysis, std::optional<Objective> objective = std::nullopt,
                       AnalysisOptions options = {});
  ~GraspSolver();
  GraspSolver(GraspSolver&&) noexcept;
  GraspSolver& operator=(GraspSolver&&) noexcept;
  /// The analysis of `problem` (the objective given at construction, else
  /// the problem's own); valid until the next call.
  const GraspResult& solve(const GraspProblem& problem);
  /// How many times the solver has been set up (1 where every problem so
  /// far had the first's structure).
  int setups() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A stateful optimizer for sequences of nearby problems (contacts or wrench
/// change a little each step): the formulation is built once, then each step
/// updates the data and warm-starts from the last solution.
namespace detail {
struct SequenceAccess;
}

class GraspSequence {
 public:
  GraspSequence(const GraspProblem& first, const Objective& objective, const AnalysisOptions& options = {});
  ~GraspSequence();
  GraspSequence(GraspSequence&&) noexcept;
  GraspSequence& operator=(GraspSequence&&) noexcept;
  /// Solves the next problem: same contact models, bases shapes and limits
  /// layout as the first; geometry, wrench and bounds may change.
  const GraspResult& solve(const GraspProblem& problem);

 private:
  friend struct detail::SequenceAccess;  // (the trajectory's steps)
  struct Impl;
  Impl* impl_;
};

}  // namespace grasplmi
