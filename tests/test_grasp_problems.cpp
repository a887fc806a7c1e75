// The paper's three problems end to end: section V's example and its
// verdicts, the relations section V.C reports between the objectives, and
// every solution checked by independent means (equilibrium, cones, bounds,
// the same problem in SDP form and in CSDP).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "csdp_reference.hpp"
#include "example_files.hpp"
#include "grasplmi/analysis.hpp"
#include "grasplmi/batch.hpp"
#include "grasplmi/check.hpp"
#include "test_grasps.hpp"

using namespace grasplmi;

namespace {
using example_files::load;

Objective objective(ObjectiveType t, double d) { return Objective{t, std::vector<double>(4, d)}; }

/// Independent feasibility checks of a contact force: cones by the spec's
/// formulas, bounds, and the equilibrium residual.
void expect_admissible(const GraspProblem& p, const VecX& x, double residual_tol) {
  const auto off = wrench_offsets(p.contacts);
  for (size_t i = 0; i < p.contacts.size(); ++i)
    EXPECT_TRUE(FrictionCone(p.contacts[i]).contains(x.segment(off[i], p.contacts[i].size()), 1e-7)) << "contact " << i;
  if (p.force_bounds) {
    EXPECT_GE((x - p.force_bounds->lower).minCoeff(), -1e-7);
    EXPECT_GE((p.force_bounds->upper - x).minCoeff(), -1e-7);
  }
  EXPECT_LT((grasp_map(p.contacts) * x - p.wrench).cwiseAbs().maxCoeff(), residual_tol);
}

/// The same conic problem with every arrow block written as a dense LMI.
solver::Problem as_sdp(const solver::Problem& in) {
  solver::Problem out = in;
  for (auto& b : out.blocks) {
    if (b.kind != solver::ConeKind::arrow) continue;
    const int q = b.size;
    solver::Block d = b;
    d.kind = solver::ConeKind::semidefinite;
    d.coef = MatX(q * q, b.vars.size());
    for (size_t a = 0; a < b.vars.size(); ++a) {
      MatX M = csdp_reference::block_matrix(b, static_cast<int>(a));
      d.coef.col(a) = Eigen::Map<VecX>(M.data(), q * q);
    }
    MatX M0 = csdp_reference::block_matrix(b, -1);
    d.offset = Eigen::Map<VecX>(M0.data(), q * q);
    b = d;
  }
  return out;
}

/// A contact on the unit ball at spherical coordinates (u, v).
Contact ball_contact(ContactModel model, double u, double v, double mu, double mu_torsion) {
  Contact c;
  c.model = model;
  const SpherePoint s = sphere_contact(1.0, u, v);
  c.position = s.position;
  c.frame = s.frame;
  c.mu = mu;
  c.mu_torsion = mu_torsion;
  return c;
}

double sum_normals(const GraspResult& r) {
  double s = 0;
  for (const auto& c : r.contacts) s += c.normal;
  return s;
}
}  // namespace

TEST(PaperExample, FeasibilityVerdictsAndMargins) {
  const GraspProblem first_out = load("paper_ball.json");
  const GraspResult yes = force_feasibility(first_out);
  EXPECT_EQ(yes.status, solver::Status::optimal);
  EXPECT_EQ(yes.feasible, true);
  ASSERT_TRUE(yes.margin.has_value());
  EXPECT_NEAR(*yes.margin, 2.0921406, 2e-6);
  expect_admissible(first_out, yes.x.value(), 1e-3);  // the printed 4-digit basis leaves ~1e-4
  EXPECT_GT(yes.equilibrium_residual, 1e-6);
  EXPECT_LT(yes.duality_gap, 1e-8);

  const GraspProblem last_out = load("paper_ball_last_not_admissible.json");
  const GraspResult no = force_feasibility(last_out);
  EXPECT_EQ(no.feasible, false);
  EXPECT_EQ(no.status, solver::Status::infeasible);
  ASSERT_TRUE(no.margin.has_value());
  EXPECT_NEAR(*no.margin, -2.2038664, 2e-6);
  ASSERT_TRUE(no.certificate.has_value());
  EXPECT_GT(no.certificate->value, 0);
}

TEST(PaperExample, InfeasibilityCertificateHoldsIndependently) {
  // Farkas in the paper's variables z (x = x0 + V z): duals s_j of every
  // block (cones and bounds) with sum_j M_j' s_j = 0 and -sum_j g_j' s_j > 0
  // rule out every z; checked here from the conic form without the solver.
  const GraspProblem p = load("paper_ball_last_not_admissible.json");
  const GraspResult r = force_feasibility(p);
  const ConicForm form = conic_form(p, Analysis::feasibility);
  ASSERT_TRUE(r.certificate.has_value());
  const auto& blocks = form.problem.blocks;
  VecX stationarity = VecX::Zero(form.problem.num_variables);
  double value = 0;
  size_t limit = 0;
  std::vector<size_t> piece_at(p.contacts.size(), 0);
  int contact = 0;
  size_t cone_blocks = 0;
  for (const auto& c : p.contacts) cone_blocks += FrictionCone(c).pieces().size();
  for (size_t j = 0; j < blocks.size(); ++j) {
    VecX s;
    if (j < cone_blocks) {
      while (piece_at[contact] >= static_cast<size_t>(r.certificate->cone_duals[contact].size())) ++contact;
      s = r.certificate->cone_duals[contact].segment(piece_at[contact], blocks[j].offset.size());
      piece_at[contact] += blocks[j].offset.size();
    } else {
      s = VecX::Constant(1, r.certificate->limit_duals[limit++]);
    }
    if (s.size() == 1) EXPECT_GE(s[0], -1e-12);
    else EXPECT_GE(s[0] - s.tail(s.size() - 1).norm(), -1e-12);
    for (size_t a = 0; a < blocks[j].vars.size(); ++a) stationarity[blocks[j].vars[a]] += blocks[j].coef.col(a).dot(s);
    value -= blocks[j].offset.dot(s);
  }
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(value, 1e-3);
  EXPECT_NEAR(value, r.certificate->value, 1e-9);
}

TEST(PaperExample, ForceClosureAndItsMargin) {
  const GraspResult r = force_closure(load("paper_ball_closure.json"));
  EXPECT_EQ(r.rank, 6);
  EXPECT_EQ(r.force_closure, true);
  ASSERT_TRUE(r.margin.has_value());
  EXPECT_NEAR(*r.margin, 0.100420, 2e-6);
  EXPECT_LT(r.equilibrium_residual, 1e-9);
  EXPECT_NEAR(sum_normals(r), 1.0, 1e-9);
  for (const auto& c : r.contacts) EXPECT_GE(c.cone_margin, *r.margin - 1e-7);
}

TEST(ForceClosure, NoClosureCarriesAnUnreachableWrench) {
  GraspProblem p;
  auto add = [&](Vec3 pos, Vec3 n) {
    Contact c;
    c.model = ContactModel::point_friction;
    c.position = pos;
    c.frame = frame_from_normal(n);
    c.mu = 0.3;
    p.contacts.push_back(c);
  };
  // Antipodal pair: rank 5; the certificate is the missing torsion.
  add(Vec3(1, 0, 0), Vec3(-1, 0, 0));
  add(Vec3(-1, 0, 0), Vec3(1, 0, 0));
  GraspResult r = force_closure(p);
  EXPECT_EQ(r.rank, 5);
  EXPECT_EQ(r.force_closure, false);
  ASSERT_TRUE(r.certificate && r.certificate->wrench);
  EXPECT_NEAR(std::abs((*r.certificate->wrench)[3]), 1.0, 1e-9);

  // Four fingers all pushing up from below a plate: rank 6, but no internal
  // force; no cone force x reaches the certificate wrench u (u' G x <= 0).
  p.contacts.clear();
  add(Vec3(1, 0, 0), Vec3(0, 0, 1));
  add(Vec3(0, 1, 0), Vec3(0, 0, 1));
  add(Vec3(-1, 0, 0.2), Vec3(0, 0, 1));
  add(Vec3(0, -1, 0.1), Vec3(0, 0, 1));
  r = force_closure(p);
  EXPECT_EQ(r.rank, 6);
  EXPECT_EQ(r.force_closure, false);
  ASSERT_TRUE(r.certificate && r.certificate->wrench);
  const Vec6 u = *r.certificate->wrench;
  EXPECT_NEAR(u.norm(), 1.0, 1e-9);
  const MatX G = grasp_map(p.contacts);
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 2000; ++trial) {
    VecX x(12);
    for (int i = 0; i < 4; ++i) {
      const double n = std::abs(g(rng));
      const double ang = g(rng), rad = 0.3 * n * std::abs(std::tanh(g(rng)));
      x.segment(3 * i, 3) << rad * std::cos(ang), rad * std::sin(ang), n;
    }
    EXPECT_LE(u.dot(G * x), 1e-9 * (1 + x.norm()));
  }
}

TEST(ForceClosure, ThinConesCloseWhereTheirInternalForceIsStrictlyInside) {
  // Four point contacts at a regular tetrahedron's vertices, pushing to the
  // centre: equal normal forces are internal, with no tangential part, so
  // the margin is mu n = mu / 4 > 0 however small mu is, and the grasp is
  // force closure. With mu = 1e-9 that margin (2.5e-10) is below the
  // solver's absolute accuracy; the verdict must still be yes, the margin
  // mu / 4, and the product's own check must pass (a "no" carried a
  // certificate that the check refuted).
  for (double mu : {1e-9, 1e-6, 0.3}) {
    const GraspProblem p = test_grasps::tetrahedron(mu);
    const GraspResult r = force_closure(p);
    EXPECT_EQ(r.rank, 6) << mu;
    EXPECT_EQ(r.force_closure, true) << mu;
    ASSERT_TRUE(r.margin) << mu;
    // (the margin x attains: within the solve's accuracy of the optimum, far
    // finer than the margin itself)
    EXPECT_NEAR(*r.margin, mu / 4, 1e-7 * mu + 1e-15) << mu;
    EXPECT_EQ(check_result(p, r), std::vector<std::string>{}) << mu;
  }
}

TEST(ForceClosure, InternalBasisWithoutClosureCertificate) {
  // The paper's grasp with one printed internal direction only: the wrench
  // certificate must be orthogonal to everything G V can produce.
  GraspProblem p = load("paper_ball_closure.json");
  MatX V(9, 1);
  V << 0.1866, 0.6042, 0.1183, -0.2781, -0.5772, 0.2051, 0.2368, 0.2781, -0.0128;  // the first printed vector
  p.internal_basis = V;
  const GraspResult r = force_closure(p);
  EXPECT_EQ(r.force_closure, false);  // no multiple of it is strictly inside every cone
  ASSERT_TRUE(r.margin.has_value());
  EXPECT_LT(*r.margin, 0);
  ASSERT_TRUE(r.certificate && r.certificate->wrench);
  const Vec6 u = *r.certificate->wrench;
  EXPECT_NEAR(u.norm(), 1.0, 1e-12);
  EXPECT_LT((u.transpose() * grasp_map(p.contacts) * V).norm(), 1e-12);
}

TEST(PaperExample, ObjectivesBehaveAsSectionVCReports) {
  const GraspProblem p = load("paper_ball.json");
  const GraspResult d10 = force_optimization(p, objective(ObjectiveType::maxdet_cones, 10));
  const GraspResult d06 = force_optimization(p, objective(ObjectiveType::maxdet_cones, 0.6));
  const GraspResult d001 = force_optimization(p, objective(ObjectiveType::maxdet_cones, 0.01));
  const GraspResult m2 = force_optimization(p, objective(ObjectiveType::maxdet_all, 0.01));
  for (const GraspResult* r : {&d10, &d06, &d001, &m2}) {
    EXPECT_EQ(r->status, solver::Status::optimal);
    expect_admissible(p, r->x.value(), 1e-3);
    EXPECT_LT(r->duality_gap.value(), 1e-9 * (1 + std::abs(r->objective.value())));
  }
  // Larger weights give smaller normal forces.
  EXPECT_LT(sum_normals(d10), sum_normals(d06));
  EXPECT_LT(sum_normals(d06), sum_normals(d001));
  // d = 10 lies nearest the friction-cone boundaries (contacts 3 and 4).
  for (int i : {2, 3}) {
    EXPECT_LT(d10.contacts[i].cone_margin, d06.contacts[i].cone_margin);
    EXPECT_LT(d06.contacts[i].cone_margin, d001.contacts[i].cone_margin);
  }
  // maxdet1 at d = 0.01 drives a normal force to its bound 10, maxdet2 keeps
  // every component off its bounds.
  double max_normal = 0;
  for (const auto& c : d001.contacts) max_normal = std::max(max_normal, c.normal);
  EXPECT_GT(max_normal, 10 - 1e-4);
  EXPECT_LT(m2.x.value().cwiseAbs().maxCoeff(), 10 - 0.5);
}

TEST(GraspProblems, SocpAndSdpFormsAgreeOnEveryObjective) {
  // The same analyses with each arrow block as a dense LMI block, and the
  // linear objectives against CSDP.
  for (const char* file : {"paper_ball.json"}) {
    GraspProblem base = load(file);
    for (bool x_space : {false, true}) {
      GraspProblem p = base;
      if (x_space) p.internal_basis.reset();
      for (auto t : {ObjectiveType::min_normal, ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all,
                     ObjectiveType::min_max_force, ObjectiveType::max_margin}) {
        const ConicForm form = conic_form(p, Analysis::optimize, objective(t, 0.6));
        solver::Settings s;
        s.margin_only = form.margin_only;
        const solver::Result soc = solver::solve(form.problem, s);
        const solver::Result sdp = solver::solve(as_sdp(form.problem), s);
        ASSERT_EQ(soc.info.status, solver::Status::optimal) << to_string(t);
        ASSERT_EQ(sdp.info.status, solver::Status::optimal) << to_string(t);
        EXPECT_NEAR(soc.info.primal_objective, sdp.info.primal_objective, 1e-7 * (1 + std::abs(soc.info.primal_objective)))
            << to_string(t) << (x_space ? " x-space" : " z-space");
        // Each dual bound is a true bound on the other form's optimum, to
        // the default accuracy (1e-9 relative: the other's primal point may
        // be that far outside its cones).
        EXPECT_LE(soc.info.primal_objective - soc.info.gap,
                  sdp.info.primal_objective + 1e-9 * (1 + std::abs(sdp.info.primal_objective)))
            << to_string(t) << (x_space ? " x-space" : " z-space");
        if (!x_space && !form.margin_only &&
            (t == ObjectiveType::min_normal || t == ObjectiveType::min_max_force)) {
          const auto ref = csdp_reference::solve(form.problem);
          EXPECT_NEAR(soc.info.primal_objective, ref.dual, 1e-6 * (1 + std::abs(ref.dual))) << to_string(t);
        }
        expect_admissible(p, form.force(soc.y), x_space ? 1e-8 : 1e-3);
      }
    }
  }
}

TEST(GraspProblems, HandEffortLimitsAndExternalLoad) {
  // One finger joint that moves contacts 3's normal: its effort bounds the force.
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  Hand h;
  h.jacobian = MatX::Zero(9, 1);
  h.jacobian(4, 0) = 0.05;  // contact 3's normal component
  h.tau_min = VecX::Constant(1, -std::numeric_limits<double>::infinity());
  h.tau_max = VecX::Constant(1, 0.2);
  h.tau_ext = VecX::Constant(1, 0.05);
  p.hand = h;
  const GraspResult r = force_optimization(p, objective(ObjectiveType::maxdet_all, 0.01));
  ASSERT_EQ(r.status, solver::Status::optimal);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR((*r.tau)[0], 0.05 * r.x.value()[4] + 0.05, 1e-12);
  EXPECT_LT((*r.tau)[0], 0.2);
  EXPECT_LT(r.x.value()[4], (0.2 - 0.05) / 0.05);
  expect_admissible(p, r.x.value(), 1e-8);
  // A limit the grasp cannot meet: infeasible, with a certificate.
  p.hand->tau_max[0] = 0.05 + 0.05 * 0.5;  // contact 3 normal force <= 0.5
  const GraspResult f = force_feasibility(p);
  EXPECT_EQ(f.feasible, false);
  EXPECT_TRUE(f.certificate.has_value());
}

TEST(GraspProblems, SequenceWarmStartsMatchColdSolves) {
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  const Objective obj = objective(ObjectiveType::maxdet_all, 0.01);
  GraspSequence seq(p, obj);
  for (int step = 0; step < 5; ++step) {
    GraspProblem q = p;
    const double a = 0.02 * step;
    q.wrench[0] += a;
    q.wrench[5] -= a;
    const GraspResult warm = seq.solve(q);
    const GraspResult cold = force_optimization(q, obj);
    ASSERT_EQ(warm.status, solver::Status::optimal);
    EXPECT_NEAR(warm.objective.value(), cold.objective.value(), 1e-8 * (1 + std::abs(cold.objective.value())));
    EXPECT_LT((warm.x.value() - cold.x.value()).norm(), 1e-5);
    if (step > 0) EXPECT_LT(warm.iterations, cold.iterations);
  }
}

TEST(GraspProblems, SequenceRefusesAnotherShapeAndGoesOn) {
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  const Objective obj = objective(ObjectiveType::min_normal, 1.0);
  GraspSequence seq(p, obj);
  const double first = seq.solve(p).objective.value();
  GraspProblem fewer = p;
  fewer.contacts.pop_back();
  fewer.force_bounds.reset();
  EXPECT_THROW(seq.solve(fewer), ProblemError);
  GraspProblem other_model = p;
  other_model.contacts[3].model = ContactModel::soft_elliptic;
  other_model.contacts[3].mu_torsion = 0.5;
  other_model.force_bounds.reset();
  EXPECT_THROW(seq.solve(other_model), ProblemError);
  const GraspResult& again = seq.solve(p);  // (the refused problems left the sequence as it was)
  ASSERT_EQ(again.status, solver::Status::optimal);
  EXPECT_NEAR(again.objective.value(), first, 1e-8 * (1 + std::abs(first)));
}

TEST(GraspProblems, SequenceAnswersForcesFarFromOneAsSingleCallsDo) {
  // The paper's ball holding 1e5 times its load within 1e6 N bounds: a
  // single call solves it in force units of the load's size (with maxdet's
  // cost ramped up from cold); a sequence must too, at every step, and give
  // the single calls' answers.
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  p.wrench *= 1e5;
  p.force_bounds = ForceBounds{VecX::Constant(p.wrench_size(), -1e6), VecX::Constant(p.wrench_size(), 1e6)};
  for (const ObjectiveType type : {ObjectiveType::maxdet_all, ObjectiveType::min_normal}) {
    const Objective obj = objective(type, 0.01);
    GraspSequence seq(p, obj);
    for (int step = 0; step < 4; ++step) {
      GraspProblem q = p;
      const double a = 0.03 * step;  // (the load turning about z)
      const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
      q.wrench.head<3>() = R * p.wrench.head<3>();
      q.wrench.tail<3>() = R * p.wrench.tail<3>();
      const GraspResult& r = seq.solve(q);
      const GraspResult single = force_optimization(q, obj);
      ASSERT_EQ(single.status, solver::Status::optimal) << step;
      ASSERT_EQ(r.status, solver::Status::optimal) << to_string(type) << " step " << step;
      EXPECT_NEAR(*r.objective, *single.objective, 1e-7 * std::abs(*single.objective)) << step;
      EXPECT_LT((*r.x - *single.x).cwiseAbs().maxCoeff(), 1e-4 * single.x->cwiseAbs().maxCoeff()) << step;
      EXPECT_LT(r.equilibrium_residual.value(), 1e-9 * 1e5 * 10);
    }
  }
}

TEST(GraspProblems, SequenceStartsWarmWhateverTheSettingsSay) {
  // Settings of the user's that leave out warm-start parts: a sequence
  // still starts each step from the last, under the automatic method.
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  AnalysisOptions o;
  o.settings = solver::Settings{};
  o.settings->warm_start = false;
  const Objective obj = objective(ObjectiveType::min_normal, 1.0);
  GraspSequence seq(p, obj, o);
  for (int step = 0; step < 3; ++step) {
    GraspProblem q = p;
    q.wrench[0] += 0.02 * step;
    const GraspResult warm = seq.solve(q);
    const GraspResult cold = force_optimization(q, obj, o);
    ASSERT_EQ(warm.status, solver::Status::optimal) << step;
    EXPECT_NEAR(warm.objective.value(), cold.objective.value(), 1e-7 * (1 + std::abs(cold.objective.value())));
  }
}

TEST(GraspProblems, SequenceAnswersAsASingleOptimizationDoes) {
  // Under max_margin a step whose wrench the bounds cannot hold is a "no"
  // with its certificate, as force_optimization says, not a "yes" at the
  // closest force; every step's answer passes the product's own check.
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  const Objective obj = objective(ObjectiveType::max_margin, 1.0);
  GraspSequence seq(p, obj);
  for (double scale : {1.0, 2.0, 40.0, 1.0}) {
    GraspProblem q = p;
    q.wrench *= scale;
    const GraspResult warm = seq.solve(q);
    const GraspResult cold = force_optimization(q, obj);
    EXPECT_EQ(warm.feasible, cold.feasible) << scale;
    EXPECT_EQ(warm.status, cold.status) << scale;
    EXPECT_EQ(warm.certificate.has_value(), cold.certificate.has_value()) << scale;
    ASSERT_TRUE(warm.margin && cold.margin) << scale;
    EXPECT_NEAR(*warm.margin, *cold.margin, 1e-6 * (1 + std::abs(*cold.margin))) << scale;
    EXPECT_EQ(check_result(q, warm), std::vector<std::string>{}) << scale;
  }
  EXPECT_EQ(force_optimization([&] {
              GraspProblem q = p;
              q.wrench *= 40.0;
              return q;
            }(), obj).feasible,
            false);  // (the case above is a "no")
}

/// A contact of `model` on a sphere of random radius, at a random place,
/// with random coefficients.
Contact random_sphere_contact(std::mt19937& rng, ContactModel model) {
  std::uniform_real_distribution<double> U(0, 1);
  Contact c;
  c.model = model;
  const SpherePoint sp = sphere_contact(0.5 + 1.5 * U(rng), 3 * U(rng) - 1.5, 6.2 * U(rng) - 3.1);
  c.position = sp.position;
  c.frame = sp.frame;
  c.mu = 0.1 + 1.1 * U(rng);
  c.mu_torsion = 0.05 + 0.95 * U(rng);
  return c;
}

/// A grasp of mixed contacts on spheres of random radius: the same
/// structure for every seed (models, bounds), its data random.
GraspProblem mixed_grasp(std::mt19937& rng, bool bounds) {
  std::normal_distribution<double> N;
  GraspProblem p;
  for (ContactModel model : {ContactModel::frictionless, ContactModel::point_friction, ContactModel::soft_elliptic,
                             ContactModel::soft_linear})
    p.contacts.push_back(random_sphere_contact(rng, model));
  for (int j = 0; j < 6; ++j) p.wrench[j] = N(rng);
  const int m = p.wrench_size();
  if (bounds) p.force_bounds = ForceBounds{VecX::Constant(m, -10), VecX::Constant(m, 10)};
  return p;
}

TEST(GraspProblems, GraspSolverAnswersAsTheOneShotCallsAndSetsUpOnce) {
  // Feasible and infeasible grasps alike: one solver set up once per
  // analysis, its answers those of the one-shot calls.
  const Objective min_normal{ObjectiveType::min_normal, std::vector<double>(4, 1.0)};
  const Objective min_max{ObjectiveType::min_max_force, std::vector<double>(4, 1.0)};
  GraspSolver closure(Analysis::closure), feasibility(Analysis::feasibility),
      optimize(Analysis::optimize, min_normal), optimize_max(Analysis::optimize, min_max);
  const auto same = [](const GraspResult& a, const GraspResult& b, const char* what, int trial) {
    EXPECT_EQ(a.status, b.status) << what << " " << trial;
    EXPECT_EQ(a.feasible, b.feasible) << what << " " << trial;
    EXPECT_EQ(a.force_closure, b.force_closure) << what << " " << trial;
    EXPECT_EQ(a.margin.has_value(), b.margin.has_value()) << what << " " << trial;
    if (a.margin && b.margin) EXPECT_NEAR(*a.margin, *b.margin, 1e-8 * (1 + std::abs(*b.margin))) << what << " " << trial;
    EXPECT_EQ(a.objective.has_value(), b.objective.has_value()) << what << " " << trial;
    if (a.objective && b.objective)
      EXPECT_NEAR(*a.objective, *b.objective, 1e-8 * (1 + std::abs(*b.objective))) << what << " " << trial;
    EXPECT_EQ(a.certificate.has_value(), b.certificate.has_value()) << what << " " << trial;
  };
  std::mt19937 rng(7);
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const GraspProblem p = mixed_grasp(rng, true);
    same(closure.solve(p), force_closure(p), "closure", trial);
    same(feasibility.solve(p), force_feasibility(p), "feasibility", trial);
    const GraspResult& o = optimize.solve(p);
    same(o, force_optimization(p, min_normal), "min_normal", trial);
    same(optimize_max.solve(p), force_optimization(p, min_max), "min_max_force", trial);
    (o.feasible == true ? feasible : infeasible) += 1;
  }
  EXPECT_GT(feasible, 3);
  EXPECT_GT(infeasible, 3);
  EXPECT_EQ(closure.setups(), 1);
  EXPECT_EQ(feasibility.setups(), 1);
  EXPECT_EQ(optimize.setups(), 1);
  EXPECT_EQ(optimize_max.setups(), 1);
  // Another structure (no bounds) is set up anew, and answered as well.
  const GraspProblem unbounded = mixed_grasp(rng, false);
  same(optimize.solve(unbounded), force_optimization(unbounded, min_normal), "no bounds", -1);
  EXPECT_EQ(optimize.setups(), 2);
}

TEST(GraspProblems, OneShotCallsAnswerBitwiseAsOnAFreshThread) {
  // The one-shot calls reuse their thread's workspace: whatever came before
  // on the thread (other shapes, other analyses, a trace), each answer is
  // bit for bit the one a thread that never analysed a grasp gives.
  const Objective min_normal{ObjectiveType::min_normal, std::vector<double>(4, 1.0)};
  std::mt19937 rng(11);
  std::vector<GraspProblem> grasps;
  for (int i = 0; i < 6; ++i) grasps.push_back(mixed_grasp(rng, i % 3 != 0));
  grasps.push_back(load("paper_ball.json"));
  const auto analyses = [&](const GraspProblem& p, const AnalysisOptions& o) {
    return std::vector<GraspResult>{force_closure(p, o), force_feasibility(p, o), force_optimization(p, min_normal, o)};
  };
  std::vector<std::vector<GraspResult>> fresh(grasps.size());
  for (size_t i = 0; i < grasps.size(); ++i)
    std::thread([&, i] { fresh[i] = analyses(grasps[i], {}); }).join();
  const auto expect_bitwise = [](const GraspResult& a, const GraspResult& b, size_t i) {
    EXPECT_EQ(a.status, b.status) << i;
    EXPECT_EQ(a.feasible, b.feasible) << i;
    EXPECT_EQ(a.force_closure, b.force_closure) << i;
    EXPECT_EQ(a.margin, b.margin) << i;
    EXPECT_EQ(a.objective, b.objective) << i;
    EXPECT_EQ(a.iterations, b.iterations) << i;
    ASSERT_EQ(a.x.has_value(), b.x.has_value()) << i;
    if (a.x) EXPECT_TRUE(*a.x == *b.x) << i;
  };
  // Backwards, each grasp after a traced analysis of another whose trace
  // analyses a third grasp from inside the solve.
  for (size_t n = grasps.size(); n-- > 0;) {
    AnalysisOptions traced;
    int rows = 0;
    traced.trace = [&](const TraceRow&) {
      if (rows++ == 0) (void)force_closure(grasps[(n + 2) % grasps.size()]);
    };
    (void)force_optimization(grasps[(n + 1) % grasps.size()], min_normal, traced);
    EXPECT_GT(rows, 0);
    const std::vector<GraspResult> again = analyses(grasps[n], {});
    for (size_t a = 0; a < again.size(); ++a) expect_bitwise(again[a], fresh[n][a], n);
  }
}

TEST(GraspProblems, TraceSeesEveryIterate) {
  const GraspProblem p = load("paper_ball.json");
  int rows = 0, phase1 = 0;
  AnalysisOptions o;
  o.trace = [&](const TraceRow& row) {
    ++rows;
    phase1 += row.phase1;
    EXPECT_EQ(row.x.size(), 9);
  };
  const GraspResult r = force_optimization(p, objective(ObjectiveType::maxdet_cones, 0.6), o);
  EXPECT_EQ(rows, r.iterations);
  EXPECT_GT(phase1, 0);
}

TEST(GraspProblems, RandomGraspsVerdictsAgreeAndSolutionsCheckOut) {
  // Random grasps of 2-6 mixed contacts on spheres, random wrenches, with
  // and without bounds: feasibility and optimization must agree on the
  // verdict, every "yes" must hold up independently, every "no" must carry a
  // certificate with a positive value.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N;
  const ContactModel models[] = {ContactModel::frictionless, ContactModel::point_friction,
                                 ContactModel::soft_elliptic, ContactModel::soft_linear};
  int yes = 0, no = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GraspProblem p;
    const int k = 2 + trial % 5;
    for (int i = 0; i < k; ++i) {
      const ContactModel model = models[static_cast<int>(4 * U(rng)) % 4];
      p.contacts.push_back(random_sphere_contact(rng, model));
    }
    for (int j = 0; j < 6; ++j) p.wrench[j] = N(rng);
    const int m = p.wrench_size();
    if (trial % 3 != 0) p.force_bounds = ForceBounds{VecX::Constant(m, -10), VecX::Constant(m, 10)};
    const GraspResult f = force_feasibility(p);
    const GraspResult o = force_optimization(p, Objective{ObjectiveType::min_normal, std::vector<double>(k, 1.0)});
    // Every trial must reach a verdict: a failed solve is a failure here.
    const auto verdict = [](solver::Status s) {
      return s == solver::Status::optimal || s == solver::Status::optimal_inaccurate ||
             s == solver::Status::infeasible || s == solver::Status::unbounded;
    };
    EXPECT_TRUE(verdict(f.status)) << "trial " << trial << ": " << solver::to_string(f.status);
    EXPECT_TRUE(verdict(o.status)) << "trial " << trial << ": " << solver::to_string(o.status);
    EXPECT_EQ(f.feasible, o.feasible) << "trial " << trial;
    if (o.feasible == true && o.status == solver::Status::optimal) {
      ++yes;
      expect_admissible(p, o.x.value(), 1e-7);
      EXPECT_LE(o.duality_gap.value(), 1e-8 * (1 + std::abs(o.objective.value())));
    }
    if (f.feasible == false) {
      ++no;
      ASSERT_TRUE(f.certificate.has_value()) << "trial " << trial;
      EXPECT_GT(f.certificate->value, 0) << "trial " << trial;
    }
  }
  EXPECT_GT(yes, 10);
  EXPECT_GT(no, 10);
}

TEST(GraspProblems, PrimalDualLinearSolversAgree) {
  // The grouped elimination (a group per contact; the margin's t in every
  // block, a group member on small grasps and a global variable on large
  // ones) against the block elimination and the barrier method, on random
  // x-space grasps of 3 to 40 contacts.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  const ContactModel models[] = {ContactModel::point_friction, ContactModel::soft_elliptic, ContactModel::soft_linear};
  int optimal = 0;
  for (int k : {3, 8, 24, 40}) {
    GraspProblem p;
    for (int i = 0; i < k; ++i) {
      const double u = 3 * U(rng) - 1.5, v = 6.2 * U(rng) - 3.1, mu = 0.3 + 0.7 * U(rng);
      p.contacts.push_back(ball_contact(models[i % 3], u, v, mu, 0.1 + 0.5 * U(rng)));
    }
    p.wrench << 0, 0, 0.05 * k, 0, 0, 0;
    const int m = p.wrench_size();
    p.force_bounds = ForceBounds{VecX::Constant(m, -10), VecX::Constant(m, 10)};
    const std::vector<double> d(k, 1.0);
    const std::pair<Analysis, Objective> cases[] = {
        {Analysis::feasibility, Objective{}},
        {Analysis::closure, Objective{}},
        {Analysis::optimize, Objective{ObjectiveType::min_normal, d}},
        {Analysis::optimize, Objective{ObjectiveType::min_max_force, d}},
        {Analysis::optimize, Objective{ObjectiveType::max_margin, d}}};
    for (const auto& [analysis, objective] : cases) {
      SCOPED_TRACE(std::to_string(k) + " contacts, " + std::string(to_string(analysis)) + " " +
                   std::string(to_string(objective.type)));
      const ConicForm form = conic_form(p, analysis, objective);
      auto run = [&](solver::Method method, solver::LinearSolver ls) {
        solver::Settings s;
        s.margin_only = form.margin_only;
        s.method = method;
        s.linear_solver = ls;
        return solver::solve(form.problem, s);
      };
      const auto grouped = run(solver::Method::primal_dual, solver::LinearSolver::grouped);
      const auto eliminated = run(solver::Method::primal_dual, solver::LinearSolver::block_elimination);
      const auto barrier = run(solver::Method::barrier, solver::LinearSolver::automatic);
      EXPECT_EQ(grouped.info.linear_solver, solver::LinearSolver::grouped);
      EXPECT_EQ(eliminated.info.linear_solver, solver::LinearSolver::block_elimination);
      if (std::getenv("GRASPLMI_TEST_VERBOSE"))
        std::fprintf(stderr, "%d %s %s: grouped %s (%d) eliminated %s (%d) barrier %s (%d)\n", k,
                     std::string(to_string(analysis)).c_str(), std::string(to_string(objective.type)).c_str(),
                     std::string(solver::to_string(grouped.info.status)).c_str(), grouped.info.iterations,
                     std::string(solver::to_string(eliminated.info.status)).c_str(), eliminated.info.iterations,
                     std::string(solver::to_string(barrier.info.status)).c_str(), barrier.info.iterations);
      // The same verdict (a small grasp may be unable to hold the load;
      // the barrier method may stop without one there)...
      EXPECT_EQ(grouped.info.status, eliminated.info.status);
      if (barrier.info.status == solver::Status::optimal || barrier.info.status == solver::Status::infeasible)
        EXPECT_EQ(grouped.info.status, barrier.info.status);
      if (grouped.info.status != solver::Status::optimal) continue;
      ++optimal;
      // ... and the same optimum.
      auto value = [&](const solver::Result& r) { return form.margin_only ? r.info.margin : r.info.primal_objective; };
      const double scale = 1 + std::abs(value(eliminated));
      EXPECT_NEAR(value(grouped), value(eliminated), 1e-7 * scale);
      if (barrier.info.status == solver::Status::optimal) EXPECT_NEAR(value(grouped), value(barrier), 1e-7 * scale);
    }
  }
  EXPECT_GE(optimal, 16);
}

TEST(GraspProblems, DenseZFormTakesTheDenseBackEnd) {
  // The paper's form x = G# F + V z of a 12-contact grasp: 30 variables in
  // every block. The automatic choice is the dense back end (wide kernels),
  // and it agrees with the block elimination and the barrier method.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(0, 1);
  GraspProblem p;
  for (int i = 0; i < 12; ++i) {
    Contact c;
    c.model = ContactModel::point_friction;
    const SpherePoint s = sphere_contact(1.0, 3 * U(rng) - 1.5, 6.2 * U(rng) - 3.1);
    c.position = s.position;
    c.frame = s.frame;
    c.mu = 0.5;
    p.contacts.push_back(c);
  }
  p.wrench << 0, 0, 0.3, 0, 0, 0;
  p.force_bounds = ForceBounds{VecX::Constant(36, -10), VecX::Constant(36, 10)};
  p.internal_basis = analyze_grasp_map(grasp_map(p.contacts), true).null_space;
  for (auto t : {ObjectiveType::min_normal, ObjectiveType::min_max_force}) {
    SCOPED_TRACE(std::string(to_string(t)));
    const ConicForm form = conic_form(p, Analysis::optimize, Objective{t, std::vector<double>(12, 1.0)});
    EXPECT_EQ(form.problem.num_variables, 30 + (t == ObjectiveType::min_max_force ? 1 : 0));
    solver::Settings s;
    const auto dense = solver::solve(form.problem, s);
    s.linear_solver = solver::LinearSolver::block_elimination;
    const auto eliminated = solver::solve(form.problem, s);
    s.method = solver::Method::barrier;
    const auto barrier = solver::solve(form.problem, s);
    EXPECT_EQ(dense.info.linear_solver, solver::LinearSolver::dense);
    ASSERT_EQ(dense.info.status, solver::Status::optimal);
    ASSERT_EQ(eliminated.info.status, solver::Status::optimal);
    ASSERT_EQ(barrier.info.status, solver::Status::optimal);
    const double scale = 1 + std::abs(barrier.info.primal_objective);
    EXPECT_NEAR(dense.info.primal_objective, eliminated.info.primal_objective, 1e-7 * scale);
    EXPECT_NEAR(dense.info.primal_objective, barrier.info.primal_objective, 1e-7 * scale);
    expect_admissible(p, form.force(dense.y), 1e-6);
  }
}

// ---------------------------------------------------------------------------
// Contract 1.1, "Answers without exceptions": every yes with its witness,
// nothing printed that was not computed.

namespace {
/// Two fingers pinch a ball of radius 1 along x, mu = 0.5.
GraspProblem pinch(const Vec6& wrench) {
  GraspProblem p;
  for (double side : {1.0, -1.0}) {
    Contact c;
    c.model = ContactModel::point_friction;
    c.position = Vec3(side, 0, 0);
    c.frame = frame_from_normal(Vec3(-side, 0, 0));
    c.mu = 0.5;
    p.contacts.push_back(c);
  }
  p.wrench = wrench;
  return p;
}
}  // namespace

TEST(Contract, UnboundedMarginComesWithAStrictlyFeasibleForce) {
  // The margin grows with the squeeze: unbounded. The witness must hold the
  // weight (G x = F) strictly inside both cones: checked here by the cone's
  // closed form mu n - ||t||, not through the solver.
  const GraspProblem p = pinch((Vec6() << 0, 0, -1, 0, 0, 0).finished());
  for (const GraspResult& r : {force_feasibility(p), force_optimization(p, Objective{ObjectiveType::max_margin, {1, 1}})}) {
    EXPECT_EQ(r.status, solver::Status::unbounded);
    EXPECT_EQ(r.feasible, true);
    EXPECT_FALSE(r.margin.has_value());
    ASSERT_TRUE(r.x.has_value());
    const VecX& x = *r.x;
    EXPECT_LT((grasp_map(p.contacts) * x - p.wrench).cwiseAbs().maxCoeff(), 1e-12);
    for (int i = 0; i < 2; ++i) EXPECT_GT(0.5 * x[3 * i + 2] - std::hypot(x[3 * i], x[3 * i + 1]), 0) << i;
    // The ray: a pure squeeze, G r = 0 with r strictly inside the cones.
    ASSERT_TRUE(r.ray.has_value());
    EXPECT_LT((grasp_map(p.contacts) * *r.ray).cwiseAbs().maxCoeff(), 1e-9);
    for (int i = 0; i < 2; ++i) EXPECT_GT(0.5 * (*r.ray)[3 * i + 2] - std::hypot((*r.ray)[3 * i], (*r.ray)[3 * i + 1]), 0);
    EXPECT_FALSE(r.objective.has_value());  // max_margin's optimum is -inf: none printed
  }
}

TEST(Contract, InfeasibleOptimizeHasNoObjectiveAndNoGap) {
  // A moment about the line through both contacts: no point contact force
  // makes it, whatever the bounds.
  GraspProblem p = pinch((Vec6() << 0, 0, 0, 1, 0, 0).finished());
  p.force_bounds = ForceBounds{VecX::Constant(6, -10), VecX::Constant(6, 10)};
  for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::min_max_force, ObjectiveType::max_margin,
                          ObjectiveType::maxdet_all}) {
    const GraspResult r = force_optimization(p, Objective{t, {1, 1}});
    EXPECT_EQ(r.status, solver::Status::infeasible) << to_string(t);
    EXPECT_EQ(r.feasible, false) << to_string(t);
    EXPECT_FALSE(r.objective.has_value()) << to_string(t);
    EXPECT_FALSE(r.duality_gap.has_value()) << to_string(t);
  }
  const GraspResult f = force_feasibility(p);
  EXPECT_EQ(f.status, solver::Status::infeasible);
  ASSERT_TRUE(f.certificate.has_value());
  EXPECT_GT(f.certificate->value, 0);
}

TEST(Contract, OptimumAtTheApexIsOptimal) {
  // Zero wrench, bounds around zero: x = 0 is optimal for min_normal (every
  // n_i >= 0) and min_max_force (every norm >= 0), with optimum exactly 0.
  // That is the data's answer, exact (a gap of exactly 0 is then true, as
  // the contract allows), with no method run; the max_margin of the same
  // grasp is a solve.
  GraspProblem p = pinch(Vec6::Zero());
  p.force_bounds = ForceBounds{VecX::Constant(6, -1), VecX::Constant(6, 1)};
  for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::min_max_force}) {
    const GraspResult r = force_optimization(p, Objective{t, {1, 1}});
    EXPECT_EQ(r.status, solver::Status::optimal) << to_string(t);
    ASSERT_TRUE(r.objective.has_value());
    EXPECT_EQ(*r.objective, 0.0) << to_string(t);
    ASSERT_TRUE(r.duality_gap.has_value());
    EXPECT_EQ(*r.duality_gap, 0.0);
    EXPECT_EQ(r.x.value().cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(r.method, solver::Method::automatic);
    EXPECT_EQ(r.iterations, 0);
  }
  const GraspResult m = force_optimization(p, Objective{ObjectiveType::max_margin, {1, 1}});
  EXPECT_EQ(m.status, solver::Status::optimal);
  EXPECT_NE(m.method, solver::Method::automatic);
  EXPECT_GT(m.duality_gap.value(), 0);
}

TEST(Contract, ClosureOfAnInconsistentGraspPrintsNoMargin) {
  // Frictionless contacts all pushing the same way: no internal force has
  // sum n = 1 (G x = 0 forces n = 0), so nothing attains a margin.
  GraspProblem p;
  for (double y : {-1.0, 1.0}) {
    Contact c;
    c.model = ContactModel::frictionless;
    c.position = Vec3(1, y, 0);
    c.frame = frame_from_normal(Vec3(-1, 0, 0));
    p.contacts.push_back(c);
  }
  const GraspResult r = force_closure(p);
  EXPECT_EQ(r.force_closure, false);
  EXPECT_FALSE(r.margin.has_value());
  EXPECT_FALSE(r.x.has_value());
  EXPECT_TRUE(r.contacts.empty());
  ASSERT_TRUE(r.certificate.has_value());
}

TEST(Contract, UnreachableTolerancesEndOptimalInaccurateNeverOptimal) {
  // Tolerances below rounding cannot be met; the answer is still given, as
  // optimal_inaccurate, with its certified gap within solver.reduced_tol.
  GraspProblem p = load("paper_ball.json");
  solver::Settings s;
  s.abstol = s.reltol = 1e-300;
  s.feastol = 1e-30;
  for (solver::Method m : {solver::Method::primal_dual, solver::Method::barrier}) {
    s.method = m;
    AnalysisOptions o;
    o.settings = s;
    const GraspResult r = force_optimization(p, Objective{ObjectiveType::min_normal, std::vector<double>(4, 1.0)}, o);
    EXPECT_EQ(r.status, solver::Status::optimal_inaccurate) << to_string(m);
    ASSERT_TRUE(r.duality_gap.has_value());
    EXPECT_LE(*r.duality_gap, 1e-6 * (1 + std::abs(r.objective.value())));
    expect_admissible(p, r.x.value(), 1e-3);
  }
}

// ---------------------------------------------------------------------------
// Scale invariance as a metamorphic property: the physics fixes how answers
// move when the grasp is scaled, whatever the solver does inside.

namespace {
GraspProblem random_grasp(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  const ContactModel models[] = {ContactModel::point_friction, ContactModel::soft_elliptic, ContactModel::soft_linear,
                                 ContactModel::frictionless};
  GraspProblem p;
  const int k = 3 + static_cast<int>(4 * U(rng));
  for (int i = 0; i < k; ++i) {
    const ContactModel model = models[static_cast<int>(3.3 * U(rng)) % 4];
    const double u = 2.4 * U(rng) - 1.2, v = 6.2 * U(rng) - 3.1, mu = 0.3 + 0.6 * U(rng);
    p.contacts.push_back(ball_contact(model, u, v, mu, 0.1 + 0.3 * U(rng)));
  }
  p.wrench << 0.3 * U(rng), -0.2 * U(rng), -1, 0.1 * U(rng), 0, -0.05;
  const int m = p.wrench_size();
  p.force_bounds = ForceBounds{VecX::Constant(m, -4), VecX::Constant(m, 4)};
  // Torsions unbounded: a bound in moment units would enter the margin as a
  // moment, which no scaling of lengths leaves alone.
  const auto off = wrench_offsets(p.contacts);
  for (size_t i = 0; i < p.contacts.size(); ++i)
    if (has_torsion(p.contacts[i].model)) {
      p.force_bounds->lower[off[i] + 3] = -std::numeric_limits<double>::infinity();
      p.force_bounds->upper[off[i] + 3] = std::numeric_limits<double>::infinity();
    }
  return p;
}

/// Lengths times s: positions, mu_torsion (a length: torsional friction
/// per unit normal force) and every moment (the wrench's, the contacts'
/// torsions) times s; forces the same.
GraspProblem positions_scaled(GraspProblem p, double s) {
  for (Contact& c : p.contacts) {
    c.position *= s;
    c.mu_torsion *= s;
  }
  p.wrench.tail(3) *= s;
  return p;
}
/// x with each contact's torsion times s.
VecX torsions_scaled(const GraspProblem& p, VecX x, double s) {
  const auto off = wrench_offsets(p.contacts);
  for (size_t i = 0; i < p.contacts.size(); ++i)
    if (has_torsion(p.contacts[i].model)) x[off[i] + 3] *= s;
  return x;
}
/// Wrench, bounds (and limits) times k: every force times k.
GraspProblem forces_scaled(GraspProblem p, double k) {
  p.wrench *= k;
  p.force_bounds->lower *= k;
  p.force_bounds->upper *= k;
  return p;
}

/// `scaled` is `base` with forces times k (and, given `torsion`, torsions
/// times that).
void expect_scaled(GraspResult base, const GraspResult& scaled, double k, const std::string& what,
                   const GraspProblem* torsion_of = nullptr, double torsion = 1.0) {
  if (torsion_of && base.x) base.x = torsions_scaled(*torsion_of, *base.x, torsion);
  ASSERT_EQ(scaled.status, base.status) << what;
  EXPECT_EQ(scaled.feasible, base.feasible) << what;
  EXPECT_EQ(scaled.force_closure, base.force_closure) << what;
  ASSERT_EQ(scaled.margin.has_value(), base.margin.has_value()) << what;
  if (base.margin) EXPECT_NEAR(*scaled.margin, k * *base.margin, 1e-6 * k * (1 + std::abs(*base.margin))) << what;
  ASSERT_EQ(scaled.x.has_value(), base.x.has_value()) << what;
  if (base.x) EXPECT_LT((*scaled.x - k * *base.x).cwiseAbs().maxCoeff(), 1e-5 * k * (1 + base.x->cwiseAbs().maxCoeff())) << what;
}
}  // namespace

TEST(ScaleInvariance, AnswersMoveAsThePhysicsSays) {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 6; ++trial) {
    const GraspProblem p = random_grasp(rng);
    const std::vector<double> ones(p.contacts.size(), 1.0);
    for (double s : {1e-6, 1e6}) {  // positions: every answer the same
      const std::string what = "trial " + std::to_string(trial) + " positions x" + std::to_string(s);
      const GraspProblem q = positions_scaled(p, s);
      expect_scaled(force_closure(p), force_closure(q), 1.0, what + " closure", &p, s);
      expect_scaled(force_feasibility(p), force_feasibility(q), 1.0, what + " feasibility", &p, s);
      // (min_max_force's norms mix forces and torsions: not invariant.)
      for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::max_margin}) {
        const GraspResult a = force_optimization(p, Objective{t, ones});
        const GraspResult b = force_optimization(q, Objective{t, ones});
        expect_scaled(a, b, 1.0, what + " " + std::string(to_string(t)), &p, s);
        if (a.objective && b.objective) EXPECT_NEAR(*b.objective, *a.objective, 1e-6 * (1 + std::abs(*a.objective))) << what;
      }
    }
    for (double k : {1e-8, 1e8}) {  // forces: x, margins and the linear objectives times k
      const std::string what = "trial " + std::to_string(trial) + " forces x" + std::to_string(k);
      const GraspProblem q = forces_scaled(p, k);
      expect_scaled(force_feasibility(p), force_feasibility(q), k, what + " feasibility");
      for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::min_max_force, ObjectiveType::max_margin}) {
        const GraspResult a = force_optimization(p, Objective{t, ones});
        const GraspResult b = force_optimization(q, Objective{t, ones});
        expect_scaled(a, b, k, what + " " + std::string(to_string(t)));
        if (a.objective && b.objective) EXPECT_NEAR(*b.objective, k * *a.objective, 1e-6 * k * (1 + std::abs(*a.objective))) << what;
      }
      // maxdet: d'n - log det D(x) at x = k x' is k d'n' - log det D(x')
      // less a constant, so weights d / k on the scaled problem keep x = k x'.
      for (ObjectiveType t : {ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all}) {
        const GraspResult a = force_optimization(p, Objective{t, ones});
        const GraspResult b = force_optimization(q, Objective{t, std::vector<double>(ones.size(), 1 / k)});
        expect_scaled(a, b, k, what + " " + std::string(to_string(t)));
      }
    }
  }
}

TEST(Checker, EveryAnalysisOfTheExamplesHoldsAndDefectsAreFound) {
  // The product's checker (check_result: the model, not the solver) on
  // every analysis and objective of the examples, "yes" and "no" alike ...
  for (const char* name : {"paper_ball.json", "paper_ball_closure.json", "paper_ball_last_not_admissible.json"}) {
    const GraspProblem p = load(name);
    std::vector<GraspResult> results = {force_closure(p), force_feasibility(p)};
    for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all,
                            ObjectiveType::min_max_force, ObjectiveType::max_margin})
      results.push_back(force_optimization(p, Objective{t, std::vector<double>(p.contacts.size(), 1.0)}));
    const std::vector<double> ones(p.contacts.size(), 1.0);
    for (const GraspResult& r : results) {
      const std::vector<std::string> faults = check_result(p, r, ones);
      EXPECT_TRUE(faults.empty()) << name << ": " << (faults.empty() ? "" : faults[0]);
    }
  }
  // ... and each defect below is one it names.
  const GraspProblem p = load("paper_ball.json");
  GraspResult yes = force_optimization(p, Objective{ObjectiveType::min_normal, std::vector<double>(4, 1.0)});
  const std::vector<double> ones(4, 1.0);
  ASSERT_TRUE(check_result(p, yes, ones).empty());
  auto names = [&](const GraspResult& r, const std::string& what) {
    const std::vector<std::string> faults = check_result(p, r, ones);
    bool found = false;
    for (const auto& f : faults) found = found || f.find(what) != std::string::npos;
    EXPECT_TRUE(found) << "no fault naming '" << what << "'";
  };
  GraspResult moved = yes;
  (*moved.x)[2] += 0.5;
  names(moved, "G x - F");
  GraspResult placeholder = yes;
  placeholder.objective = 0.0;
  names(placeholder, "objective");
  GraspResult zero_gap = yes;
  zero_gap.duality_gap = 0.0;
  names(zero_gap, "duality_gap");
  const GraspProblem no = parse_problem(
      read_problem_file(std::string(GRASPLMI_SOURCE_DIR) + "/tests/instances/infeasible_wrench/bounded_0.json"));
  GraspResult refuted = force_feasibility(no);
  ASSERT_EQ(refuted.feasible, false);
  ASSERT_TRUE(check_result(no, refuted).empty());
  ASSERT_EQ(refuted.certificate->y.size(), 6);
  refuted.certificate->y[0] += 0.5;  // the Farkas identity no longer holds
  EXPECT_FALSE(check_result(no, refuted).empty());
  EXPECT_EQ(check_result(p, std::string("{not json")).size(), 1u);
}

TEST(GraspProblems, AnAdmissibleBasisInNullGIsTheGraspWithoutOne) {
  // A basis of Null(G) admits every internal force and nothing else: G V is
  // rounding noise, which must count as zero rows (not as full rank, which
  // pinned every force to 0). Closure and feasibility answer as without the
  // basis, and a closure "no" carries a wrench that its check accepts.
  for (const char* name : {"paper_ball_closure.json", "paper_ball.json"}) {
    GraspProblem p = load(name);
    p.internal_basis.reset();
    p.admissible_basis = analyze_grasp_map(grasp_map(p.contacts), true).null_space;
    GraspProblem plain = p;
    plain.admissible_basis.reset();
    const GraspResult a = force_closure(p), b = force_closure(plain);
    ASSERT_TRUE(a.margin && b.margin) << name;
    EXPECT_NEAR(*a.margin, *b.margin, 1e-7) << name;
    EXPECT_EQ(a.force_closure, b.force_closure) << name;
    EXPECT_EQ(check_result(p, a), std::vector<std::string>{}) << name;
    // (zero wrench: the internal forces' margin within the upper bounds)
    GraspProblem squeeze = p, squeeze_plain = plain;
    squeeze.wrench.setZero();
    squeeze_plain.wrench.setZero();
    squeeze.force_bounds = squeeze_plain.force_bounds =
        ForceBounds{VecX::Constant(p.wrench_size(), -std::numeric_limits<double>::infinity()), VecX::Constant(p.wrench_size(), 1.0)};
    const GraspResult f = force_feasibility(squeeze), g = force_feasibility(squeeze_plain);
    ASSERT_TRUE(f.margin && g.margin) << name;
    EXPECT_NEAR(*f.margin, *g.margin, 1e-7) << name;
    EXPECT_GT(*f.margin, 0.01) << name;  // (not the zero force's 0)
    EXPECT_EQ(check_result(squeeze, f), std::vector<std::string>{}) << name;
  }
  // Where the closure fails: six contacts, two of them frictionless, all on
  // one side of a 5 cm ball.
  GraspProblem p;
  const Vec3 at[] = {Vec3(0.011, -0.036, 0.033), Vec3(-0.028, -0.039, -0.014), Vec3(-0.026, 0.013, 0.041),
                     Vec3(-0.048, 0.001, 0.013), Vec3(-0.025, 0.033, -0.028), Vec3(-0.015, 0.048, -0.003)};
  const Vec3 normal[] = {Vec3(-0.225, 0.721, -0.656), Vec3(0.568, 0.773, 0.281), Vec3(0.51, -0.269, -0.817),
                         Vec3(0.966, -0.021, -0.259), Vec3(0.495, -0.662, 0.562), Vec3(0.302, -0.952, 0.054)};
  for (int i = 0; i < 6; ++i) {
    Contact c;
    c.model = i < 2 ? ContactModel::frictionless : ContactModel::point_friction;
    c.position = at[i];
    c.frame = frame_from_normal(normal[i]);
    c.mu = 0.5;
    p.contacts.push_back(c);
  }
  p.admissible_basis = analyze_grasp_map(grasp_map(p.contacts), true).null_space;
  const GraspResult r = force_closure(p);
  ASSERT_EQ(r.force_closure, false);
  EXPECT_TRUE(r.certificate && r.certificate->wrench);
  EXPECT_EQ(check_result(p, r), std::vector<std::string>{});
}

TEST(GraspProblems, AnUnboundedAnswersRayIsAForceDirection) {
  // Soft contacts, whose torsions the solver counts in units of mu_torsion:
  // the ray must be turned back into forces (G ray = 0), as x is.
  GraspProblem p;
  const Vec3 at[] = {Vec3(-0.03, 0.02, 0.004), Vec3(0.03, -0.03, 0.04), Vec3(0.02, 0.02, -0.002)};
  const Vec3 normal[] = {Vec3(-0.196, 0.981, 0.0059), Vec3(0.7035, -0.7035, -0.1005), Vec3(-0.609, -0.609, 0.508)};
  for (int i = 0; i < 3; ++i) {
    Contact c;
    c.model = ContactModel::soft_linear;
    c.position = at[i];
    c.frame = frame_from_normal(normal[i]);
    c.mu = 0.5;
    c.mu_torsion = 0.5;
    p.contacts.push_back(c);
  }
  const GraspResult r = force_feasibility(p);
  ASSERT_EQ(r.status, solver::Status::unbounded);
  ASSERT_TRUE(r.ray);
  EXPECT_LT((grasp_map(p.contacts) * *r.ray).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(check_result(p, r), std::vector<std::string>{});
}

TEST(GraspProblems, MinMaxForceByTheBarrierMethodCertifiesItsNo) {
  // min_max_force under the barrier method decides feasibility first; its
  // "no" keeps that decision's certificate (it was dropped).
  GraspProblem p = load("paper_ball.json");
  p.internal_basis.reset();
  p.wrench *= 40.0;
  AnalysisOptions o;
  o.settings = solver::Settings{};
  o.settings->method = solver::Method::barrier;
  const GraspResult r = force_optimization(p, Objective{ObjectiveType::min_max_force, {1, 1, 1, 1}}, o);
  ASSERT_EQ(r.feasible, false);
  EXPECT_TRUE(r.certificate);
  EXPECT_EQ(check_result(p, r), std::vector<std::string>{});
}

TEST(GraspProblems, AFailedSolvesYesHoldsEveryRowToItsOwnRounding) {
  // Solves cut short (a few iterations) end wherever they are; a "yes" from
  // such a point must still hold every cone, bound and limit within that
  // constraint's own rounding, not within one in proportion to the largest
  // force (which a far-off point makes large). Checked from x alone.
  std::mt19937 rng(41);
  std::normal_distribution<double> N(0, 1);
  int yes = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GraspProblem p;
    for (int i = 0; i < 4; ++i) {
      Vec3 d(N(rng), N(rng), N(rng));
      d.normalize();
      Contact c;
      c.model = i == 0 ? ContactModel::frictionless : ContactModel::point_friction;
      c.mu = 0.5;
      c.position = d;
      c.frame = frame_from_normal(-d + 0.2 * Vec3(N(rng), N(rng), N(rng)));
      p.contacts.push_back(c);
    }
    for (int a = 0; a < 6; ++a) p.wrench[a] = 0.2 * N(rng);
    const int m = p.wrench_size();
    p.force_bounds = ForceBounds{VecX::Constant(m, -std::numeric_limits<double>::infinity()), VecX::Constant(m, 2.0)};
    AnalysisOptions o;
    o.settings = solver::Settings{};
    o.settings->max_iterations = 1 + trial % 12;
    for (const GraspResult& r : {force_feasibility(p, o), force_optimization(p, Objective{ObjectiveType::min_normal,
                                                                                           {1, 1, 1, 1}}, o)}) {
      if (r.feasible != true) continue;
      ++yes;
      ASSERT_TRUE(r.x.has_value());
      const VecX& x = *r.x;
      // (to 1e-8 of each row's own terms: the solve's rounding, with room)
      for (Eigen::Index l = 0; l < m; ++l) EXPECT_LE(x[l], 2.0 + 1e-8 * (1 + std::abs(x[l]))) << "trial " << trial;
      int at = 0;
      for (const Contact& c : p.contacts) {
        const auto xi = x.segment(at, c.size());
        EXPECT_GE(FrictionCone(c).margin(xi), -1e-8 * (1 + xi.cwiseAbs().maxCoeff())) << "trial " << trial;
        at += c.size();
      }
    }
  }
  EXPECT_GT(yes, 10);
}
