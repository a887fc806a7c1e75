#include "sensitivity.hpp"

#include <cmath>

#include "cone.hpp"

namespace grasplmi::solver::detail {

namespace {

/// L(s), the Jordan product's matrix (L(s) y = s o y): s itself for a
/// scalar, [[s0, s1'], [s1, s0 I]] for the second-order cone.
MatX jordan_matrix(const VecX& s) {
  const Eigen::Index q = s.size();
  MatX L = s[0] * MatX::Identity(q, q);
  L.row(0) = s.transpose();
  L.col(0) = s;
  return L;
}

}  // namespace

bool SolutionAdjoint::factor(const Problem& P, const Result& r, bool margin, const VecX& scale, double tol) {
  n_ = P.num_variables;
  me_ = static_cast<int>(P.A.rows());
  margin_ = margin;
  const double t = margin ? r.info.margin : 0.0;
  const auto unit = [&](int var) { return var < scale.size() ? scale[var] : 1.0; };
  const int tcol = n_;                      // t's unknown and its stationarity row
  const int nu0 = n_ + (margin ? 1 : 0);    // nu's unknowns; the equality rows
  block_row_.assign(P.blocks.size(), 0);
  int row = nu0 + me_;
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    if (P.blocks[j].kind == ConeKind::semidefinite) return false;
    block_row_[j] = row;
    row += static_cast<int>(P.blocks[j].offset.size());
  }
  rows_ = row;
  if (static_cast<int>(r.s.size()) != static_cast<int>(P.blocks.size()) || r.y.size() != n_ || r.y_eq.size() != me_)
    return false;

  // The stationarity residual, against the sizes of its terms.
  VecX residual(n_), size(n_);
  for (int i = 0; i < n_; ++i) {
    residual[i] = P.c[i] / unit(i);
    size[i] = std::abs(residual[i]);
  }
  for (int e = 0; e < me_; ++e)
    for (int i = 0; i < n_; ++i) {
      const double term = P.A(e, i) / unit(i) * r.y_eq[e];
      residual[i] -= term;
      size[i] += std::abs(term);
    }
  double t_residual = -1, t_size = 1;
  std::vector<Eigen::Triplet<double>> entries;  // of dF/dz: (equation, unknown)
  sigma_map_.assign(P.blocks.size(), MatX());
  Cone cone;
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const Block& b = P.blocks[j];
    const int q = static_cast<int>(b.offset.size()), r0 = block_row_[j];
    const int s0 = r0;  // (s_j's unknowns are numbered as its rows)
    const VecX& s = r.s[j];
    if (s.size() != q) return false;
    MatX Cx(q, b.vars.size());
    for (size_t a = 0; a < b.vars.size(); ++a) Cx.col(static_cast<Eigen::Index>(a)) = b.coef.col(a) / unit(b.vars[a]);
    VecX w = b.offset;
    for (size_t a = 0; a < b.vars.size(); ++a) w += r.y[b.vars[a]] * b.coef.col(static_cast<Eigen::Index>(a));
    if (margin) w[0] -= t;
    for (size_t a = 0; a < b.vars.size(); ++a) {
      const double term = Cx.col(static_cast<Eigen::Index>(a)).dot(s);
      residual[b.vars[a]] -= term;
      size[b.vars[a]] += std::abs(term);
    }
    if (margin) {
      t_residual += s[0];
      t_size += std::abs(s[0]);
    }
    // Stationarity's rows: -C_j' on s_j; t's row: +e_j' s_j.
    for (size_t a = 0; a < b.vars.size(); ++a)
      for (int l = 0; l < q; ++l) entries.emplace_back(b.vars[a], s0 + l, -Cx(l, static_cast<Eigen::Index>(a)));
    if (margin) entries.emplace_back(tcol, s0, 1.0);
    // The block's rows: M (C_j dx - e_j dt) + N ds_j.
    MatX M, N;
    if (b.in_log_det) {
      cone.reset(b.kind, b.size);
      VecX grad(q);
      MatX hess(q, q);
      cone.derivatives(w, grad, hess);
      M = b.weight * hess;
      N = MatX::Identity(q, q);
    } else {
      M = jordan_matrix(s);
      N = jordan_matrix(w);
    }
    if (!M.allFinite() || !N.allFinite()) return false;
    sigma_map_[j] = M;
    const MatX MC = M * Cx;
    for (int l = 0; l < q; ++l) {
      for (size_t a = 0; a < b.vars.size(); ++a) entries.emplace_back(r0 + l, b.vars[a], MC(l, static_cast<Eigen::Index>(a)));
      if (margin) entries.emplace_back(r0 + l, tcol, -M(l, 0));
      for (int c = 0; c < q; ++c)
        if (N(l, c) != 0) entries.emplace_back(r0 + l, s0 + c, N(l, c));
    }
  }
  for (int i = 0; i < n_; ++i)
    if (!(std::abs(residual[i]) <= tol * (1 + size[i]))) return false;
  if (margin && !(std::abs(t_residual) <= tol * t_size)) return false;
  // Stationarity's rows: -A' on nu; the equality rows: A on x.
  for (int e = 0; e < me_; ++e)
    for (int i = 0; i < n_; ++i) {
      const double a = P.A(e, i) / unit(i);
      if (a == 0) continue;
      entries.emplace_back(i, nu0 + e, -a);
      entries.emplace_back(nu0 + e, i, a);
    }
  // (transposed as assembled: the adjoint solves with (dF/dz)')
  for (auto& e : entries) e = Eigen::Triplet<double>(e.col(), e.row(), e.value());
  transposed_.resize(rows_, rows_);
  transposed_.setFromTriplets(entries.begin(), entries.end());
  transposed_.makeCompressed();
  lu_.compute(transposed_);
  return lu_.info() == Eigen::Success;
}

bool SolutionAdjoint::solve(const VecX& v, Multipliers& out) const {
  if (v.size() != n_) return false;
  VecX rhs = VecX::Zero(rows_);
  rhs.head(n_) = v;
  const VecX lambda = lu_.solve(rhs);
  if (!lambda.allFinite() || (transposed_ * lambda - rhs).lpNorm<Eigen::Infinity>() > 1e-8 * (1 + v.lpNorm<Eigen::Infinity>()))
    return false;
  const int nu0 = n_ + (margin_ ? 1 : 0);
  out.x = lambda.head(n_);
  out.equality = lambda.segment(nu0, me_);
  out.sigma.resize(block_row_.size());
  for (size_t j = 0; j < block_row_.size(); ++j)
    out.sigma[j] = sigma_map_[j] * lambda.segment(block_row_[j], sigma_map_[j].cols());
  return true;
}

}  // namespace grasplmi::solver::detail
