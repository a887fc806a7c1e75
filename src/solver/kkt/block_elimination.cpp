#include "block_elimination.hpp"

namespace grasplmi::solver::detail {

void BlockEliminationKkt::setup(const ConicModel& model, const CompositeCone& cones, SchurElimination& elimination,
                                const KktSettings& settings) {
  setup_base(model, settings);
  spans_.setup(model, cones);
  elimination_ = &elimination;
}

void BlockEliminationKkt::load(const ConicModel& model) {
  A_ = model.A;
  spans_.load(model);
}

void BlockEliminationKkt::update(CompositeCone* cones) {
  spans_.scale(cones);
  for (int k = 0; k < spans_.count(); ++k) {
    const BlockSpans::Span& sp = spans_.span(k);
    if (!elimination_->wide(sp.block)) {
      spans_.gram(k, elimination_->gram(sp.block).data());
    } else if (cones) {
      MatX& H = elimination_->hessian(sp.block);
      cones->nt_hessian_block(sp.cone, H.data(), static_cast<int>(H.rows()));
    } else {
      elimination_->hessian(sp.block).setIdentity();
    }
  }
}

bool BlockEliminationKkt::factor() { return elimination_->factor(1.0, true, settings_.proximal); }

void BlockEliminationKkt::solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) {
  elimination_->solve(r, q, dx, dy, 1.0, 0);
}

}  // namespace grasplmi::solver::detail
