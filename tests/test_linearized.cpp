// The linearized-cone baseline: the pyramids are inscribed in the exact
// cones, and grasplmi's LP answers agree with GLPK's simplex on random grasps.
#include <glpk.h>
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <random>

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

/// The same LP through GLPK: min sum d_i n_i, G x = F, L_i x_i >= 0,
/// lower <= x <= upper. Returns the optimum, or NaN when GLPK finds no
/// feasible point.
double glpk_min_normal(const GraspProblem& p, int facets) {
  const MatX G = grasp_map(p.contacts);
  const int m = static_cast<int>(G.cols());
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  glp_add_cols(lp, m);
  const auto off = wrench_offsets(p.contacts);
  for (int j = 0; j < m; ++j) {
    const double lo = p.force_bounds ? p.force_bounds->lower[j] : -INFINITY;
    const double hi = p.force_bounds ? p.force_bounds->upper[j] : INFINITY;
    const int type = std::isfinite(lo) ? (std::isfinite(hi) ? GLP_DB : GLP_LO) : (std::isfinite(hi) ? GLP_UP : GLP_FR);
    glp_set_col_bnds(lp, j + 1, type, std::isfinite(lo) ? lo : 0, std::isfinite(hi) ? hi : 0);
  }
  for (size_t i = 0; i < p.contacts.size(); ++i)
    glp_set_obj_coef(lp, off[i] + normal_index(p.contacts[i].model) + 1, p.objective->weights[i]);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0};
  int row = 0;
  for (int r = 0; r < 6; ++r) {
    glp_add_rows(lp, 1);
    ++row;
    glp_set_row_bnds(lp, row, GLP_FX, p.wrench[r], p.wrench[r]);
    for (int j = 0; j < m; ++j)
      if (G(r, j) != 0) {
        ia.push_back(row);
        ja.push_back(j + 1);
        ar.push_back(G(r, j));
      }
  }
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const MatX L = linearized_cone(p.contacts[i], facets);
    for (Eigen::Index q = 0; q < L.rows(); ++q) {
      glp_add_rows(lp, 1);
      ++row;
      glp_set_row_bnds(lp, row, GLP_LO, 0, 0);
      for (Eigen::Index a = 0; a < L.cols(); ++a)
        if (L(q, a) != 0) {
          ia.push_back(row);
          ja.push_back(off[i] + static_cast<int>(a) + 1);
          ar.push_back(L(q, a));
        }
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.it_lim = 20000;
  glp_scale_prob(lp, GLP_SF_AUTO);
  // GLPK's floating-point simplex stalls on some of these degenerate LPs
  // and calls a few strictly feasible ones infeasible; its exact (rational)
  // simplex, started from the basis the floating one reached, settles them.
  glp_simplex(lp, &parm);
  parm.it_lim = INT_MAX;
  glp_exact(lp, &parm);
  double out = NAN;
  if (glp_get_status(lp) == GLP_OPT) out = glp_get_obj_val(lp);
  else if (glp_get_status(lp) != GLP_NOFEAS) ADD_FAILURE() << "GLPK gave no verdict, status " << glp_get_status(lp);
  glp_delete_prob(lp);
  return out;
}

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
      const double reference = glpk_min_normal(p, facets);
      const GraspResult feas = force_feasibility(p);
      const GraspResult opt = force_optimization(p);
      if (std::isnan(reference)) {
        ++infeasible;
        {
          double worst = 0;
          const auto off = wrench_offsets(p.contacts);
          for (size_t i = 0; i < p.contacts.size(); ++i)
            worst = std::min(worst, (linearized_cone(p.contacts[i], facets) * feas.x.segment(off[i], p.contacts[i].size())).minCoeff());
          EXPECT_FALSE(feas.feasible) << "trial " << trial << " N=" << facets << " margin " << feas.margin.value_or(NAN)
                                      << " eq " << feas.equilibrium_residual << " facet " << worst << " status "
                                      << solver::to_string(feas.status) << " |x| " << feas.x.norm();
        }
        EXPECT_EQ(opt.status, solver::Status::infeasible) << "trial " << trial;
        continue;
      }
      ++optimal;
      EXPECT_TRUE(feas.feasible) << "trial " << trial << " N=" << facets;
      ASSERT_EQ(opt.status, solver::Status::optimal) << "trial " << trial << " N=" << facets;
      EXPECT_NEAR(opt.objective, reference, 1e-6 * (1 + std::abs(reference))) << "trial " << trial << " N=" << facets;
      // The LP's answer is inside the exact cones (the pyramid is inscribed).
      for (const auto& c : opt.contacts) EXPECT_GE(c.cone_margin, -1e-7);
    }
  }
  EXPECT_GT(optimal, 20);
  EXPECT_GT(infeasible, 5);
}
