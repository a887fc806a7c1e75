#pragma once
// The primal-dual method for problems without log-det terms (LP, SOCP, SDP):
// the homogeneous self-dual embedding of
//
//     minimize c'x  s.t.  A x = b,  s = h + U x in K        (U = coef, h = offset)
//     maximize b'y_eq - h'z  s.t.  U'z + A'y_eq = c,  z in K
//
// solved by Mehrotra predictor-corrector steps in Nesterov-Todd scaling, as
// ECOS and Clarabel do. It needs no feasible start, ends in one of optimal /
// infeasible / unbounded with the matching certificate, and takes 8-20
// iterations where the barrier method takes 35-60.
//
// solve() is the loop of named phases; each is a call on a component:
// - the model (model.hpp): c, A, b, h, U, perhaps on x~ = the equality
//   rows' free directions;
// - the cones (cones/composite.hpp): NT scalings, W^-T and W^-1, step
//   lengths, Mehrotra's correction, by family;
// - the KKT system (kkt/kkt.hpp): update, factor and refined solves, with
//   the dense, grouped or block-elimination back end behind it.
// Private to the solver.

#include <functional>
#include <memory>

#include "../cones/composite.hpp"
#include "../kkt/kkt.hpp"
#include "../model.hpp"
#include "grasplmi/solver/result.hpp"
#include "grasplmi/solver/settings.hpp"

namespace grasplmi::solver::detail {

/// The embedding's iterate (x, y, s, z, tau, kappa): y here is the negated
/// equality multiplier, the embedding's sign.
struct Variables {
  VecX x, y, s, z;
  double tau = 1, kappa = 1;
  void resize(int p, int me, int n);
};

/// The embedding's residuals, all zero at its solutions:
///   r1 = A'y - U'z + tau c,  r2 = A x - tau b,  r3 = s - U x - tau h,
///   r4 = kappa + c'x + b'y + h'z,
/// with U x, U'z and the sums and maxima the measures read. (U x is mapped
/// afresh rather than carried with the step: carried, r3 shrinks by exactly
/// (1 - alpha (1 - sigma)) and falls below what s - U x - tau h can reach,
/// which changes verdicts on unbounded problems.)
struct Residuals {
  VecX r1, r2, r3, ux, utz;
  double r4 = 0, cx = 0, by = 0, hz = 0, sz = 0;
  double norm_r3 = 0, norm_ux = 0, norm_s = 0;
  void resize(int p, int me, int n);
  void update(const Variables& v, const ConicModel& m, const KktSystem& kkt);
  /// |A'y - U'z|: the Farkas certificate's residual, and max(|U x - s|,
  /// |A x|): the primal ray's.
  double farkas_residual(const Variables& v, const ConicModel& m) const;
  double ray_residual(const Variables& v, const ConicModel& m) const;
};

/// The measures of an iterate and the termination test on them.
struct Measures {
  double pres = 0, dres = 0, pcost = 0, dcost = 0, gap = 0, mu = 0;
  // The sizes the dual residual and the equality rows' residual are
  // measured against.
  double dual_scale = 1, equality_scale = 1;
  enum class Verdict { go_on, optimal, infeasible, unbounded };
  /// Relative residuals, objectives, gap and mu.
  void update(const Residuals& r, const Variables& v, const ConicModel& m, double degree);
  bool finite() const;
  /// Within the requested tolerances (optimal), or the reduced ones.
  bool converged(const Settings& st) const;
  bool near(const Settings& st) const;
  /// The worst relative measure: what the best iterate is kept by.
  double score() const;
  /// optimal, infeasible (a Farkas ray: b'y + h'z < 0 with A'y - U'z ~ 0),
  /// unbounded (c'x < 0 with A x ~ 0, U x ~ s), or go on.
  Verdict check_termination(const Settings& st, const Residuals& r, const Variables& v, const ConicModel& m) const;
};

/// A search direction: dx, dy, dz~ = W dz, ds~ = W^-T ds, dz, ds, and its
/// tau and kappa parts.
struct Direction {
  VecX dx, dy, dzt, dst, dz, ds;
  double dtau = 0, dkappa = 0;
  void resize(int p, int me, int n);
};

class PrimalDual {
 public:
  /// Called after each iteration with (x / tau, objective, gap, mu).
  using Observer = std::function<void(const VecX& x, double objective, double gap, double mu)>;

  /// Sizes everything for the form's problem (its block structure), with
  /// the linear solver asked for where the structure allows it; the block
  /// elimination (set up on the form, or null) is for the back end of that
  /// name.
  void setup(const StandardForm& form, SchurElimination* elimination, const Settings& settings);
  /// The KKT back end setup chose (block_elimination where none could be
  /// set up without the elimination: it is to be set up first).
  LinearSolver linear_solver() const { return kkt_ ? kkt_->kind() : LinearSolver::block_elimination; }
  /// To be called when the form's c, A, b or blocks' data change: the next
  /// solve reads them again.
  void data_changed() { loaded_ = false; }
  /// Solves the form's problem from the embedding's standard start.
  /// `iterations` counts up (shared with other phases) and stops the run
  /// at `settings.max_iterations`; the phases' times add to `times`.
  Status solve(const StandardForm& form, const Settings& settings, int& iterations, PhaseTimes& times);
  /// Called after each step (set once: calls must not allocate).
  Observer observe;

  // The answer, after solve(): optimal: x, y_eq, z the primal point, the
  // equality multipliers (c = U'z + A'y_eq) and the block duals; infeasible:
  // (y_eq, z) a Farkas certificate normalized to b'y_eq - h'z = 1;
  // unbounded: x a unit ray.
  const VecX& x() const { return xo_; }
  const VecX& y_eq() const { return yo_; }
  const VecX& z() const { return zo_; }
  double primal_objective() const { return pcost_; }
  double dual_objective() const { return dcost_; }
  double gap() const { return gap_; }
  /// The reported point's relative primal and dual residuals.
  double primal_residual() const { return best_.pres; }
  double dual_residual() const { return best_.dres; }

 private:
  // The phases.
  bool start();
  bool scale();
  double affine_direction();
  bool tau_pivot();
  double centering(double alpha_affine) const;
  bool combined_direction(double sigma);
  double step_length(double sigma);
  void take_step(double alpha);

  /// dtau and dkappa for the direction just solved (right side scaled by
  /// keep = 1 - sigma, complementarity dk of tau kappa), and the tau
  /// column's share added to it.
  bool add_tau_column(double keep, double dk);
  /// The largest step keeping tau and kappa positive, at most `alpha`.
  double tau_kappa_limit(double alpha) const;
  /// Stopped before the requested tolerances: the best iterate, graded by
  /// what it meets.
  Status stop_short(Status reason);
  void set_optimal(const Variables& v);
  void set_infeasible();
  void set_unbounded();
  void keep_best();
  void print_header() const;
  void print_row(int iteration, double step) const;

  ConicModel model_;
  CompositeCone cones_;
  std::unique_ptr<KktSystem> kkt_;
  bool loaded_ = false;
  double degree_ = 0;
  // Two buffers for the iterate: the current one (v_) and the best so far
  // (best_v_: the other, or the current).
  Variables iterates_[2];
  Variables* v_ = nullptr;
  const Variables* best_v_ = nullptr;
  Residuals r_;
  Measures m_, best_;
  Direction d_;
  // The scaled data h~ = W^-T h and r3~ = W^-T r3; the tau column (the
  // solve for [-c; b; h~]) and its pivot; right sides (rz_ holds xi first);
  // h~'dz~ of the tau column and of the last direction solved (from the
  // solves: KktStep::h_dzt).
  VecX ht_, r3t_, x1_, y1_, z1t_, rx_, ry_, rz_, minus_c_;
  double denom_ = 0, h_z1t_ = 0, h_dzt_ = 0;
  // How small this iteration's KKT solves must make rows 1 and 2's residual
  // (solve()).
  double kkt_target_ = 0;
  VecX xo_, yo_, zo_;
  double pcost_ = 0, dcost_ = 0, gap_ = 0;
  const Settings* settings_ = nullptr;
};

}  // namespace grasplmi::solver::detail
