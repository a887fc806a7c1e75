// The closure margin's gradient (GraspGradient): against central finite
// differences of the margin itself on random grasps of every contact model,
// and against the identities that rigid motions of the whole grasp give.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "grasplmi/analysis.hpp"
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
    AnalysisOptions o = tight();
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
  EXPECT_FALSE(force_closure(p).gradient);  // (only where asked for)
}
