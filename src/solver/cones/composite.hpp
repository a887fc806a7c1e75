#pragma once
// The product of all blocks' cones, as the primal-dual method sees it: the
// three families (scalars, second-order cones, dense LMI blocks), each over
// its own entries of the flat vectors, and lambda = W z. The method's
// phases call these whole-vector operations and never ask what kind a
// block is; the KKT back ends scale U through mul_w_inv_t_columns (dense)
// or mul_w_inv_t_block and nt_hessian_block (by blocks). Private to the
// solver.

#include <Eigen/Core>
#include <vector>

#include "family.hpp"
#include "nonnegative.hpp"
#include "second_order.hpp"
#include "semidefinite.hpp"

namespace grasplmi::solver::detail {

/// One block as the cones see it: its kind's family, its first flat entry
/// and its length (scalars first in the flat order).
struct ConeBlockSpec {
  ConeRef::Family family;
  int flat, dim;
};

class CompositeCone {
 public:
  using VecX = Eigen::VectorXd;
  /// The blocks, in flat order (every scalar before the first other block);
  /// n: the flat length.
  void setup(const std::vector<ConeBlockSpec>& blocks, int n);
  /// The barrier parameter nu: the sum of the blocks' degrees.
  double degree() const { return nonnegative_.degree() + second_order_.degree() + semidefinite_.degree(); }
  /// Where block j (setup's order) sits among the families.
  ConeRef ref(int j) const { return refs_[j]; }

  /// The smallest eigenvalue over all blocks at v.
  double margin(const double* v);
  /// v + t e.
  void shift(double* v, double t) const;
  /// The NT scalings at interior s and z, lambda, and out_a = W^-T a and
  /// out_b = W^-T b at the new scaling (the method's h~ and r3~), in one
  /// walk over the blocks (the scalars' in one pass); false where either
  /// point is not interior.
  bool update_scaling(const VecX& s, const VecX& z, const double* a, double* out_a, const double* b, double* out_b);
  const VecX& lambda() const { return lambda_; }
  /// W^-T of each of the p columns of the column-major n x p V into OUT.
  void mul_w_inv_t_columns(const double* V, int p, double* out);
  /// W^-T of one block on its own entries, and its (W'W)^-1 (d x d, column-major, leading dimension ld).
  void mul_w_inv_t_block(ConeRef c, const double* v, double* out);
  void nt_hessian_block(ConeRef c, double* H, int ld) const;
  /// The step (ds, dz) in both scalings, ds~ = W^-T ds and dz = W^-1 dz~,
  /// and the largest alpha keeping s + alpha ds and z + alpha dz in every
  /// cone, that is lambda + alpha ds~ and lambda + alpha dz~ (+inf where
  /// every alpha does), in one walk over the blocks.
  double step_length(const VecX& ds, const VecX& dzt, VecX& dst, VecX& dz);
  /// The affine step's ds~ = -lambda - dz~ (complementarity linearized:
  /// lambda o (ds~ + dz~) = -lambda o lambda) into ds, and the largest
  /// alpha for (ds~, dz~) as step_length measures it, sharing the passes.
  double affine_step_length(const VecX& dz, VecX& ds);
  /// Mehrotra's corrected complementarity target, divided by lambda:
  /// xi = lambda \ (target e - lambda o lambda - ds~_a o dz~_a).
  void combined_shift(const VecX& ds, const VecX& dz, double target, VecX& xi);

 private:
  int n_ = 0;
  // Which families have blocks: one with none is not called (its call
  // costs more than a small problem's pass).
  bool has_nonnegative_ = false, has_second_order_ = false, has_semidefinite_ = false;
  NonnegativeCone nonnegative_;
  SecondOrderCones second_order_;
  SemidefiniteCones semidefinite_;
  std::vector<ConeRef> refs_;
  VecX lambda_;
};

}  // namespace grasplmi::solver::detail
