// The gradients of the answers' values (GraspGradient): the closure margin,
// the feasibility margin and every objective's optimum, against central
// finite differences of the value itself on random grasps of every contact
// model, and against the identities that rigid motions of the whole grasp
// give; and the sensitivity of the force x* (GraspResult::force_jacobian,
// force_vjp) against central differences of x* and against the value's
// gradient, which min_normal's c'x* must reproduce.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>

#include "grasplmi/analysis.hpp"
#include "grasplmi/problem.hpp"
#include "../src/face_rank.hpp"  // (private: the differentiability's rank tests, against dense ones below)
#include "test_grasps.hpp"

using namespace grasplmi;

namespace {

/// A grasp of `models` at random places around the origin, normals pointing
/// roughly inward, random coefficients: force closure with room, almost
/// always, for four or more contacts with friction.
GraspProblem random_grasp(std::mt19937& rng, const std::vector<ContactModel>& models) {
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  GraspProblem p;
  for (ContactModel m : models) {
    Vec3 d(N(rng), N(rng), N(rng));
    d.normalize();
    Contact c;
    c.model = m;
    c.position = (0.5 + U(rng)) * d;
    c.frame = frame_from_normal(-d + 0.3 * Vec3(N(rng), N(rng), N(rng)));
    c.mu = 0.2 + U(rng);
    c.mu_torsion = 0.05 + 0.3 * U(rng);
    p.contacts.push_back(c);
  }
  return p;
}

/// Tight tolerances, so that a central difference of the margin is not
/// lost in the solve's own error.
AnalysisOptions tight() {
  AnalysisOptions o;
  solver::Settings s;
  s.abstol = 1e-13;
  s.reltol = 1e-13;
  s.max_iterations = 200;
  o.settings = s;
  return o;
}

double margin_of(const GraspProblem& p) {
  const GraspResult r = force_closure(p, tight());
  if (!r.margin) throw std::runtime_error("no margin");
  return *r.margin;
}

/// The central difference of the margin as `change(q, h)` moves the grasp.
template <typename Change>
double difference(const GraspProblem& p, double h, Change change) {
  GraspProblem up = p, down = p;
  change(up, h);
  change(down, -h);
  return (margin_of(up) - margin_of(down)) / (2 * h);
}

/// The unit normal turned by `angle` toward the tangent `t` (frames anew,
/// as a problem file's normal gives them).
void turn_normal(Contact& c, const Vec3& t, double angle) {
  c.frame = frame_from_normal(std::cos(angle) * c.frame.n + std::sin(angle) * t);
}

/// The whole frame turned by `angle` about n x t, carrying n toward the
/// tangent t: the tangents follow the normal by the smallest rotation, as
/// the gradient's normal rows assume (bounds on tangential components see
/// the tangents, so a frame built anew from the normal would differ).
void turn_frame(Contact& c, const Vec3& t, double angle) {
  const Eigen::AngleAxisd turn(angle, c.frame.n.cross(t).normalized());
  c.frame.t1 = turn * c.frame.t1;
  c.frame.t2 = turn * c.frame.t2;
  c.frame.n = turn * c.frame.n;
}

}  // namespace

TEST(Gradient, ClosureMarginAgreesWithFiniteDifferencesForEveryModel) {
  std::mt19937 rng(7);
  const std::vector<std::vector<ContactModel>> grasps = {
      {ContactModel::point_friction, ContactModel::point_friction, ContactModel::point_friction,
       ContactModel::point_friction},
      {ContactModel::soft_elliptic, ContactModel::soft_linear, ContactModel::point_friction,
       ContactModel::soft_elliptic, ContactModel::frictionless},
      {ContactModel::soft_linear, ContactModel::soft_linear, ContactModel::soft_linear},
  };
  const double h = 1e-5;
  int compared = 0;
  for (const auto& models : grasps) {
    // (the first of a few random grasps where the margin is differentiable:
    // a soft_linear contact's optimum often sits at its cone's edge, where
    // both arrow pieces hold with equality and the multipliers are not unique)
    GraspProblem p;
    GraspResult r;
    AnalysisOptions o;  // (the solve at its default tolerance: the gradient polishes its point)
    o.gradient = true;
    for (int attempt = 0; attempt < 20; ++attempt) {
      p = random_grasp(rng, models);
      r = force_closure(p, o);
      if (r.gradient && r.gradient->differentiable) break;
    }
    ASSERT_TRUE(r.margin && r.gradient);
    ASSERT_TRUE(r.gradient->differentiable);
    const GraspGradient& g = *r.gradient;
    const auto expect_close = [&](double analytic, double numeric, const char* what, size_t i) {
      EXPECT_NEAR(analytic, numeric, 1e-5 * std::abs(numeric) + 1e-8) << what << " of contact " << i;
      ++compared;
    };
    for (size_t i = 0; i < p.contacts.size(); ++i) {
      for (int a = 0; a < 3; ++a)
        expect_close(g.position(i, a),
                     difference(p, h, [&](GraspProblem& q, double s) { q.contacts[i].position[a] += s; }), "position", i);
      const Contact& c = p.contacts[i];
      for (const Vec3& t : {c.frame.t1, c.frame.t2})
        expect_close(g.normal.row(i).dot(t),
                     difference(p, h, [&](GraspProblem& q, double s) { turn_normal(q.contacts[i], t, s); }), "normal", i);
      EXPECT_NEAR(g.normal.row(i).dot(c.frame.n), 0, 1e-14);
      if (c.model != ContactModel::frictionless) {
        expect_close(g.mu[i], difference(p, h * c.mu, [&](GraspProblem& q, double s) { q.contacts[i].mu += s; }), "mu", i);
      } else {
        EXPECT_TRUE(std::isnan(g.mu[i]));
      }
      if (has_torsion(c.model)) {
        expect_close(g.mu_torsion[i],
                     difference(p, h * c.mu_torsion, [&](GraspProblem& q, double s) { q.contacts[i].mu_torsion += s; }),
                     "mu_torsion", i);
      } else {
        EXPECT_TRUE(std::isnan(g.mu_torsion[i]));
      }
    }
  }
  EXPECT_GT(compared, 60);
}

namespace {

/// What an analysis answers, as a number: the margin of closure and
/// feasibility, the optimal objective of optimize.
struct Valued {
  Analysis analysis;
  std::optional<Objective> objective;
  GraspResult run(const GraspProblem& p, const AnalysisOptions& o) const {
    switch (analysis) {
      case Analysis::closure: return force_closure(p, o);
      case Analysis::feasibility: return force_feasibility(p, o);
      case Analysis::optimize: break;
    }
    return force_optimization(p, objective, o);
  }
  double value(const GraspProblem& p) const {
    const GraspResult r = run(p, tight());
    const std::optional<double> v = analysis == Analysis::optimize ? r.objective : r.margin;
    // (a solve that stopped short of 1e-13 still serves where its gap is
    // far below what a difference of step 1e-5 resolves)
    const bool close = r.status == solver::Status::optimal ||
                       (r.status == solver::Status::optimal_inaccurate && r.duality_gap && *r.duality_gap < 1e-11);
    if (!v || !close) throw std::runtime_error("no value: " + std::string(solver::to_string(r.status)));
    return *v;
  }
  template <typename Change>
  double difference(const GraspProblem& p, double h, Change change) const {
    GraspProblem up = p, down = p;
    change(up, h);
    change(down, -h);
    return (value(up) - value(down)) / (2 * h);
  }
};

}  // namespace

TEST(Gradient, FeasibilityMarginAndEveryOptimumAgreeWithFiniteDifferences) {
  // A wrench to hold within force bounds, some of which the optimum of a
  // max-norm or margin objective presses against; every datum's derivative
  // against the central difference of the value.
  const std::vector<std::pair<Valued, const char*>> cases = {
      {{Analysis::feasibility, std::nullopt}, "feasibility"},
      {{Analysis::optimize, Objective{ObjectiveType::min_normal, {1.0, 2.0, 0.5, 1.5}}}, "min_normal"},
      {{Analysis::optimize, Objective{ObjectiveType::maxdet_cones, {0.3, 0.2, 0.4, 0.3}}}, "maxdet_cones"},
      {{Analysis::optimize, Objective{ObjectiveType::maxdet_all, {0.3, 0.2, 0.4, 0.3}}}, "maxdet_all"},
      {{Analysis::optimize, Objective{ObjectiveType::min_max_force, {1.0, 1.0, 1.0, 1.0}}}, "min_max_force"},
      {{Analysis::optimize, Objective{ObjectiveType::max_margin, {1.0, 1.0, 1.0, 1.0}}}, "max_margin"},
  };
  std::mt19937 rng(19);
  std::normal_distribution<double> N(0, 1);
  const double h = 1e-5;
  for (const auto& [valued, name] : cases) {
    GraspProblem p;
    GraspResult r;
    AnalysisOptions o;
    o.gradient = true;
    for (int attempt = 0; attempt < 20; ++attempt) {
      p = random_grasp(rng, {ContactModel::point_friction, ContactModel::soft_elliptic, ContactModel::soft_linear,
                             ContactModel::point_friction});
      for (int a = 0; a < 6; ++a) p.wrench[a] = 0.4 * N(rng);
      const int m = p.wrench_size();
      p.force_bounds = ForceBounds{VecX::Constant(m, -1.5), VecX::Constant(m, 2.0)};
      r = valued.run(p, o);
      if (r.gradient && r.gradient->differentiable && r.status == solver::Status::optimal) break;
    }
    ASSERT_TRUE(r.gradient && r.gradient->differentiable) << name;
    const GraspGradient& g = *r.gradient;
    int compared = 0, nonzero = 0;
    const auto expect_close = [&](double analytic, double numeric, const std::string& what) {
      EXPECT_NEAR(analytic, numeric, 1e-5 * std::abs(numeric) + 1e-8) << name << ": " << what;
      ++compared;
      nonzero += std::abs(numeric) > 1e-6;
    };
    for (size_t i = 0; i < p.contacts.size(); ++i) {
      const std::string of = " of contact " + std::to_string(i);
      for (int a = 0; a < 3; ++a)
        expect_close(g.position(i, a),
                     valued.difference(p, h, [&](GraspProblem& q, double d) { q.contacts[i].position[a] += d; }),
                     "position" + of);
      const Contact& c = p.contacts[i];
      for (const Vec3& t : {c.frame.t1, c.frame.t2})
        expect_close(g.normal.row(i).dot(t),
                     valued.difference(p, h, [&](GraspProblem& q, double d) { turn_frame(q.contacts[i], t, d); }),
                     "normal" + of);
      expect_close(g.mu[i], valued.difference(p, h, [&](GraspProblem& q, double d) { q.contacts[i].mu += d; }),
                   "mu" + of);
      if (has_torsion(c.model))
        expect_close(g.mu_torsion[i],
                     valued.difference(p, h, [&](GraspProblem& q, double d) { q.contacts[i].mu_torsion += d; }),
                     "mu_torsion" + of);
    }
    ASSERT_EQ(g.wrench.size(), 6);
    for (int a = 0; a < 6; ++a)
      expect_close(g.wrench[a], valued.difference(p, h, [&](GraspProblem& q, double d) { q.wrench[a] += d; }),
                   "wrench " + std::to_string(a));
    ASSERT_EQ(g.force_lower.size(), p.wrench_size());
    for (int l = 0; l < p.wrench_size(); ++l) {
      expect_close(g.force_lower[l],
                   valued.difference(p, h, [&](GraspProblem& q, double d) { q.force_bounds->lower[l] += d; }),
                   "lower bound " + std::to_string(l));
      expect_close(g.force_upper[l],
                   valued.difference(p, h, [&](GraspProblem& q, double d) { q.force_bounds->upper[l] += d; }),
                   "upper bound " + std::to_string(l));
    }
    EXPECT_GT(compared, 50) << name;
    EXPECT_GT(nonzero, 20) << name;  // (a gradient of zeros would pass the rest)
  }
}

TEST(Gradient, EffortLimitsAgreeWithFiniteDifferences) {
  // Two joints whose efforts tau = J' x + tau_ext the grasp must keep within
  // limits (joint 0 unlimited below: its entry NaN); under max_margin and
  // min_max_force the limits press, and their derivatives are the rows'
  // multipliers.
  std::mt19937 rng(29);
  std::normal_distribution<double> N(0, 1);
  const double inf = std::numeric_limits<double>::infinity();
  for (const Valued& valued : {Valued{Analysis::optimize, Objective{ObjectiveType::max_margin, {1, 1, 1, 1}}},
                               Valued{Analysis::feasibility, std::nullopt}}) {
    GraspProblem p;
    GraspResult r;
    AnalysisOptions o;
    o.gradient = true;
    int pressing = 0;
    for (int attempt = 0; attempt < 30 && !pressing; ++attempt) {
      p = random_grasp(rng, std::vector<ContactModel>(4, ContactModel::point_friction));
      for (int a = 0; a < 6; ++a) p.wrench[a] = 0.4 * N(rng);
      Hand h;
      h.jacobian = MatX::Zero(12, 2);
      for (int l = 0; l < 12; ++l)
        for (int j = 0; j < 2; ++j) h.jacobian(l, j) = 0.1 * N(rng);
      h.tau_min = Eigen::Vector2d(-inf, -0.3);
      h.tau_max = Eigen::Vector2d(0.2, 0.25);
      h.tau_ext = Eigen::Vector2d(0.02, -0.01);
      p.hand = h;
      r = valued.run(p, o);
      if (!(r.gradient && r.gradient->differentiable && r.status == solver::Status::optimal)) continue;
      for (const VecX* v : {&r.gradient->tau_min, &r.gradient->tau_max})
        for (Eigen::Index j = 0; j < v->size(); ++j) pressing += std::isfinite((*v)[j]) && std::abs((*v)[j]) > 1e-4;
    }
    ASSERT_GT(pressing, 0);
    const GraspGradient& g = *r.gradient;
    ASSERT_EQ(g.tau_min.size(), 2);
    EXPECT_TRUE(std::isnan(g.tau_min[0]));
    EXPECT_EQ(g.force_lower.size(), 0);  // (no bounds given)
    const double h = 1e-5;
    EXPECT_NEAR(g.tau_min[1], valued.difference(p, h, [](GraspProblem& q, double d) { q.hand->tau_min[1] += d; }),
                1e-5 * std::abs(g.tau_min[1]) + 1e-8);
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(g.tau_max[j], valued.difference(p, h, [j](GraspProblem& q, double d) { q.hand->tau_max[j] += d; }),
                  1e-5 * std::abs(g.tau_max[j]) + 1e-8)
          << j;
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(g.position(1, a),
                  valued.difference(p, h, [a](GraspProblem& q, double d) { q.contacts[1].position[a] += d; }),
                  1e-5 * std::abs(g.position(1, a)) + 1e-8);
  }
}

TEST(Gradient, SpinningTheTangentsChangesNoExactConeValue) {
  // The known zeros: an exact cone does not see its tangent frame, so
  // turning t1, t2 about n leaves the closure margin, the feasibility margin
  // and the optimum unchanged (bounds on the normal components only), and
  // the normal's rows, orthogonal to n, say nothing of such a turn.
  std::mt19937 rng(37);
  std::normal_distribution<double> N(0, 1);
  GraspProblem p = random_grasp(rng, {ContactModel::point_friction, ContactModel::soft_elliptic,
                                      ContactModel::soft_linear, ContactModel::point_friction});
  for (int a = 0; a < 6; ++a) p.wrench[a] = 0.3 * N(rng);
  const int m = p.wrench_size();
  const double inf = std::numeric_limits<double>::infinity();
  p.force_bounds = ForceBounds{VecX::Constant(m, -inf), VecX::Constant(m, inf)};
  for (int i = 0, at = 0; i < 4; at += p.contacts[i].size(), ++i) p.force_bounds->upper[at + 2] = 3;
  for (const Valued& valued : {Valued{Analysis::closure, std::nullopt}, Valued{Analysis::feasibility, std::nullopt},
                               Valued{Analysis::optimize, Objective{ObjectiveType::maxdet_all, {0.3, 0.3, 0.3, 0.3}}}}) {
    const double v = valued.value(p);
    for (size_t i = 0; i < p.contacts.size(); ++i) {
      GraspProblem spun = p;
      Contact& c = spun.contacts[i];
      const Eigen::AngleAxisd turn(0.7, c.frame.n);
      c.frame.t1 = turn * c.frame.t1;
      c.frame.t2 = turn * c.frame.t2;
      EXPECT_NEAR(valued.value(spun), v, 1e-9 * (1 + std::abs(v))) << "contact " << i;
    }
  }
}

TEST(Gradient, ScaledForcesGiveTheProblemsOwnDerivatives) {
  // A wrench of 1e5: the analyses solve in force units of its size and map
  // the answer back, the gradient with it (kappa, kappa / s; analysis.cpp's
  // from_force_units). Against the same grasp at a unit wrench, scaled: the
  // margin and min_normal are homogeneous of degree 1 in (F, bounds).
  std::mt19937 rng(23);
  const GraspProblem unit = [&] {
    GraspProblem p = random_grasp(rng, std::vector<ContactModel>(4, ContactModel::point_friction));
    p.wrench << 0.3, -0.2, 0.5, 0.05, -0.1, 0.02;
    p.force_bounds = ForceBounds{VecX::Constant(12, -3), VecX::Constant(12, 3)};
    return p;
  }();
  const double scale = 1e5;
  GraspProblem big = unit;
  big.wrench *= scale;
  big.force_bounds->lower *= scale;
  big.force_bounds->upper *= scale;
  AnalysisOptions o;
  o.gradient = true;
  for (const Valued& valued : {Valued{Analysis::feasibility, std::nullopt},
                               Valued{Analysis::optimize, Objective{ObjectiveType::min_normal, {1, 1, 1, 1}}}}) {
    const GraspResult a = valued.run(unit, o), b = valued.run(big, o);
    ASSERT_TRUE(a.gradient && b.gradient);
    const GraspGradient &ga = *a.gradient, &gb = *b.gradient;
    const double size = ga.position.cwiseAbs().maxCoeff();
    ASSERT_GT(size, 1e-3);
    EXPECT_LT((gb.position / scale - ga.position).cwiseAbs().maxCoeff(), 1e-6 * size);
    EXPECT_LT((gb.normal / scale - ga.normal).cwiseAbs().maxCoeff(), 1e-6 * size);
    EXPECT_LT((gb.mu / scale - ga.mu).cwiseAbs().maxCoeff(), 1e-6 * size);
    EXPECT_LT((gb.wrench - ga.wrench).cwiseAbs().maxCoeff(), 1e-6 * (1 + ga.wrench.cwiseAbs().maxCoeff()));
    EXPECT_LT((gb.force_upper - ga.force_upper).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Gradient, RigidMotionsOfTheWholeGraspChangeNothing) {
  // The margin does not see where the grasp is or how it is turned: moved
  // by d, the change sum_i g_p,i . d vanishes; turned by w, so does
  // sum_i g_p,i . (w x p_i) + g_n,i . (w x n_i) = w . sum_i (p_i x g_p,i +
  // n_i x g_n,i). Neither holds term by term: only the multipliers of the
  // optimum make them sum to zero.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const GraspProblem p = random_grasp(rng, {ContactModel::point_friction, ContactModel::soft_elliptic,
                                             ContactModel::soft_linear, ContactModel::point_friction});
    AnalysisOptions o;  // (a gradient's solve runs to 1e-12 by itself)
    o.gradient = true;
    const GraspResult r = force_closure(p, o);
    ASSERT_TRUE(r.gradient) << trial;
    const GraspGradient& g = *r.gradient;
    Vec3 shift = Vec3::Zero(), turn = Vec3::Zero();
    double size = 0;
    for (size_t i = 0; i < p.contacts.size(); ++i) {
      const Vec3 gp = g.position.row(i).transpose(), gn = g.normal.row(i).transpose();
      shift += gp;
      turn += p.contacts[i].position.cross(gp) + p.contacts[i].frame.n.cross(gn);
      size = std::max({size, gp.norm(), gn.norm()});
    }
    ASSERT_GT(size, 1e-3) << trial;
    EXPECT_LT(shift.norm(), 1e-6 * size) << trial;
    EXPECT_LT(turn.norm(), 1e-6 * size) << trial;
  }
}

TEST(Gradient, FlaggedNotDifferentiableWhereTheMarginIsNot) {
  // The regular tetrahedron pushing to its centre: at the optimum every
  // cone's slack is at its apex (no tangential force) and the margin,
  // mu n - |t| at t = 0, has a kink: its finite difference in mu_1 is not
  // the Lagrangian's derivative. The flag must say so.
  const GraspProblem p = test_grasps::tetrahedron(0.3);
  AnalysisOptions o;
  o.gradient = true;
  const GraspResult r = force_closure(p, o);
  ASSERT_TRUE(r.gradient);
  EXPECT_FALSE(r.gradient->differentiable);
  const double numeric = difference(p, 1e-6, [](GraspProblem& q, double h) { q.contacts[0].mu += h; });
  EXPECT_GT(std::abs(numeric - r.gradient->mu[0]), 1e-3);  // (what the flag warns of)
}

TEST(Gradient, RefusedWhereTheMarginDependsOnMoreThanTheContacts) {
  GraspProblem p;
  std::mt19937 rng(3);
  p = random_grasp(rng, std::vector<ContactModel>(4, ContactModel::point_friction));
  AnalysisOptions o;
  o.gradient = true;
  GraspProblem linear = p;
  linear.linearize = 8;
  EXPECT_THROW(force_closure(linear, o), ProblemError);
  GraspProblem based = p;
  based.internal_basis = MatX::Identity(12, 6);
  EXPECT_THROW(force_closure(based, o), ProblemError);
  EXPECT_THROW(force_feasibility(linear, o), ProblemError);
  EXPECT_THROW(force_optimization(based, Objective{ObjectiveType::min_normal, {1, 1, 1, 1}}, o), ProblemError);
  EXPECT_FALSE(force_closure(p).gradient);  // (only where asked for)
}

TEST(Gradient, BlockwiseRankTestsAgreeWithDenseOnes) {
  // Faces of the shape an optimum has: groups of a few variables (a
  // contact's), rows over one group and the shared margin t (and a shared
  // bound variable), and dense equality rows. Some groups get too few rows,
  // some rows repeat scaled (dependent multipliers): the blockwise tests
  // must say what one dense pivoted QR of the whole says, either way.
  std::mt19937 rng(31);
  std::normal_distribution<double> N(0, 1);
  std::uniform_int_distribution<int> coin(0, 9);
  int cases = 0, primal_true = 0, primal_false = 0, dual_true = 0, dual_false = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int groups = 2 + trial % 40, size = 3 + trial % 2;
    const bool bound_variable = trial % 3 == 0;
    const int n = groups * size + 1 + (bound_variable ? 1 : 0), t = groups * size;
    std::vector<detail::SparseVector> rows;
    for (int g = 0; g < groups; ++g) {
      // (some groups short of rows, some with more than their variables;
      // every other trial none with more, and no copies)
      const bool sparse = trial % 2 == 1;
      const int draw = coin(rng), count = draw < 2 ? 1 : draw < 6 || sparse ? size - 1 : size + draw % 2;
      for (int r = 0; r < count; ++r) {
        detail::SparseVector v;
        for (int a = 0; a < size; ++a) {
          v.index.push_back(g * size + a);
          v.value.push_back(N(rng));
        }
        if (coin(rng) < 7) v.index.push_back(t), v.value.push_back(-1.0);
        if (bound_variable && coin(rng) < 3) v.index.push_back(t + 1), v.value.push_back(1.0);
        rows.push_back(v);
        if (!sparse && coin(rng) == 0) {  // a scaled copy: dependent
          detail::SparseVector copy = v;
          for (double& x : copy.value) x *= 2.5;
          rows.push_back(copy);
        }
      }
    }
    MatX A = MatX::Zero(6 + trial % 2, n);
    A.leftCols(t) = MatX::Random(A.rows(), t);
    std::vector<int> shared{t};
    if (bound_variable) shared.push_back(t + 1);
    const bool primal = detail::full_column_rank(A, rows, n, shared);
    const bool dual = detail::independent_columns(A, rows, n, shared);
    EXPECT_EQ(primal, detail::full_column_rank_dense(A, rows, n)) << "trial " << trial;
    EXPECT_EQ(dual, detail::independent_columns_dense(A, rows, n)) << "trial " << trial;
    ++cases;
    (primal ? primal_true : primal_false)++;
    (dual ? dual_true : dual_false)++;
  }
  EXPECT_EQ(cases, 300);
  // (both answers, many times each: a test that always said one would pass the rest)
  EXPECT_GT(primal_true, 20);
  EXPECT_GT(primal_false, 20);
  EXPECT_GT(dual_true, 20);
  EXPECT_GT(dual_false, 20);
}

TEST(Gradient, NoneWhereTheValueIsNot) {
  // An infeasible min_max_force by the barrier method: its feasibility phase
  // answers "no" (with its certificate) and the objective is null, so there
  // is no value to differentiate and no gradient, though that phase's
  // margin had one (an attack's find).
  const GraspProblem p = parse_problem(R"json({"contacts": [{"model": "soft_linear", "position": [-0.010455794185574482, -0.27969741497337425, -0.7746209585945116], "normal": [0.28210243105700167, 0.4588448841586368, 0.8425435244978011], "tangent": [0.5818564147193392, 0.6164312892076856, -0.5305238715983541], "mu": 0.5237116386196253, "mu_torsion": 0.3302844687468985}, {"model": "frictionless", "position": [0.44873453818687914, 0.7533936664314557, 0.5323388009219335], "normal": [-0.4649302961255709, -0.6802919096561396, -0.5666063337106212], "tangent": [-0.3814609257281112, -0.4236078770408263, 0.821610569948815]}, {"model": "soft_elliptic", "position": [-0.013554552212621224, 0.29349615809842644, -0.884721059732488], "normal": [-0.34942451531608004, -0.3106855316500239, 0.8839553204316747], "tangent": [-0.8432004635934546, -0.3070998406066911, -0.4412512505309512], "mu": 0.9487537273794172, "mu_torsion": 0.2533274013468676}, {"model": "frictionless", "position": [0.5561535501295274, -0.531491885208547, -0.19688854837002345], "normal": [-0.4084913424022245, 0.81145003177307, 0.4179517545338367], "tangent": [-0.8809702244706934, -0.2307043836079823, -0.4131185677019577]}], "wrench": [-0.37284352531497245, -0.36267961442772945, -0.29615950653418005, -0.2725092013551956, -0.5396318553669648, 0.3818316458034426], "force_bounds": {"lower": [-6.40539548708454, -17.503240637771075, -15.36401027702232, -8.31985053394144, -8.414865182249946, -18.35875140774986, -5.796795763692151, -2.801182358209715, -12.164731662044126, -11.78029463865598], "upper": [12.902200430021692, 7.798229106455214, 10.027786159012503, 15.616867701164809, 6.2726689519830945, 9.021312594108213, 19.253663066776934, 19.744054756619835, 5.698070523420512, 19.031669666725893]}})json");
  AnalysisOptions o;
  o.gradient = true;
  o.settings = solver::Settings{};
  o.settings->method = solver::Method::barrier;
  const GraspResult r = force_optimization(p, Objective{ObjectiveType::min_max_force,
                                                        std::vector<double>(p.contacts.size(), 1.0)}, o);
  ASSERT_EQ(r.feasible, false);
  EXPECT_FALSE(r.objective.has_value());
  EXPECT_FALSE(r.gradient.has_value());
  GraspSolver solver(Analysis::optimize, Objective{ObjectiveType::min_max_force,
                                                   std::vector<double>(p.contacts.size(), 1.0)}, o);
  EXPECT_FALSE(solver.solve(p).gradient.has_value());
}

namespace {

/// The force x* an analysis answers, solved tightly.
VecX force_of(const Valued& valued, const GraspProblem& p) {
  const GraspResult r = valued.run(p, tight());
  if (!r.x || r.status != solver::Status::optimal) throw std::runtime_error("no force");
  return *r.x;
}

}  // namespace

TEST(Sensitivity, ForceJacobianAgreesWithFiniteDifferences) {
  // x*'s derivatives in every datum against central differences of x*
  // itself: a margin's maximizer, the linear objectives' optima (on a face
  // of the cones), maxdet's (inside them) and min_max_force's. A margin's
  // x* is pinned in some directions only by the cones' curvature, where a
  // solve to 1e-13 fixes it to about 1e-9: steps of 3e-4 resolve 1e-5 of
  // the entries (which are of order 0.01 to 5). The exact identity below
  // holds them to 1e-6.
  const std::vector<std::pair<Valued, const char*>> cases = {
      {{Analysis::closure, std::nullopt}, "closure"},
      {{Analysis::feasibility, std::nullopt}, "feasibility"},
      {{Analysis::optimize, Objective{ObjectiveType::min_normal, {1.0, 2.0, 0.5, 1.5}}}, "min_normal"},
      {{Analysis::optimize, Objective{ObjectiveType::maxdet_all, {0.3, 0.2, 0.4, 0.3}}}, "maxdet_all"},
      {{Analysis::optimize, Objective{ObjectiveType::min_max_force, {1.0, 1.0, 1.0, 1.0}}}, "min_max_force"},
      {{Analysis::optimize, Objective{ObjectiveType::max_margin, {1.0, 1.0, 1.0, 1.0}}}, "max_margin"},
  };
  std::mt19937 rng(41);
  std::normal_distribution<double> N(0, 1);
  const double h = 3e-4;
  for (const auto& [valued, name] : cases) {
    GraspProblem p;
    GraspResult r;
    AnalysisOptions o;
    o.force_jacobian = true;  // (implies the gradient)
    for (int attempt = 0; attempt < 20; ++attempt) {
      p = random_grasp(rng, {ContactModel::point_friction, ContactModel::soft_elliptic, ContactModel::point_friction,
                             ContactModel::soft_linear});
      for (int a = 0; a < 6; ++a) p.wrench[a] = 0.4 * N(rng);
      const int m = p.wrench_size();
      if (valued.analysis != Analysis::closure)
        p.force_bounds = ForceBounds{VecX::Constant(m, -1.5), VecX::Constant(m, 2.0)};
      r = valued.run(p, o);
      if (r.gradient && r.status == solver::Status::optimal && !r.force_jacobian.empty() &&
          r.force_jacobian[0].differentiable)
        break;
    }
    const int m = p.wrench_size();
    ASSERT_EQ(static_cast<int>(r.force_jacobian.size()), m) << name;
    ASSERT_TRUE(r.force_jacobian[0].differentiable) << name;
    EXPECT_TRUE(r.gradient->differentiable) << name;
    EXPECT_TRUE(r.tau_jacobian.empty());  // (no hand)
    int compared = 0, nonzero = 0;
    // Every component of x*'s derivative in one datum, against the change.
    const auto expect_column = [&](const std::function<double(const GraspGradient&)>& entry, const auto& change,
                                   const std::string& what) {
      GraspProblem up = p, down = p;
      change(up, h);
      change(down, -h);
      const VecX numeric = (force_of(valued, up) - force_of(valued, down)) / (2 * h);
      for (int i = 0; i < m; ++i) {
        EXPECT_NEAR(entry(r.force_jacobian[i]), numeric[i], 1e-4 * std::abs(numeric[i]) + 1e-5)
            << name << ": x_" << i << " in " << what;
        ++compared;
        nonzero += std::abs(numeric[i]) > 1e-4;
      }
    };
    for (size_t c = 0; c < p.contacts.size(); ++c) {
      const std::string of = " of contact " + std::to_string(c);
      for (int a = 0; a < 3; ++a)
        expect_column([&](const GraspGradient& g) { return g.position(c, a); },
                      [&](GraspProblem& q, double d) { q.contacts[c].position[a] += d; }, "position" + of);
      const Vec3 t = p.contacts[c].frame.t1;
      expect_column([&](const GraspGradient& g) { return g.normal.row(c).dot(t); },
                    [&](GraspProblem& q, double d) { turn_frame(q.contacts[c], t, d); }, "normal" + of);
      expect_column([&](const GraspGradient& g) { return g.mu[c]; },
                    [&](GraspProblem& q, double d) { q.contacts[c].mu += d; }, "mu" + of);
      if (has_torsion(p.contacts[c].model))
        expect_column([&](const GraspGradient& g) { return g.mu_torsion[c]; },
                      [&](GraspProblem& q, double d) { q.contacts[c].mu_torsion += d; }, "mu_torsion" + of);
    }
    if (valued.analysis != Analysis::closure) {
      for (int a = 0; a < 6; ++a)
        expect_column([&](const GraspGradient& g) { return g.wrench[a]; },
                      [&](GraspProblem& q, double d) { q.wrench[a] += d; }, "wrench " + std::to_string(a));
      for (int l = 0; l < m; l += 3)
        expect_column([&](const GraspGradient& g) { return g.force_upper[l]; },
                      [&](GraspProblem& q, double d) { q.force_bounds->upper[l] += d; }, "upper " + std::to_string(l));
    }
    EXPECT_GT(nonzero, 40) << name;  // (a Jacobian of zeros would pass the rest)
    EXPECT_GT(compared, 200) << name;
  }
}

TEST(Sensitivity, MinNormalsCotangentGivesTheObjectivesGradient) {
  // min_normal's optimum is c'x* with c (the weights on the normal
  // components) no datum: d(c'x*) is the value's gradient, which the
  // multipliers give by another route; and a cotangent's product is that
  // combination of the Jacobian's rows.
  std::mt19937 rng(43);
  std::normal_distribution<double> N(0, 1);
  const std::vector<double> weights = {1.0, 2.0, 0.5, 1.5};
  const Valued valued{Analysis::optimize, Objective{ObjectiveType::min_normal, weights}};
  GraspProblem p;
  GraspResult r;
  VecX c;
  for (int attempt = 0; attempt < 20; ++attempt) {
    p = random_grasp(rng, {ContactModel::soft_elliptic, ContactModel::point_friction, ContactModel::soft_linear,
                           ContactModel::point_friction});
    for (int a = 0; a < 6; ++a) p.wrench[a] = 0.4 * N(rng);
    c = VecX::Zero(p.wrench_size());
    int at = 0;
    for (size_t i = 0; i < p.contacts.size(); ++i) {
      c[at + normal_index(p.contacts[i].model)] = weights[i];
      at += p.contacts[i].size();
    }
    AnalysisOptions o;
    o.force_cotangent = c;
    o.force_jacobian = true;
    r = valued.run(p, o);
    if (r.force_vjp && r.force_vjp->differentiable && r.status == solver::Status::optimal) break;
  }
  ASSERT_TRUE(r.force_vjp && r.force_vjp->differentiable && r.gradient);
  const GraspGradient &v = *r.force_vjp, &g = *r.gradient;
  const double scale = g.position.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-3);
  const auto close = [&](const MatX& a, const MatX& b, const char* what) {
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-6 * scale) << what << "\n" << a << "\n" << b;
  };
  close(v.position, g.position, "position");
  close(v.normal, g.normal, "normal");
  close(v.mu, g.mu, "mu");
  close(v.wrench, g.wrench, "wrench");
  for (int i = 0; i < 4; ++i)
    if (has_torsion(p.contacts[i].model)) EXPECT_NEAR(v.mu_torsion[i], g.mu_torsion[i], 1e-6 * scale);
  MatX combined = MatX::Zero(4, 3);
  for (int i = 0; i < p.wrench_size(); ++i) combined += c[i] * r.force_jacobian[i].position;
  close(combined, v.position, "the Jacobian's rows combined");
}

TEST(Sensitivity, RefusedWhereItCannotBeGiven) {
  GraspProblem p = test_grasps::tetrahedron(0.5);
  AnalysisOptions o;
  o.force_cotangent = VecX::Ones(3);
  try {
    force_feasibility(p, o);
    FAIL() << "a cotangent of 3 numbers for 12 force components";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "force_cotangent");
  }
  o.force_cotangent.reset();
  o.tau_cotangent = VecX::Ones(2);
  try {
    force_feasibility(p, o);
    FAIL() << "a cotangent of tau without a hand";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "tau_cotangent");
  }
}
