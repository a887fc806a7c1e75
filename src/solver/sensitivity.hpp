#pragma once
// Internal: how a conic program's solution moves with its data, by implicit
// differentiation of the optimality conditions at the solution (as in
// Agrawal et al., "Differentiating through a cone program", 2019, but on
// the conditions themselves rather than a residual map). With z = (x, t,
// nu, s_1 ... s_J), the conditions F(z) = 0 of the problem in
// solver/problem.hpp, its variables measured as x = scale .* y, are
//   c - A' nu - sum_j C_j' s_j = 0                 (n rows)
//   -1 + sum_j e_j' s_j = 0                         (margin problems: max t)
//   A x - b = 0
//   w_j o s_j = 0          (a constraint block; o the cone's Jordan product)
//   s_j + weight_j grad phi(w_j) = 0                (a log-det block)
// with w_j = C_j x + d_j - t e_j (t only in margin problems) and phi the
// block's barrier -log det. At a strictly complementary solution with
// unique primal and dual points, dF/dz is nonsingular, and for a cotangent
// v of x the derivative of v'x in any datum theta is -lambda' dF/dtheta,
// where (dF/dz)' lambda = (v, 0, 0, 0). That last step is the caller's,
// who knows what the data are: the terms of dF/dtheta are
//   lambda_x' (dA' nu + sum_j dC_j' s_j) - lambda_eq' (dA x - db)
//   - sum_j sigma_j' (dC_j x + dd_j)
// with sigma_j = L(s_j) lambda_j (constraint blocks; L(s) y = s o y) or
// weight_j Hess phi(w_j) lambda_j (log-det blocks).
//
// The system is sparse (each block touches its own variables), factored
// once by a sparse LU and solved once per cotangent.

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <vector>

#include "grasplmi/solver/problem.hpp"
#include "grasplmi/solver/result.hpp"

namespace grasplmi::solver::detail {

/// F(z) and dF/dz at a point z = (y, t, y_eq, s) of a problem (above), the
/// variables measured as x = scale .* y.
struct OptimalityConditions {
  int n = 0, me = 0, size = 0;
  bool margin = false;
  std::vector<int> block_row;     // each block's first row among the equations
  std::vector<MatX> sigma_map;    // per block: sigma_j = sigma_map_j lambda_j
  std::vector<Eigen::Triplet<double>> entries;  // of dF/dz: (equation, unknown)
  VecX F;                         // the conditions' residuals
  VecX term_size;                 // per stationarity row: the sum of its terms' sizes
  /// False for a semidefinite block, sizes that do not match, or a point
  /// where a log-det block is outside its cone.
  bool assemble(const Problem& P, const Result& r, bool margin, const VecX& scale);
  /// Whether stationarity holds to `tol` of its terms' sizes.
  bool stationary(double tol) const;
};

class SolutionAdjoint {
 public:
  /// The adjoint's multipliers for one cotangent.
  struct Multipliers {
    VecX x;                     ///< lambda on the stationarity rows (x's units)
    VecX equality;              ///< lambda on A x = b's rows
    std::vector<VecX> sigma;    ///< per block: what multiplies dC_j x + dd_j
  };

  /// Forms and factors (dF/dz)' at r's solution of P (a margin problem's
  /// where `margin`: r.info.margin is t); x = scale .* y on the first
  /// scale.size() variables (the others as they are). False where the
  /// solution does not meet stationarity to `tol` (relative), a
  /// semidefinite block is present, or the system is singular: there x
  /// has no derivative this can give.
  bool factor(const Problem& P, const Result& r, bool margin, const VecX& scale, double tol);
  /// The multipliers for cotangent v of x (length P.num_variables, in x's
  /// units); false where the solve does not reproduce v to 1e-8.
  bool solve(const VecX& v, Multipliers& out) const;

 private:
  OptimalityConditions conditions_;
  Eigen::SparseMatrix<double> transposed_;  // (dF/dz)'
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu_;
};

}  // namespace grasplmi::solver::detail
