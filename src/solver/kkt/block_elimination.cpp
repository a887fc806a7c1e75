#include "block_elimination.hpp"

namespace grasplmi::solver::detail {

void BlockEliminationKkt::setup(const ConicModel& model, const CompositeCone& cones, Engine& E,
                                const KktSettings& settings) {
  setup_base(model, settings);
  spans_.setup(model, cones);
  engine_ = &E;
}

void BlockEliminationKkt::load(const ConicModel& model) {
  A_ = model.A;
  spans_.load(model);
}

void BlockEliminationKkt::update(CompositeCone* cones) {
  spans_.scale(cones);
  for (int k = 0; k < spans_.count(); ++k) {
    const BlockSpans::Span& sp = spans_.span(k);
    BlockWork& bw = engine_->block(sp.block);
    if (!sp.wide) {
      spans_.gram(k, bw.K.data());
    } else if (cones) {
      cones->nt_hessian_block(sp.cone, bw.H.data(), static_cast<int>(bw.H.rows()));
    } else {
      bw.H.setIdentity();
    }
  }
}

bool BlockEliminationKkt::factor() { return engine_->factor(1.0, true, settings_.proximal); }

void BlockEliminationKkt::solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) {
  engine_->solve(r, q, dx, dy, 1.0, 0);
}

}  // namespace grasplmi::solver::detail
