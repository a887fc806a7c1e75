// The conic / log-det solver on its own: closed-form problems, random
// LPs, SOCPs and SDPs against CSDP, log-det problems by their optimality
// conditions, certificates of infeasibility and unboundedness checked by
// Farkas' conditions, and degenerate problems.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "../src/solver/cone.hpp"  // (private: the cone type, checked directly below)
#include "../src/solver/soc.hpp"   // (private, header-only: its kernels checked directly below)
#include "csdp_reference.hpp"
#include "grasplmi/solver/solver.hpp"

using namespace grasplmi::solver;

namespace {

Block scalar(std::vector<int> vars, std::vector<double> coef, double offset, bool log_det = false) {
  Block b;
  b.kind = ConeKind::nonnegative;
  b.vars = std::move(vars);
  b.coef = MatX(1, b.vars.size());
  for (size_t i = 0; i < coef.size(); ++i) b.coef(0, i) = coef[i];
  b.offset = VecX::Constant(1, offset);
  b.in_log_det = log_det;
  return b;
}

/// An arrow block `w = offset + coef y[vars]` from dense data.
Block arrow(std::vector<int> vars, MatX coef, VecX offset, bool log_det = false) {
  Block b;
  b.kind = ConeKind::arrow;
  b.size = static_cast<int>(offset.size());
  b.vars = std::move(vars);
  b.coef = std::move(coef);
  b.offset = std::move(offset);
  b.in_log_det = log_det;
  return b;
}

Problem empty_problem(int p) {
  Problem P;
  P.num_variables = p;
  P.c = VecX::Zero(p);
  P.A = MatX::Zero(0, p);
  P.b = VecX::Zero(0);
  return P;
}

/// Dense block matrix B_j(y).
MatX block_at(const Block& b, const VecX& y) {
  VecX w = b.offset;
  for (size_t a = 0; a < b.vars.size(); ++a) w += y[b.vars[a]] * b.coef.col(a);
  Block tmp = b;
  tmp.offset = w;
  return csdp_reference::block_matrix(tmp, -1);
}

double lambda_min(const MatX& M) { return Eigen::SelfAdjointEigenSolver<MatX>(M).eigenvalues().minCoeff(); }

/// Whether s is in the dual cone of the block (self-dual cones).
bool in_dual_cone(const Block& b, const VecX& s, double tol) {
  Block tmp = b;
  tmp.offset = s;
  if (b.kind == ConeKind::arrow) return s[0] - s.tail(s.size() - 1).norm() >= -tol;
  return lambda_min(csdp_reference::block_matrix(tmp, -1)) >= -tol;
}

/// Farkas: s_j in K_j*, sum coef_j' s_j + A' y_eq = 0, b' y_eq - sum offset' s > 0.
void expect_farkas(const Problem& P, const Certificate& c) {
  VecX r = P.A.transpose() * c.y_eq;
  double value = P.b.dot(c.y_eq);
  double scale = c.y_eq.cwiseAbs().sum();
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const Block& b = P.blocks[j];
    EXPECT_TRUE(in_dual_cone(b, c.s[j], 1e-9)) << "block " << j;
    for (size_t a = 0; a < b.vars.size(); ++a) r[b.vars[a]] += b.coef.col(a).dot(c.s[j]);
    value -= b.offset.dot(c.s[j]);
    scale += c.s[j].cwiseAbs().sum();
  }
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-8 * scale);
  EXPECT_GT(value, 1e-6 * scale);
}

/// A primal ray: A r = 0, every block's linear part at r in its cone, c'r < 0.
void expect_ray(const Problem& P, const VecX& ray) {
  ASSERT_GT(ray.norm(), 0);
  const VecX r = ray / ray.norm();
  if (P.A.rows()) EXPECT_LT((P.A * r).cwiseAbs().maxCoeff(), 1e-8);
  for (const Block& b : P.blocks) {
    Block lin = b;
    lin.offset.setZero();
    EXPECT_GE(lambda_min(block_at(lin, r)), -1e-8);
  }
  EXPECT_LT(P.c.dot(r), -1e-9);
}

/// A random bounded problem with y = 0 strictly feasible.
Problem random_problem(std::mt19937& rng, int p, int n_lp, int n_soc, int n_sdp) {
  std::normal_distribution<double> g;
  Problem P = empty_problem(p);
  for (int i = 0; i < p; ++i) P.c[i] = g(rng);
  auto dense_vars = [&](Block& b) {
    for (int i = 0; i < p; ++i) b.vars.push_back(i);
  };
  for (int i = 0; i < p; ++i) {  // box |y_i| <= 3 keeps it bounded
    P.blocks.push_back(scalar({i}, {1}, 3));
    P.blocks.push_back(scalar({i}, {-1}, 3));
  }
  for (int l = 0; l < n_lp; ++l) {
    Block b;
    b.kind = ConeKind::nonnegative;
    dense_vars(b);
    b.coef = MatX(1, p);
    for (int i = 0; i < p; ++i) b.coef(0, i) = g(rng);
    b.offset = VecX::Constant(1, 1.0 + std::abs(g(rng)));
    P.blocks.push_back(b);
  }
  for (int l = 0; l < n_soc; ++l) {
    Block b;
    b.kind = ConeKind::arrow;
    b.size = 3 + l % 3;
    dense_vars(b);
    b.coef = MatX(b.size, p);
    for (int r = 0; r < b.size; ++r)
      for (int i = 0; i < p; ++i) b.coef(r, i) = g(rng);
    b.offset = VecX::Zero(b.size);
    b.offset[0] = 2.0 + std::abs(g(rng));
    for (int r = 1; r < b.size; ++r) b.offset[r] = 0.5 * g(rng);
    P.blocks.push_back(b);
  }
  for (int l = 0; l < n_sdp; ++l) {
    Block b;
    b.kind = ConeKind::semidefinite;
    b.size = 2 + l % 3;
    const int q = b.size;
    dense_vars(b);
    b.coef = MatX(q * q, p);
    for (int i = 0; i < p; ++i) {
      MatX S = MatX::Zero(q, q);
      for (int r = 0; r < q; ++r)
        for (int c = 0; c <= r; ++c) S(r, c) = S(c, r) = g(rng);
      b.coef.col(i) = Eigen::Map<VecX>(S.data(), q * q);
    }
    MatX S0 = MatX::Identity(q, q) * (1.5 + std::abs(g(rng)));
    b.offset = Eigen::Map<VecX>(S0.data(), q * q);
    P.blocks.push_back(b);
  }
  return P;
}

/// minimize -u1 - u2 subject to ||(u1, u2)|| <= 2: optimum -2 sqrt 2 at
/// u = (sqrt 2, sqrt 2).
Problem disc_problem() {
  Problem P = empty_problem(2);
  P.c << -1, -1;
  MatX coef = MatX::Zero(3, 2);
  coef(1, 0) = coef(2, 1) = 1;
  P.blocks.push_back(arrow({0, 1}, coef, Eigen::Vector3d(2, 0, 0)));
  return P;
}

}  // namespace

TEST(Solver, BoxLinearProgram) {
  Problem P = empty_problem(3);
  P.c << 1, -2, 0.5;
  for (int i = 0; i < 3; ++i) {
    P.blocks.push_back(scalar({i}, {1}, 1));
    P.blocks.push_back(scalar({i}, {-1}, 1));
  }
  const Result r = solve(P);
  ASSERT_EQ(r.info.status, Status::optimal);
  EXPECT_NEAR(r.info.primal_objective, -3.5, 1e-8);
  EXPECT_LT((r.y - Eigen::Vector3d(-1, 1, -1)).norm(), 1e-7);
  EXPECT_LE(r.info.gap, 1e-9 * 3.5 + 1e-12);
  EXPECT_GE(r.info.primal_objective - (-3.5), -1e-12);  // primal feasible, so never below the optimum
  EXPECT_LE(r.info.primal_objective - r.info.gap, -3.5 + 1e-12);  // the dual bound is a true bound
}

TEST(Solver, SingleSecondOrderCone) {
  const Problem P = disc_problem();
  const Result r = solve(P);
  ASSERT_EQ(r.info.status, Status::optimal);
  EXPECT_NEAR(r.info.primal_objective, -2 * std::sqrt(2.0), 1e-8);
  EXPECT_NEAR(r.y[0], std::sqrt(2.0), 1e-4);
}

TEST(Solver, SmallSdpWithKnownSolution) {
  // minimize y0 + y1 subject to [[y0, 1], [1, y1]] >= 0: optimum 2 at (1, 1).
  Problem P = empty_problem(2);
  P.c << 1, 1;
  Block b;
  b.kind = ConeKind::semidefinite;
  b.size = 2;
  b.vars = {0, 1};
  b.coef = MatX::Zero(4, 2);
  b.coef(0, 0) = 1;
  b.coef(3, 1) = 1;
  b.offset = VecX::Zero(4);
  b.offset[1] = b.offset[2] = 1;
  P.blocks.push_back(b);
  const Result r = solve(P);
  ASSERT_EQ(r.info.status, Status::optimal);
  EXPECT_NEAR(r.info.primal_objective, 2.0, 1e-8);
  EXPECT_LT((r.y - Eigen::Vector2d(1, 1)).norm(), 1e-4);
}

TEST(Solver, LogDetProblemsWithKnownOptimum) {
  {  // minimize 2y - log y: y = 1/2, value 1 + log 2.
    Problem P = empty_problem(1);
    P.c << 2;
    P.blocks.push_back(scalar({0}, {1}, 0, true));
    const Result r = solve(P);
    ASSERT_EQ(r.info.status, Status::optimal);
    EXPECT_NEAR(r.y[0], 0.5, 1e-8);
    EXPECT_NEAR(r.info.primal_objective, 1 + std::log(2.0), 1e-9);
  }
  {  // minimize a - log det [[a, 1], [1, a]] = a - log(a^2 - 1): a = 1 + sqrt 2.
    Problem P = empty_problem(1);
    P.c << 1;
    P.blocks.push_back(arrow({0}, Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), true));
    const Result r = solve(P);
    ASSERT_EQ(r.info.status, Status::optimal);
    const double a = 1 + std::sqrt(2.0);
    EXPECT_NEAR(r.y[0], a, 1e-7);
    EXPECT_NEAR(r.info.primal_objective, a - std::log(a * a - 1), 1e-9);
  }
  {  // with a weight and an equality: minimize -3 log x1 - log x2 s.t. x1 + x2 = 4: x = (3, 1).
    Problem P = empty_problem(2);
    P.A = MatX::Ones(1, 2);
    P.b = VecX::Constant(1, 4);
    P.blocks.push_back(scalar({0}, {1}, 0, true));
    P.blocks.back().weight = 3;
    P.blocks.push_back(scalar({1}, {1}, 0, true));
    const Result r = solve(P);
    ASSERT_EQ(r.info.status, Status::optimal);
    EXPECT_LT((r.y - Eigen::Vector2d(3, 1)).norm(), 1e-7);
    EXPECT_NEAR(r.info.primal_objective, -3 * std::log(3.0), 1e-9);
  }
}

TEST(Solver, RandomConicProblemsAgreeWithCsdp) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 60; ++trial) {
    const int kind = trial % 3;
    const int p = 2 + trial % 5;
    Problem P = random_problem(rng, p, kind == 0 ? 4 : 1, kind == 1 ? 3 : 0, kind == 2 ? 2 : 0);
    const Result r = solve(P);
    const auto ref = csdp_reference::solve(P);
    ASSERT_TRUE(ref.status == 0 || ref.status == 3) << "CSDP failed on trial " << trial;
    ASSERT_EQ(r.info.status, Status::optimal) << "trial " << trial;
    EXPECT_NEAR(r.info.primal_objective, ref.dual, 1e-6 * (1 + std::abs(ref.dual))) << "trial " << trial;
    // Our dual bound is a true bound on CSDP's optimum.
    EXPECT_LE(r.info.primal_objective - r.info.gap, ref.dual + 1e-7 * (1 + std::abs(ref.dual)));
    for (const Block& b : P.blocks) EXPECT_GE(lambda_min(block_at(b, r.y)), -1e-9);
  }
}

TEST(Solver, RandomLogDetProblemsMeetOptimalityConditions) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 30; ++trial) {
    const int p = 2 + trial % 4;
    Problem P = random_problem(rng, p, 2, 2, trial % 2);
    for (auto& b : P.blocks) b.in_log_det = true;  // maxdet2-like: everything in the log det
    for (int i = 0; i < p; ++i) P.c[i] *= 0.3;
    const Result r = solve(P);
    ASSERT_EQ(r.info.status, Status::optimal) << "trial " << trial;
    // Stationarity computed independently: c_i = sum_j w_j tr(B_j^-1 B_ji).
    VecX grad = P.c;
    for (const Block& b : P.blocks) {
      const MatX Binv = block_at(b, r.y).inverse();
      for (size_t a = 0; a < b.vars.size(); ++a) {
        Block unit = b;
        unit.offset = b.coef.col(a);
        grad[b.vars[a]] -= b.weight * (Binv * csdp_reference::block_matrix(unit, -1)).trace();
      }
    }
    EXPECT_LT(grad.norm(), 1e-6 * (1 + P.c.norm())) << "trial " << trial;
    EXPECT_LE(r.info.gap, 1e-8);
  }
}

TEST(Solver, InfeasibleProblemsCarryAFarkasCertificate) {
  // Both methods: the embedding's dual ray and Phase I's dual optimum.
  for (Method method : {Method::primal_dual, Method::barrier}) {
  SCOPED_TRACE(std::string(to_string(method)));
  Settings settings;
  settings.method = method;
  {  // y0 + y1 = -1 with y >= 0
    Problem P = empty_problem(2);
    P.c << 1, 1;
    P.A = MatX::Ones(1, 2);
    P.b = VecX::Constant(1, -1);
    P.blocks.push_back(scalar({0}, {1}, 0));
    P.blocks.push_back(scalar({1}, {1}, 0));
    const Result r = solve(P, settings);
    ASSERT_EQ(r.info.status, Status::infeasible);
    expect_farkas(P, r.certificate);
  }
  {  // ||(y, 1)|| <= y - 2: no y
    Problem P = empty_problem(1);
    P.c << 1;
    P.blocks.push_back(arrow({0}, Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(-2, 0, 1)));
    const Result r = solve(P, settings);
    ASSERT_EQ(r.info.status, Status::infeasible);
    expect_farkas(P, r.certificate);
  }
  {  // inconsistent equalities
    Problem P = empty_problem(2);
    P.A = MatX(2, 2);
    P.A << 1, 1, 2, 2;
    P.b = Eigen::Vector2d(1, 3);
    P.blocks.push_back(scalar({0}, {1}, 0));
    const Result r = solve(P, settings);
    ASSERT_EQ(r.info.status, Status::infeasible);
    expect_farkas(P, r.certificate);
  }
  }
}

TEST(Solver, UnboundedProblemsCarryARay) {
  Problem P = empty_problem(2);
  P.c << -1, 0.5;
  P.blocks.push_back(scalar({0}, {1}, 0));
  P.blocks.push_back(scalar({1}, {1}, 0));
  P.blocks.push_back(scalar({0, 1}, {-1, 1}, 1));  // y1 >= y0 - 1
  for (Method method : {Method::primal_dual, Method::barrier}) {
    Settings settings;
    settings.method = method;
    const Result r = solve(P, settings);
    ASSERT_EQ(r.info.status, Status::unbounded) << to_string(method);
    expect_ray(P, r.ray);
  }
}

TEST(Solver, DegenerateProblemsEndWithACorrectStatus) {
  {  // redundant equality rows
    Problem P = empty_problem(2);
    P.c << 1, 2;
    P.A = MatX(3, 2);
    P.A << 1, 1, 2, 2, -1, -1;
    P.b = Eigen::Vector3d(1, 2, -1);
    P.blocks.push_back(scalar({0}, {1}, 0));
    P.blocks.push_back(scalar({1}, {1}, 0));
    const Result r = solve(P);
    ASSERT_EQ(r.info.status, Status::optimal);
    EXPECT_NEAR(r.info.primal_objective, 1.0, 1e-8);
  }
  for (double scale : {1e-6, 1.0, 1e6}) {  // data scaled
    std::mt19937 rng(5);
    Problem P = random_problem(rng, 3, 2, 2, 1);
    for (auto& b : P.blocks) {
      b.coef *= scale;
      b.offset *= scale;
    }
    P.c *= scale;
    Settings relative_only;
    relative_only.abstol = 1e-300;  // abstol is absolute: at scale 1e-6 it would stop early
    const Result r = solve(P, relative_only);
    std::mt19937 same_seed(5);
    const auto ref = csdp_reference::solve(random_problem(same_seed, 3, 2, 2, 1));
    ASSERT_EQ(r.info.status, Status::optimal) << "scale " << scale;
    EXPECT_NEAR(r.info.primal_objective / scale, ref.dual, 1e-6 * (1 + std::abs(ref.dual))) << "scale " << scale;
  }
  {  // no strict interior: y >= 0 and -y >= 0; never called infeasible. The
     // primal-dual method solves it; the barrier method cannot start.
    Problem P = empty_problem(1);
    P.c << 1;
    P.blocks.push_back(scalar({0}, {1}, 0));
    P.blocks.push_back(scalar({0}, {-1}, 0));
    const Result r = solve(P);
    EXPECT_EQ(r.info.status, Status::optimal);
    EXPECT_NEAR(r.y[0], 0.0, 1e-6);
    Settings barrier;
    barrier.method = Method::barrier;
    const Result rb = solve(P, barrier);
    EXPECT_EQ(rb.info.status, Status::no_interior);
    EXPECT_NEAR(rb.y[0], 0.0, 1e-6);
  }
  {  // a maxdet block with no interior: not optimal, never a crash
    Problem P = empty_problem(1);
    P.blocks.push_back(scalar({0}, {1}, 0, true));
    P.blocks.push_back(scalar({0}, {-1}, 0));
    const Result r = solve(P);
    EXPECT_EQ(r.info.status, Status::no_interior);
  }
}

/// The problem `P` in other units: y = D y~ with D_i = 10^U(-k, k), every
/// block multiplied by 10^U(-k, k). Its optimal value is P's, its optimal
/// y~ is D^-1 y*.
Problem rescaled(const Problem& P, std::mt19937& rng, double k, VecX& D, bool blocks = true) {
  std::uniform_real_distribution<double> exponent(-k, k);
  Problem out = P;
  D.resize(P.num_variables);
  for (int i = 0; i < P.num_variables; ++i) D[i] = std::pow(10.0, exponent(rng));
  out.c = P.c.cwiseProduct(D);
  for (auto& b : out.blocks) {
    const double e = blocks ? std::pow(10.0, exponent(rng)) : 1.0;
    for (size_t a = 0; a < b.vars.size(); ++a) b.coef.col(a) *= e * D[b.vars[a]];
    b.offset *= e;
  }
  return out;
}

/// The dual equality c = sum coef' s + A' y_eq, each variable's residual
/// relative to its own column: a relative test over all columns would pass
/// duals that are wrong in the small ones.
double worst_dual_residual(const Problem& P, const Result& r) {
  VecX res = P.c - P.A.transpose() * r.y_eq;
  VecX size = P.c.cwiseAbs() + (P.A.transpose() * r.y_eq).cwiseAbs();
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const Block& b = P.blocks[j];
    for (size_t a = 0; a < b.vars.size(); ++a) {
      res[b.vars[a]] -= b.coef.col(a).dot(r.s[j]);
      size[b.vars[a]] += b.coef.col(a).cwiseAbs().dot(r.s[j].cwiseAbs());
    }
  }
  return res.cwiseQuotient(size.cwiseMax(1e-300)).cwiseAbs().maxCoeff();
}

TEST(Solver, BadlyScaledDataIsSolvedInEquilibratedUnits) {
  // Columns and blocks scaled by up to 1e+-6 (entries over 24 orders): the
  // primal-dual method on the given units passes relative residuals while
  // the small columns' duals are wrong, and ends "optimal" at values off by
  // a third (6 of 100 such problems before equilibration).
  std::mt19937 rng(11);
  int equilibrated = 0;
  for (int n = 0; n < 12; ++n) {
    const Problem P = random_problem(rng, 5, 2, 3, 1);
    const double optimum = csdp_reference::solve(P).dual;
    VecX D;
    const Problem S = rescaled(P, rng, 6, D);
    for (Method method : {Method::primal_dual, Method::automatic}) {
      Settings settings;
      settings.method = method;
      const Result r = solve(S, settings);
      ASSERT_TRUE(r.info.status == Status::optimal || r.info.status == Status::optimal_inaccurate)
          << "problem " << n << ": " << to_string(r.info.status);
      const double tol = r.info.status == Status::optimal ? 1e-6 : 1e-4;
      EXPECT_NEAR(r.info.primal_objective, optimum, tol * (1 + std::abs(optimum))) << "problem " << n;
      EXPECT_NEAR(S.c.dot(r.y), r.info.primal_objective, 1e-6 * (1 + std::abs(optimum))) << "problem " << n;
      if (r.info.status == Status::optimal) EXPECT_LT(worst_dual_residual(S, r), 1e-6) << "problem " << n;
      equilibrated += r.info.equilibrated;
    }
  }
  EXPECT_GT(equilibrated, 12);  // (most spread beyond 1e6; the rest fall back when short)

  // Updates of a solver set up on such data pass through the same scaling:
  // they give what a fresh setup gives.
  const Problem P = random_problem(rng, 4, 1, 2, 1);
  VecX D;
  const Problem S = rescaled(P, rng, 6, D);
  Solver solver;
  solver.setup(S);
  ASSERT_TRUE(solver.solve().info.equilibrated);
  Problem changed = S;
  changed.c = -S.c;
  changed.blocks[0].offset *= 2;
  solver.update_linear_cost(changed.c);
  solver.update_block(0, changed.blocks[0].coef, changed.blocks[0].offset);
  const Result& updated = solver.solve();
  const Result fresh = solve(changed);
  ASSERT_EQ(updated.info.status, fresh.info.status);
  EXPECT_NEAR(updated.info.primal_objective, fresh.info.primal_objective, 1e-7 * (1 + std::abs(fresh.info.primal_objective)));

  // update_data writes all of it at once, as those calls one by one do, on
  // an equilibrated solver and on one that is not; another structure is
  // refused and changes nothing.
  for (const Problem* start : {&S, &P}) {
    Problem moved = *start;
    moved.c = -start->c;
    for (Block& b : moved.blocks) b.offset *= 1.5;
    Solver by_parts, at_once;
    by_parts.setup(*start);
    at_once.setup(*start);
    by_parts.update_linear_cost(moved.c);
    by_parts.update_equality(moved.A, moved.b);
    for (size_t j = 0; j < moved.blocks.size(); ++j)
      by_parts.update_block(static_cast<int>(j), moved.blocks[j].coef, moved.blocks[j].offset);
    at_once.update_data(moved);
    const Result& one = by_parts.solve();
    const Result& other = at_once.solve();
    ASSERT_EQ(one.info.status, other.info.status);
    EXPECT_EQ(one.info.equilibrated, start == &S);
    EXPECT_EQ(one.info.iterations, other.info.iterations);
    EXPECT_NEAR((one.y - other.y).cwiseAbs().maxCoeff(), 0, 1e-12 * (1 + one.y.cwiseAbs().maxCoeff()));
    EXPECT_NEAR(other.info.primal_objective, solve(moved).info.primal_objective,
                1e-7 * (1 + std::abs(other.info.primal_objective)));
    Problem other_structure = moved;
    other_structure.blocks.pop_back();
    EXPECT_THROW(at_once.update_data(other_structure), std::invalid_argument);
    EXPECT_EQ(at_once.problem().c, moved.c);
  }

  // A margin is the given units' margin: column scaling leaves it as it is,
  // one factor on every block multiplies it.
  Settings margin;
  margin.margin_only = true;
  margin.phase1_stop_early = false;
  const double reference = solve(P, margin).info.margin;
  VecX D2;
  const Problem columns_only = rescaled(P, rng, 7, D2, false);
  const Result m = solve(columns_only, margin);
  EXPECT_TRUE(m.info.equilibrated);
  EXPECT_NEAR(m.info.margin, reference, 1e-7 * (1 + std::abs(reference)));
  // Phase I's dual in the user's units: sum_j <e_j, s_j> = 1 (t's column).
  double weight = 0;
  for (size_t j = 0; j < columns_only.blocks.size(); ++j) {
    const Block& b = columns_only.blocks[j];
    VecX e(cone_dim(b.kind, b.size));
    Cone(b.kind, b.size).identity(e);
    weight += e.dot(m.s[j]);
  }
  EXPECT_NEAR(weight, 1.0, 1e-6);
  Settings given_units = margin;
  given_units.equilibrate = false;
  EXPECT_NEAR(solve(columns_only, given_units).info.margin, reference, 1e-4 * (1 + std::abs(reference)));
}

TEST(Solver, DeterminedProblemsAreAnsweredFromTheirOnePoint) {
  // A y = b with A square and invertible: y0 = A^-1 b is the only point.
  // At a cone's boundary (the apex here) no interior-point method can move;
  // the answer is y0's own, exact.
  Problem P = empty_problem(3);
  P.c << 1, 2, 3;
  P.A = MatX::Identity(3, 3);
  P.A(0, 1) = 1;  // (not orthonormal rows: their reduction maps the multipliers back)
  P.b = VecX::Zero(3);
  P.blocks.push_back(arrow({0, 1, 2}, MatX::Identity(3, 3), VecX::Zero(3)));  // y in the second-order cone
  P.blocks.push_back(scalar({2}, {1}, 0.5));
  for (Method method : {Method::automatic, Method::primal_dual, Method::barrier}) {
    Settings settings;
    settings.method = method;
    const Result r = solve(P, settings);
    ASSERT_EQ(r.info.status, Status::optimal);
    EXPECT_EQ(r.info.iterations, 0);
    EXPECT_EQ(r.y.norm(), 0.0);
    EXPECT_EQ(r.info.gap, 0.0);
    EXPECT_EQ(r.info.method, Method::automatic);  // (no method ran)
    // The dual: c = A' y_eq with every block's s = 0.
    EXPECT_LT((P.A.transpose() * r.y_eq - P.c).norm(), 1e-12);
  }
  // b moves y0 outside the cone (y0 = (-1, 0, 0)): infeasible, with a
  // Farkas certificate; its margin is lambda_min of the arrow at y0.
  P.b << -1, 0, 0;
  const Result r = solve(P);
  ASSERT_EQ(r.info.status, Status::infeasible);
  expect_farkas(P, r.certificate);
  Settings margin;
  margin.margin_only = true;
  const Result m = solve(P, margin);
  ASSERT_EQ(m.info.status, Status::optimal);
  EXPECT_NEAR(m.info.margin, -1.0, 1e-14);
  EXPECT_NEAR(m.info.dual_objective, 1.0, 1e-14);  // t* = -margin, attained by Phase I's dual
  expect_farkas(P, m.certificate);
}

TEST(Solver, WarmStartAndCallback) {
  std::mt19937 rng(3);
  Problem P = random_problem(rng, 4, 2, 2, 1);
  Solver s;
  s.setup(P);
  int calls = 0;
  s.set_callback([&](const Iterate& it) {
    ++calls;
    EXPECT_EQ(it.y.size(), 4);
  });
  const VecX cold = s.solve().y;
  const int cold_iters = s.result().info.iterations;
  EXPECT_EQ(calls, cold_iters);
  const Result& warm = s.solve(cold);
  ASSERT_EQ(warm.info.status, Status::optimal);
  EXPECT_EQ(warm.info.phase1_iterations, 0);
  EXPECT_LT((warm.y - cold).norm(), 1e-4);
}

TEST(Solver, WithoutWarmStartsSetupLeavesTheBarrierMethodForItsFallback) {
  std::mt19937 rng(3);
  const Problem P = random_problem(rng, 4, 2, 2, 1);
  Settings cold;
  cold.warm_start = false;
  Solver with, without;
  with.setup(P);
  without.setup(P, cold);
  // What setup leaves out changes no answer of a cold solve.
  const Result a = with.solve(), b = without.solve();
  ASSERT_EQ(a.info.status, Status::optimal);
  EXPECT_EQ(b.info.status, a.info.status);
  EXPECT_EQ(b.y, a.y);
  EXPECT_EQ(b.info.iterations, a.info.iterations);
  // A start has no method to run.
  EXPECT_THROW(without.solve(a.y), std::invalid_argument);
  // Settings updated to take one rebuild what it runs on.
  without.update_settings(Settings{});
  const Result& warm = without.solve(a.y);
  EXPECT_EQ(warm.info.status, Status::optimal);
  EXPECT_EQ(warm.info.method, Method::barrier);
  // A primal-dual run stopped short falls back to the barrier method,
  // which is built then.
  Settings short_run = cold;
  short_run.max_iterations = 2;
  short_run.equilibrate = false;
  Solver s;
  s.setup(P, short_run);
  const Result& r = s.solve();
  EXPECT_EQ(r.info.method, Method::barrier);
  EXPECT_EQ(r.info.status, Status::max_iterations);
}

TEST(Solver, SetUpAgainOnAnotherProblemAnswersAsAFreshSolver) {
  // The same number of variables and equality rows, other blocks: a setup
  // keeps nothing of the problem before (it once kept its blocks' forms).
  std::mt19937 rng(8);
  const Problem first = random_problem(rng, 4, 3, 2, 1);
  const Problem second = random_problem(rng, 4, 1, 1, 0);
  Solver reused;
  reused.setup(first);
  ASSERT_EQ(reused.solve().info.status, Status::optimal);
  reused.setup(second);
  const Result again = reused.solve();
  const Result fresh = solve(second);
  ASSERT_EQ(fresh.info.status, Status::optimal);
  EXPECT_EQ(again.info.status, fresh.info.status);
  ASSERT_EQ(again.s.size(), second.blocks.size());
  EXPECT_NEAR(again.info.primal_objective, fresh.info.primal_objective, 1e-9 * (1 + std::abs(fresh.info.primal_objective)));
  EXPECT_LT((again.y - fresh.y).norm(), 1e-6 * (1 + fresh.y.norm()));
}

TEST(Solver, UpdatedWithANewProblemAnswersAsASetupOnIt) {
  // Problems of one structure with other data, one badly scaled: each
  // update leaves the solver as a setup on the new problem would.
  std::mt19937 rng(12);
  Solver updated;
  updated.setup(random_problem(rng, 4, 3, 2, 1));
  for (int trial = 0; trial < 6; ++trial) {
    Problem P = random_problem(rng, 4, 3, 2, 1);
    if (trial == 3)
      for (auto& b : P.blocks) b.coef.col(0) *= 1e14;  // (equilibrated first)
    updated.update(P);
    const Result& a = updated.solve();
    const Result fresh = solve(P);
    ASSERT_EQ(a.info.status, fresh.info.status) << trial;
    EXPECT_EQ(a.y, fresh.y) << trial;
    EXPECT_EQ(a.info.iterations, fresh.info.iterations) << trial;
  }
  // One setup, and a second for the badly scaled one, whose data the
  // update could not take (the one after it is set up again too).
  EXPECT_EQ(updated.setups(), 3);
  // Another structure: set up anew.
  const int before = updated.setups();
  const Problem other = random_problem(rng, 4, 1, 1, 0);
  updated.update(other);
  EXPECT_EQ(updated.setups(), before + 1);
  const Result kept = updated.solve();
  EXPECT_EQ(kept.info.status, Status::optimal);
  // Data that setup would refuse change nothing, through either call.
  Problem bad = other;
  bad.blocks[0].offset[0] = std::nan("");
  EXPECT_THROW(updated.update(bad), std::invalid_argument);
  EXPECT_THROW(updated.setup(bad), std::invalid_argument);
  EXPECT_EQ(updated.setups(), before + 1);
  EXPECT_EQ(updated.solve().y, kept.y);
  // An update needs a problem set up.
  Solver fresh;
  EXPECT_THROW(fresh.update(other), std::logic_error);
}

TEST(ConeScaling, NesterovToddIdentities) {
  // At random interior s, z of every cone: W z = W^-T s = lambda, the
  // products with W, W^T and their inverses undo each other, the Hessian is
  // (W'W)^-1, lambda \ is the inverse of lambda o, and s'z = lambda'lambda.
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  auto interior = [&](Cone& cone) {
    VecX v(cone.dim()), e(cone.dim());
    for (auto& x : v) x = g(rng);
    if (cone.kind() == ConeKind::semidefinite) {  // symmetric
      const int q = cone.size();
      Eigen::Map<MatX> M(v.data(), q, q);
      M = (0.5 * (M + M.transpose())).eval();
    }
    cone.identity(e);
    const double m = cone.margin(v);
    v += (0.1 + std::abs(g(rng)) - m) * e;  // margin 0.1 .. ~3
    return v;
  };
  std::vector<std::pair<ConeKind, int>> kinds = {{ConeKind::nonnegative, 1}, {ConeKind::semidefinite, 2},
                                                 {ConeKind::semidefinite, 3}};
  for (int q = 1; q <= 6; ++q) kinds.emplace_back(ConeKind::arrow, q);
  for (const auto& [kind, q] : kinds) {
    for (int trial = 0; trial < 20; ++trial) {
      Cone cone(kind, q);
      const VecX s = interior(cone), z = interior(cone);
      ASSERT_TRUE(cone.nt_scaling(s, z));
      const int d = cone.dim();
      VecX a(d), b(d), v = interior(cone), y = interior(cone);
      const double tol = 1e-10 * (1 + s.norm() * z.norm());
      cone.mul_w(z, a);
      cone.mul_w_inv_t(s, b);
      EXPECT_LT((a - cone.lambda()).norm(), tol) << int(kind) << " q " << q;
      EXPECT_LT((b - cone.lambda()).norm(), tol);
      EXPECT_NEAR(s.dot(z), cone.lambda().squaredNorm(), tol);
      EXPECT_GT(cone.margin(cone.lambda()), 0);  // the scaled point is interior
      cone.mul_w(v, a);
      cone.mul_w_inv(a, b);
      EXPECT_LT((b - v).norm(), 1e-9 * v.norm());
      cone.mul_wt(v, a);
      cone.mul_w_inv_t(a, b);
      EXPECT_LT((b - v).norm(), 1e-9 * v.norm());
      // H (W'W v) = v
      MatX H(d, d);
      cone.nt_hessian(H);
      cone.mul_w(v, a);
      cone.mul_wt(a, b);
      EXPECT_LT((H * b - v).norm(), 1e-8 * v.norm());
      cone.lambda_divide(y, a);
      cone.jordan_product(cone.lambda(), a, b);
      EXPECT_LT((b - y).norm(), 1e-9 * y.norm());
    }
  }
}

TEST(ConeScaling, StepLengthsFromLambdaMatchTheQuadraticRoot) {
  // The primal-dual method measures second-order cones' step lengths from
  // lambda = W z with the NT scaling's 1 / sqrt(lambda'J lambda), by the
  // cone's automorphism onto the identity (soc::inverse_step), and not by
  // the root of (a + t da)^2 - |u + t du|^2 (soc::max_step): both must give
  // the same step, and it must end on the boundary.
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  std::exponential_distribution<double> ex(1.0);
  int finite = 0;
  for (int d = 2; d <= 7; ++d)
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> s(d), z(d), w(d), l(d), dl(d);
      auto interior = [&](std::vector<double>& v) {
        double nn = 0;
        for (int i = 1; i < d; ++i) nn += (v[i] = g(rng)) * v[i];
        v[0] = std::sqrt(nn) * (1 + 1e-3 + ex(rng));
      };
      interior(s);
      interior(z);
      double eta = 0, inv_eta = 0, k = 0;
      ASSERT_TRUE(soc::nt_scaling(s.data(), z.data(), d, w.data(), eta, inv_eta, k));
      EXPECT_NEAR(eta * inv_eta, 1.0, 1e-12);
      soc::scale(w.data(), d, eta, 1.0, z.data(), l.data());  // lambda = W z
      double ljl = l[0] * l[0];
      for (int i = 1; i < d; ++i) ljl -= l[i] * l[i];
      EXPECT_NEAR(k * k * ljl, 1.0, 1e-8) << "d " << d;
      for (int i = 0; i < d; ++i) dl[i] = g(rng) * (1 + 3 * ex(rng));
      const double inv = soc::inverse_step(l.data(), d, k, 1.0 / (k * l[0] + 1.0), dl.data());
      const double t = soc::max_step(l.data(), dl.data(), d);
      if (!(inv > 0)) {
        EXPECT_EQ(t, std::numeric_limits<double>::infinity()) << "d " << d << " trial " << trial;
        continue;
      }
      ++finite;
      EXPECT_NEAR(1.0 / inv, t, 1e-8 * (1 + t)) << "d " << d << " trial " << trial;
      std::vector<double> e(d);
      for (int i = 0; i < d; ++i) e[i] = l[i] + dl[i] / inv;
      EXPECT_NEAR(soc::margin(e.data(), d), 0.0, 1e-8 * (1 + std::abs(e[0])));
    }
  EXPECT_GT(finite, 300);  // most random directions leave the cone
}

TEST(Solver, PrimalDualAndBarrierAgree) {
  // The two methods on the same random LPs, SOCPs and SDPs (some with
  // equality rows): the same optimum, each within the other's certified gap,
  // and the primal-dual method in fewer iterations.
  std::mt19937 rng(77);
  std::normal_distribution<double> g;
  int pd_iterations = 0, barrier_iterations = 0;
  int linear_solvers_run[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 45; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int kind = trial % 3;
    const int p = 2 + trial % 9;  // both back ends: dense up to 6 variables
    Problem P = random_problem(rng, p, kind == 0 ? 5 : 1, kind == 1 ? 3 : 0, kind == 2 ? 2 : 0);
    if (trial % 2) {  // one equality row through y = 0 (which stays strictly feasible)
      P.A = MatX(1, p);
      for (int i = 0; i < p; ++i) P.A(0, i) = g(rng);
      P.b = VecX::Zero(1);
    }
    Settings pd, barrier;
    pd.method = Method::primal_dual;
    barrier.method = Method::barrier;
    const Result a = solve(P, pd), b = solve(P, barrier);
    ASSERT_EQ(a.info.status, Status::optimal) << "trial " << trial;
    ASSERT_EQ(b.info.status, Status::optimal) << "trial " << trial;
    const double scale = 1 + std::abs(b.info.primal_objective);
    EXPECT_NEAR(a.info.primal_objective, b.info.primal_objective, 1e-8 * scale) << "trial " << trial;
    EXPECT_LE(a.info.gap, 1e-9 * scale);
    // Each method's dual bound lies below the other's primal value.
    EXPECT_LE(a.info.dual_objective, b.info.primal_objective + 1e-9 * scale);
    EXPECT_LE(b.info.dual_objective, a.info.primal_objective + 1e-9 * scale);
    // The primal-dual point is feasible (to its residual tolerance).
    for (const Block& blk : P.blocks) EXPECT_GE(lambda_min(block_at(blk, a.y)), -1e-8 * scale);
    if (P.A.rows()) EXPECT_LT((P.A * a.y - P.b).norm(), 1e-12 * (1 + a.y.norm()));
    pd_iterations += a.info.iterations;
    barrier_iterations += b.info.iterations;
    EXPECT_EQ(a.info.method, Method::primal_dual);
    EXPECT_EQ(b.info.method, Method::barrier);
    // Every linear solver of the primal-dual method (where the structure
    // allows it) reaches the same optimum.
    for (auto ls : {LinearSolver::dense, LinearSolver::grouped, LinearSolver::block_elimination}) {
      Settings s = pd;
      s.linear_solver = ls;
      const Result c = solve(P, s);
      SCOPED_TRACE(std::string(to_string(ls)) + " ran as " + std::string(to_string(c.info.linear_solver)));
      ASSERT_EQ(c.info.status, Status::optimal);
      EXPECT_NEAR(c.info.primal_objective, b.info.primal_objective, 1e-8 * scale);
      EXPECT_LE(c.info.gap, 1e-9 * scale);
      ++linear_solvers_run[static_cast<int>(c.info.linear_solver)];
      EXPECT_EQ(c.info.linear_solver, ls);  // (these structures allow each)
    }
  }
  EXPECT_LT(2 * pd_iterations, barrier_iterations);
  for (auto ls : {LinearSolver::dense, LinearSolver::grouped, LinearSolver::block_elimination})
    EXPECT_GT(linear_solvers_run[static_cast<int>(ls)], 10) << to_string(ls);
}

TEST(Solver, EliminatedEqualityRowsKeepDualsAndCertificates) {
  // Problems whose equality rows leave at most 6 free directions, which
  // the primal-dual method solves on x = x0 + N x~: the same optimum as
  // the block elimination (which keeps the rows), equality multipliers that
  // satisfy c = sum coef' s + A'y_eq independently, and, with a row the box
  // |y_i| <= 3 cannot meet, a Farkas certificate.
  std::mt19937 rng(2026);
  std::normal_distribution<double> g;
  auto stationarity = [](const Problem& P, const Result& r) {
    VecX v = P.c - P.A.transpose() * r.y_eq;
    for (size_t j = 0; j < P.blocks.size(); ++j)
      for (size_t a = 0; a < P.blocks[j].vars.size(); ++a) v[P.blocks[j].vars[a]] -= P.blocks[j].coef.col(a).dot(r.s[j]);
    return v.cwiseAbs().maxCoeff();
  };
  int infeasible = 0;
  for (int trial = 0; trial < 30; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int p = 4 + trial % 6, free = 1 + trial % std::min(6, p - 1), me = p - free;
    Problem P = random_problem(rng, p, 3, 1 + trial % 2, trial % 4 == 0 ? 1 : 0);
    VecX y0(p);
    for (int i = 0; i < p; ++i) y0[i] = 0.3 * g(rng);
    P.A = MatX(me, p);
    for (int k = 0; k < me; ++k)
      for (int i = 0; i < p; ++i) P.A(k, i) = g(rng);
    P.b = P.A * y0;
    const bool cut = trial % 3 == 2;
    if (cut) {  // y_0 = 10 on the last row, outside the box
      P.A.row(me - 1).setZero();
      P.A(me - 1, 0) = 1;
      P.b[me - 1] = 10;
    }
    Settings reduced, kept;
    reduced.method = kept.method = Method::primal_dual;
    kept.linear_solver = LinearSolver::block_elimination;
    const Result a = solve(P, reduced), b = solve(P, kept);
    EXPECT_EQ(a.info.linear_solver, LinearSolver::dense);
    if (cut) {
      ASSERT_EQ(a.info.status, Status::infeasible);
      ASSERT_EQ(b.info.status, Status::infeasible);
      expect_farkas(P, a.certificate);
      ++infeasible;
      continue;
    }
    ASSERT_EQ(a.info.status, Status::optimal);
    ASSERT_EQ(b.info.status, Status::optimal);
    const double scale = 1 + std::abs(b.info.primal_objective);
    EXPECT_NEAR(a.info.primal_objective, b.info.primal_objective, 1e-8 * scale);
    EXPECT_NEAR(a.info.dual_objective, b.info.dual_objective, 1e-8 * scale);
    EXPECT_LE(a.info.gap, 1e-9 * scale);
    EXPECT_LT((P.A * a.y - P.b).cwiseAbs().maxCoeff(), 1e-12 * (1 + a.y.norm()));
    for (const Block& blk : P.blocks) EXPECT_GE(lambda_min(block_at(blk, a.y)), -1e-8 * scale);
    for (size_t j = 0; j < P.blocks.size(); ++j) EXPECT_TRUE(in_dual_cone(P.blocks[j], a.s[j], 1e-9)) << "block " << j;
    const double size = 1 + P.c.cwiseAbs().maxCoeff() + a.y_eq.cwiseAbs().maxCoeff();
    EXPECT_LT(stationarity(P, a), 1e-8 * size);
    EXPECT_LT(stationarity(P, b), 1e-8 * size);
  }
  EXPECT_GE(infeasible, 10);
}

TEST(Solver, GroupedEliminationMatchesBlockEliminationOnEveryShape) {
  // Grasp-like problems of many small groups: in each, a second-order cone
  // of 3-5 entries on 1-7 of the group's variables (perhaps with a global
  // variable that every group shares, as a closure margin), a scalar on
  // several, a 2 x 2 LMI on some, and bounds on each; 0, 6 or 7 dense
  // equality rows. The grouped elimination (blocks added through their
  // slots, kernels compiled per shape and coupling) and the general block
  // elimination reach the same optimum and dual bound.
  std::mt19937 rng(4242);
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> pick(0, 1 << 20);
  int grouped_runs = 0;
  for (int trial = 0; trial < 24; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int groups = 12 + trial % 5, size = 1 + trial % 7;
    const bool shared = trial % 2 == 1;
    const int p = groups * size + (shared ? 1 : 0), t = p - 1;
    Problem P = empty_problem(p);
    for (int i = 0; i < p; ++i) P.c[i] = g(rng);
    for (int i = 0; i < p; ++i) {
      P.blocks.push_back(scalar({i}, {1}, 3));
      P.blocks.push_back(scalar({i}, {-1}, 3));
    }
    for (int k = 0; k < groups; ++k) {
      std::vector<int> vars;
      for (int i = 0; i < size; ++i) vars.push_back(k * size + i);
      std::vector<int> with_t = vars;
      if (shared) with_t.push_back(t);
      const int d = 3 + (k + trial) % 3;
      MatX coef(d, with_t.size());
      for (int r = 0; r < d; ++r)
        for (size_t a = 0; a < with_t.size(); ++a) coef(r, a) = g(rng);
      VecX offset = VecX::Zero(d);
      offset[0] = 2.0 + std::abs(g(rng));
      for (int r = 1; r < d; ++r) offset[r] = 0.3 * g(rng);
      P.blocks.push_back(arrow(with_t, coef, offset));
      if (size > 1) {
        std::vector<double> w;
        for (size_t a = 0; a < with_t.size(); ++a) w.push_back(g(rng));
        P.blocks.push_back(scalar(with_t, w, 1.0 + std::abs(g(rng))));
      }
      if (pick(rng) % 3 == 0) {
        Block b;
        b.kind = ConeKind::semidefinite;
        b.size = 2;
        b.vars = vars;
        b.coef = MatX(4, vars.size());
        for (size_t a = 0; a < vars.size(); ++a) {
          const double u = g(rng), v = g(rng), w = g(rng);
          b.coef.col(a) << u, v, v, w;
        }
        b.offset = VecX(4);
        b.offset << 2, 0, 0, 2;
        P.blocks.push_back(b);
      }
    }
    const int me = trial % 3 == 0 ? 0 : 5 + trial % 3;
    P.A = MatX(me, p);
    for (int k = 0; k < me; ++k)
      for (int i = 0; i < p; ++i) P.A(k, i) = g(rng);
    P.b = VecX::Zero(me);  // through y = 0, which stays strictly feasible
    Settings grouped, general;
    grouped.method = general.method = Method::primal_dual;
    grouped.linear_solver = LinearSolver::grouped;
    general.linear_solver = LinearSolver::block_elimination;
    const Result a = solve(P, grouped), b = solve(P, general);
    ASSERT_EQ(a.info.status, Status::optimal);
    ASSERT_EQ(b.info.status, Status::optimal);
    grouped_runs += a.info.linear_solver == LinearSolver::grouped;
    EXPECT_EQ(b.info.linear_solver, LinearSolver::block_elimination);
    const double scale = 1 + std::abs(b.info.primal_objective);
    EXPECT_NEAR(a.info.primal_objective, b.info.primal_objective, 1e-8 * scale);
    EXPECT_NEAR(a.info.dual_objective, b.info.dual_objective, 1e-8 * scale);
    EXPECT_LE(a.info.gap, 1e-9 * scale);
    for (const Block& blk : P.blocks) EXPECT_GE(lambda_min(block_at(blk, a.y)), -1e-8 * scale);
    if (me) EXPECT_LT((P.A * a.y).cwiseAbs().maxCoeff(), 1e-9 * (1 + a.y.norm()));
  }
  // (Groups of one variable with a shared global are too short to stand
  // alone: that structure is not grouped, and falls back.)
  EXPECT_GE(grouped_runs, 20);
}

TEST(Solver, UpdatedSettingsRunWhatTheyName) {
  // A Solver set up for one method builds only what that method runs; a
  // later update_settings to another method, linear solver or to the margin
  // must build the rest: each run matches a Solver set up afresh with the
  // same settings.
  std::mt19937 rng(91);
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int p = 3 + trial;
    Problem P = random_problem(rng, p, 2, 1 + trial % 2, trial % 3 == 2 ? 1 : 0);
    Settings pd, barrier, automatic, margin, eliminated;
    pd.method = Method::primal_dual;
    barrier.method = Method::barrier;
    margin.margin_only = true;
    eliminated.method = Method::primal_dual;
    eliminated.linear_solver = LinearSolver::block_elimination;
    const Result fresh_barrier = solve(P, barrier), fresh_margin = solve(P, margin);
    ASSERT_EQ(fresh_barrier.info.status, Status::optimal);
    ASSERT_EQ(fresh_margin.info.status, Status::optimal);
    const double scale = 1 + std::abs(fresh_barrier.info.primal_objective);
    Solver s;
    s.setup(P, trial % 2 ? pd : margin);
    for (const Settings& next : {barrier, automatic, margin, eliminated, pd, barrier}) {
      s.update_settings(next);
      const Result& r = next.method == Method::automatic ? s.solve(VecX::Zero(p)) : s.solve();
      ASSERT_EQ(r.info.status, Status::optimal);
      if (next.margin_only) {
        EXPECT_NEAR(r.info.margin, fresh_margin.info.margin, 1e-7 * (1 + std::abs(fresh_margin.info.margin)));
        EXPECT_EQ(r.info.method, Method::primal_dual);
        continue;
      }
      EXPECT_NEAR(r.info.primal_objective, fresh_barrier.info.primal_objective, 1e-7 * scale);
      // (automatic with a warm start: the barrier method.)
      EXPECT_EQ(r.info.method, next.method == Method::primal_dual ? Method::primal_dual : Method::barrier);
      if (next.linear_solver == LinearSolver::block_elimination)
        EXPECT_EQ(r.info.linear_solver, LinearSolver::block_elimination);
    }
  }
}

TEST(Solver, SettingsAreValidated) {
  Settings s;
  s.max_iterations = 0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = Settings{};
  s.feastol = 0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  Problem P = empty_problem(2);
  P.blocks.push_back(scalar({0, 5}, {1, 1}, 0));
  EXPECT_THROW(solve(P), std::invalid_argument);
}

TEST(Solver, KktSettingsAreValidatedNamingTheField) {
  auto message = [](Settings s) {
    try {
      s.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Settings s;
  s.kkt_proximal = 0;  // (the regularized factorization's shifts would never grow)
  EXPECT_NE(message(s).find("kkt_proximal"), std::string::npos);
  s = Settings{};
  s.kkt_refine_tolerance = -1;
  EXPECT_NE(message(s).find("kkt_refine_tolerance"), std::string::npos);
  s = Settings{};
  s.kkt_refine_passes = -1;
  EXPECT_NE(message(s).find("kkt_refine_passes"), std::string::npos);
}

TEST(Solver, InfoReportsResidualsAndTheTimeOfEachPhase) {
  // The disc by the primal-dual method; minimize 2y - log y by the barrier
  // method.
  const Problem P = disc_problem();
  Settings s;
  Result r = solve(P, s);
  ASSERT_EQ(r.info.status, Status::optimal);
  EXPECT_LE(r.info.primal_residual, s.feastol);
  EXPECT_LE(r.info.dual_residual, s.feastol);
  // Independently of the method's measure: the dual equation c = coef's
  // holds to the same order (coef's columns are e1, e2 in the cone's rows
  // 1, 2, so s's tail is c).
  EXPECT_NEAR(r.s[0][1], -1.0, 1e-7);
  EXPECT_NEAR(r.s[0][2], -1.0, 1e-7);
  const PhaseTimes& t = r.info.phase_times;
  auto total = [](const PhaseTimes& t) {
    return t.start + t.residuals + t.termination + t.scaling + t.kkt_factor + t.affine + t.centering + t.combined +
           t.step_length + t.update;
  };
  EXPECT_EQ(total(t), 0.0);  // not asked for
  s.time_phases = true;
  r = solve(P, s);
  ASSERT_EQ(r.info.status, Status::optimal);
  EXPECT_GT(r.info.phase_times.kkt_factor, 0.0);
  EXPECT_GT(r.info.phase_times.affine, 0.0);
  EXPECT_GT(r.info.phase_times.combined, 0.0);
  EXPECT_LE(total(r.info.phase_times), r.info.solve_time_us * 1.0001 + 1.0);  // the phases are inside the solve

  Problem L = empty_problem(1);
  L.c << 2;
  L.blocks.push_back(scalar({0}, {1}, 0, true));
  const Result b = solve(L, s);
  ASSERT_EQ(b.info.status, Status::optimal);
  EXPECT_EQ(b.info.method, Method::barrier);
  EXPECT_GT(b.info.phase_times.kkt_factor, 0.0);   // its Newton steps
  EXPECT_GT(b.info.phase_times.termination, 0.0);  // its certificates
  EXPECT_EQ(b.info.phase_times.scaling, 0.0);      // no NT scaling in a barrier method
  EXPECT_EQ(b.info.phase_times.affine, 0.0);
}
