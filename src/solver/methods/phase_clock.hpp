#pragma once
// Time per phase of an iteration (Info::phase_times): one clock reading a
// phase, each adding the time since the last to its phase's total.
// Private to the solver.

#include <chrono>

#include "grasplmi/solver/solver.hpp"

namespace grasplmi::solver::detail {

class PhaseClock {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PhaseClock(PhaseTimes& times) : times_(times), last_(Clock::now()) {}
  /// Ends the running phase as `phase`.
  void lap(double PhaseTimes::*phase) {
    const Clock::time_point now = Clock::now();
    times_.*phase += std::chrono::duration<double, std::micro>(now - last_).count();
    last_ = now;
  }

 private:
  PhaseTimes& times_;
  Clock::time_point last_;
};

}  // namespace grasplmi::solver::detail
