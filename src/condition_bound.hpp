#pragma once
// A cheap proof of full rank for the analyses' and the solver's rank tests:
// for a triangular R, sigma_max <= |R|_F and sigma_min >= 1 / |R^-1|_F, so
// a bound on |R|_F |R^-1|_F bounds the ratio of any two singular values.
// Where it shows the smallest well above a relative rank tolerance, the
// SVD would count full rank too, and need not run.
#include <Eigen/Dense>
#include <cmath>

namespace grasplmi::detail {

// The proof must clear the tolerance by this factor, so that no rounding in
// the bound or in the SVD it stands for could count another rank.
inline constexpr double kConditionBoundSlack = 4;

/// Whether the square upper triangle of `R` (its upper part read; its size
/// the number of columns) has every singular value above `tolerance` times
/// the largest, by the bound.
template <typename Derived>
bool full_rank_by_bound(const Eigen::MatrixBase<Derived>& R, double tolerance) {
  using Square = Eigen::Matrix<double, Derived::ColsAtCompileTime, Derived::ColsAtCompileTime>;
  const Eigen::Index n = R.cols();
  const Square T = R.topRows(n).template triangularView<Eigen::Upper>();
  if (!(T.diagonal().array() != 0).all()) return false;
  // T^-1 by back substitution, column by column (it is upper triangular
  // too); only its Frobenius norm is wanted.
  Square X = Square::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    X(j, j) = 1 / T(j, j);
    for (Eigen::Index i = j - 1; i >= 0; --i)
      X(i, j) = -T.row(i).segment(i + 1, j - i).dot(X.col(j).segment(i + 1, j - i)) / T(i, i);
  }
  const double bound = T.norm() * X.norm();
  return std::isfinite(bound) && kConditionBoundSlack * tolerance * bound < 1;
}

}  // namespace grasplmi::detail
