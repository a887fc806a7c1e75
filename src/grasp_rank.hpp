#pragma once
// What a grasp analysis needs of the grasp map G (6 x m): its rank, the
// wrenches out of its range where it is short of 6, and (for the paper's
// z-form) the least-norm force G# F. Not the whole GraspMapAnalysis: most
// grasps have rank 6 with room to spare, and a bound on the QR's triangle
// proves it at a fraction of the SVD's cost.
#include "grasplmi/grasp.hpp"


namespace grasplmi::detail {

class GraspMapRank {
 public:
  /// Analyses G in place (its storage reused for a G of the same size).
  /// `with_least_norm`: least_norm_force will be called.
  void analyze(const MatX& G, bool with_least_norm);

  /// The numerical rank as analyze_grasp_map counts it (singular values
  /// above kRankTolerance times the largest).
  int rank() const { return rank_; }
  /// An orthonormal basis of Range(G)'s complement in R^6 (6 x (6 - rank)).
  const MatX& range_complement() const { return range_complement_; }
  /// G# F: the least-norm x with G x = F (F in Range(G)).
  VecX least_norm_force(const Vec6& F) const;
  /// An orthonormal basis of Null(G) (m x (m - rank)), as
  /// analyze_grasp_map(G, true) gives it: the trailing columns of G''s QR
  /// factor where the bound proved rank 6.
  MatX null_space(const MatX& G) const;
  /// The same into N, whose storage is reused for a G of the same size.
  void write_null_space(const MatX& G, MatX& N) const;
  /// Whether rank 6 was proved by the bound, without the SVD.
  bool certified_by_bound() const { return certified_; }

 private:
  int rank_ = 0;
  bool certified_ = false;
  MatX range_complement_;
  // G' = Q R (householder.hpp's factors), kept where the bound certified
  // rank 6: G# F = Q R^-T F.
  Eigen::Matrix<double, Eigen::Dynamic, 6> qr_;
  Eigen::Matrix<double, 6, 1> tau_;
  GraspMapAnalysis svd_;  // the analysis otherwise
};

}  // namespace grasplmi::detail
