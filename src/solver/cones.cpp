#include "cone.hpp"

#include <cmath>
#include <limits>

#include "soc.hpp"

namespace grasplmi::solver {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void Cone::reset(ConeKind kind, int q) {
  kind_ = kind;
  q_ = q;
  dim_ = cone_dim(kind, q);
  sdp_.reset();
  // The scaling's storage only where it is used: the primal-dual method
  // scales scalars and arrows through its cone families, and a standard
  // form's blocks (thousands, in a large grasp) never scale themselves;
  // a scalar's or arrow's is sized at its first nt_scaling.
  lambda_.resize(0);
  wbar_.resize(0);
  if (kind_ == ConeKind::semidefinite) {
    lambda_.setZero(dim_);
    wbar_.setZero(dim_);
    sdp_ = std::make_unique<Scratch>();
    sdp_->W.resize(q, q);
    sdp_->Winv.resize(q, q);
    sdp_->D.resize(q, q);
    for (MatX* m : {&sdp_->R, &sdp_->Rinv, &sdp_->P, &sdp_->L, &sdp_->Ls, &sdp_->T1, &sdp_->T2}) m->setZero(q, q);
    sdp_->lam.setZero(q);
    sdp_->llt_s.compute(MatX::Identity(q, q));
    sdp_->svd = Eigen::JacobiSVD<MatX>(q, q, Eigen::ComputeFullU | Eigen::ComputeFullV);
    sdp_->svd.compute(MatX::Identity(q, q), Eigen::ComputeFullU | Eigen::ComputeFullV);
    // Computing once on the identity sizes the decompositions' storage (and
    // initializes their state, which their sizing constructors leave unset).
    sdp_->llt.compute(MatX::Identity(q, q));
    sdp_->eig.compute(MatX::Identity(q, q), Eigen::EigenvaluesOnly);
  }
}

void Cone::identity(Eigen::Ref<VecX> e) const {
  e.setZero();
  if (kind_ == ConeKind::semidefinite) {
    for (int i = 0; i < q_; ++i) e[i * q_ + i] = 1.0;
  } else {
    e[0] = 1.0;
  }
}

double Cone::margin(const Eigen::Ref<const VecX>& w) {
  switch (kind_) {
    case ConeKind::nonnegative: return w[0];
    case ConeKind::arrow: return soc::margin(w.data(), q_);
    case ConeKind::semidefinite:
      sdp_->W = Eigen::Map<const MatX>(w.data(), q_, q_);
      sdp_->eig.compute(sdp_->W, Eigen::EigenvaluesOnly);
      return sdp_->eig.eigenvalues()[0];
  }
  return -kInf;
}

double Cone::log_det(const Eigen::Ref<const VecX>& w) {
  switch (kind_) {
    case ConeKind::nonnegative: return w[0] > 0 ? std::log(w[0]) : -kInf;
    case ConeKind::arrow: {
      const double a = w[0];
      if (!(a > 0)) return -kInf;
      if (q_ == 1) return std::log(a);
      // (a - |u|)(a + |u|) rather than a^2 - |u|^2: near the boundary it keeps
      // the sign the margin has, and its digits.
      const double un = w.tail(q_ - 1).norm();
      const double s = (a - un) * (a + un);
      if (!(a - un > 0)) return -kInf;
      return (q_ - 2) * std::log(a) + std::log(s);
    }
    case ConeKind::semidefinite: {
      sdp_->W = Eigen::Map<const MatX>(w.data(), q_, q_);
      sdp_->llt.compute(sdp_->W);
      if (sdp_->llt.info() != Eigen::Success) return -kInf;
      const auto& L = sdp_->llt.matrixLLT();
      double s = 0;
      for (int i = 0; i < q_; ++i) {
        if (!(L(i, i) > 0)) return -kInf;
        s += std::log(L(i, i));
      }
      return 2 * s;
    }
  }
  return -kInf;
}

void Cone::derivatives(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> grad, Eigen::Ref<MatX> hess) {
  switch (kind_) {
    case ConeKind::nonnegative:
      grad[0] = -1.0 / w[0];
      hess(0, 0) = 1.0 / (w[0] * w[0]);
      return;
    case ConeKind::arrow: {
      const double a = w[0];
      if (q_ == 1) {
        grad[0] = -1.0 / a;
        hess(0, 0) = 1.0 / (a * a);
        return;
      }
      const int n = q_ - 1;
      const auto u = w.tail(n);
      const double un = u.norm();
      const double s = (a - un) * (a + un);
      const double k = q_ - 2.0;
      // psi = k log a + log s; phi = -psi.
      grad[0] = -(k / a + 2 * a / s);
      grad.tail(n) = (2.0 / s) * u;
      hess(0, 0) = k / (a * a) - 2.0 / s + 4 * a * a / (s * s);
      hess.block(1, 0, n, 1) = (-4 * a / (s * s)) * u;
      hess.block(0, 1, 1, n) = hess.block(1, 0, n, 1).transpose();
      hess.bottomRightCorner(n, n).noalias() = (4.0 / (s * s)) * u * u.transpose();
      hess.bottomRightCorner(n, n).diagonal().array() += 2.0 / s;
      return;
    }
    case ConeKind::semidefinite: {
      // grad_ij = -(W^-1)_ij, Hess[(ij),(kl)] = (W^-1)_ik (W^-1)_lj, acting on
      // the full column-major vectorization (symmetric directions only).
      sdp_->W = Eigen::Map<const MatX>(w.data(), q_, q_);
      sdp_->llt.compute(sdp_->W);
      sdp_->Winv.setIdentity();
      sdp_->llt.solveInPlace(sdp_->Winv);
      for (int j = 0; j < q_; ++j)
        for (int i = 0; i < q_; ++i) grad[j * q_ + i] = -sdp_->Winv(i, j);
      for (int j = 0; j < q_; ++j)
        for (int i = 0; i < q_; ++i)
          for (int l = 0; l < q_; ++l)
            for (int k = 0; k < q_; ++k) hess(j * q_ + i, l * q_ + k) = sdp_->Winv(i, k) * sdp_->Winv(l, j);
      return;
    }
  }
}

double Cone::max_step(const Eigen::Ref<const VecX>& w, const Eigen::Ref<const VecX>& d) {
  switch (kind_) {
    case ConeKind::nonnegative: return d[0] < 0 ? -w[0] / d[0] : kInf;
    case ConeKind::arrow: {
      if (q_ == 1) return d[0] < 0 ? -w[0] / d[0] : kInf;
      return soc::max_step(w.data(), d.data(), q_);
    }
    case ConeKind::semidefinite: {
      // Largest t with L^-1 (W + t D) L^-T >= 0, i.e. 1 / max(0, -lambda_min(L^-1 D L^-T)).
      sdp_->W = Eigen::Map<const MatX>(w.data(), q_, q_);
      sdp_->llt.compute(sdp_->W);
      sdp_->D = Eigen::Map<const MatX>(d.data(), q_, q_);
      sdp_->llt.matrixL().solveInPlace(sdp_->D);
      sdp_->Winv = sdp_->D.transpose();
      sdp_->llt.matrixL().solveInPlace(sdp_->Winv);
      sdp_->eig.compute(sdp_->Winv, Eigen::EigenvaluesOnly);
      const double lmin = sdp_->eig.eigenvalues()[0];
      return lmin < 0 ? -1.0 / lmin : kInf;
    }
  }
  return kInf;
}

}  // namespace grasplmi::solver
