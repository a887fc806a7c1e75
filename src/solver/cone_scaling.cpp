// Nesterov-Todd scalings of the solver's cones, for the primal-dual method
// (cones.hpp). Formulas: Vandenberghe, "The CVXOPT linear and quadratic cone
// program solvers" (2010), sections on the second-order and semidefinite
// cones; the semidefinite scaling is computed from two Cholesky factors and
// the SVD of their product.
#include <cmath>

#include "cone.hpp"
#include "soc.hpp"

namespace grasplmi::solver {

namespace {
using CMap = Eigen::Map<const MatX>;
using Map = Eigen::Map<MatX>;
}  // namespace

int Cone::degree() const {
  if (scalar()) return 1;
  return kind_ == ConeKind::arrow ? 2 : q_;
}

bool Cone::nt_scaling(const Eigen::Ref<const VecX>& s, const Eigen::Ref<const VecX>& z) {
  if (lambda_.size() != dim_) {  // (first use: see reset())
    lambda_.setZero(dim_);
    wbar_.setZero(dim_);
  }
  if (scalar()) {
    if (!(s[0] > 0) || !(z[0] > 0)) return false;
    w_ = std::sqrt(s[0] / z[0]);
    lambda_[0] = std::sqrt(s[0] * z[0]);
    return true;
  }
  if (kind_ == ConeKind::arrow) {
    if (!soc::nt_scaling(s.data(), z.data(), q_, wbar_.data(), eta_)) return false;
    mul_w(z, lambda_);
    return true;
  }
  auto& X = *sdp_;
  const int q = q_;
  X.llt.compute(CMap(z.data(), q, q));
  X.llt_s.compute(CMap(s.data(), q, q));
  if (X.llt.info() != Eigen::Success || X.llt_s.info() != Eigen::Success) return false;
  X.L = X.llt.matrixL();
  X.Ls = X.llt_s.matrixL();
  // L_z' L_s = U Lambda V' (its singular values keep their digits where the
  // eigenvalues of L_z' S L_z, their squares, would lose half of them).
  X.T2.noalias() = X.L.transpose() * X.Ls;
  X.svd.compute(X.T2, Eigen::ComputeFullU | Eigen::ComputeFullV);
  X.lam = X.svd.singularValues();
  if (!(X.lam[q - 1] > 0)) return false;
  // R = L_s V Lambda^-1/2, R^-1 = Lambda^-1/2 U' L_z': R' Z R = R^-1 S R^-T = Lambda.
  X.R.noalias() = X.Ls * X.svd.matrixV();
  for (int j = 0; j < q; ++j) X.R.col(j) /= std::sqrt(X.lam[j]);
  X.Rinv.noalias() = X.svd.matrixU().transpose() * X.L.transpose();
  for (int i = 0; i < q; ++i) X.Rinv.row(i) /= std::sqrt(X.lam[i]);
  X.P.noalias() = X.Rinv.transpose() * X.Rinv;
  lambda_.setZero();
  for (int i = 0; i < q; ++i) lambda_[i * q + i] = X.lam[i];
  return true;
}

namespace {
/// out = M' V M (transpose_left) or M V M', V and out q x q column-major.
void congruence(const MatX& M, bool transpose_left, const double* v, double* out, MatX& scratch) {
  const Eigen::Index q = M.rows();
  if (transpose_left) {
    scratch.noalias() = CMap(v, q, q) * M;
    Map(out, q, q).noalias() = M.transpose() * scratch;
  } else {
    scratch.noalias() = CMap(v, q, q) * M.transpose();
    Map(out, q, q).noalias() = M * scratch;
  }
}
}  // namespace

void Cone::mul_w(const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) {
  if (scalar()) {
    out[0] = w_ * v[0];
  } else if (kind_ == ConeKind::arrow) {
    soc::scale(wbar_.data(), q_, eta_, 1.0, v.data(), out.data());
  } else {
    congruence(sdp_->R, true, v.data(), out.data(), sdp_->T1);  // R' V R
  }
}

void Cone::mul_wt(const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) {
  if (kind_ != ConeKind::semidefinite) return mul_w(v, out);  // W is symmetric there
  congruence(sdp_->R, false, v.data(), out.data(), sdp_->T1);  // R V R'
}

void Cone::mul_w_inv(const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) {
  if (kind_ != ConeKind::semidefinite) return mul_w_inv_t(v, out);  // W is symmetric there
  congruence(sdp_->Rinv, true, v.data(), out.data(), sdp_->T1);  // R^-T V R^-1
}

void Cone::mul_w_inv_t(const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) {
  if (scalar()) {
    out[0] = v[0] / w_;
  } else if (kind_ == ConeKind::arrow) {
    soc::scale(wbar_.data(), q_, 1.0 / eta_, -1.0, v.data(), out.data());
  } else {
    congruence(sdp_->Rinv, false, v.data(), out.data(), sdp_->T1);  // R^-1 V R^-T
  }
}

void Cone::nt_hessian(Eigen::Ref<MatX> H) const {
  if (scalar()) {
    H(0, 0) = 1.0 / (w_ * w_);
    return;
  }
  if (kind_ == ConeKind::arrow) {
    soc::nt_hessian(wbar_.data(), q_, eta_, H.data(), static_cast<int>(H.outerStride()));
    return;
  }
  // vec(P V P) = (P kron P) vec(V), P = R^-T R^-1.
  const auto& P = sdp_->P;
  const int q = q_;
  for (int j = 0; j < q; ++j)
    for (int i = 0; i < q; ++i)
      for (int l = 0; l < q; ++l)
        for (int k = 0; k < q; ++k) H(j * q + i, l * q + k) = P(i, k) * P(l, j);
}

void Cone::jordan_product(const Eigen::Ref<const VecX>& x, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> out) {
  if (scalar()) {
    out[0] = x[0] * y[0];
    return;
  }
  if (kind_ == ConeKind::arrow) {
    soc::jordan_product(x.data(), y.data(), q_, out.data());
    return;
  }
  auto& X = *sdp_;
  X.T1.noalias() = CMap(x.data(), q_, q_) * CMap(y.data(), q_, q_);
  Map(out.data(), q_, q_) = 0.5 * (X.T1 + X.T1.transpose());
}

void Cone::lambda_divide(const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> out) const {
  if (scalar()) {
    out[0] = y[0] / lambda_[0];
    return;
  }
  if (kind_ == ConeKind::arrow) {
    soc::divide(lambda_.data(), q_, y.data(), out.data());
    return;
  }
  // lambda is diagonal: (lambda X + X lambda) / 2 = Y entrywise.
  const auto& lam = sdp_->lam;
  const int q = q_;
  for (int j = 0; j < q; ++j)
    for (int i = 0; i < q; ++i) out[j * q + i] = 2.0 * y[j * q + i] / (lam[i] + lam[j]);
}

}  // namespace grasplmi::solver
