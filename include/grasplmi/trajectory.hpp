#pragma once
/// \file trajectory.hpp
/// The manipulation of section V.C: the object turns about its z axis while
/// the contacts slide over it, and the force optimization is solved at every
/// step, warm-started from the last (GraspSequence).

#include <functional>
#include <optional>
#include <vector>

#include "grasplmi/analysis.hpp"

namespace grasplmi {

/// The motion and the set-up choices the paper leaves open.
struct TrajectorySetup {
  int steps = 100;             ///< solves after the start (the paper: 100)
  double step_deg = 1.8;       ///< object rotation about z per step
  /// Per step, the increments of every contact's sphere coordinates, in the
  /// order (u_1, v_1, u_2, v_2, ...); the paper's eight numbers by default.
  std::vector<double> increments{0.000396, 0.000840, 0.000353, 0.000447, 0.000319, 0.000886, 0.000016, 0.000584};
  /// The wrench stays fixed in the world frame (so in the object frame it
  /// turns by -step_deg per step); false keeps it fixed in the object frame.
  bool wrench_fixed_in_world = true;
};

/// One step of the motion.
struct TrajectoryStep {
  int step = 0;
  double angle_deg = 0;
  GraspResult result;
};

/// The whole motion and the figures the paper reports about it.
struct TrajectoryReport {
  std::vector<TrajectoryStep> steps;   ///< the start (step 0) and every step
  double total_solve_time_us = 0;      ///< the solves after the start
  int total_iterations = 0;
  /// Largest step-to-step change of any x component (NaN, null in JSON,
  /// where no two consecutive steps have an x).
  double max_force_change = 0;
  /// Per contact: the sum of |change| of atan2(x_t2, x_t1) over consecutive
  /// steps that both have an x, and its net (unwrapped) change; NaN (null)
  /// for a frictionless contact and where no such pair of steps exists.
  std::vector<double> friction_turn_deg;
  std::vector<double> friction_net_deg;
  int failed_steps = 0;                ///< steps whose status is not optimal
};

/// Refuses (ProblemError naming the field or option) a start or setup that
/// run_trajectory cannot take: contacts not given by sphere coordinates,
/// increments of the wrong count or not finite, steps out of range, a step
/// angle that is not finite. run_trajectory checks the same first; this
/// lets a caller check before it writes anything.
void check_trajectory(const GraspProblem& start, const TrajectorySetup& setup);

/// Runs the motion for `start`, whose contacts must be given by sphere
/// coordinates. With an internal basis in `start`, the admissible internal
/// forces at every step are the null space of G less the direction nearest
/// the one the basis leaves out at the start (the paper's example: its first
/// printed vector); otherwise all of it. `progress` sees each finished step.
TrajectoryReport run_trajectory(const GraspProblem& start, const Objective& objective, const TrajectorySetup& setup,
                                const std::function<void(int, int)>& progress = {});

}  // namespace grasplmi
