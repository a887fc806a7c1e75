#pragma once
// U block by block, for the grouped and block-elimination back ends: each
// block's U_j (dim x nv, column-major) and U~_j = W_j^-T U_j packed into one
// array each, in flat order, so that the maps stream through memory rather
// than visit each block's own allocation. The scalars of one variable (a
// grasp's bounds and most of its blocks) come first; the other blocks run
// in consecutive stretches of one shape (a grasp's contacts are alike),
// each walked by a loop compiled for that shape. Private to the solver.

#include <vector>

#include "../cones/composite.hpp"
#include "../model.hpp"

namespace grasplmi::solver::detail {

class BlockSpans {
 public:
  struct Span {
    int block, flat, dim, nv, var, coef;  // var, coef: offsets into vars() and the packed arrays
    ConeRef cone;
  };
  void setup(const ConicModel& model, const CompositeCone& cones);
  /// Copies the model's coefficients.
  void load(const ConicModel& model);
  int count() const { return static_cast<int>(spans_.size()); }
  int singles() const { return singles_; }
  const Span& span(int k) const { return spans_[k]; }
  const std::vector<int>& vars() const { return vars_; }
  int widest() const { return widest_; }

  /// out = U x and out = U'z (out sized p).
  void map(const VecX& x, VecX& out) const { map_with(coef_, x, out); }
  void map_transpose(const VecX& z, VecX& out) const { map_transpose_with(coef_, z, out); }
  /// The same with U~.
  void scaled_map(const VecX& x, VecX& out) const { map_with(scaled_, x, out); }
  void scaled_map_transpose(const VecX& v, VecX& out) const { map_transpose_with(scaled_, v, out); }
  /// U~ = W^-T U at the cones' scaling (null: U~ = U).
  void scale(CompositeCone* cones);
  /// U~_k's entry for a single (scalar of one variable) span k.
  double single_scaled(int k) const { return scaled_[k]; }
  /// K = U~_k'U~_k of span k (nv x nv, column-major).
  void gram(int k, double* K) const;

 private:
  void map_with(const VecX& coef, const VecX& x, VecX& out) const;
  void map_transpose_with(const VecX& coef, const VecX& z, VecX& out) const;
  struct Run {
    int first, last, dim, nv;  // spans [first, last), all dim x nv
  };
  std::vector<Span> spans_;
  std::vector<Run> runs_;
  std::vector<int> vars_, single_flat_;
  int singles_ = 0, p_ = 0, widest_ = 0;
  VecX coef_, scaled_;
};

}  // namespace grasplmi::solver::detail
