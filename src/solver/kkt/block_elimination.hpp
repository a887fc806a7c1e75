#pragma once
// The general back end: U by blocks (spans.hpp), each block's K_j =
// U~_j'U~_j handed to the block elimination (schur.hpp: groups, globals and
// auxiliary rows for wide blocks, which take their NT Hessian instead), for
// any structure. Private to the solver.

#include "kkt.hpp"
#include "schur.hpp"
#include "spans.hpp"

namespace grasplmi::solver::detail {

class BlockEliminationKkt final : public KktSystem {
 public:
  /// The elimination must be set up on the model's standard form.
  void setup(const ConicModel& model, const CompositeCone& cones, SchurElimination& elimination,
             const KktSettings& settings);
  LinearSolver kind() const override { return LinearSolver::block_elimination; }
  void load(const ConicModel& model) override;
  void map(const VecX& x, VecX& out) const override { spans_.map(x, out); }
  void map_transpose(const VecX& z, VecX& out) const override { spans_.map_transpose(z, out); }
  void update(CompositeCone* cones) override;
  bool factor() override;

 protected:
  void solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) override;
  void scaled_map(const VecX& x, VecX& out) const override { spans_.scaled_map(x, out); }
  void scaled_map_transpose(const VecX& v, VecX& out) const override { spans_.scaled_map_transpose(v, out); }

 private:
  BlockSpans spans_;
  SchurElimination* elimination_ = nullptr;
};

}  // namespace grasplmi::solver::detail
