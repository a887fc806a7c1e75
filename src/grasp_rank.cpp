#include "grasp_rank.hpp"

#include "condition_bound.hpp"
#include "householder.hpp"

namespace grasplmi::detail {

void GraspMapRank::analyze(const MatX& G, bool with_least_norm) {
  certified_ = false;
  range_complement_.resize(6, 0);
  if (G.rows() == 6 && G.cols() >= 6 && G.allFinite()) {
    // (with G' = Q R, G's singular values are R's)
    qr_ = G.transpose();
    householder_qr(qr_.data(), static_cast<int>(qr_.rows()), 6, tau_.data());
    certified_ = full_rank_by_bound(qr_.topRows<6>(), kRankTolerance);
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
  const Eigen::Matrix<double, 6, 6> R = qr_.topRows<6>().triangularView<Eigen::Upper>();
  x.head<6>() = R.transpose().triangularView<Eigen::Lower>().solve(F);
  householder_apply(qr_.data(), static_cast<int>(qr_.rows()), 6, tau_.data(), x.data());
  return x;
}

MatX GraspMapRank::null_space(const MatX& G) const {
  MatX N;
  write_null_space(G, N);
  return N;
}

void GraspMapRank::write_null_space(const MatX& G, MatX& N) const {
  if (!certified_) {
    N = analyze_grasp_map(G, true).null_space;
    return;
  }
  // Q's trailing m - 6 columns (never the m x m Q).
  const int m = static_cast<int>(qr_.rows());
  N.resize(m, m - 6);
  householder_q(qr_.data(), m, 6, tau_.data(), 6, m - 6, N.data());
}

}  // namespace grasplmi::detail
