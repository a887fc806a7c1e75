// The linearized-cone baseline: the pyramids are inscribed in the exact
// cones, and grasplmi's LP answers agree with GLPK's simplex on random grasps.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <random>

#include "glpk_reference.hpp"
#include "grasplmi/analysis.hpp"
#include "grasplmi/friction_cone.hpp"
#include "grasplmi/problem.hpp"

using namespace grasplmi;

namespace {

Contact random_contact(std::mt19937& rng, ContactModel model) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.2, 1.0);
  Contact c;
  c.model = model;
  const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
  c.position = -n + 0.2 * Vec3(g(rng), g(rng), g(rng));
  c.frame = frame_from_normal(n);
  c.mu = u(rng);
  c.mu_torsion = 0.3 * u(rng);
  return c;
}

const ContactModel kModels[] = {ContactModel::frictionless, ContactModel::point_friction, ContactModel::soft_elliptic,
                                ContactModel::soft_linear};

}  // namespace

TEST(LinearizedCone, PyramidIsInscribedAndTightensWithFacets) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (ContactModel model : kModels) {
    for (int trial = 0; trial < 20; ++trial) {
      const Contact c = random_contact(rng, model);
      const FrictionCone cone(c);
      for (int facets : {3, 4, 8, 16}) {
        const MatX L = linearized_cone(c, facets);
        for (int s = 0; s < 200; ++s) {
          VecX x(c.size());
          for (Eigen::Index a = 0; a < x.size(); ++a) x[a] = g(rng);
          x[normal_index(model)] = std::abs(x[normal_index(model)]) * 2;
          const double facet_margin = (L * x).minCoeff();
          // Never looser than the exact cone: a facet slack is at most lambda_min(P_i).
          EXPECT_LE(facet_margin, cone.margin(x) + 1e-12) << to_string(model) << " N=" << facets;
        }
      }
      if (model == ContactModel::point_friction) {
        // The polygon's vertices lie on the exact cone's boundary.
        for (int k = 0; k < 8; ++k) {
          const double a = 2 * M_PI * k / 8;
          const VecX x = (VecX(3) << c.mu * std::cos(a), c.mu * std::sin(a), 1.0).finished();
          EXPECT_NEAR((linearized_cone(c, 8) * x).minCoeff(), 0.0, 1e-12);
          EXPECT_NEAR(cone.margin(x), 0.0, 1e-12);
        }
        // A point strictly inside the cone is inside the pyramid once N is large.
        const VecX inside = (VecX(3) << 0.9 * c.mu * std::cos(1.0), 0.9 * c.mu * std::sin(1.0), 1.0).finished();
        EXPECT_LT((linearized_cone(c, 4) * inside).minCoeff(), 0.0);
        EXPECT_GT((linearized_cone(c, 32) * inside).minCoeff(), 0.0);
      }
    }
  }
  EXPECT_THROW(linearized_cone(random_contact(rng, ContactModel::point_friction), 2), std::invalid_argument);
}

TEST(LinearizedCone, AgreesWithGlpkOnRandomGrasps) {
  std::mt19937 rng(17);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> pick(0, 3), count(2, 6);
  int optimal = 0, infeasible = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GraspProblem p;
    const int k = count(rng);
    for (int i = 0; i < k; ++i) p.contacts.push_back(random_contact(rng, kModels[pick(rng)]));
    for (int r = 0; r < 6; ++r) p.wrench[r] = g(rng);
    if (trial % 2) p.force_bounds = ForceBounds{VecX::Constant(p.wrench_size(), -10), VecX::Constant(p.wrench_size(), 10)};
    p.objective = Objective{ObjectiveType::min_normal, std::vector<double>(k, 1.0)};
    for (int facets : {4, 8}) {
      p.linearize = facets;
      const double reference = glpk_reference::min_normal(p, facets);
      const GraspResult feas = force_feasibility(p);
      const GraspResult opt = force_optimization(p);
      if (std::isnan(reference)) {
        ++infeasible;
        {
          double worst = 0;
          const auto off = wrench_offsets(p.contacts);
          for (size_t i = 0; i < p.contacts.size(); ++i)
            worst = std::min(worst, (linearized_cone(p.contacts[i], facets) * feas.x.value_or(VecX::Zero(p.wrench_size())).segment(off[i], p.contacts[i].size())).minCoeff());
          EXPECT_EQ(feas.feasible, false) << "trial " << trial << " N=" << facets << " margin " << feas.margin.value_or(NAN)
                                      << " eq " << feas.equilibrium_residual.value_or(NAN) << " facet " << worst << " status "
                                      << solver::to_string(feas.status) << " |x| " << (feas.x ? feas.x->norm() : -1.0);
        }
        EXPECT_EQ(opt.status, solver::Status::infeasible) << "trial " << trial;
        continue;
      }
      ++optimal;
      EXPECT_EQ(feas.feasible, true) << "trial " << trial << " N=" << facets;
      ASSERT_EQ(opt.status, solver::Status::optimal) << "trial " << trial << " N=" << facets;
      EXPECT_NEAR(opt.objective.value(), reference, 1e-6 * (1 + std::abs(reference))) << "trial " << trial << " N=" << facets;
      // The LP's answer is inside the exact cones (the pyramid is inscribed).
      for (const auto& c : opt.contacts) EXPECT_GE(c.cone_margin, -1e-7);
    }
  }
  EXPECT_GT(optimal, 20);
  EXPECT_GT(infeasible, 5);
}
