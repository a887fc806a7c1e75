#pragma once
// The reduced KKT system [M A'; A 0] [dx; dy] = [r; q] of the primal-dual
// method for problems whose variables fall into small groups: M = sum_j K_j,
// each block's K_j coupling the variables of one group (a contact's forces)
// and perhaps a few global variables (a margin t, a force bound) that many
// blocks share. The groups are eliminated one by one onto the global
// variables and the equality rows, whose small Schur complement is solved
// densely; the cost of a factorization or a solve is linear in the number
// of groups. All storage is packed into a handful of arrays, so that a
// pass streams through memory. Knows nothing of cones. Private to the solver.

#include <Eigen/Core>
#include <vector>

namespace grasplmi::solver::detail {

class GroupedElimination {
 public:
  using VecX = Eigen::VectorXd;
  using MatX = Eigen::MatrixXd;

  /// The structure: p variables, block j of rows[j] rows touching
  /// vars[offsets[j] .. offsets[j + 1]), me equality rows. False (and
  /// unusable) when a group would be larger than max_group variables.
  bool setup(int p, int me, const std::vector<int>& vars, const std::vector<int>& offsets,
             const std::vector<int>& rows, int max_group);

  /// Starts a factorization: M = 0.
  void begin();
  /// M += K for block j (K: its nv x nv matrix, column-major).
  void add(int j, const double* K) {
    const int* slot = slot_.data() + slot_off_[j];
    const int m = slot_off_[j + 1] - slot_off_[j];
    double* acc = acc_.data();
    for (int i = 0; i < m; ++i) acc[slot[i]] += K[i];
  }
  /// M += k for block j of one variable.
  void add_scalar(int j, double k) { acc_[slot_[slot_off_[j]]] += k; }
  /// Factors [M A'; A 0] (A: me x p with orthonormal rows), each group's
  /// matrix and the global variables' diagonal shifted by the proximal
  /// term (regularize.hpp). False when the system is singular.
  bool factor(const MatX& A, double proximal);
  /// Solves with the last factorization.
  void solve(const VecX& r, const VecX& q, VecX& dx, VecX& dy);

  int num_groups() const { return static_cast<int>(group_size_.size()); }

 private:
  int p_ = 0, me_ = 0, ng_ = 0, nc_ = 0;  // nc_ = globals + equality rows
  // What the blocks add to: one array holding every group's H (n x n), then
  // every group's E = [M_gG, A_g'] (n x nc), then M_GG (ng x ng), then one
  // spare entry. Per block, the slot in it of each entry of its K
  // (column-major; the spare where the entry has no place: M_Gg, whose
  // transpose E holds).
  VecX acc_;
  std::vector<int> slot_, slot_off_;
  int e_at_ = 0, c_at_ = 0;
  // Per group: size, its variables (packed), and offsets of its packed
  // matrices H, E and X = H^-1 E (H's and E's within their stretch of acc_).
  std::vector<int> group_size_, group_var_, var_off_, h_off_, e_off_;
  std::vector<int> globals_;  // the global variables, in order
  VecX L_, X_, t_;  // L: the groups' Cholesky factors
  MatX S_;  // the Schur complement D - sum E'X, then its LU factor
  std::vector<int> pivots_;
  VecX rc_, u_;
};

}  // namespace grasplmi::solver::detail
