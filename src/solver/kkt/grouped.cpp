#include "grouped.hpp"

namespace grasplmi::solver::detail {

bool GroupedKktSystem::setup(const ConicModel& model, const CompositeCone& cones, const KktSettings& settings,
                             int max_group) {
  setup_base(model, settings);
  spans_.setup(model, cones);
  std::vector<int> offsets{0}, rows;
  for (int k = 0; k < spans_.count(); ++k) {
    offsets.push_back(spans_.span(k).var + spans_.span(k).nv);
    rows.push_back(spans_.span(k).dim);
  }
  K_.setZero(spans_.widest() * spans_.widest());
  return elimination_.setup(p_, me_, spans_.vars(), offsets, rows, max_group);
}

void GroupedKktSystem::load(const ConicModel& model) {
  A_ = model.A;
  spans_.load(model);
}

void GroupedKktSystem::update(CompositeCone* cones) {
  spans_.scale(cones);
  elimination_.begin();
  for (int k = 0; k < spans_.singles(); ++k) {
    const double v = spans_.single_scaled(k);
    elimination_.add_scalar(k, v * v);
  }
  for (int k = spans_.singles(); k < spans_.count(); ++k) {
    spans_.gram(k, K_.data());
    elimination_.add(k, K_.data());
  }
}

bool GroupedKktSystem::factor() { return elimination_.factor(*A_, settings_.proximal); }

}  // namespace grasplmi::solver::detail
