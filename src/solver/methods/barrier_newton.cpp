#include "barrier_newton.hpp"

#include <cmath>
#include <limits>

namespace grasplmi::solver::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void BarrierNewton::setup(StandardForm& form, SchurElimination& elimination) {
  form_ = &form;
  elimination_ = &elimination;
  for (VecX* v : {&w_, &d_, &g_, &s_, &wt_}) v->setZero(form.flat_size());
  const int p = form.num_variables(), me = form.num_equalities();
  for (VecX* v : {&y_newton_, &grad_, &dy_, &rhs_v_}) v->setZero(p);
  y_eq_.setZero(me);
  resid_.setZero(me);
}

double BarrierNewton::evaluate(const Eigen::Ref<const VecX>& y) {
  FormBlock* const blocks = form_->blocks().data();
  double m = kInf;
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    auto w = at(w_, fb);
    if (fb.dim == 1) {  // scalar blocks are most of a grasp's: plain arithmetic
      double v = fb.offset[0];
      const double* c = fb.coef.data();
      const int* vars = fb.vars.data();
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) v += y[vars[a]] * c[a];
      w[0] = v;
      m = std::min(m, v);
      continue;
    }
    w = fb.offset;
    for (int a = 0, nv = fb.num_vars(); a < nv; ++a) w.noalias() += y[fb.vars[a]] * fb.coef.col(a);
    m = std::min(m, fb.cone.margin(w));
  }
  return m;
}

double BarrierNewton::objective(const Eigen::Ref<const VecX>& y) {
  FormBlock* const blocks = form_->blocks().data();
  double f = form_->c().dot(y);
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    if (fb.in_log_det) f -= fb.weight * fb.cone.log_det(at(w_, fb));
  }
  return f;
}

double BarrierNewton::merit(double alpha, double mu) {
  FormBlock* const blocks = form_->blocks().data();
  double f = alpha * form_->c().dot(dy_);
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    const double rho = fb.rho(mu);
    if (fb.dim == 1) {
      const double w = w_[fb.flat] + alpha * d_[fb.flat];
      if (!(w > 0)) return kInf;
      f -= rho * std::log(w);
      continue;
    }
    auto wt = at(wt_, fb);
    wt = at(w_, fb) + alpha * at(d_, fb);
    const double ld = fb.cone.log_det(wt);
    if (!std::isfinite(ld)) return kInf;
    f -= rho * ld;
  }
  return f;
}

bool BarrierNewton::newton(const Eigen::Ref<const VecX>& y, double mu) {
  FormBlock* const blocks = form_->blocks().data();
  y_newton_ = y;
  grad_ = form_->c();
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    MatX& H = elimination_->hessian(j);
    const double rho = fb.rho(mu);
    const int nv = static_cast<int>(fb.vars.size());
    if (fb.dim == 1) {
      const double inv = 1.0 / w_[fb.flat];
      g_[fb.flat] = -inv;
      H(0, 0) = inv * inv;
      const double* c = fb.coef.data();
      const int* vars = fb.vars.data();
      const double k = rho * inv;
      for (int a = 0; a < nv; ++a) grad_[vars[a]] -= k * c[a];
    } else {
      auto g = at(g_, fb);
      fb.cone.derivatives(at(w_, fb), g, H);
      for (int a = 0; a < nv; ++a) grad_[fb.vars[a]] += rho * fb.coef.col(a).dot(g);
    }
  }
  if (!elimination_->factor(mu)) return false;
  resid_.noalias() = form_->b() - form_->A() * y;
  rhs_v_ = -grad_;
  if (!elimination_->solve(rhs_v_, resid_, dy_, y_eq_, mu)) return false;
  y_eq_ = -y_eq_;

  lambda2_ = 0;
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    const FormBlock& fb = blocks[j];
    const MatX& H = elimination_->hessian(j);
    const double rho = fb.rho(mu);
    if (fb.dim == 1) {
      double d = 0;
      const double* c = fb.coef.data();
      const int* vars = fb.vars.data();
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) d += dy_[vars[a]] * c[a];
      d_[fb.flat] = d;
      lambda2_ += rho * H(0, 0) * d * d;
      continue;
    }
    auto d = at(d_, fb);
    auto hd = at(s_, fb);  // scratch: H d
    d.setZero();
    for (int a = 0, nv = fb.num_vars(); a < nv; ++a) d.noalias() += dy_[fb.vars[a]] * fb.coef.col(a);
    hd.noalias() = H.lazyProduct(d);
    lambda2_ += rho * d.dot(hd);
  }
  return true;
}

double BarrierNewton::max_step() {
  FormBlock* const blocks = form_->blocks().data();
  double a = kInf;
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    if (fb.dim == 1) {
      if (d_[fb.flat] < 0) a = std::min(a, -w_[fb.flat] / d_[fb.flat]);
      continue;
    }
    a = std::min(a, fb.cone.max_step(at(w_, fb), at(d_, fb)));
  }
  return a;
}

double BarrierNewton::certificate(double mu) {
  FormBlock* const blocks = form_->blocks().data();
  // s_j = -rho_j (g_j + H_j d_j) satisfies c = sum coef' s + A' y_eq by the
  // Newton equations; s_j is in the dual cone when w_j - d_j is in the cone.
  double gap = y_eq_.dot(-resid_);
  bool valid = true;
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    FormBlock& fb = blocks[j];
    const MatX& H = elimination_->hessian(j);
    const double rho = fb.rho(mu);
    if (fb.dim == 1) {
      const int f = fb.flat;
      const double w = w_[f], d = d_[f];
      s_[f] = -rho * (g_[f] + H(0, 0) * d);  // = rho (w - d) / w^2
      if (fb.in_log_det) {
        if (!(w - d > 0)) {
          valid = false;
          continue;
        }
        gap += s_[f] * w - fb.weight + fb.weight * (std::log(w) - std::log(w - d));
      } else {
        if (w - d < 0) valid = false;
        gap += s_[f] * w;
      }
      continue;
    }
    auto s = at(s_, fb), wt = at(wt_, fb);
    const auto w = at(w_, fb), d = at(d_, fb);
    s.noalias() = H.lazyProduct(d);
    s += at(g_, fb);
    s *= -rho;
    wt = w - d;
    if (fb.in_log_det) {
      // Fenchel: phi(w) >= q + log det W - <W, B(w)> with W = s / rho, whose
      // log det is psi(w - d) - 2 psi(w) for psi = log det.
      const double psi_t = fb.cone.log_det(wt);
      if (!std::isfinite(psi_t)) {
        valid = false;
        continue;
      }
      const double psi = fb.cone.log_det(w);
      gap += s.dot(w) - fb.weight * fb.cone.size() + fb.weight * (psi - psi_t);
    } else {
      if (fb.cone.margin(wt) < 0) valid = false;
      gap += s.dot(w);
    }
  }
  if (!valid) return kInf;
  // The proximal term makes the dual equality inexact along directions no
  // block sees; a certificate must satisfy it to rounding.
  grad_ = form_->c();
  grad_.noalias() -= form_->A().transpose() * y_eq_;
  double scale = form_->c().cwiseAbs().maxCoeff();
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    const FormBlock& fb = blocks[j];
    const int* vars = fb.vars.data();
    if (fb.dim == 1) {
      const double sj = s_[fb.flat];
      const double* c = fb.coef.data();
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) {
        const double v = c[a] * sj;
        grad_[vars[a]] -= v;
        scale = std::max(scale, std::abs(v));
      }
      continue;
    }
    const auto s = at(s_, fb);
    for (int a = 0, nv = fb.num_vars(); a < nv; ++a) {
      const double v = fb.coef.col(a).dot(s);
      grad_[vars[a]] -= v;
      scale = std::max(scale, std::abs(v));
    }
  }
  // What the dual equality misses by, r = c - sum coef' s - A' y_eq, moves
  // the dual objective by r'y: small r is not enough where y is large (a
  // margin reached far out, forces of 1e9), so the bound carries |r'y|; a
  // dual point that misses by more than rounding's share is no dual point.
  if (!(grad_.cwiseAbs().maxCoeff() <= 1e-7 * (1.0 + scale))) return kInf;
  return std::max(gap, 0.0) + std::abs(grad_.dot(y_newton_));
}

}  // namespace grasplmi::solver::detail
