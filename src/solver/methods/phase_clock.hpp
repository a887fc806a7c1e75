#pragma once
// Time per phase of an iteration (Info::phase_times): one clock reading a
// phase, each adding the time since the last to its phase's total, where
// Settings::time_phases asks for it (a reading costs some 25 ns, a third of
// a paper-sized solve's time at ten readings an iteration). Private to the
// solver.

#include <chrono>

#include "grasplmi/solver/solver.hpp"

namespace grasplmi::solver::detail {

class PhaseClock {
 public:
  using Clock = std::chrono::steady_clock;
  PhaseClock(PhaseTimes& times, bool on) : times_(times), on_(on) {
    if (on_) last_ = Clock::now();
  }
  /// Ends the running phase as `phase`.
  void lap(double PhaseTimes::*phase) {
    if (!on_) return;
    const Clock::time_point now = Clock::now();
    times_.*phase += std::chrono::duration<double, std::micro>(now - last_).count();
    last_ = now;
  }

 private:
  PhaseTimes& times_;
  bool on_;
  Clock::time_point last_;
};

}  // namespace grasplmi::solver::detail
