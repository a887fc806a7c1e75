#include "sensitivity.hpp"

#include <cmath>

#include "cone.hpp"

namespace grasplmi::solver::detail {

namespace {

/// L(s), the Jordan product's matrix (L(s) y = s o y): diag(s) for the
/// nonnegative orthant, [[s0, s1'], [s1, s0 I]] for the second-order cone.
MatX jordan_matrix(ConeKind kind, const VecX& s) {
  const Eigen::Index q = s.size();
  if (kind == ConeKind::nonnegative) return s.asDiagonal();
  MatX L = s[0] * MatX::Identity(q, q);
  L.row(0) = s.transpose();
  L.col(0) = s;
  return L;
}

}  // namespace

bool OptimalityConditions::assemble(const Problem& P, const Result& r, bool margin, const VecX& scale) {
  n = P.num_variables;
  me = static_cast<int>(P.A.rows());
  this->margin = margin;
  entries.clear();
  const double t = margin ? r.info.margin : 0.0;
  const auto unit = [&](int var) { return var < scale.size() ? scale[var] : 1.0; };
  const int tcol = n;                     // t's unknown and its stationarity row
  const int nu0 = n + (margin ? 1 : 0);   // nu's unknowns; the equality rows
  block_row.assign(P.blocks.size(), 0);
  int row = nu0 + me;
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    if (P.blocks[j].kind == ConeKind::semidefinite) return false;
    block_row[j] = row;
    row += static_cast<int>(P.blocks[j].offset.size());
  }
  size = row;
  if (r.s.size() != P.blocks.size() || r.y.size() != n || r.y_eq.size() != me) return false;

  // F and, per stationarity row, the sizes of its terms.
  F = VecX::Zero(size);
  term_size = VecX::Zero(nu0);
  for (int i = 0; i < n; ++i) {
    F[i] = P.c[i] / unit(i);
    term_size[i] = std::abs(F[i]);
  }
  for (int e = 0; e < me; ++e) {
    double Ay = -P.b[e];
    for (int i = 0; i < n; ++i) {
      const double a = P.A(e, i) / unit(i);
      const double term = a * r.y_eq[e];
      F[i] -= term;
      term_size[i] += std::abs(term);
      Ay += P.A(e, i) * r.y[i];
      // Stationarity's rows: -A' on nu; the equality rows: A on x.
      if (a == 0) continue;
      entries.emplace_back(i, nu0 + e, -a);
      entries.emplace_back(nu0 + e, i, a);
    }
    F[nu0 + e] = Ay;
  }
  if (margin) {
    F[tcol] = -1;
    term_size[tcol] = 1;
  }
  sigma_map.assign(P.blocks.size(), MatX());
  Cone cone;
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const Block& b = P.blocks[j];
    const int q = static_cast<int>(b.offset.size()), r0 = block_row[j];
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
      F[b.vars[a]] -= term;
      term_size[b.vars[a]] += std::abs(term);
    }
    if (margin) {
      F[tcol] += s[0];
      term_size[tcol] += std::abs(s[0]);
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
      F.segment(r0, q) = s + b.weight * grad;
    } else {
      M = jordan_matrix(b.kind, s);
      N = jordan_matrix(b.kind, w);
      F.segment(r0, q) = N * s;  // w o s
    }
    if (!M.allFinite() || !N.allFinite() || !F.segment(r0, q).allFinite()) return false;
    sigma_map[j] = M;
    const MatX MC = M * Cx;
    for (int l = 0; l < q; ++l) {
      for (size_t a = 0; a < b.vars.size(); ++a) entries.emplace_back(r0 + l, b.vars[a], MC(l, static_cast<Eigen::Index>(a)));
      if (margin) entries.emplace_back(r0 + l, tcol, -M(l, 0));
      for (int c = 0; c < q; ++c)
        if (N(l, c) != 0) entries.emplace_back(r0 + l, s0 + c, N(l, c));
    }
  }
  return true;
}

bool OptimalityConditions::stationary(double tol) const {
  for (Eigen::Index i = 0; i < term_size.size(); ++i)
    if (!(std::abs(F[i]) <= tol * (1 + term_size[i]))) return false;
  return true;
}

bool SolutionAdjoint::factor(const Problem& P, const Result& r, bool margin, const VecX& scale, double tol) {
  if (!conditions_.assemble(P, r, margin, scale) || !conditions_.stationary(tol)) return false;
  // (transposed as assembled: the adjoint solves with (dF/dz)')
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(conditions_.entries.size());
  for (const auto& e : conditions_.entries) entries.emplace_back(e.col(), e.row(), e.value());
  transposed_.resize(conditions_.size, conditions_.size);
  transposed_.setFromTriplets(entries.begin(), entries.end());
  transposed_.makeCompressed();
  lu_.compute(transposed_);
  return lu_.info() == Eigen::Success;
}

bool SolutionAdjoint::solve(const VecX& v, Multipliers& out) const {
  const OptimalityConditions& C = conditions_;
  if (v.size() != C.n) return false;
  VecX rhs = VecX::Zero(C.size);
  rhs.head(C.n) = v;
  const VecX lambda = lu_.solve(rhs);
  // (against v's size, not lambda's: a nearly singular system's huge lambda
  // meets a residual test relative to itself, and is no derivative; this
  // one answers NaN there instead, where a badly conditioned one may have
  // had a number)
  if (!lambda.allFinite() || (transposed_ * lambda - rhs).lpNorm<Eigen::Infinity>() > 1e-8 * (1 + v.lpNorm<Eigen::Infinity>()))
    return false;
  const int nu0 = C.n + (C.margin ? 1 : 0);
  out.x = lambda.head(C.n);
  out.equality = lambda.segment(nu0, C.me);
  out.sigma.resize(C.block_row.size());
  for (size_t j = 0; j < C.block_row.size(); ++j)
    out.sigma[j] = C.sigma_map[j] * lambda.segment(C.block_row[j], C.sigma_map[j].cols());
  return true;
}

}  // namespace grasplmi::solver::detail
