#include "primal_dual.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../lanes.hpp"
#include "../small_dense.hpp"
#include "phase_clock.hpp"

namespace grasplmi::solver::detail {

namespace {
using lanes::load;
using lanes::store;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Fraction of the way to the boundary a step goes.
constexpr double kStepFraction = 0.99;
// An iterate this many times worse than the best, once the best is near a
// solution, ends the run (solve()).
constexpr double kProgressLoss = 100;
// The start's smallest margin in each of s and z, relative to its largest
// entry. 0.04-0.07 took the fewest iterations on random grasps (min_normal,
// min_max_force, max_margin) and on the paper's example; 0.08 and 0.02 cost
// more on either.
constexpr double kStartMargin = 0.05;

double inf_norm(const VecX& v) { return amax(v.data(), static_cast<int>(v.size())); }
double dot(const VecX& a, const VecX& b) { return detail::dot(a.data(), b.data(), static_cast<int>(a.size())); }
}  // namespace

// --- the iterate, its residuals and measures --------------------------------

void Variables::resize(int p, int me, int n) {
  x.setZero(p);
  y.setZero(me);
  s.setZero(n);
  z.setZero(n);
  tau = kappa = 1;
}

void Direction::resize(int p, int me, int n) {
  dx.setZero(p);
  dy.setZero(me);
  for (VecX* v : {&dzt, &dst, &dz, &ds}) v->setZero(n);
}

void Residuals::resize(int p, int me, int n) {
  for (VecX* v : {&r1, &utz}) v->setZero(p);
  r2.setZero(me);
  for (VecX* v : {&r3, &ux}) v->setZero(n);
}

void Residuals::update(const Variables& v, const ConicModel& m, const KktSystem& kkt) {
  kkt.map_pair(v.x, v.z, ux, utz);
  // One pass down the rows, two at a time (lanes.hpp: the sums and maxima
  // across rows keep the compiler from vectorizing it).
  const double *__restrict s = v.s.data(), *__restrict z = v.z.data(), *__restrict h = m.h.data(),
                           *__restrict u = ux.data();
  double* __restrict r = r3.data();
  const double tau = v.tau;
  lanes::RowSums<5> acc;  // h'z, s'z, |r3|, |U x|, |s|
  lanes::rows(0, m.n, [&](auto tag, int i) {
    using T = decltype(tag);
    T* a = acc.of(tag);
    const T si = load<T>(s + i), zi = load<T>(z + i), hi = load<T>(h + i), ui = load<T>(u + i);
    const T ri = si - ui - tau * hi;
    store(r + i, ri);
    a[0] += hi * zi;
    a[1] += si * zi;
    a[2] = lanes::max(a[2], lanes::abs(ri));
    a[3] = lanes::max(a[3], lanes::abs(ui));
    a[4] = lanes::max(a[4], lanes::abs(si));
  });
  hz = acc.sum(0);
  sz = acc.sum(1);
  norm_r3 = acc.max(2);
  norm_ux = acc.max(3);
  norm_s = acc.max(4);
  r1 = v.tau * m.c - utz;
  if (m.me > 0) {
    r2 = -v.tau * m.b;
    gemv_t(m.A->data(), m.me, m.p, 1.0, v.y.data(), r1.data());
    gemv(m.A->data(), m.me, m.p, 1.0, v.x.data(), r2.data());
  }
  cx = dot(m.c, v.x);
  by = dot(m.b, v.y);
  r4 = v.kappa + cx + by + hz;
}

double Residuals::farkas_residual(const Variables& v, const ConicModel& m) const {
  // max_i |(A'y - U'z)_i|, column by column of A (no scratch).
  double worst = 0;
  for (int i = 0; i < m.p; ++i) {
    const double aty = m.me > 0 ? detail::dot(m.A->col(i).data(), v.y.data(), m.me) : 0.0;
    worst = std::max(worst, std::abs(aty - utz[i]));
  }
  return worst;
}

double Residuals::ray_residual(const Variables& v, const ConicModel& m) const {
  double worst = 0;
  for (int i = 0; i < m.n; ++i) worst = std::max(worst, std::abs(ux[i] - v.s[i]));
  for (int k = 0; k < m.me; ++k) worst = std::max(worst, std::abs(m.A->row(k).dot(v.x)));
  return worst;
}

void Measures::update(const Residuals& r, const Variables& v, const ConicModel& m, double degree) {
  // Residuals relative to the size of the terms of their equation: the
  // measures do not change when the data are scaled. (|A| |x| rather than
  // |A x|, which the residual itself may be.) The maps' own sizes (|A| and
  // |U| at a unit x) are terms too: where the solution is the apex (x = 0,
  // s = 0, h = 0) the other terms shrink with the residual and would keep
  // its ratio at 1 for ever.
  constexpr double tiny = 1e-300;
  const double tau = v.tau;
  const double ax = m.anorm * inf_norm(v.x), aty = m.anorm * inf_norm(v.y);
  equality_scale = std::max({tau * m.bnorm, tau * m.anorm, ax, tiny});
  dual_scale = std::max({tau * m.cnorm, aty, inf_norm(r.utz), tiny});
  const double p2 = inf_norm(r.r2) / equality_scale;
  const double p3 = r.norm_r3 / std::max({tau * m.hnorm, tau * m.unorm, r.norm_ux, r.norm_s, tiny});
  pres = std::max(p2, p3);
  dres = inf_norm(r.r1) / dual_scale;
  pcost = r.cx / tau + m.cx0;
  dcost = -(r.by + r.hz) / tau + m.cx0;
  gap = std::max(r.sz / (tau * tau), pcost - dcost);
  mu = (r.sz + tau * v.kappa) / (degree + 1);
}

bool Measures::finite() const { return std::isfinite(pres + dres + gap); }

bool Measures::converged(const Settings& st) const {
  const double size = std::min(std::abs(pcost), std::abs(dcost));
  return pres <= st.feastol && dres <= st.feastol && (gap <= st.abstol || gap <= st.reltol * size);
}

bool Measures::near(const Settings& st) const {
  const double size = std::min(std::abs(pcost), std::abs(dcost));
  const double tol = st.reduced_tol;
  return pres <= tol && dres <= tol && gap <= tol * std::max(1.0, size);
}

double Measures::score() const {
  const double relgap = gap / std::max(1e-300, std::min(std::abs(pcost), std::abs(dcost)));
  return std::max({pres, dres, std::min(relgap, gap)});
}

Measures::Verdict Measures::check_termination(const Settings& st, const Residuals& r, const Variables& v,
                                              const ConicModel& m) const {
  if (converged(st)) return Verdict::optimal;
  // (Certificates relative to t alone, as ECOS: a residual small next to
  // |U'z| but not next to t proves nothing.)
  if (r.by + r.hz < 0 && r.farkas_residual(v, m) <= st.feastol * -(r.by + r.hz)) return Verdict::infeasible;
  if (r.cx < 0 && r.ray_residual(v, m) <= st.feastol * -r.cx) return Verdict::unbounded;
  return Verdict::go_on;
}

// --- setup --------------------------------------------------------------------

void PrimalDual::setup(const StandardForm& form, SchurElimination* elimination, const Settings& settings) {
  model_.setup(form, runs_reduced(settings.linear_solver, form));
  std::vector<ConeBlockSpec> specs;
  specs.reserve(form.blocks().size());
  for (const FormBlock& bw : form.blocks()) {
    const ConeRef::Family family = bw.dim == 1                                   ? ConeRef::nonnegative
                                   : bw.cone.kind() == ConeKind::semidefinite ? ConeRef::semidefinite
                                                                              : ConeRef::second_order;
    specs.push_back({family, bw.flat, bw.dim});
  }
  cones_.setup(specs, model_.n);
  degree_ = cones_.degree();
  const KktSettings kkt{settings.kkt_proximal, {settings.kkt_refine_tolerance, settings.kkt_refine_passes}};
  kkt_ = make_kkt(settings.linear_solver, model_, cones_, elimination, kkt);
  const int p = model_.p, me = model_.me, n = model_.n;
  for (Variables& b : iterates_) b.resize(p, me, n);
  v_ = &iterates_[0];
  best_v_ = nullptr;
  r_.resize(p, me, n);
  d_.resize(p, me, n);
  for (VecX* v : {&x1_, &rx_, &minus_c_}) v->setZero(p);
  for (VecX* v : {&y1_, &ry_}) v->setZero(me);
  for (VecX* v : {&ht_, &r3t_, &z1t_, &rz_}) v->setZero(n);
  xo_.setZero(model_.original_variables());
  yo_.setZero(model_.original_equalities());
  zo_.setZero(n);
  loaded_ = false;
}

// --- the method -----------------------------------------------------------------

Status PrimalDual::solve(const StandardForm& form, const Settings& st, int& iterations, PhaseTimes& times) {
  settings_ = &st;
  if (!loaded_) {
    model_.load(form);
    kkt_->load(model_);
    minus_c_ = -model_.c;
    loaded_ = true;
  }
  // (Settings::update_settings may have changed them since setup.)
  kkt_->set_settings({st.kkt_proximal, {st.kkt_refine_tolerance, st.kkt_refine_passes}});
  kkt_->set_tau_row(&ht_);  // (a pointer into this object: set at each solve)
  if (st.verbose) print_header();
  // What a run that fails before its first iterate reports.
  xo_.setZero();
  yo_.setZero();
  zo_.setZero();
  pcost_ = dcost_ = 0;
  gap_ = kInf;
  v_ = &iterates_[0];  // (pointers into this object: set again after any move)
  best_v_ = nullptr;
  best_ = Measures{};
  PhaseClock clock(times, st.time_phases);
  if (!start()) return Status::numerical_error;
  clock.lap(&PhaseTimes::start);

  double step = 0;  // (the last step's length, for the table)
  for (int steps = 0;; ++steps) {
    r_.update(*v_, model_, *kkt_);
    m_.update(r_, *v_, model_, degree_);
    clock.lap(&PhaseTimes::residuals);

    if (!m_.finite()) return stop_short(Status::numerical_error);
    keep_best();
    if (st.verbose) print_row(steps, step);
    if (observe && steps > 0) {
      model_.original_x(v_->x, 1.0 / v_->tau, true, xo_);
      observe(xo_, m_.pcost, m_.gap, m_.mu);
    }
    switch (m_.check_termination(st, r_, *v_, model_)) {
      case Measures::Verdict::optimal: set_optimal(*v_); return Status::optimal;
      case Measures::Verdict::infeasible: set_infeasible(); return Status::infeasible;
      case Measures::Verdict::unbounded: set_unbounded(); return Status::unbounded;
      case Measures::Verdict::go_on: break;
    }
    if (iterations >= st.max_iterations) return stop_short(Status::max_iterations);
    // Insufficient progress, as Clarabel has it: once the best iterate meets
    // the reduced tolerances, one 100 times worse ends the run with it
    // (rounding has taken over: on degenerate problems the iterates then
    // drift off toward a certificate that does not exist).
    if (best_.near(st) && m_.score() > kProgressLoss * best_.score()) return stop_short(Status::numerical_error);
    ++iterations;
    clock.lap(&PhaseTimes::termination);

    // A step adds its solves' error in rows 1 and 2 to their residuals.
    // Near the end it must stay below a tenth of what they are now, or of
    // what termination accepts: the right sides' sizes alone let it through
    // where r3~ is large next to r1, and the dual residual stalled.
    kkt_target_ = !m_.near(st) ? kInf
                               : 0.1 * std::max(inf_norm(r_.r1) + inf_norm(r_.r2),
                                                st.feastol * std::min(m_.dual_scale, m_.equality_scale));
    if (!scale()) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::scaling);

    kkt_->update(&cones_);
    if (!kkt_->factor()) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::kkt_factor);

    const double alpha_affine = affine_direction();
    if (!(alpha_affine > 0)) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::affine);

    const double sigma = centering(alpha_affine);
    clock.lap(&PhaseTimes::centering);

    if (!combined_direction(sigma)) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::combined);

    step = step_length(sigma);
    if (!(step > 1e-12)) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::step_length);

    take_step(step);
    if (!(v_->tau > 0) || !(v_->kappa > 0)) return stop_short(Status::numerical_error);
    clock.lap(&PhaseTimes::update);
  }
}

bool PrimalDual::start() {
  // ECOS's start: least-squares points for W = I, pushed into the cones.
  // Primal: [0 A' -U'; A 0 0; -U 0 -I] [x; y; z~] = [0; b; h], s = -z~ =
  // h + U x. Dual: right side [-c; 0; 0], z = z~ = -U x'.
  kkt_->update(nullptr);
  if (!kkt_->factor()) return false;

  rx_.setZero();
  if (!kkt_->solve({rx_, model_.b, model_.h}, {v_->x, v_->y, d_.dzt})) return false;
  v_->s = -d_.dzt;
  ry_.setZero();
  rz_.setZero();
  if (!kkt_->solve({minus_c_, ry_, rz_}, {d_.dx, v_->y, v_->z})) return false;
  // One shift along e for every block, as ECOS and Clarabel do, to a
  // smallest margin of kStartMargin times the vector's largest entry (the
  // data's scale, not 1). Lifting only the blocks that are short, each to
  // that size, distorts the least-squares point: on random grasps it took
  // 12% more iterations (29% more on min_normal).
  for (VecX* w : {&v_->s, &v_->z}) {
    double ref = inf_norm(*w);
    if (!(ref > 0) || !std::isfinite(ref)) ref = 1.0;
    const double low = kStartMargin * ref, margin = cones_.margin(w->data());
    if (margin < low) cones_.shift(w->data(), low - margin);
  }
  v_->tau = v_->kappa = 1.0;
  return v_->s.allFinite() && v_->z.allFinite() && v_->x.allFinite() && v_->y.allFinite();
}

bool PrimalDual::scale() {
  // W at (s, z), lambda = W z, and the data in the scaled space.
  return cones_.update_scaling(v_->s, v_->z, model_.h.data(), ht_.data(), r_.r3.data(), r3t_.data());
}

bool PrimalDual::tau_pivot() {
  // The tau row's pivot c'x1 + b'y1 + h~'dz~1 - kappa / tau, for the tau
  // column (x1, y1, dz~1) that solves the system for [-c; b; h~], is
  // computed the way the row itself is, so that the step satisfies the row
  // to rounding; it equals -(|dz~1|^2 + kappa / tau) in exact arithmetic,
  // the form used where rounding gives the other the wrong sign.
  const double kt = v_->kappa / v_->tau;
  denom_ = dot(model_.c, x1_) + dot(model_.b, y1_) + h_z1t_ - kt;
  if (!(denom_ < 0)) denom_ = -(z1t_.squaredNorm() + kt);
  return std::isfinite(denom_) && denom_ < 0;
}

bool PrimalDual::add_tau_column(double keep, double dk) {
  const double tau = v_->tau, kappa = v_->kappa;
  d_.dtau = (-keep * r_.r4 - dk / tau - (dot(model_.c, d_.dx) + dot(model_.b, d_.dy) + h_dzt_)) / denom_;
  d_.dkappa = (dk - kappa * d_.dtau) / tau;
  if (!std::isfinite(d_.dtau) || !std::isfinite(d_.dkappa)) return false;
  axpy(d_.dtau, x1_.data(), d_.dx.data(), model_.p);
  axpy(d_.dtau, y1_.data(), d_.dy.data(), model_.me);
  axpy(d_.dtau, z1t_.data(), d_.dzt.data(), model_.n);
  return true;
}

double PrimalDual::tau_kappa_limit(double alpha) const {
  if (d_.dtau < 0) alpha = std::min(alpha, -v_->tau / d_.dtau);
  if (d_.dkappa < 0) alpha = std::min(alpha, -v_->kappa / d_.dkappa);
  return alpha;
}

double PrimalDual::affine_direction() {
  // Complementarity, linearized in the scaled space: lambda o (dz~ + ds~)
  // = d_c with d_c = -lambda o lambda, so dz~ + ds~ = xi = -lambda, and
  // row 3 of the system has the right side rz = -r3~ - xi. The affine step
  // only sets sigma and the corrector's second-order term, so its length is
  // measured in the scaled space, where ds = W'ds~ is never formed.
  // Solved with the tau column, which shares its factorization.
  const VecX& lambda = cones_.lambda();
  rx_ = -r_.r1;
  ry_ = -r_.r2;
  rz_ = lambda - r3t_;
  if (!kkt_->solve_pair({minus_c_, model_.b, ht_}, {x1_, y1_, z1t_, &h_z1t_}, {rx_, ry_, rz_},
                        {d_.dx, d_.dy, d_.dzt, &h_dzt_}, kkt_target_))
    return 0;
  if (!tau_pivot() || !add_tau_column(1.0, -v_->tau * v_->kappa)) return 0;
  return std::min(1.0, tau_kappa_limit(cones_.affine_step_length(d_.dzt, d_.dst)));
}

double PrimalDual::centering(double alpha_affine) const {
  // (1 - alpha_aff)^2, rather than Mehrotra's cube (ECOS, Clarabel): 4%
  // fewer iterations over closure, feasibility and the three linear
  // objectives on random grasps of 3-128 contacts, and none more on the
  // paper's example. (In the embedding the affine step leaves mu
  // (1 - alpha_aff) mu exactly, so this is also (mu_aff / mu)^2.)
  const double miss = 1.0 - alpha_affine;
  return miss * miss;
}

bool PrimalDual::combined_direction(double sigma) {
  // d_c = sigma mu e - lambda o lambda - ds~_a o dz~_a (Mehrotra's second-
  // order term from the affine step just taken), xi = lambda \ d_c, and the
  // right side [-(1 - sigma) r1; -(1 - sigma) r2; -(1 - sigma) r3~ - xi].
  const double keep = 1.0 - sigma, target = sigma * m_.mu;
  cones_.combined_shift(d_.dst, d_.dzt, target, rz_);  // (xi, in place)
  const double dk = -v_->tau * v_->kappa - d_.dtau * d_.dkappa + target;
  rx_ = -keep * r_.r1;
  ry_ = -keep * r_.r2;
  rz_ = -keep * r3t_ - rz_;
  return kkt_->solve({rx_, ry_, rz_}, {d_.dx, d_.dy, d_.dzt, &h_dzt_}, kkt_target_) && add_tau_column(keep, dk);
}

double PrimalDual::step_length(double sigma) {
  // ds from the primal row, ds = U dx + dtau h - (1 - sigma) r3 (rather
  // than W'(xi - dz~): the linear row keeps the primal residual shrinking
  // by exactly (1 - alpha)); dz = W^-1 dz~.
  kkt_->map_shifted(d_.dx, d_.dtau, model_.h, -(1.0 - sigma), r_.r3, d_.ds);
  const double alpha = tau_kappa_limit(cones_.step_length(d_.ds, d_.dzt, d_.dst, d_.dz));
  return std::min(1.0, kStepFraction * alpha);
}

void PrimalDual::take_step(double alpha) {
  // In place, unless the current iterate is the best: then into the other
  // buffer (whose best it superseded), so that the best stays uncopied.
  Variables* next = v_ != best_v_ ? v_ : v_ == &iterates_[0] ? &iterates_[1] : &iterates_[0];
  const Variables& v = *v_;
  axpy_into(v.x.data(), alpha, d_.dx.data(), next->x.data(), model_.p);
  axpy_into(v.y.data(), alpha, d_.dy.data(), next->y.data(), model_.me);
  const double *s = v.s.data(), *z = v.z.data(), *ds = d_.ds.data(), *dz = d_.dz.data();
  double *s_next = next->s.data(), *z_next = next->z.data();
  lanes::rows(0, model_.n, [&](auto tag, int i) {  // (s and z in one pass)
    using T = decltype(tag);
    store(s_next + i, load<T>(s + i) + alpha * load<T>(ds + i));
    store(z_next + i, load<T>(z + i) + alpha * load<T>(dz + i));
  });
  next->tau = v.tau + alpha * d_.dtau;
  next->kappa = v.kappa + alpha * d_.dkappa;
  v_ = next;
}

// --- answers --------------------------------------------------------------------

void PrimalDual::keep_best() {
  if (best_v_ && !(m_.score() < best_.score())) return;
  best_v_ = v_;
  best_ = m_;
}

Status PrimalDual::stop_short(Status reason) {
  if (!best_v_ || !std::isfinite(best_.score())) return reason;  // no iterate worth reporting: zeros
  set_optimal(*best_v_);
  if (best_.converged(*settings_)) return Status::optimal;
  return best_.near(*settings_) ? Status::optimal_inaccurate : reason;
}

void PrimalDual::set_optimal(const Variables& v) {
  const double tau = v.tau;
  zo_ = v.z / tau;
  if (model_.reduced()) {
    model_.original_x(v.x, 1.0 / tau, true, xo_);
    model_.original_multipliers(zo_, true, yo_);
    pcost_ = model_.cx0 + dot(model_.c, v.x) / tau;
    dcost_ = model_.cx0 - dot(model_.h, zo_);  // (b'y_eq - h'z of the original rows)
  } else {
    xo_ = v.x / tau;
    // Rows of A are orthonormal (the solver reduces them): project exactly.
    if (model_.me > 0) {
      ry_ = model_.b;
      ry_.noalias() -= *model_.A * xo_;
      xo_.noalias() += model_.A->transpose() * ry_;
    }
    yo_ = -v.y / tau;
    pcost_ = dot(model_.c, xo_);
    dcost_ = dot(model_.b, yo_) - dot(model_.h, zo_);
  }
  // The complementarity of the iterate bounds the gap too (where rounding
  // makes pcost - dcost come out negative).
  gap_ = std::max(pcost_ - dcost_, dot(v.s, v.z) / (tau * tau));
  if (&v == v_) best_ = m_;
}

void PrimalDual::set_infeasible() {
  const double t = -(r_.by + r_.hz);
  zo_ = v_->z / t;
  if (model_.reduced()) {
    model_.original_multipliers(zo_, false, yo_);
  } else {
    yo_ = -v_->y / t;  // y_eq = -y / t: b'y_eq - h'z = 1
  }
  best_ = m_;
}

void PrimalDual::set_unbounded() {
  model_.original_x(v_->x, 1.0 / v_->x.norm(), false, xo_);
  best_ = m_;
}

void PrimalDual::print_header() const {
  std::fprintf(stderr, "primal-dual: %d variables (of %d), %d equality rows (of %d), %d cone entries, %s KKT\n",
               model_.p, model_.original_variables(), model_.me, model_.original_equalities(), model_.n,
               std::string(to_string(kkt_->kind())).c_str());
  std::fprintf(stderr, "%4s %14s %14s %9s %9s %9s %9s %9s %6s\n", "iter", "pcost", "dcost", "gap", "pres", "dres",
               "k/t", "mu", "step");
}

void PrimalDual::print_row(int iteration, double step) const {
  std::fprintf(stderr, "%4d %+14.7e %+14.7e %9.2e %9.2e %9.2e %9.2e %9.2e %6.4f\n", iteration, m_.pcost, m_.dcost,
               m_.gap, m_.pres, m_.dres, v_->kappa / v_->tau, m_.mu, step);
}

}  // namespace grasplmi::solver::detail
