// Nesterov-Todd scalings of the solver's cones, for the primal-dual method
// (cones.hpp). Formulas: Vandenberghe, "The CVXOPT linear and quadratic cone
// program solvers" (2010), sections on the second-order and semidefinite
// cones; the semidefinite scaling is computed from two Cholesky factors and
// the SVD of their product.
#include <cmath>

#include "grasplmi/solver/cones.hpp"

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
  if (scalar()) {
    if (!(s[0] > 0) || !(z[0] > 0)) return false;
    w_ = std::sqrt(s[0] / z[0]);
    lambda_[0] = std::sqrt(s[0] * z[0]);
    return true;
  }
  if (kind_ == ConeKind::arrow) {
    const int n = q_ - 1;
    const double sn = s.tail(n).norm(), zn = z.tail(n).norm();
    if (!(s[0] - sn > 0) || !(z[0] - zn > 0)) return false;
    // sqrt of the hyperbolic norms s'Js, z'Js, factored to keep digits.
    const double ss = std::sqrt((s[0] - sn) * (s[0] + sn));
    const double zs = std::sqrt((z[0] - zn) * (z[0] + zn));
    const double cosh_like = s.dot(z) / (ss * zs);  // sbar' zbar >= 1
    const double gamma = std::sqrt(0.5 * (1.0 + cosh_like));
    wbar_.tail(n) = (s.tail(n) / ss - z.tail(n) / zs) / (2 * gamma);
    // wbar' J wbar = 1 exactly: w0 from w1 rather than from its formula.
    wbar_[0] = std::sqrt(1.0 + wbar_.tail(n).squaredNorm());
    eta_ = std::sqrt(ss / zs);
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
/// out = W x for the second-order cone's W = f [w0, s w1'; s w1, I + w1 w1' / (1 + w0)]
/// (W: f = eta, s = 1; W^-1: f = 1 / eta, s = -1), in plain loops: these
/// blocks have 2-7 entries, too few for expressions.
void arrow_product(const double* w, int q, double f, double s, const double* x, double* o) {
  double dot = 0;
  for (int i = 1; i < q; ++i) dot += w[i] * x[i];
  dot *= s;
  const double k = s * (dot / (1.0 + w[0]) + x[0]);
  o[0] = f * (w[0] * x[0] + dot);
  for (int i = 1; i < q; ++i) o[i] = f * (x[i] + k * w[i]);
}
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
    arrow_product(wbar_.data(), q_, eta_, 1.0, v.data(), out.data());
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
    arrow_product(wbar_.data(), q_, 1.0 / eta_, -1.0, v.data(), out.data());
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
    // (W^T W)^-1 = W^-2 = (2 J w w' J - J) / eta^2.
    const int n = q_ - 1;
    const double k = 1.0 / (eta_ * eta_), w0 = wbar_[0];
    const auto w1 = wbar_.tail(n);
    H(0, 0) = k * (2 * w0 * w0 - 1);
    H.block(1, 0, n, 1) = (-2 * k * w0) * w1;
    H.block(0, 1, 1, n) = H.block(1, 0, n, 1).transpose();
    H.bottomRightCorner(n, n).noalias() = (2 * k) * w1 * w1.transpose();
    H.bottomRightCorner(n, n).diagonal().array() += k;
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
    double dot = 0;
    for (int i = 0; i < q_; ++i) dot += x[i] * y[i];
    for (int i = 1; i < q_; ++i) out[i] = x[0] * y[i] + y[0] * x[i];
    out[0] = dot;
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
    // Arw(lambda) out = y, in closed form.
    const double* l = lambda_.data();
    double nn = 0, dot = 0;
    for (int i = 1; i < q_; ++i) nn += l[i] * l[i], dot += l[i] * y[i];
    const double ln = std::sqrt(nn);
    const double rho = (l[0] - ln) * (l[0] + ln);
    const double o0 = (l[0] * y[0] - dot) / rho;
    for (int i = 1; i < q_; ++i) out[i] = (y[i] - o0 * l[i]) / l[0];
    out[0] = o0;
    return;
  }
  // lambda is diagonal: (lambda X + X lambda) / 2 = Y entrywise.
  const auto& lam = sdp_->lam;
  const int q = q_;
  for (int j = 0; j < q; ++j)
    for (int i = 0; i < q; ++i) out[j * q + i] = 2.0 * y[j * q + i] / (lam[i] + lam[j]);
}

}  // namespace grasplmi::solver
