#include "barrier.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "phase_clock.hpp"

namespace grasplmi::solver::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Rounding can jam the iterates for good (degenerate LPs near the optimum):
// when neither the objective moves nor the certified gap shrinks for this
// many steps, the run stops with the best certified point.
constexpr int kIdleLimit = 25;
}  // namespace

double phase1_infeasibility_tolerance(double abstol, double t) {
  return std::max(abstol, 1e-9 * std::max(1.0, std::abs(t)));
}

void BarrierMethod::setup(int n) {
  for (VecX* v : {&best_y_, &last_y_, &y_begin_, &ray_}) v->setZero(n);
}

BarrierMethod::Outcome BarrierMethod::run(BarrierNewton& N, VecX& yy, const Task& task, const Settings& st, int& iterations,
                                          int& phase1_iterations, PhaseTimes& times) {
  newton_ = &N;
  y_ = &yy;
  settings_ = &st;
  task_ = task;
  const int n = static_cast<int>(yy.size());
  t_ = n - 1;
  mu_ = 0;
  if (!(N.evaluate(yy) > 0)) return end(Status::numerical_error);
  P_ = N.objective(yy);
  if (N.form().has_barrier_blocks()) {
    // The objective's size at the start, in the data's units.
    const double scale = std::abs(P_) + N.form().c().cwiseAbs().maxCoeff() * (1.0 + yy.cwiseAbs().maxCoeff());
    mu_ = std::max(1e-300, 0.1 * scale / N.form().barrier_parameter());
  }
  if (st.verbose)
    std::fprintf(stderr, "barrier, %s: %d variables\n%4s %16s %9s %9s\n",
                 task.phase1 ? "phase I (minimize t)" : "main problem", N.form().num_variables(), "iter", "objective", "gap",
                 "mu");
  gap_ = kInf;
  primal_ = P_;
  y_begin_.head(n) = yy;
  far_ = 1e6 * (1.0 + yy.cwiseAbs().maxCoeff());
  best_gap_ = kInf;
  best_mu_ = mu_;
  polished_ = false;
  polished_gap_ = kInf;
  stalls_ = raises_ = idle_ = 0;
  last_lambda_ = kInf;
  last_P_ = P_;
  last_best_ = kInf;
  PhaseClock clock(times, st.time_phases);
  for (;;) {
    if (iterations >= st.max_iterations) return stalled(Status::max_iterations);
    ++iterations;
    if (task.phase1) ++phase1_iterations;

    if (!newton()) return stalled(Status::numerical_error);
    clock.lap(&PhaseTimes::kkt_factor);

    const Next verdict = certify(iterations);
    clock.lap(&PhaseTimes::termination);
    if (verdict == Next::stop) return outcome_;
    if (verdict == Next::again) continue;  // (the polishing step)

    const bool centered = center();
    clock.lap(&PhaseTimes::centering);
    if (centered) continue;

    double alpha = 0;
    const Next step = step_length(alpha);
    clock.lap(&PhaseTimes::step_length);
    if (step == Next::stop) return outcome_;
    if (step == Next::again) continue;  // (mu raised)

    const Next moved = update(alpha);
    clock.lap(&PhaseTimes::update);
    if (moved == Next::stop) return outcome_;
  }
}

bool BarrierMethod::newton() { return newton_->newton(*y_, mu_); }

BarrierMethod::Next BarrierMethod::certify(int iteration) {
  BarrierNewton& N = *newton_;
  VecX& yy = *y_;
  const Settings& s = *settings_;
  const int n = static_cast<int>(yy.size());
  const double gap = N.certificate(mu_);
  P_ = N.objective(yy);
  if (gap < gap_) gap_ = gap;
  if (gap < best_gap_) {
    best_gap_ = gap;
    best_mu_ = mu_;
    best_y_.head(n) = yy;
  }
  primal_ = P_;
  if (s.verbose) std::fprintf(stderr, "%4d %+16.9e %9.2e %9.2e\n", iteration, P_, gap, mu_);
  if (observe) observe(iteration, task_.phase1, yy, P_, gap, mu_);
  idle_ = (std::abs(P_ - last_P_) <= 1e-13 * (1.0 + std::abs(P_)) && !(best_gap_ < last_best_)) ? idle_ + 1 : 0;
  last_P_ = P_;
  last_best_ = best_gap_;
  auto stop = [&](Outcome o) {
    outcome_ = o;
    return Next::stop;
  };
  if (idle_ >= kIdleLimit) return stop(stalled(Status::numerical_error));
  if (task_.phase1 && task_.stop_at_interior && yy[t_] < 0) return stop(end(Status::optimal, true));
  if (task_.phase1 && task_.stop_at_infeasible && std::isfinite(gap) &&
      P_ - gap > phase1_infeasibility_tolerance(s.abstol, P_)) {
    gap_ = gap;
    return stop(end(Status::infeasible));
  }
  const bool within = std::isfinite(gap) && (gap <= s.abstol || gap <= s.reltol * std::abs(P_));
  if (polished_ && !within) {  // the polishing step did not certify: keep the certified point
    yy = last_y_.head(n);
    N.evaluate(yy);
    gap_ = polished_gap_;
    primal_ = N.objective(yy);
    return stop(end(Status::optimal));
  }
  if (!within) return Next::step;
  gap_ = gap;
  // Without barrier terms Newton converges quadratically: one more full
  // step costs one system and makes the point itself accurate.
  if (mu_ > 0 || polished_) return stop(end(Status::optimal));
  polished_ = true;
  if (!(N.max_step() > 1.0)) return stop(end(Status::optimal));
  last_y_.head(n) = yy;
  polished_gap_ = gap;
  yy.noalias() += N.dy();
  if (!(N.evaluate(yy) > 0)) {
    yy = last_y_.head(n);
    N.evaluate(yy);
    return stop(end(Status::optimal));
  }
  return Next::again;
}

bool BarrierMethod::center() {
  // Centered when the decrement of F_mu / mu (self-concordant) is small.
  if (!(mu_ > 0 && newton_->decrement() < settings_->centering * mu_)) return false;
  mu_ /= settings_->mu_factor;
  stalls_ = 0;
  last_lambda_ = kInf;
  return true;
}

BarrierMethod::Next BarrierMethod::step_length(double& alpha) {
  BarrierNewton& N = *newton_;
  VecX& yy = *y_;
  const Settings& s = *settings_;
  const double amax = N.max_step();
  if (!std::isfinite(amax)) {
    // The whole ray y + a dy stays feasible: if it also lowers the
    // objective without bound, it proves unboundedness.
    const double slope = N.form().c().dot(N.dy());
    const bool descends = slope < -1e-12 * (1 + N.dy().norm()) * (1 + N.form().c().norm());
    if (descends && !(task_.phase1 && task_.stop_at_interior)) {
      ray_.head(yy.size()) = N.dy() / N.dy().norm();
      outcome_ = end(Status::unbounded);
      return Next::stop;
    }
  }
  alpha = std::min(1.0, 0.99 * amax);
  // Long steps (to 0.99 of the boundary, then backtracking) recenter in a
  // few steps; when the decrement stops shrinking they have jammed along
  // the boundary, and damped Newton (Nesterov's 1 / (1 + lambda)), which
  // guarantees a fixed decrease, takes over until the next mu.
  const double lam = std::sqrt(N.decrement() / (mu_ > 0 ? mu_ : 1.0));
  if (lam > 0.5 && lam >= 0.95 * last_lambda_) ++stalls_;
  last_lambda_ = lam;
  if (stalls_ >= 3 && lam > 0.5) alpha = std::min(alpha, 1.0 / (1.0 + lam));
  // Still far from the center after many steps: the center of a larger mu
  // is nearer; back off a few times. Also in a Phase I run to its optimum
  // (the margin is the answer), where degenerate LPs jam.
  if ((!task_.phase1 || !task_.stop_at_interior) && stalls_ >= 8 && mu_ > 0 && raises_ < 4) {
    mu_ *= s.mu_factor;
    ++raises_;
    stalls_ = 0;
    last_lambda_ = kInf;
    return Next::again;
  }
  if (task_.phase1 && task_.stop_at_interior && N.dy()[t_] < 0) {
    // Phase I only needs t < 0: do not run far along a long step.
    const double target = -0.5 * std::abs(yy[t_]) - 1e-3;
    alpha = std::min(alpha, (yy[t_] - target) / -N.dy()[t_]);
  }
  // Backtracking on F_mu (Armijo, a quarter of the decrement).
  const double f0 = N.merit(0.0, mu_);
  const double dec = N.decrement();
  int tries = 0;
  while (!(N.merit(alpha, mu_) <= f0 - 0.25 * alpha * dec) && tries < 60) {
    alpha *= 0.5;
    ++tries;
  }
  if (tries < 60) return Next::step;
  outcome_ = along_ray() ? end(Status::unbounded) : stalled(Status::numerical_error);
  return Next::stop;
}

BarrierMethod::Next BarrierMethod::update(double alpha) {
  BarrierNewton& N = *newton_;
  VecX& yy = *y_;
  yy.noalias() += alpha * N.dy();
  double margin = N.evaluate(yy);
  // The largest step is computed, the margins evaluated, each with
  // rounding in proportion to the forces: where these are large the step
  // to 0.99 of the boundary may land just outside. Shorter steps.
  for (int shorter = 0; !(margin > 0) && shorter < 30; ++shorter) {
    alpha *= 0.5;
    yy.noalias() -= alpha * N.dy();
    margin = N.evaluate(yy);
  }
  auto stop = [&](Outcome o) {
    outcome_ = o;
    return Next::stop;
  };
  if (!(margin > 0)) return stop(along_ray() ? end(Status::unbounded) : stalled(Status::numerical_error));
  if (yy.cwiseAbs().maxCoeff() > far_ && along_ray()) return stop(end(Status::unbounded));
  // Phase I's t falling far below where it began: try the ray early, the
  // margin may be unbounded (a grasp without limits).
  if (task_.phase1 && -yy[t_] > 1e2 * (1.0 + std::abs(y_begin_[t_])) && along_ray())
    return stop(end(Status::unbounded));
  if (!(yy.cwiseAbs().maxCoeff() < 1e15 * far_)) return stop(stalled(Status::numerical_error));
  return Next::step;
}

BarrierMethod::Outcome BarrierMethod::stalled(Status reason) {
  if (!std::isfinite(best_gap_)) return end(reason);
  BarrierNewton& N = *newton_;
  VecX& yy = *y_;
  const Settings& s = *settings_;
  yy = best_y_.head(yy.size());
  N.evaluate(yy);
  if (!N.newton(yy, best_mu_)) return end(reason);
  const double g = N.certificate(best_mu_);
  if (!std::isfinite(g)) return end(reason);
  gap_ = g;
  primal_ = N.objective(yy);
  if (g <= s.abstol || g <= s.reltol * std::abs(primal_)) return end(Status::optimal);
  return end(g <= s.reduced_tol * std::max(1.0, std::abs(primal_)) ? Status::optimal_inaccurate : reason);
}

bool BarrierMethod::along_ray() {
  // Candidates: the last Newton direction (offsets cancel out of it) and the
  // whole displacement.
  BarrierNewton& N = *newton_;
  const VecX& yy = *y_;
  const int n = static_cast<int>(yy.size());
  ray_.head(n) = N.dy();
  if (N.form().is_ray(ray_.head(n))) return ray_.head(n) /= ray_.head(n).norm(), true;
  ray_.head(n) = yy - y_begin_.head(n);
  return N.form().is_ray(ray_.head(n)) ? (ray_.head(n) /= ray_.head(n).norm(), true) : false;
}

}  // namespace grasplmi::solver::detail
