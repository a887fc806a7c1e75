#pragma once
// The grouped back end: U by blocks (spans.hpp), M = sum_j U~_j'U~_j
// assembled into the grouped elimination (grouped_elimination.hpp), which
// eliminates each group of variables that blocks tie together (a contact's
// forces) onto the few shared ones and the equality rows. Cost linear in
// the number of groups. Private to the solver.

#include "grouped_elimination.hpp"
#include "kkt.hpp"
#include "spans.hpp"

namespace grasplmi::solver::detail {

class GroupedKktSystem final : public KktSystem {
 public:
  /// False (and unusable) where some group would have more than max_group
  /// variables.
  bool setup(const ConicModel& model, const CompositeCone& cones, const KktSettings& settings, int max_group);
  LinearSolver kind() const override { return LinearSolver::grouped; }
  void load(const ConicModel& model) override;
  void map(const VecX& x, VecX& out) const override { spans_.map(x, out); }
  void map_transpose(const VecX& z, VecX& out) const override { spans_.map_transpose(z, out); }
  void update(CompositeCone* cones) override;
  bool factor() override;

 protected:
  void solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) override { elimination_.solve(r, q, dx, dy); }
  void scaled_map(const VecX& x, VecX& out) const override { spans_.scaled_map(x, out); }
  void scaled_map_transpose(const VecX& v, VecX& out) const override { spans_.scaled_map_transpose(v, out); }

 private:
  BlockSpans spans_;
  GroupedElimination elimination_;
  VecX K_;  // one block's K
};

}  // namespace grasplmi::solver::detail
