#pragma once
// The problem as both methods read it, in the paper's standard form
//
//     minimize c'y + sum_{j in L} w_j phi_j(B_j(y))  s.t.  A y = b,
//     B_j(y) = offset_j + coef_j y[vars_j] in K_j  (every block j),
//
// with phi_j = -log det (K_j's barrier; blocks in L carry the objective's
// log-det terms, weight w_j). It stores the data and answers questions of
// the data alone (margins, rays); the barrier method's Newton steps
// (methods/barrier_newton.hpp), the block elimination (kkt/schur.hpp) and
// the primal-dual method's model (model.hpp) read it. Phase I is a second
// standard form, augmented by t. Private to the solver.

#include <vector>

#include "cone.hpp"
#include "grasplmi/solver/problem.hpp"

namespace grasplmi::solver::detail {

/// One block B_j: its cone, the variables it touches and their
/// coefficients, its offset, and its place in the concatenation of all
/// blocks' vectors (scalars first).
struct FormBlock {
  Cone cone;
  int dim = 1;  // entries of B_j (the cone's dimension)
  std::vector<int> vars;
  MatX coef;  // dim x vars
  VecX offset;
  bool in_log_det = false;
  double weight = 1.0;
  int flat = 0;
  int num_vars() const { return static_cast<int>(vars.size()); }
  /// rho_j of the barrier's sum: the log-det weight in L, else mu.
  double rho(double mu) const { return in_log_det ? weight : mu; }
};

class StandardForm {
 public:
  void setup(int p, const VecX& c, const MatX& A, const VecX& b, const std::vector<Block>& blocks);
  /// Phase I's form of `form` (the paper's Optimization Problem 5): one
  /// variable t more, minimize t s.t. A y = b and B_j(y) + t e_j in K_j,
  /// no log-det terms (t is the last variable, each block's last column).
  void setup_phase1(const StandardForm& form);
  /// Phase I's Null(A) from that of `form`, its main form (after a change
  /// of the main form's equality rows).
  void phase1_null_space(const StandardForm& form);

  int num_variables() const { return p_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  int num_equalities() const { return static_cast<int>(A_.rows()); }
  /// Sum of the matrix sizes of the blocks outside L (the barrier parameter).
  double barrier_parameter() const { return nu_; }
  bool has_barrier_blocks() const { return nu_ > 0; }
  /// Length of the concatenated block vectors.
  int flat_size() const { return flat_size_; }

  VecX& c() { return c_; }
  MatX& A() { return A_; }
  VecX& b() { return b_; }
  const VecX& c() const { return c_; }
  const MatX& A() const { return A_; }
  const VecX& b() const { return b_; }
  /// An orthonormal basis of Null(A) (p x (p - rows of A)) where the
  /// solver's reduction of A has one, the trailing columns of the QR factor
  /// whose leading ones are A's rows; null where it has none (the
  /// primal-dual method's reduced model then forms one itself).
  const MatX* null_space() const { return has_null_space_ ? &null_space_ : nullptr; }
  /// Keeps N as that basis (none where null).
  void set_null_space(const MatX* N) {
    has_null_space_ = N != nullptr;
    if (N) null_space_ = *N;
  }
  FormBlock& block(int j) { return blocks_[j]; }
  const FormBlock& block(int j) const { return blocks_[j]; }
  std::vector<FormBlock>& blocks() { return blocks_; }
  const std::vector<FormBlock>& blocks() const { return blocks_; }

  /// The smallest block margin at y; without offsets, that of the blocks'
  /// linear parts (a ray's).
  double margin_at(const Eigen::Ref<const VecX>& y, bool with_offsets = true);
  /// The largest coefficient of any block's linear part (the maps' scale).
  double coefficient_size() const;
  /// Whether r is a primal ray: A r = 0, each block's linear part at r in
  /// its cone, and the objective falling along it (relative tolerances).
  bool is_ray(const Eigen::Ref<const VecX>& r);

 private:
  int p_ = 0, flat_size_ = 0;
  double nu_ = 0;
  VecX c_, b_;
  MatX A_;
  MatX null_space_;
  bool has_null_space_ = false;
  std::vector<FormBlock> blocks_;
  VecX linear_;  // scratch: the blocks' values at a point, at their flat entries
};

}  // namespace grasplmi::solver::detail
