#pragma once
// The barrier engine: Newton steps on F_mu(y) = c'y + sum_j rho_j phi_j(w_j)
// subject to A y = b, where rho_j is the block's log-det weight (blocks in L)
// or mu (the others), with the block-eliminated KKT solve. Private to the
// solver; Phase I runs a second engine on the problem augmented by t.

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <limits>
#include <vector>

#include "cone.hpp"
#include "grasplmi/solver/solver.hpp"

namespace grasplmi::solver::detail {

struct BlockWork {
  Cone cone;
  int dim = 1;
  std::vector<int> vars;
  MatX coef;
  VecX offset;
  bool in_log_det = false;
  double weight = 1.0;
  enum Class { local, wide, global_only } cls = local;
  int group = -1;
  int aux = -1;  // wide: start of its rows in the coupling vector
  int flat = 0;  // start of its w in the concatenation of all blocks' vectors (scalars first)
  // per-iteration values
  VecX w, d, g, s, wt, yv, kv;
  MatX H, Hc, K, Hinv;
  Eigen::LLT<MatX> llt;
};

struct Group {
  std::vector<int> vars;
  MatX H, B, X;
  VecX r, u;
  Eigen::LLT<MatX> llt;
};

/// The barrier method's proximal term on the global variables' diagonal
/// (relative to each entry): 1e-13, larger than the primal-dual method's
/// Settings::kkt_proximal, since its refinement takes at most 2 passes.
constexpr double kBarrierProximal = 1e-13;

/// Newton machinery for one problem in standard form.
class Engine {
 public:
  /// The problem's data, cones and layout; with `elimination`, also what
  /// the barrier method and the block elimination need (prepare_elimination).
  void setup(int p, const VecX& c, const MatX& A, const VecX& b, const std::vector<Block>& blocks,
             bool elimination = true);
  /// The block elimination's groups (with their rank checks) and every
  /// block's Newton workspace, where setup left them out: a primal-dual run
  /// on the dense or grouped back end uses neither.
  void prepare_elimination();
  bool elimination_ready() const { return elimination_ready_; }

  int num_variables() const { return p_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  int num_equalities() const { return me_; }
  /// Sum of the matrix sizes of the blocks outside L (barrier parameter).
  double barrier_parameter() const { return nu_; }
  bool has_barrier_blocks() const { return nu_ > 0; }

  VecX& c() { return c_; }
  MatX& A() { return A_; }
  VecX& b() { return b_; }
  const VecX& c() const { return c_; }
  const MatX& A() const { return A_; }
  const VecX& b() const { return b_; }
  BlockWork& block(int j) { return blocks_[j]; }

  /// Fills w_j at y; returns the smallest block margin.
  double evaluate(const Eigen::Ref<const VecX>& y);
  /// The smallest block margin at y, from the data alone (no workspace:
  /// valid whether or not the elimination was prepared); without offsets,
  /// that of the blocks' linear parts (a ray's).
  double margin_at(const Eigen::Ref<const VecX>& y, bool with_offsets = true);
  /// The largest coefficient of any block's linear part (the maps' scale).
  double coefficient_size() const;
  /// F_mu at y + alpha * dy, from the w_j and d_j of the last Newton step.
  double merit(double alpha, double mu);
  /// The primal objective c'y + sum_L w_j phi_j at the last evaluated y.
  double objective(const Eigen::Ref<const VecX>& y);
  /// Newton step at the last evaluated y (w_j must be interior). Returns
  /// false when the KKT system is singular. Fills dy, nu and the d_j.
  bool newton(const Eigen::Ref<const VecX>& y, double mu);
  /// Assembles and factors K = [sum_j rho_j U_j' H_j U_j, A'; A, 0] from the
  /// H_j already in the blocks (rho_j: the log-det weight, or mu); with
  /// given_k, blocks other than wide ones bring their U_j' H_j U_j in K;
  /// the global variables' diagonal shifted by `proximal` (regularize.hpp).
  bool factor(double mu, bool given_k = false, double proximal = kBarrierProximal);
  /// Solves K [dy; sol_eq] = [rv; r_eq] with the last factorization, refined
  /// against the unshifted K (`refine` passes at most); false when the
  /// result is not finite.
  bool solve(const VecX& rv, const VecX& r_eq, VecX& dy, VecX& sol_eq, double mu, int refine = 2);
  /// Length of the concatenated block vectors.
  int flat_size() const { return flat_size_; }
  const std::vector<BlockWork>& blocks() const { return blocks_; }
  /// Newton decrement squared of the last step.
  double decrement() const { return lambda2_; }
  /// The largest step keeping every block in its closed cone.
  double max_step();
  /// From the last Newton step: the dual point, and the certified gap
  /// (primal - dual), or +inf when the dual point is outside the cones.
  double certificate(double mu);

  const VecX& dy() const { return dy_; }
  /// Whether r is a primal ray: A r = 0, each block's linear part at r in
  /// its cone, c'r < 0 (relative tolerances).
  bool is_ray(const VecX& r);
  const VecX& y_eq() const { return y_eq_; }

 private:
  void classify();
  /// Solves K [dy; sol] = [rv; rc] with the factorization of the last newton().
  void solve_factored(const VecX& rv, const VecX& rc, VecX& dy, VecX& sol);
  /// res_v_, res_c_ = rhs - K [dy; sol].
  void kkt_residual(const VecX& dy, const VecX& sol, double mu);
  int p_ = 0, me_ = 0, nG_ = 0, nc_ = 0, flat_size_ = 0;
  double nu_ = 0;
  VecX c_, b_;
  MatX A_;
  std::vector<BlockWork> blocks_;
  std::vector<Group> groups_;
  std::vector<int> var_group_, var_local_, var_global_;
  std::vector<int> globals_;
  // workspace
  VecX y_newton_;  // the point of the last newton(): the certificate's bound needs it
  VecX grad_, dy_, y_eq_, rc_, sol_, resid_, dsol_, rhs_c_, res_c_, rhs_v_, res_v_, ddy_, prox_;
  MatX C_, S_;
  Eigen::PartialPivLU<MatX> lu_;
  double lambda2_ = 0;
  bool given_k_ = false;
  bool elimination_ready_ = false;
};

}  // namespace grasplmi::solver::detail
