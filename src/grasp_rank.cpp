#include "grasp_rank.hpp"

namespace grasplmi::detail {

namespace {
// The bound proves the ratio of the smallest singular value to the largest
// above kRankTolerance with this factor to spare, so that no rounding in the
// bound or in the SVD could count a different rank.
constexpr double kBoundSlack = 4;
}  // namespace

void GraspMapRank::analyze(const MatX& G, bool with_least_norm) {
  certified_ = false;
  range_complement_.resize(6, 0);
  if (G.rows() == 6 && G.cols() >= 6 && G.allFinite()) {
    // With G' = Q R, G's singular values are R's, and for the triangle
    // sigma_max <= ||R||_F and sigma_min >= 1 / ||R^-1||_F.
    qr_.compute(G.transpose());
    const Eigen::Matrix<double, 6, 6> R = qr_.matrixQR().topRows<6>().triangularView<Eigen::Upper>();
    if ((R.diagonal().array() != 0).all()) {
      const Eigen::Matrix<double, 6, 6> R_inverse =
          R.triangularView<Eigen::Upper>().solve(Eigen::Matrix<double, 6, 6>::Identity());
      const double bound = R.norm() * R_inverse.norm();
      certified_ = std::isfinite(bound) && kBoundSlack * kRankTolerance * bound < 1;
    }
  }
  if (certified_) {
    rank_ = 6;
    return;
  }
  svd_ = analyze_grasp_map(G, false, with_least_norm);
  rank_ = svd_.rank;
  range_complement_ = svd_.range_complement;
}

VecX GraspMapRank::least_norm_force(const Vec6& F) const {
  if (!certified_) return svd_.least_norm_force(F);
  // G' (G G')^-1 F with G G' = R' R.
  VecX x = VecX::Zero(qr_.rows());
  x.head<6>() = qr_.matrixQR().topRows<6>().triangularView<Eigen::Upper>().transpose().solve(F);
  x.applyOnTheLeft(qr_.householderQ());
  return x;
}

MatX GraspMapRank::null_space(const MatX& G) const {
  if (!certified_) return analyze_grasp_map(G, true).null_space;
  const Eigen::Index m = qr_.rows();
  MatX Q = MatX::Identity(m, m);
  Q.applyOnTheLeft(qr_.householderQ());
  return Q.rightCols(m - 6);
}

}  // namespace grasplmi::detail
