#include "primal_dual.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace grasplmi::solver::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Fraction of the way to the boundary a step goes.
constexpr double kStepFraction = 0.99;
// A run stopped short still counts as solved when every measure is within
// this (reduced accuracy); its true gap is reported.
constexpr double kAccuracyLimit = 1e-6;
double inf_norm(const VecX& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

void PrimalDual::setup(const Engine& E) {
  p_ = E.num_variables();
  me_ = E.num_equalities();
  n_ = E.flat_size();
  nu_ = 0;
  for (const auto& bw : E.blocks()) nu_ += bw.cone.degree();
  for (VecX* v : {&x_, &r1_, &x1_, &dx_, &rx_, &tmp_p_, &rv_, &bx_, &xo_, &e1_, &ex_}) v->setZero(p_);
  for (VecX* v : {&y_, &r2_, &y1_, &dy_, &ry_, &by_v_, &yo_, &e2_, &ey_}) v->setZero(me_);
  for (VecX* v : {&s_, &z_, &h_, &r3_, &dz_, &ds_, &rz_, &tmp_n_, &tmp2_n_, &xi_, &wids_, &e3_, &ez_, &bz_, &bs_, &ht_, &z1t_, &dzt_, &zo_}) v->setZero(n_);
}

void PrimalDual::residuals(Engine& E) {
  // r1 = A'y - U'z + tau c, r2 = A x - tau b, r3 = s - U x - tau h,
  // r4 = kappa + c'x + b'y + h'z: all zero at a solution of the embedding.
  E.map_blocks_transpose(z_, tmp_p_);
  r1_ = tau_ * E.c() - tmp_p_;
  if (me_ > 0) r1_.noalias() += E.A().transpose() * y_;
  r2_ = -tau_ * E.b();
  if (me_ > 0) r2_.noalias() += E.A() * x_;
  E.map_blocks(x_, tmp_n_);
  r3_ = s_ - tmp_n_ - tau_ * h_;
  cx_ = E.c().dot(x_);
  by_ = E.b().dot(y_);
  hz_ = h_.dot(z_);
  sz_ = s_.dot(z_);
  r4_ = kappa_ + cx_ + by_ + hz_;
}

PrimalDual::Measures PrimalDual::measure(const Engine&) const {
  Measures m;
  m.pres = std::max(inf_norm(r2_) / (1 + bnorm_), inf_norm(r3_) / (1 + hnorm_)) / tau_;
  m.dres = inf_norm(r1_) / (1 + cnorm_) / tau_;
  m.pcost = cx_ / tau_;
  m.dcost = -(by_ + hz_) / tau_;
  m.gap = std::max(sz_ / (tau_ * tau_), m.pcost - m.dcost);
  m.mu = (sz_ + tau_ * kappa_) / (nu_ + 1);
  return m;
}

bool PrimalDual::scale(Engine& E) {
  // Scaled coefficients U~_j = W_j^-T U_j and K_j = U~_j' U~_j: the reduced
  // system never forms (W'W)^-1, whose condition number is the square of
  // W's (for a second-order cone with s and z on its boundary, ~ 1/mu^2).
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    if (!bw.cone.nt_scaling(s_.segment(bw.flat, bw.dim), z_.segment(bw.flat, bw.dim))) return false;
    const int nv = static_cast<int>(bw.vars.size());
    if (bw.dim == 1) {
      const double* u = bw.coef.data();
      const double inv = 1.0 / bw.cone.scale_factor();
      for (int a = 0; a < nv; ++a) bw.Hc(0, a) = u[a] * inv;
    } else {
      for (int a = 0; a < nv; ++a) bw.cone.mul_w_inv_t(bw.coef.col(a), bw.Hc.col(a));
    }
    if (bw.cls == BlockWork::wide) {
      bw.cone.nt_hessian(bw.H);
    } else {
      bw.K.noalias() = bw.Hc.transpose().lazyProduct(bw.Hc);
    }
  }
  return E.factor(1.0, true);
}

void PrimalDual::scaled_map(const Engine& E, const VecX& x, VecX& out) const {
  for (const auto& bw : E.blocks()) {
    auto o = out.segment(bw.flat, bw.dim);
    const int nv = static_cast<int>(bw.vars.size());
    if (bw.dim == 1) {
      double v = 0;
      for (int a = 0; a < nv; ++a) v += x[bw.vars[a]] * bw.Hc(0, a);
      o[0] = v;
      continue;
    }
    o.setZero();
    for (int a = 0; a < nv; ++a) o.noalias() += x[bw.vars[a]] * bw.Hc.col(a);
  }
}

void PrimalDual::scaled_map_transpose(const Engine& E, const VecX& v, VecX& out) const {
  out.setZero();
  for (const auto& bw : E.blocks()) {
    const int nv = static_cast<int>(bw.vars.size());
    if (bw.dim == 1) {
      const double vj = v[bw.flat];
      for (int a = 0; a < nv; ++a) out[bw.vars[a]] += bw.Hc(0, a) * vj;
      continue;
    }
    const auto vj = v.segment(bw.flat, bw.dim);
    for (int a = 0; a < nv; ++a) out[bw.vars[a]] += bw.Hc.col(a).dot(vj);
  }
}

bool PrimalDual::reduced_solve(Engine& E, const VecX& r1, const VecX& r2, const VecX& r3t, VecX& dx, VecX& dy,
                               VecX& dzt) {
  // In scaled variables dz~ = W dz, r3~ = W^-T r3 the system
  // [0 A' -U'; A 0 0; -U 0 -W'W] [dx; dy; dz] = [r1; r2; r3] reads
  // dz~ = -(U~ dx + r3~), (U~'U~) dx + A' dy = r1 - U~' r3~, A dx = r2.
  scaled_map_transpose(E, r3t, tmp_p_);
  rv_ = r1 - tmp_p_;
  if (!E.solve(rv_, r2, dx, dy, 1.0)) return false;
  scaled_map(E, dx, dzt);
  dzt += r3t;
  dzt = -dzt;
  return true;
}

bool PrimalDual::kkt_solve(Engine& E, const VecX& r1, const VecX& r2, const VecX& r3t, VecX& dx, VecX& dy,
                           VecX& dzt) {
  if (!reduced_solve(E, r1, r2, r3t, dx, dy, dzt)) return false;
  // One pass of refinement against the whole (scaled) system.
  scaled_map_transpose(E, dzt, tmp_p_);
  e1_ = r1 + tmp_p_;
  if (me_ > 0) e1_.noalias() -= E.A().transpose() * dy;
  e2_ = r2;
  if (me_ > 0) e2_.noalias() -= E.A() * dx;
  scaled_map(E, dx, e3_);
  e3_ += r3t;
  e3_ += dzt;
  const double size = inf_norm(r1) + inf_norm(r2) + inf_norm(r3t);
  if (!(inf_norm(e1_) + inf_norm(e2_) + inf_norm(e3_) > 1e-14 * size)) return true;
  if (!reduced_solve(E, e1_, e2_, e3_, ex_, ey_, ez_)) return false;
  dx += ex_;
  dy += ey_;
  dzt += ez_;
  return true;
}

bool PrimalDual::direction(Engine& E, double sigma, double mu, bool corrector) {
  // Complementarity, linearized in the scaled space: lambda o (dz~ + ds~)
  // = d_c with ds~ = W^-T ds, so dz~ + ds~ = xi = lambda \ d_c, where
  // d_c = -lambda o lambda (affine), minus the second-order term of the
  // affine step ds~_a o dz~_a and plus sigma mu e (combined).
  double dk = -tau_ * kappa_;
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    const int f = bw.flat, d = bw.dim;
    auto xi = xi_.segment(f, d);
    if (!corrector) {
      xi = -bw.cone.lambda();
      continue;
    }
    auto dc = tmp_n_.segment(f, d);
    bw.cone.jordan_product(bw.cone.lambda(), bw.cone.lambda(), dc);
    bw.cone.jordan_product(wids_.segment(f, d), dzt_.segment(f, d), bw.g);
    dc = -dc - bw.g;
    bw.cone.identity(bw.wt);
    dc += (sigma * mu) * bw.wt;
    bw.cone.lambda_divide(dc, xi);
  }
  if (corrector) dk += -dtau_ * dkappa_ + sigma * mu;
  // Right side: -(1 - sigma) r for the linear rows; row 3 (scaled):
  // -(1 - sigma) W^-T r3 - xi.
  const double keep = 1.0 - sigma;
  rx_ = -keep * r1_;
  ry_ = -keep * r2_;
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    const int f = bw.flat, d = bw.dim;
    bw.cone.mul_w_inv_t(r3_.segment(f, d), rz_.segment(f, d));
    rz_.segment(f, d) *= -keep;
    rz_.segment(f, d) -= xi_.segment(f, d);
  }
  if (!kkt_solve(E, rx_, ry_, rz_, dx_, dy_, dzt_)) return false;
  // The tau row fixes dtau (h'dz = h~'dz~); the rest follows from d = d2 + dtau d1.
  const double num = -keep * r4_ - dk / tau_ - (E.c().dot(dx_) + E.b().dot(dy_) + ht_.dot(dzt_));
  dtau_ = num / denom_;
  dx_ += dtau_ * x1_;
  dy_ += dtau_ * y1_;
  dzt_ += dtau_ * z1t_;
  // ds from the primal row (ds = -(1 - sigma) r3 + U dx + h dtau) rather
  // than from W^T (xi - dz~): the linear row keeps the primal residual
  // shrinking by exactly (1 - alpha).
  E.map_blocks(dx_, ds_);
  ds_ += dtau_ * h_;
  ds_.noalias() -= keep * r3_;
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    const int f = bw.flat, d = bw.dim;
    bw.cone.mul_w_inv(dzt_.segment(f, d), dz_.segment(f, d));
    bw.cone.mul_w_inv_t(ds_.segment(f, d), wids_.segment(f, d));
  }
  dkappa_ = (dk - kappa_ * dtau_) / tau_;
  return dx_.allFinite() && dz_.allFinite() && ds_.allFinite() && std::isfinite(dtau_);
}

double PrimalDual::max_step(Engine& E) {
  double a = kInf;
  if (dtau_ < 0) a = std::min(a, -tau_ / dtau_);
  if (dkappa_ < 0) a = std::min(a, -kappa_ / dkappa_);
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    const int f = bw.flat, d = bw.dim;
    if (d == 1) {
      if (ds_[f] < 0) a = std::min(a, -s_[f] / ds_[f]);
      if (dz_[f] < 0) a = std::min(a, -z_[f] / dz_[f]);
      continue;
    }
    a = std::min(a, bw.cone.max_step(s_.segment(f, d), ds_.segment(f, d)));
    a = std::min(a, bw.cone.max_step(z_.segment(f, d), dz_.segment(f, d)));
  }
  return a;
}

void PrimalDual::into_cone(Engine& E, VecX& v) {
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    auto vj = v.segment(bw.flat, bw.dim);
    const double m = bw.cone.margin(vj);
    if (m >= 1e-2 * std::max(1.0, vj.cwiseAbs().maxCoeff())) continue;
    bw.cone.identity(bw.wt);
    vj += (1.0 - m) * bw.wt;
  }
}

void PrimalDual::keep_best(const Measures& m) {
  const double relgap = m.gap / std::max(1.0, std::min(std::abs(m.pcost), std::abs(m.dcost)));
  const double score = std::max({m.pres, m.dres, relgap});
  if (!(score < bscore_)) return;
  bscore_ = score;
  bm_ = m;
  bx_ = x_;
  bs_ = s_;
  by_v_ = y_;
  bz_ = z_;
  btau_ = tau_;
}

void PrimalDual::set_optimal(Engine& E, const VecX& x, const VecX& s, const VecX& y, const VecX& z, double tau) {
  xo_ = x / tau;
  // Rows of A are orthonormal (the solver reduces them): project exactly.
  if (me_ > 0) {
    ry_ = E.b();
    ry_.noalias() -= E.A() * xo_;
    xo_.noalias() += E.A().transpose() * ry_;
  }
  yo_ = -y / tau;
  zo_ = z / tau;
  pcost_ = E.c().dot(xo_);
  dcost_ = E.b().dot(yo_) - h_.dot(zo_);
  // The complementarity of the iterate bounds the gap too (where rounding
  // makes pcost - dcost come out negative).
  gap_ = std::max(pcost_ - dcost_, s.dot(z) / (tau * tau));
}

PrimalDual::Outcome PrimalDual::solve(Engine& E, const Settings& st, int& iterations) {
  for (const auto& bw : E.blocks()) h_.segment(bw.flat, bw.dim) = bw.offset;
  bnorm_ = inf_norm(E.b());
  hnorm_ = inf_norm(h_);
  cnorm_ = inf_norm(E.c());
  bscore_ = kInf;

  // Start (ECOS): least-squares points for W = I, pushed into the cones.
  for (int j = 0; j < E.num_blocks(); ++j) {
    BlockWork& bw = E.block(j);
    bw.Hc = bw.coef;
    bw.H.setIdentity();
    if (bw.cls != BlockWork::wide) bw.K.noalias() = bw.coef.transpose() * bw.coef;
  }
  if (!E.factor(1.0, true)) return Outcome::numerical_error;
  rx_.setZero();
  if (!kkt_solve(E, rx_, E.b(), h_, x_, y_, z_)) return Outcome::numerical_error;
  s_ = -z_;  // = h + U x
  rx_ = -E.c();
  ry_.setZero();
  rz_.setZero();
  if (!kkt_solve(E, rx_, ry_, rz_, dx_, y_, z_)) return Outcome::numerical_error;
  into_cone(E, s_);
  into_cone(E, z_);
  tau_ = kappa_ = 1.0;

  for (int steps = 0;; ++steps) {
    residuals(E);
    const Measures m = measure(E);
    keep_best(m);
    if (std::getenv("PD_DEBUG")) std::fprintf(stderr, "pd %d pres %.2e dres %.2e gap %.2e pc %.10g dc %.10g tau %.3e kap %.3e mu %.2e\n", steps, m.pres, m.dres, m.gap, m.pcost, m.dcost, tau_, kappa_, m.mu);
    if (observe && steps > 0) {
      xo_ = x_ / tau_;
      observe(xo_, m.pcost, m.gap, m.mu);
    }
    const double size = std::max(1.0, std::min(std::abs(m.pcost), std::abs(m.dcost)));
    if (m.pres <= st.feastol && m.dres <= st.feastol && (m.gap <= st.abstol || m.gap <= st.reltol * size)) {
      set_optimal(E, x_, s_, y_, z_, tau_);
      return Outcome::optimal;
    }
    // Infeasible: b'y + h'z < 0 with A'y - U'z ~ 0 (a Farkas ray).
    if (by_ + hz_ < 0) {
      const double t = -(by_ + hz_);
      E.map_blocks_transpose(z_, tmp_p_);
      rv_ = -tmp_p_;
      if (me_ > 0) rv_.noalias() += E.A().transpose() * y_;
      const double size = std::max(inf_norm(tmp_p_), 1e-300);
      if (inf_norm(rv_) <= st.feastol * std::max(t, size)) {
        yo_ = y_ / t;  // y_eq = -y / t after the sign change: b'y_eq - h'z = 1
        yo_ = -yo_;
        zo_ = z_ / t;
        return Outcome::infeasible;
      }
    }
    // Unbounded: c'x < 0 with A x ~ 0, U x ~ s in K (a primal ray).
    if (cx_ < 0) {
      const double t = -cx_;
      E.map_blocks(x_, tmp_n_);
      tmp2_n_ = tmp_n_ - s_;
      double res = inf_norm(tmp2_n_);
      if (me_ > 0) {
        ry_.noalias() = E.A() * x_;
        res = std::max(res, inf_norm(ry_));
      }
      if (res <= st.feastol * std::max(t, inf_norm(tmp_n_))) {
        xo_ = x_ / x_.norm();
        return Outcome::unbounded;
      }
    }
    auto stop_short = [&](Outcome o) {
      const double relgap = bm_.gap / std::max(1.0, std::min(std::abs(bm_.pcost), std::abs(bm_.dcost)));
      if (bm_.pres <= std::sqrt(st.feastol) && bm_.dres <= std::sqrt(st.feastol) && relgap <= kAccuracyLimit) {
        set_optimal(E, bx_, bs_, by_v_, bz_, btau_);
        return Outcome::optimal;
      }
      set_optimal(E, bx_, bs_, by_v_, bz_, btau_);
      return o;
    };
    if (iterations >= st.max_iterations) return stop_short(Outcome::max_iterations);
    ++iterations;

    if (!scale(E)) return stop_short(Outcome::numerical_error);
    for (int j = 0; j < E.num_blocks(); ++j) {
      BlockWork& bw = E.block(j);
      bw.cone.mul_w_inv_t(h_.segment(bw.flat, bw.dim), ht_.segment(bw.flat, bw.dim));
    }
    rx_ = -E.c();
    if (!kkt_solve(E, rx_, E.b(), ht_, x1_, y1_, z1t_)) return stop_short(Outcome::numerical_error);
    denom_ = E.c().dot(x1_) + E.b().dot(y1_) + ht_.dot(z1t_) - kappa_ / tau_;
    // Predictor (affine scaling), then the centered, corrected step.
    if (!direction(E, 0.0, m.mu, false)) return stop_short(Outcome::numerical_error);
    const double alpha_aff = std::min(1.0, max_step(E));
    const double sigma = std::clamp(std::pow(1.0 - alpha_aff, 3), 0.0, 1.0);
    if (!direction(E, sigma, m.mu, true)) return stop_short(Outcome::numerical_error);
    const double alpha = std::min(1.0, kStepFraction * max_step(E));
    if (!(alpha > 1e-12)) return stop_short(Outcome::numerical_error);
    x_ += alpha * dx_;
    y_ += alpha * dy_;
    z_ += alpha * dz_;
    s_ += alpha * ds_;
    tau_ += alpha * dtau_;
    kappa_ += alpha * dkappa_;
    if (!(tau_ > 0) || !(kappa_ > 0)) return stop_short(Outcome::numerical_error);
  }
}

}  // namespace grasplmi::solver::detail
