#include "schur.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "grouping.hpp"
#include "refinement.hpp"

namespace grasplmi::solver::detail {

namespace {
// A block touching more (non-global) variables than this is eliminated
// through auxiliary rows instead of merging its variables into one group.
constexpr int kWideVariables = 16;
// A variable in more blocks than this joins the dense Schur part. Larger
// than the grouped elimination's 8: there a small grasp's margin t, in
// every block, is better in the one group (at 8, a 3-contact margin problem
// ended optimal_inaccurate, and the paper's maxdet took 1.6% more
// instructions).
constexpr int kGlobalBlocks = 32;

double inf_norm(const VecX& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

void SchurElimination::setup(const StandardForm& form) {
  form_ = &form;
  p_ = form.num_variables();
  me_ = form.num_equalities();
  blocks_.clear();
  blocks_.resize(form.num_blocks());
  int widest = 0, most_vars = 0;
  for (int j = 0; j < form.num_blocks(); ++j) {
    const FormBlock& fb = form.block(j);
    Eliminated& e = blocks_[j];
    const int nv = static_cast<int>(fb.vars.size());
    e.H.setZero(fb.dim, fb.dim);
    e.K.setZero(nv, nv);
    widest = std::max(widest, fb.dim);
    most_vars = std::max(most_vars, nv);
  }
  classify();
  for (int j = 0; j < form.num_blocks(); ++j) {
    Eliminated& e = blocks_[j];
    if (e.cls != Eliminated::wide) continue;
    const int d = form.block(j).dim;
    e.Hinv.resize(d, d);
    e.llt.compute(MatX::Identity(d, d));  // sizes it (and sets its state)
  }
  Hc_.resize(widest, most_vars);
  yv_.resize(most_vars);
  kv_.resize(most_vars);
  w_.resize(form.flat_size());
  s_.resize(form.flat_size());
  rc_.resize(nc_);
  sol_.resize(nc_);
  dsol_.resize(nc_);
  rhs_c_.resize(nc_);
  res_c_.resize(nc_);
  rhs_v_.resize(p_);
  res_v_.resize(p_);
  ddy_.resize(p_);
  prox_.resize(nG_);
  C_.resize(nc_, nc_);
  S_.resize(nc_, nc_);
  if (nc_ > 0) lu_.compute(MatX::Identity(nc_, nc_));  // sizes it (and sets its state)
}

void SchurElimination::classify() {
  const std::vector<FormBlock>& fbs = form_->blocks();
  std::vector<int> count(p_, 0);
  for (const auto& fb : fbs)
    for (int v : fb.vars) ++count[v];
  std::vector<char> global = shared_variables(count, kGlobalBlocks);

  // Repeat until every group's Hessian is structurally nonsingular: a group
  // whose blocks do not determine all its variables goes global.
  VariableGroups grouping;
  std::vector<int> sizes;
  for (;;) {
    grouping.reset(p_);
    std::vector<char> covered(p_, 0);
    for (size_t j = 0; j < fbs.size(); ++j) {
      const FormBlock& fb = fbs[j];
      Eliminated& e = blocks_[j];
      int nlocal = 0;
      for (int v : fb.vars) nlocal += !global[v];
      if (nlocal == 0) {
        e.cls = Eliminated::global_only;
      } else if (nlocal > kWideVariables) {
        e.cls = Eliminated::wide;
      } else {
        e.cls = Eliminated::local;
        for (int v : fb.vars) covered[v] = covered[v] || !global[v];
        grouping.tie(fb.vars.data(), static_cast<int>(fb.vars.size()), global);
      }
    }
    bool changed = false;
    for (int v = 0; v < p_; ++v)
      if (!global[v] && !covered[v]) global[v] = 1, changed = true;
    if (changed) continue;

    grouping.number(global, var_group_, var_local_, sizes, globals_, var_global_);
    groups_.clear();
    groups_.resize(sizes.size());
    for (size_t g = 0; g < sizes.size(); ++g) groups_[g].vars.reserve(sizes[g]);
    for (int v = 0; v < p_; ++v)
      if (var_group_[v] >= 0) groups_[var_group_[v]].vars.push_back(v);
    // Rank check of each group's stacked block maps.
    std::vector<MatX> stacked(groups_.size());
    std::vector<int> rows(groups_.size(), 0);
    for (size_t j = 0; j < fbs.size(); ++j) {
      Eliminated& e = blocks_[j];
      if (e.cls != Eliminated::local) continue;
      for (int v : fbs[j].vars)
        if (!global[v]) {
          e.group = var_group_[v];
          break;
        }
      rows[e.group] += fbs[j].dim;
    }
    for (size_t gi = 0; gi < groups_.size(); ++gi) stacked[gi] = MatX::Zero(rows[gi], groups_[gi].vars.size());
    std::vector<int> at(groups_.size(), 0);
    for (size_t j = 0; j < fbs.size(); ++j) {
      const FormBlock& fb = fbs[j];
      const Eliminated& e = blocks_[j];
      if (e.cls != Eliminated::local) continue;
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) {
        const int v = fb.vars[a];
        if (global[v]) continue;
        stacked[e.group].block(at[e.group], var_local_[v], fb.dim, 1) = fb.coef.col(a);
      }
      at[e.group] += fb.dim;
    }
    for (size_t gi = 0; gi < groups_.size(); ++gi) {
      Eigen::ColPivHouseholderQR<MatX> qr(stacked[gi]);
      qr.setThreshold(1e-12);
      if (qr.rank() < static_cast<int>(groups_[gi].vars.size())) {
        for (int v : groups_[gi].vars) global[v] = 1;
        changed = true;
      }
    }
    if (!changed) break;
  }

  nG_ = static_cast<int>(globals_.size());
  int aux = nG_ + me_;
  for (size_t j = 0; j < fbs.size(); ++j)
    if (blocks_[j].cls == Eliminated::wide) {
      blocks_[j].aux = aux;
      aux += fbs[j].dim;
    }
  nc_ = aux;
  for (auto& g : groups_) {
    const int pg = static_cast<int>(g.vars.size());
    g.H.resize(pg, pg);
    g.B.resize(pg, nc_);
    g.X.resize(pg, nc_);
    g.r.resize(pg);
    g.u.resize(pg);
    g.llt.compute(MatX::Identity(pg, pg));
  }
}

bool SchurElimination::factor(double mu, bool given_k, double proximal) {
  given_k_ = given_k;
  for (auto& g : groups_) {
    g.H.setZero();
    g.B.setZero();
  }
  C_.setZero();

  const FormBlock* const fbs = form_->blocks().data();
  Eliminated* const els = blocks_.data();
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    const FormBlock& fb = fbs[j];
    Eliminated& e = els[j];
    const double rho = fb.rho(mu);
    const int nv = fb.num_vars();
    if (e.cls == Eliminated::wide) {
      // Auxiliary rows sigma = rho H U' dy; -(rho H)^-1 on their diagonal.
      e.llt.compute(e.H);
      if (e.llt.info() != Eigen::Success) return false;
      e.Hinv.setIdentity();
      e.llt.solveInPlace(e.Hinv);
      C_.block(e.aux, e.aux, fb.dim, fb.dim) = (-1.0 / rho) * e.Hinv;
      for (int a = 0; a < nv; ++a) {
        const int v = fb.vars[a];
        if (var_group_[v] >= 0) {
          groups_[var_group_[v]].B.block(var_local_[v], e.aux, 1, fb.dim) += fb.coef.col(a).transpose();
        } else {
          const int gi = var_global_[v];
          C_.block(gi, e.aux, 1, fb.dim) += fb.coef.col(a).transpose();
          C_.block(e.aux, gi, fb.dim, 1) += fb.coef.col(a);
        }
      }
      continue;
    }
    // Blocks are tiny: coefficient-wise (lazy) products beat GEMM dispatch.
    if (given_k) {
      // K = U' H U came with the call.
    } else if (fb.dim == 1) {
      const double h = e.H(0, 0);
      const double* c = fb.coef.data();
      for (int bb = 0; bb < nv; ++bb)
        for (int a = 0; a < nv; ++a) e.K(a, bb) = h * c[a] * c[bb];
    } else {
      Eigen::Map<MatX> Hc(Hc_.data(), fb.dim, nv);  // (a Map of the exact shape: the product's loop inlines)
      Hc.noalias() = e.H.lazyProduct(fb.coef);
      e.K.noalias() = fb.coef.transpose().lazyProduct(Hc);
    }
    const int* vars = fb.vars.data();
    for (int a = 0; a < nv; ++a) {
      const int va = vars[a];
      for (int bb = 0; bb < nv; ++bb) {
        const int vb = vars[bb];
        const double h = rho * e.K(a, bb);
        const int ga = var_group_[va], gb = var_group_[vb];
        if (ga >= 0 && gb >= 0) {
          groups_[ga].H(var_local_[va], var_local_[vb]) += h;
        } else if (ga >= 0) {
          groups_[ga].B(var_local_[va], var_global_[vb]) += h;
        } else if (gb < 0) {
          C_(var_global_[va], var_global_[vb]) += h;
        }
      }
    }
  }
  // Equality rows (none: no blocks of zero width, which Eigen would form
  // from null storage).
  const MatX& A = form_->A();
  for (int v = 0; v < p_ && me_ > 0; ++v) {
    const int g = var_group_[v];
    if (g >= 0) {
      groups_[g].B.block(var_local_[v], nG_, 1, me_) = A.col(v).transpose();
    } else {
      const int gi = var_global_[v];
      C_.block(gi, nG_, 1, me_) = A.col(v).transpose();
      C_.block(nG_, gi, me_, 1) = A.col(v);
    }
  }

  // A tiny proximal term keeps directions that no block sees (w constant)
  // solvable: along them the step becomes long and the objective decides.
  for (int gi = 0; gi < nG_; ++gi) {
    prox_[gi] = proximal * (1.0 + std::abs(C_(gi, gi)));
    C_(gi, gi) += prox_[gi];
  }
  // Eliminate each group onto the coupling system.
  S_ = C_;
  for (auto& g : groups_) {
    g.llt.compute(g.H);
    // Near the boundary a group's Hessian can lose definiteness to rounding;
    // a diagonal shift restores it, and the refinement in solve() works
    // against the unshifted system.
    for (double shift = 1e-14; g.llt.info() != Eigen::Success && shift < 1e-4; shift *= 100) {
      g.H.diagonal().array() += shift * g.H.diagonal().cwiseAbs().maxCoeff();
      g.llt.compute(g.H);
    }
    if (g.llt.info() != Eigen::Success) return false;
    if (nc_ > 0) {  // (Eigen's triangular solve does not take an empty right side)
      g.X = g.B;
      g.llt.solveInPlace(g.X);
      S_.noalias() -= g.B.transpose() * g.X;
    }
  }
  if (nc_ > 0) lu_.compute(S_);
  return true;
}

bool SchurElimination::solve(const VecX& rv, const VecX& r_eq, VecX& dy, VecX& sol_eq, double mu, int refine) {
  rhs_v_ = rv;
  rhs_c_.setZero();
  rhs_c_.segment(nG_, me_) = r_eq;
  solve_factored(rhs_v_, rhs_c_, dy, sol_);
  // Iterative refinement: near the boundary H spans many orders of magnitude
  // and one eliminated solve loses digits; two corrections recover them.
  const double rhs_size = inf_norm(rhs_v_) + inf_norm(rhs_c_);
  detail::refine(
      {1e-13, refine}, 1e-13 * rhs_size,
      [&] {
        kkt_residual(dy, sol_, mu);
        return inf_norm(res_v_) + inf_norm(res_c_);
      },
      [&] {
        solve_factored(res_v_, res_c_, ddy_, dsol_);
        dy += ddy_;
        sol_ += dsol_;
      });
  sol_eq = sol_.segment(nG_, me_);
  return sol_.allFinite() && dy.allFinite();
}

void SchurElimination::solve_factored(const VecX& rv, const VecX& rc_in, VecX& dy, VecX& sol) {
  rc_ = rc_in;
  for (int gi = 0; gi < nG_; ++gi) rc_[gi] += rv[globals_[gi]];
  for (auto& g : groups_) {
    for (size_t a = 0; a < g.vars.size(); ++a) g.r[a] = rv[g.vars[a]];
    g.u = g.r;
    g.llt.solveInPlace(g.u);
    rc_.noalias() -= g.B.transpose() * g.u;
  }
  if (nc_ > 0) sol = lu_.solve(rc_);
  for (auto& g : groups_) {
    if (nc_ > 0) g.u.noalias() -= g.X * sol;
    for (size_t a = 0; a < g.vars.size(); ++a) dy[g.vars[a]] = g.u[a];
  }
  for (int gi = 0; gi < nG_; ++gi) dy[globals_[gi]] = sol[gi];
}

void SchurElimination::kkt_residual(const VecX& dy, const VecX& sol, double mu) {
  // res = rhs - K [dy; sol], with K's rows: variables, coupling (globals'
  // rows are variable rows too), equality, auxiliary.
  const MatX& A = form_->A();
  res_v_ = rhs_v_;
  res_c_ = rhs_c_;
  res_v_.noalias() -= A.transpose() * sol.segment(nG_, me_);
  res_c_.segment(nG_, me_).noalias() -= A * dy;
  // The proximal term is left out on purpose: refinement solves the true
  // system, so the dual point built from dy satisfies the dual equality.
  const FormBlock* const fbs = form_->blocks().data();
  Eliminated* const els = blocks_.data();
  for (int j = 0, nb = form_->num_blocks(); j < nb; ++j) {
    const FormBlock& fb = fbs[j];
    Eliminated& e = els[j];
    const double rho = fb.rho(mu);
    if (given_k_ && e.cls != Eliminated::wide) {
      const int nv = static_cast<int>(fb.vars.size());
      auto yv = yv_.head(nv);
      auto kv = kv_.head(nv);
      for (int a = 0; a < nv; ++a) yv[a] = dy[fb.vars[a]];
      kv.noalias() = e.K.lazyProduct(yv);
      for (int a = 0; a < nv; ++a) res_v_[fb.vars[a]] -= rho * kv[a];
      continue;
    }
    if (fb.dim == 1 && e.cls != Eliminated::wide) {
      const double* c = fb.coef.data();
      double d = 0;
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) d += dy[fb.vars[a]] * c[a];
      const double hs = rho * e.H(0, 0) * d;
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) res_v_[fb.vars[a]] -= c[a] * hs;
      continue;
    }
    auto w = w_.segment(fb.flat, fb.dim);
    w.setZero();
    for (int a = 0, nv = fb.num_vars(); a < nv; ++a) w.noalias() += dy[fb.vars[a]] * fb.coef.col(a);
    if (e.cls == Eliminated::wide) {
      const auto sigma = sol.segment(e.aux, fb.dim);
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) res_v_[fb.vars[a]] -= fb.coef.col(a).dot(sigma);
      res_c_.segment(e.aux, fb.dim) -= w;
      res_c_.segment(e.aux, fb.dim).noalias() += (1.0 / rho) * e.Hinv * sigma;
    } else {
      auto s = s_.segment(fb.flat, fb.dim);
      s.noalias() = e.H.lazyProduct(w);
      s *= rho;
      for (int a = 0, nv = fb.num_vars(); a < nv; ++a) res_v_[fb.vars[a]] -= fb.coef.col(a).dot(s);
    }
  }
  // Global variables' rows live in the coupling vector.
  for (int gi = 0; gi < nG_; ++gi) {
    res_c_[gi] = res_v_[globals_[gi]];
    res_v_[globals_[gi]] = 0;
  }
}

}  // namespace grasplmi::solver::detail
