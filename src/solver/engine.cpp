#include "engine.hpp"

#include "kkt/grouping.hpp"
#include "kkt/refinement.hpp"

#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

namespace grasplmi::solver::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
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

void Engine::setup(int p, const VecX& c, const MatX& A, const VecX& b, const std::vector<Block>& blocks,
                   bool elimination) {
  p_ = p;
  me_ = static_cast<int>(A.rows());
  c_ = c;
  A_ = A;
  b_ = b;
  blocks_.clear();
  blocks_.resize(blocks.size());
  nu_ = 0;
  flat_size_ = 0;
  elimination_ready_ = false;
  for (size_t j = 0; j < blocks.size(); ++j) {
    const Block& in = blocks[j];
    BlockWork& bw = blocks_[j];
    bw.cone.reset(in.kind, in.size);
    bw.dim = bw.cone.dim();
    bw.vars = in.vars;
    bw.coef = in.coef;
    bw.offset = in.offset;
    bw.in_log_det = in.in_log_det;
    bw.weight = in.weight;
    if (!in.in_log_det) nu_ += in.size;
  }
  // Scalar blocks first in the concatenated vectors: the primal-dual method
  // treats that stretch as one array.
  for (int pass = 0; pass < 2; ++pass)
    for (auto& bw : blocks_)
      if ((bw.dim == 1) == (pass == 0)) {
        bw.flat = flat_size_;
        flat_size_ += bw.dim;
      }
  if (elimination) prepare_elimination();
}

void Engine::prepare_elimination() {
  for (BlockWork& bw : blocks_) {
    const int nv = static_cast<int>(bw.vars.size());
    bw.w.resize(bw.dim);
    bw.d.resize(bw.dim);
    bw.g.resize(bw.dim);
    bw.s.resize(bw.dim);
    bw.wt.resize(bw.dim);
    bw.H.resize(bw.dim, bw.dim);
    bw.Hc.resize(bw.dim, nv);
    bw.K.resize(nv, nv);
    bw.yv.resize(nv);
    bw.kv.resize(nv);
    bw.Hinv.resize(bw.dim, bw.dim);
    bw.llt.compute(MatX::Identity(bw.dim, bw.dim));  // sizes it (and sets its state)
  }
  classify();
  grad_.resize(p_);
  dy_.resize(p_);
  y_newton_.resize(p_);
  y_eq_.resize(me_);
  rc_.resize(nc_);
  sol_.resize(nc_);
  dsol_.resize(nc_);
  rhs_c_.resize(nc_);
  res_c_.resize(nc_);
  rhs_v_.resize(p_);
  res_v_.resize(p_);
  ddy_.resize(p_);
  prox_.resize(nG_);
  resid_.resize(me_);
  C_.resize(nc_, nc_);
  S_.resize(nc_, nc_);
  if (nc_ > 0) lu_.compute(MatX::Identity(nc_, nc_));  // sizes it (and sets its state)
  elimination_ready_ = true;
}

void Engine::classify() {
  std::vector<int> count(p_, 0);
  for (const auto& bw : blocks_)
    for (int v : bw.vars) ++count[v];
  std::vector<char> global = shared_variables(count, kGlobalBlocks);

  // Repeat until every group's Hessian is structurally nonsingular: a group
  // whose blocks do not determine all its variables goes global.
  VariableGroups grouping;
  std::vector<int> sizes;
  for (;;) {
    grouping.reset(p_);
    std::vector<char> covered(p_, 0);
    for (auto& bw : blocks_) {
      int nlocal = 0;
      for (int v : bw.vars) nlocal += !global[v];
      if (nlocal == 0) {
        bw.cls = BlockWork::global_only;
      } else if (nlocal > kWideVariables) {
        bw.cls = BlockWork::wide;
      } else {
        bw.cls = BlockWork::local;
        for (int v : bw.vars) covered[v] = covered[v] || !global[v];
        grouping.tie(bw.vars.data(), static_cast<int>(bw.vars.size()), global);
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
    for (auto& bw : blocks_)
      if (bw.cls == BlockWork::local) {
        for (int v : bw.vars)
          if (!global[v]) {
            bw.group = var_group_[v];
            break;
          }
        rows[bw.group] += bw.dim;
      }
    for (size_t gi = 0; gi < groups_.size(); ++gi) stacked[gi] = MatX::Zero(rows[gi], groups_[gi].vars.size());
    std::vector<int> at(groups_.size(), 0);
    for (auto& bw : blocks_) {
      if (bw.cls != BlockWork::local) continue;
      for (size_t a = 0; a < bw.vars.size(); ++a) {
        const int v = bw.vars[a];
        if (global[v]) continue;
        stacked[bw.group].block(at[bw.group], var_local_[v], bw.dim, 1) = bw.coef.col(a);
      }
      at[bw.group] += bw.dim;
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
  for (auto& bw : blocks_)
    if (bw.cls == BlockWork::wide) {
      bw.aux = aux;
      aux += bw.dim;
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

double Engine::evaluate(const Eigen::Ref<const VecX>& y) {
  if (!elimination_ready_) throw std::logic_error("Engine: block elimination used without prepare_elimination");
  double m = kInf;
  for (auto& bw : blocks_) {
    if (bw.dim == 1) {  // scalar blocks are most of a grasp's: plain arithmetic
      double w = bw.offset[0];
      const double* c = bw.coef.data();
      for (size_t a = 0; a < bw.vars.size(); ++a) w += y[bw.vars[a]] * c[a];
      bw.w[0] = w;
      m = std::min(m, w);
      continue;
    }
    bw.w = bw.offset;
    for (size_t a = 0; a < bw.vars.size(); ++a) bw.w.noalias() += y[bw.vars[a]] * bw.coef.col(a);
    m = std::min(m, bw.cone.margin(bw.w));
  }
  return m;
}

double Engine::margin_at(const Eigen::Ref<const VecX>& y, bool with_offsets) {
  double m = kInf;
  VecX w;
  for (auto& bw : blocks_) {
    w = with_offsets ? bw.offset : VecX(VecX::Zero(bw.offset.size()));
    for (size_t a = 0; a < bw.vars.size(); ++a) w.noalias() += y[bw.vars[a]] * bw.coef.col(a);
    m = std::min(m, bw.cone.margin(w));
  }
  return m;
}

double Engine::coefficient_size() const {
  double c = 0;
  for (const auto& bw : blocks_)
    if (bw.coef.size()) c = std::max(c, bw.coef.cwiseAbs().maxCoeff());
  return c;
}

double Engine::objective(const Eigen::Ref<const VecX>& y) {
  double f = c_.dot(y);
  for (auto& bw : blocks_)
    if (bw.in_log_det) f -= bw.weight * bw.cone.log_det(bw.w);
  return f;
}

double Engine::merit(double alpha, double mu) {
  double f = alpha * c_.dot(dy_);
  for (auto& bw : blocks_) {
    if (bw.dim == 1) {
      const double w = bw.w[0] + alpha * bw.d[0];
      if (!(w > 0)) return kInf;
      f -= (bw.in_log_det ? bw.weight : mu) * std::log(w);
      continue;
    }
    bw.wt = bw.w + alpha * bw.d;
    const double ld = bw.cone.log_det(bw.wt);
    if (!std::isfinite(ld)) return kInf;
    f -= (bw.in_log_det ? bw.weight : mu) * ld;
  }
  return f;
}

bool Engine::newton(const Eigen::Ref<const VecX>& y, double mu) {
  y_newton_ = y;
  grad_ = c_;
  for (auto& bw : blocks_) {
    const double rho = bw.in_log_det ? bw.weight : mu;
    const int nv = static_cast<int>(bw.vars.size());
    if (bw.dim == 1) {
      const double inv = 1.0 / bw.w[0];
      bw.g[0] = -inv;
      bw.H(0, 0) = inv * inv;
      const double* c = bw.coef.data();
      for (int a = 0; a < nv; ++a) grad_[bw.vars[a]] -= rho * inv * c[a];
    } else {
      bw.cone.derivatives(bw.w, bw.g, bw.H);
      for (int a = 0; a < nv; ++a) grad_[bw.vars[a]] += rho * bw.coef.col(a).dot(bw.g);
    }
  }
  if (!factor(mu)) return false;
  resid_.noalias() = b_ - A_ * y;
  rhs_v_ = -grad_;
  if (!solve(rhs_v_, resid_, dy_, y_eq_, mu)) return false;
  y_eq_ = -y_eq_;

  lambda2_ = 0;
  for (auto& bw : blocks_) {
    const double rho = bw.in_log_det ? bw.weight : mu;
    if (bw.dim == 1) {
      double d = 0;
      const double* c = bw.coef.data();
      for (size_t a = 0; a < bw.vars.size(); ++a) d += dy_[bw.vars[a]] * c[a];
      bw.d[0] = d;
      lambda2_ += rho * bw.H(0, 0) * d * d;
      continue;
    }
    bw.d.setZero();
    for (size_t a = 0; a < bw.vars.size(); ++a) bw.d.noalias() += dy_[bw.vars[a]] * bw.coef.col(a);
    bw.s.noalias() = bw.H.lazyProduct(bw.d);  // scratch: H d
    lambda2_ += rho * bw.d.dot(bw.s);
  }
  return true;
}

bool Engine::factor(double mu, bool given_k, double proximal) {
  if (!elimination_ready_) throw std::logic_error("Engine: block elimination used without prepare_elimination");
  given_k_ = given_k;
  for (auto& g : groups_) {
    g.H.setZero();
    g.B.setZero();
  }
  C_.setZero();

  for (auto& bw : blocks_) {
    const double rho = bw.in_log_det ? bw.weight : mu;
    const int nv = static_cast<int>(bw.vars.size());
    if (bw.cls == BlockWork::wide) {
      // Auxiliary rows sigma = rho H U' dy; -(rho H)^-1 on their diagonal.
      bw.llt.compute(bw.H);
      if (bw.llt.info() != Eigen::Success) return false;
      bw.Hinv.setIdentity();
      bw.llt.solveInPlace(bw.Hinv);
      C_.block(bw.aux, bw.aux, bw.dim, bw.dim) = (-1.0 / rho) * bw.Hinv;
      for (int a = 0; a < nv; ++a) {
        const int v = bw.vars[a];
        if (var_group_[v] >= 0) {
          groups_[var_group_[v]].B.block(var_local_[v], bw.aux, 1, bw.dim) += bw.coef.col(a).transpose();
        } else {
          const int gi = var_global_[v];
          C_.block(gi, bw.aux, 1, bw.dim) += bw.coef.col(a).transpose();
          C_.block(bw.aux, gi, bw.dim, 1) += bw.coef.col(a);
        }
      }
      continue;
    }
    // Blocks are tiny: coefficient-wise (lazy) products beat GEMM dispatch.
    if (given_k) {
      // K = U' H U came with the call.
    } else if (bw.dim == 1) {
      const double h = bw.H(0, 0);
      const double* c = bw.coef.data();
      for (int bb = 0; bb < nv; ++bb)
        for (int a = 0; a < nv; ++a) bw.K(a, bb) = h * c[a] * c[bb];
    } else {
      bw.Hc.noalias() = bw.H.lazyProduct(bw.coef);
      bw.K.noalias() = bw.coef.transpose().lazyProduct(bw.Hc);
    }
    for (int a = 0; a < nv; ++a) {
      const int va = bw.vars[a];
      for (int bb = 0; bb < nv; ++bb) {
        const int vb = bw.vars[bb];
        const double h = rho * bw.K(a, bb);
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
  for (int v = 0; v < p_ && me_ > 0; ++v) {
    const int g = var_group_[v];
    if (g >= 0) {
      groups_[g].B.block(var_local_[v], nG_, 1, me_) = A_.col(v).transpose();
    } else {
      const int gi = var_global_[v];
      C_.block(gi, nG_, 1, me_) = A_.col(v).transpose();
      C_.block(nG_, gi, me_, 1) = A_.col(v);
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

bool Engine::solve(const VecX& rv, const VecX& r_eq, VecX& dy, VecX& sol_eq, double mu, int refine) {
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

double Engine::max_step() {
  double a = kInf;
  for (auto& bw : blocks_) {
    if (bw.dim == 1) {
      if (bw.d[0] < 0) a = std::min(a, -bw.w[0] / bw.d[0]);
      continue;
    }
    a = std::min(a, bw.cone.max_step(bw.w, bw.d));
  }
  return a;
}

void Engine::solve_factored(const VecX& rv, const VecX& rc_in, VecX& dy, VecX& sol) {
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

void Engine::kkt_residual(const VecX& dy, const VecX& sol, double mu) {
  // res = rhs - K [dy; sol], with K's rows: variables, coupling (globals'
  // rows are variable rows too), equality, auxiliary.
  res_v_ = rhs_v_;
  res_c_ = rhs_c_;
  res_v_.noalias() -= A_.transpose() * sol.segment(nG_, me_);
  res_c_.segment(nG_, me_).noalias() -= A_ * dy;
  // The proximal term is left out on purpose: refinement solves the true
  // system, so the dual point built from dy satisfies the dual equality.
  for (auto& bw : blocks_) {
    const double rho = bw.in_log_det ? bw.weight : mu;
    if (given_k_ && bw.cls != BlockWork::wide) {
      const int nv = static_cast<int>(bw.vars.size());
      for (int a = 0; a < nv; ++a) bw.yv[a] = dy[bw.vars[a]];
      bw.kv.noalias() = bw.K.lazyProduct(bw.yv);
      for (int a = 0; a < nv; ++a) res_v_[bw.vars[a]] -= rho * bw.kv[a];
      continue;
    }
    if (bw.dim == 1 && bw.cls != BlockWork::wide) {
      const double* c = bw.coef.data();
      double d = 0;
      for (size_t a = 0; a < bw.vars.size(); ++a) d += dy[bw.vars[a]] * c[a];
      const double hs = rho * bw.H(0, 0) * d;
      for (size_t a = 0; a < bw.vars.size(); ++a) res_v_[bw.vars[a]] -= c[a] * hs;
      continue;
    }
    bw.wt.setZero();
    for (size_t a = 0; a < bw.vars.size(); ++a) bw.wt.noalias() += dy[bw.vars[a]] * bw.coef.col(a);
    if (bw.cls == BlockWork::wide) {
      const auto sigma = sol.segment(bw.aux, bw.dim);
      for (size_t a = 0; a < bw.vars.size(); ++a) res_v_[bw.vars[a]] -= bw.coef.col(a).dot(sigma);
      res_c_.segment(bw.aux, bw.dim) -= bw.wt;
      res_c_.segment(bw.aux, bw.dim).noalias() += (1.0 / rho) * bw.Hinv * sigma;
    } else {
      bw.s.noalias() = bw.H.lazyProduct(bw.wt);
      bw.s *= rho;
      for (size_t a = 0; a < bw.vars.size(); ++a) res_v_[bw.vars[a]] -= bw.coef.col(a).dot(bw.s);
    }
  }
  // Global variables' rows live in the coupling vector.
  for (int gi = 0; gi < nG_; ++gi) {
    res_c_[gi] = res_v_[globals_[gi]];
    res_v_[globals_[gi]] = 0;
  }
}

bool Engine::is_ray(const VecX& r) {
  const double rn = r.norm();
  if (!(rn > 0) || !r.allFinite()) return false;
  const double slope = c_.dot(r), tol = 1e-9 * rn * (1.0 + c_.norm());
  if (slope > tol) return false;
  if (me_ > 0 && !((A_ * r).norm() <= 1e-9 * rn)) return false;
  // Along r the objective falls without bound if c'r < 0, or if c'r = 0
  // while some log-det block grows into its cone's interior.
  bool log_det_grows = false;
  double worst = 0;  // the largest violation of a cone along r
  for (auto& bw : blocks_) {
    bw.wt.setZero();
    for (size_t a = 0; a < bw.vars.size(); ++a) bw.wt.noalias() += r[bw.vars[a]] * bw.coef.col(a);
    const double m = bw.cone.margin(bw.wt);
    if (m < -1e-9 * (rn * (1.0 + bw.coef.norm()))) return false;
    worst = std::min(worst, m);
    if (bw.in_log_det && m > 1e-6 * rn * (1.0 + bw.coef.norm())) log_det_grows = true;
  }
  // A descent ray must leave the cones by far less than it lowers the
  // objective: a long r whose cone violation is small next to |r| but not
  // next to its slope proves nothing (a margin bounded by one fixed contact).
  if (slope < -tol && worst < -1e-6 * -slope) return false;
  return slope < -tol || log_det_grows;
}

double Engine::certificate(double mu) {
  // s_j = -rho_j (g_j + H_j d_j) satisfies c = sum coef' s + A' y_eq by the
  // Newton equations; s_j is in the dual cone when w_j - d_j is in the cone.
  double gap = y_eq_.dot(-resid_);
  bool valid = true;
  for (auto& bw : blocks_) {
    const double rho = bw.in_log_det ? bw.weight : mu;
    if (bw.dim == 1) {
      const double w = bw.w[0], d = bw.d[0];
      bw.s[0] = -rho * (bw.g[0] + bw.H(0, 0) * d);  // = rho (w - d) / w^2
      if (bw.in_log_det) {
        if (!(w - d > 0)) {
          valid = false;
          continue;
        }
        gap += bw.s[0] * w - bw.weight + bw.weight * (std::log(w) - std::log(w - d));
      } else {
        if (w - d < 0) valid = false;
        gap += bw.s[0] * w;
      }
      continue;
    }
    bw.s.noalias() = bw.H.lazyProduct(bw.d);
    bw.s += bw.g;
    bw.s *= -rho;
    bw.wt = bw.w - bw.d;
    if (bw.in_log_det) {
      // Fenchel: phi(w) >= q + log det W - <W, B(w)> with W = s / rho, whose
      // log det is psi(w - d) - 2 psi(w) for psi = log det.
      const double psi_t = bw.cone.log_det(bw.wt);
      if (!std::isfinite(psi_t)) {
        valid = false;
        continue;
      }
      const double psi = bw.cone.log_det(bw.w);
      gap += bw.s.dot(bw.w) - bw.weight * bw.cone.size() + bw.weight * (psi - psi_t);
    } else {
      if (bw.cone.margin(bw.wt) < 0) valid = false;
      gap += bw.s.dot(bw.w);
    }
  }
  if (!valid) return kInf;
  // The proximal term makes the dual equality inexact along directions no
  // block sees; a certificate must satisfy it to rounding.
  grad_ = c_;
  grad_.noalias() -= A_.transpose() * y_eq_;
  double scale = c_.cwiseAbs().maxCoeff();
  for (auto& bw : blocks_)
    for (size_t a = 0; a < bw.vars.size(); ++a) {
      const double v = bw.dim == 1 ? bw.coef.data()[a] * bw.s[0] : bw.coef.col(a).dot(bw.s);
      grad_[bw.vars[a]] -= v;
      scale = std::max(scale, std::abs(v));
    }
  // What the dual equality misses by, r = c - sum coef' s - A' y_eq, moves
  // the dual objective by r'y: small r is not enough where y is large (a
  // margin reached far out, forces of 1e9), so the bound carries |r'y|; a
  // dual point that misses by more than rounding's share is no dual point.
  if (!(grad_.cwiseAbs().maxCoeff() <= 1e-7 * (1.0 + scale))) return kInf;
  return std::max(gap, 0.0) + std::abs(grad_.dot(y_newton_));
}

}  // namespace grasplmi::solver::detail
