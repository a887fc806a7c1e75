#pragma once
// Ruiz equilibration of the problem data: the fallback of a solve that
// stopped short (numerical_error or max_iterations), as OSQP and Clarabel
// equilibrate by default. Badly scaled data (variables in units that differ
// by orders of magnitude) jams the primal-dual method's embedding long
// before the answer is near; the same problem in balanced units does not.
#include <vector>

#include "grasplmi/solver/solver.hpp"

namespace grasplmi::solver::detail {

/// The change of units `y = D y^`, each block `B_j` scaled by `E_j > 0`
/// and the cost by `sigma > 0`. Scaling a block by a positive number leaves
/// its cone, so the scaled problem has the same feasible set in y and the
/// same minimizers. What it changes is the margin (min_j lambda_min B_j),
/// which the blocks' scales weigh, and the log-det terms, which they shift.
/// So a margin problem takes one scale for all blocks (its margin is then
/// E times the user's), and log-det blocks and a cost next to log-det terms
/// keep a scale of 1.
class Equilibration {
 public:
  /// Ruiz's passes: each divides every variable's column and every block
  /// by the square root of its largest entry, until all are near 1.
  void compute(const Problem& problem, bool margin_only, int passes = 12);
  /// How far the scales spread: the largest ratio of two of them, or of one
  /// to 1 (1 for perfectly balanced data).
  double spread() const;
  /// The problem in the scaled units, written into `out` of the same shape
  /// (a copy of `problem`), and its parts alike for updates.
  void apply(const Problem& problem, Problem& out) const;
  void apply_cost(const VecX& c, VecX& out) const { out = sigma_ * c.cwiseProduct(D_); }
  void apply_equality(const MatX& A, MatX& out) const { out.noalias() = A * D_.asDiagonal(); }
  void apply_block(int j, const Block& block, Block& out) const;
  /// What the scaled problem's objective is in units of the user's: sigma,
  /// or a margin problem's block scale (its objective is the margin).
  double objective_scale() const;
  /// A point of the user's problem from one of the scaled problem.
  void to_user(const VecX& y_scaled, VecX& y) const { y = D_.cwiseProduct(y_scaled); }
  /// A start of the scaled problem from one of the user's problem.
  void from_user(const VecX& y, VecX& y_scaled) const { y_scaled = y.cwiseQuotient(D_); }
  /// The scaled problem's result in the user's units (its Phase I margin
  /// only where it has one: one scale for every block).
  void to_user(const Result& scaled, Result& user) const;

 private:
  VecX D_;
  std::vector<double> E_;
  // compute()'s scratch
  std::vector<int> first_;
  std::vector<double> column_max_, block_norm_;
  VecX equality_max_, column_norm_;
  double sigma_ = 1;
  bool uniform_ = true;
};

}  // namespace grasplmi::solver::detail
