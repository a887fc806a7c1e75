#pragma once
// The primal barrier method (section IV.D of the paper): path-following on
// F_mu(y) = c'y + sum_L w_j phi_j(B_j(y)) + mu sum_j phi_j(B_j(y)) subject
// to A y = b, from a strictly feasible point, with the Newton steps of
// barrier_newton.hpp (the barrier's gradient and Hessian, the
// block-eliminated KKT solve, the certificate). Phase I runs it on the
// problem augmented by t (the Solver builds that standard form). run() is the loop of named phases, as
// the primal-dual method's:
//
//   newton        the Newton step at y for F_mu           (kkt_factor)
//   certificate   the dual point and its certified gap     (termination)
//   termination   converged / Phase I done / infeasible / jammed
//   centering     mu / mu_factor once centered             (centering)
//   step length   the largest step, damping, line search   (step_length)
//   update        y + alpha dy inside the cones, ray tests (update)
//
// Private to the solver.

#include <functional>

#include "barrier_newton.hpp"
#include "grasplmi/solver/result.hpp"
#include "grasplmi/solver/settings.hpp"

namespace grasplmi::solver::detail {

/// A Phase I dual bound above this proves infeasibility.
double phase1_infeasibility_tolerance(double abstol, double t);

class BarrierMethod {
 public:
  /// How a run ends: a status, and for Phase I run to a strictly feasible
  /// point, whether it found one (status optimal then).
  struct Outcome {
    Status status = Status::not_solved;
    bool found_interior = false;
  };
  /// What a run is for: the main problem, or Phase I (t the last variable)
  /// stopping at t < 0 (stop_at_interior) and at a certificate of
  /// infeasibility (stop_at_infeasible).
  struct Task {
    bool phase1 = false, stop_at_interior = false, stop_at_infeasible = false;
  };
  /// Called after each Newton step with (iteration, phase1, y, objective,
  /// certified gap, mu); set once (calls must not allocate).
  using Observer = std::function<void(int, bool, const VecX&, double, double, double)>;

  /// Sizes the scratch for up to n variables.
  void setup(int n);
  /// Runs from the strictly feasible yy (updated in place). `iterations`
  /// (and, in Phase I, `phase1_iterations`) count up; the phases' times add
  /// to `times`.
  Outcome run(BarrierNewton& newton, VecX& yy, const Task& task, const Settings& settings, int& iterations,
              int& phase1_iterations, PhaseTimes& times);
  /// After run(): the certified gap and the primal objective at yy; for an
  /// unbounded run, a unit ray (of yy's length) in ray().
  double gap() const { return gap_; }
  double primal() const { return primal_; }
  const VecX& ray() const { return ray_; }
  Observer observe;

 private:
  enum class Next { step, again, stop };
  // The phases (each leaves a verdict in outcome_ where it ends the run).
  bool newton();
  Next certify(int iteration);
  bool center();
  Next step_length(double& alpha);
  Next update(double alpha);
  /// Where rounding stopped progress: the best certified point, graded.
  Outcome stalled(Status reason);
  /// Whether the last Newton direction, or the whole displacement, is a
  /// ray that proves unboundedness (into ray_).
  bool along_ray();
  Outcome end(Status s, bool interior = false) const { return {s, interior}; }

  BarrierNewton* newton_ = nullptr;
  VecX* y_ = nullptr;
  const Settings* settings_ = nullptr;
  Task task_;
  int t_ = 0;  // Phase I: the index of t
  double mu_ = 0, P_ = 0, gap_ = 0, primal_ = 0;
  double far_ = 0;  // a point this far from the start (1e6 times its size) tries the rays
  // The best certified point so far (returned where rounding stops
  // progress near the boundary, mu ~ 1e-10), and the polishing step's.
  double best_gap_ = 0, best_mu_ = 0, polished_gap_ = 0;
  bool polished_ = false;
  int stalls_ = 0, raises_ = 0, idle_ = 0;
  double last_lambda_ = 0, last_P_ = 0, last_best_ = 0;
  Outcome outcome_;
  VecX best_y_, last_y_, y_begin_, ray_;
};

}  // namespace grasplmi::solver::detail
