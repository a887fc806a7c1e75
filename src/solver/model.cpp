#include "model.hpp"

#include "small_dense.hpp"

namespace grasplmi::solver::detail {

namespace {
double inf_norm(const VecX& v) { return amax(v.data(), static_cast<int>(v.size())); }
}  // namespace

void ConicModel::setup(const StandardForm& form, bool reduce) {
  form_ = &form;
  po_ = form.num_variables();
  meo_ = form.num_equalities();
  reduced_ = reduce && meo_ > 0;
  p = reduced_ ? po_ - meo_ : po_;
  me = reduced_ ? 0 : meo_;
  n = form.flat_size();
  A = reduced_ ? nullptr : &form.A();
  blocks.clear();
  blocks.reserve(form.blocks().size());
  for (const FormBlock& bw : form.blocks()) blocks.push_back({bw.flat, bw.dim, &bw.vars, &bw.coef});
  c.setZero(p);
  b.setZero(me);
  h.setZero(n);
  cx0 = 0;
  U.resize(reduced_ ? n : 0, reduced_ ? p : 0);
  if (reduced_) {
    Uo_.setZero(n, po_);
    N_.setZero(po_, p);
    x0_.setZero(po_);
    tmp_.setZero(po_);
  }
}

void ConicModel::load(const StandardForm& form) {
  for (const FormBlock& bw : form.blocks()) h.segment(bw.flat, bw.dim) = bw.offset;
  if (U.size() || reduced_) {
    MatX& Ufull = reduced_ ? Uo_ : U;
    Ufull.setZero();
    for (const FormBlock& bw : form.blocks())
      for (size_t a = 0; a < bw.vars.size(); ++a) Ufull.col(bw.vars[a]).segment(bw.flat, bw.dim) += bw.coef.col(a);
  }
  if (reduced_) {
    // (A is the form's, me x po.)
    const double* Ae = form.A().data();
    if (const MatX* N = form.null_space()) {
      N_ = *N;  // (from the solver's QR of A', whose leading columns are A's rows)
    } else {
      null_space_basis(Ae, meo_, po_, N_.data(), tmp_.data());
    }
    x0_.setZero();
    gemv_t(Ae, meo_, po_, 1.0, form.b().data(), x0_.data());
    U.setZero();
    for (int k = 0; k < p; ++k) gemv(Uo_.data(), n, po_, 1.0, N_.col(k).data(), U.col(k).data());
    gemv(Uo_.data(), n, po_, 1.0, x0_.data(), h.data());
    for (int k = 0; k < p; ++k) c[k] = dot(N_.col(k).data(), form.c().data(), po_);
    cx0 = dot(form.c().data(), x0_.data(), po_);
  } else {
    c = form.c();
    b = form.b();
  }
  bnorm = inf_norm(b);
  hnorm = inf_norm(h);
  cnorm = inf_norm(c);
  anorm = me > 0 ? A->cwiseAbs().rowwise().sum().maxCoeff() : 0.0;
  unorm = 0;
  for (const FormBlock& bw : form.blocks())
    if (bw.coef.size()) unorm = std::max(unorm, bw.coef.cwiseAbs().rowwise().sum().maxCoeff());
}

void ConicModel::original_x(const VecX& x, double scale, bool shift, VecX& xo) const {
  if (!reduced_) {
    xo = scale * x;
    return;
  }
  if (shift) {
    xo = x0_;
  } else {
    xo.setZero();
  }
  gemv(N_.data(), po_, p, scale, x.data(), xo.data());
}

void ConicModel::original_multipliers(const VecX& zo, bool with_cost, VecX& yo) {
  // With A's rows orthonormal, y_eq = A (c - U'z): exact where the reduced
  // problem's dual residual N'(c - U'z) vanishes.
  const StandardForm& e = *form_;  // (the data the model was set up on)
  if (with_cost) {
    tmp_ = e.c();
  } else {
    tmp_.setZero();
  }
  gemv_t(Uo_.data(), n, po_, -1.0, zo.data(), tmp_.data());
  yo.setZero();
  gemv(e.A().data(), meo_, po_, 1.0, tmp_.data(), yo.data());
}

}  // namespace grasplmi::solver::detail
