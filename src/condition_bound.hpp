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
/// the largest, by the bound; its inverse (upper triangular too) is left in
/// `inverse`, whose storage is reused, where the diagonal has no zero.
template <typename Derived, typename Inverse>
bool full_rank_by_bound(const Eigen::MatrixBase<Derived>& R, double tolerance, Inverse& inverse) {
  const Eigen::Index n = R.cols();
  double r_norm2 = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (R(j, j) == 0) return false;
    for (Eigen::Index i = 0; i <= j; ++i) r_norm2 += R(i, j) * R(i, j);
  }
  // R^-1 by back substitution, column by column
  inverse.setZero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    inverse(j, j) = 1 / R(j, j);
    for (Eigen::Index i = j - 1; i >= 0; --i) {
      double s = 0;
      for (Eigen::Index k = i + 1; k <= j; ++k) s += R(i, k) * inverse(k, j);
      inverse(i, j) = -s / R(i, i);
    }
  }
  const double bound = std::sqrt(r_norm2) * inverse.norm();
  return std::isfinite(bound) && kConditionBoundSlack * tolerance * bound < 1;
}

template <typename Derived>
bool full_rank_by_bound(const Eigen::MatrixBase<Derived>& R, double tolerance) {
  Eigen::Matrix<double, Derived::ColsAtCompileTime, Derived::ColsAtCompileTime> inverse;
  return full_rank_by_bound(R, tolerance, inverse);
}

}  // namespace grasplmi::detail
