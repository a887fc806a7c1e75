#pragma once
/// \file result.hpp
/// What a solve gives back: the status, the point, the duals, certificates,
/// and the statistics (Info: iterations, objectives, residuals, the time per
/// phase).

#include <functional>
#include <string_view>
#include <vector>

#include "grasplmi/solver/cones.hpp"
#include "grasplmi/solver/settings.hpp"

namespace grasplmi::solver {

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
/// over the iterations and over every run of a solve (Phase I, fallbacks),
/// where Settings::time_phases asks for it (zeros otherwise).
/// The primal-dual method's phases are Clarabel's: the iterate's residuals,
/// the termination check, the Nesterov-Todd scaling update, the KKT
/// system's update and factorization, the affine (predictor) direction
/// with the tau column, the centering parameter, the combined (corrector)
/// direction, the step length and the update. The barrier method's count
/// under kkt_factor (the whole Newton step: gradient, Hessian, factor and
/// solve), termination (the certificate and its tests), centering,
/// step_length (the largest step and the line search) and update.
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

}  // namespace grasplmi::solver
