// The solver's hot loop allocates nothing after setup: every malloc made
// while solving is counted (glibc's allocator is wrapped), and the count must
// be zero for LP, SOCP, SDP and log-det problems and for grasp forms.
#include <gtest/gtest.h>

#include <execinfo.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "example_files.hpp"
#include "grasplmi/analysis.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
thread_local bool t_in_hook = false;

void note() {
  if (!g_counting.load() || t_in_hook) return;
  ++g_allocations;
  if (std::getenv("GRASPLMI_ALLOC_TRACE")) {
    t_in_hook = true;
    void* frames[16];
    const int n = backtrace(frames, 16);
    backtrace_symbols_fd(frames, n, 2);
    t_in_hook = false;
  }
}
}  // namespace

extern "C" void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}

using namespace grasplmi;

namespace {
long allocations_during_solve(const solver::Problem& problem, solver::Settings s = {}) {
  solver::Solver solver;
  solver.setup(problem, s);
  solver.solve();  // first solve may touch lazily sized buffers of the runtime
  g_allocations = 0;
  g_counting = true;
  const solver::Status cold = solver.solve().info.status;
  g_counting = false;
  const VecX y = solver.result().y;  // (copied outside the count)
  g_counting = true;
  const solver::Status warm = solver.solve(y).info.status;
  g_counting = false;
  // A count is only worth something for solves that did their whole work.
  EXPECT_EQ(cold, solver::Status::optimal);
  EXPECT_EQ(warm, solver::Status::optimal);
  return g_allocations.load();
}

GraspProblem paper() { return example_files::load("paper_ball.json"); }
}  // namespace

TEST(NoAllocation, GraspFormsEveryObjective) {
  const GraspProblem p = paper();
  for (auto t : {ObjectiveType::min_normal, ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all,
                 ObjectiveType::min_max_force, ObjectiveType::max_margin}) {
    const ConicForm form = conic_form(p, Analysis::optimize, Objective{t, std::vector<double>(4, 0.6)});
    for (auto method : {solver::Method::primal_dual, solver::Method::barrier}) {
      solver::Settings s;
      s.margin_only = form.margin_only;
      s.method = method;
      EXPECT_EQ(allocations_during_solve(form.problem, s), 0) << to_string(t) << " " << to_string(method);
    }
  }
  // The x-space form with G x = F as equality rows.
  GraspProblem x_space = p;
  x_space.internal_basis.reset();
  const ConicForm form = conic_form(x_space, Analysis::optimize, Objective{ObjectiveType::min_normal, {1, 1, 1, 1}});
  const ConicForm closure = conic_form(x_space, Analysis::closure);
  // Every linear solver of the primal-dual method that this structure allows.
  for (auto ls : {solver::LinearSolver::automatic, solver::LinearSolver::grouped,
                  solver::LinearSolver::block_elimination}) {
    solver::Settings s;
    s.linear_solver = ls;
    EXPECT_EQ(allocations_during_solve(form.problem, s), 0) << to_string(ls);
    s.margin_only = true;
    EXPECT_EQ(allocations_during_solve(closure.problem, s), 0) << to_string(ls);
  }
  // A grasp of 12 contacts: the closure margin's t is in more than 32 blocks,
  // a global variable of the grouped elimination.
  GraspProblem many = x_space;
  many.contacts.clear();
  for (int i = 0; i < 12; ++i) {
    Contact c = x_space.contacts[i % 4];
    c.position = Vec3(std::cos(0.5 * i), std::sin(0.5 * i), 0.3 * (i % 3) - 0.3);
    c.frame = frame_from_normal(-c.position.normalized());
    many.contacts.push_back(c);
  }
  many.hand.reset();  // (its Jacobian has the four contacts' columns)
  many.force_bounds.reset();
  many.admissible_basis.reset();
  solver::Settings s;
  s.margin_only = true;
  const ConicForm many_closure = conic_form(many, Analysis::closure);
  EXPECT_EQ(allocations_during_solve(many_closure.problem, s), 0);
  const auto r = solver::solve(many_closure.problem, s);
  EXPECT_EQ(r.info.status, solver::Status::optimal);
  EXPECT_EQ(r.info.linear_solver, solver::LinearSolver::grouped);
  // Its z-form (x = G# F + V z): dense in z, the dense back end's wide kernels.
  many.internal_basis = analyze_grasp_map(grasp_map(many.contacts), true).null_space;
  const ConicForm z_form =
      conic_form(many, Analysis::optimize, Objective{ObjectiveType::min_normal, std::vector<double>(12, 1.0)});
  EXPECT_EQ(allocations_during_solve(z_form.problem), 0);
  EXPECT_EQ(solver::solve(z_form.problem).info.linear_solver, solver::LinearSolver::dense);
}

TEST(NoAllocation, ColdSolvesSetUpWithoutWarmStarts) {
  // Setup without the barrier method's parts still sizes all a cold solve
  // of the automatic method needs.
  const GraspProblem p = paper();
  for (auto t : {ObjectiveType::min_normal, ObjectiveType::min_max_force, ObjectiveType::max_margin}) {
    const ConicForm form = conic_form(p, Analysis::optimize, Objective{t, std::vector<double>(4, 0.6)});
    solver::Settings s;
    s.margin_only = form.margin_only;
    s.warm_start = false;
    solver::Solver solver;
    solver.setup(form.problem, s);
    solver.solve();
    g_allocations = 0;
    g_counting = true;
    const solver::Status st = solver.solve().info.status;
    g_counting = false;
    EXPECT_EQ(st, solver::Status::optimal) << to_string(t);
    EXPECT_EQ(g_allocations.load(), 0) << to_string(t);
  }
}

TEST(NoAllocation, SemidefiniteBlock) {
  solver::Problem P;
  P.num_variables = 2;
  P.c = Eigen::Vector2d(1, 1);
  P.A = solver::MatX::Zero(0, 2);
  P.b = solver::VecX::Zero(0);
  solver::Block b;
  b.kind = solver::ConeKind::semidefinite;
  b.size = 2;
  b.vars = {0, 1};
  b.coef = solver::MatX::Zero(4, 2);
  b.coef(0, 0) = b.coef(3, 1) = 1;
  b.offset = solver::VecX::Zero(4);
  b.offset[1] = b.offset[2] = 1;
  P.blocks.push_back(b);
  for (auto method : {solver::Method::primal_dual, solver::Method::barrier}) {
    solver::Settings s;
    s.method = method;
    EXPECT_EQ(allocations_during_solve(P, s), 0) << to_string(method);
  }
}

TEST(NoAllocation, TheCounterCounts) {
  g_allocations = 0;
  g_counting = true;
  solver::VecX v(1000);  // must be seen, or the zero above proves nothing
  v.setZero();
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(NoAllocation, UpdatesOfOneStructureAllocateNothing) {
  // A batch worker's path: a solver set up on one grasp's closure and then
  // updated with another of the same structure. The update writes into what
  // setup allocated, the equality rows' QR included (the SVD, for rows short
  // of full rank, is the exception: not this grasp's).
  GraspProblem first = paper();
  first.internal_basis.reset();
  GraspProblem second = first;
  for (size_t i = 0; i < second.contacts.size(); ++i) {
    Contact& c = second.contacts[i];
    c.position += Vec3(0.01 * static_cast<double>(i), -0.02, 0.015);
    c.frame = frame_from_normal(c.frame.n + Vec3(0.03, -0.01 * static_cast<double>(i), 0.02));
  }
  const ConicForm a = conic_form(first, Analysis::closure), b = conic_form(second, Analysis::closure);
  solver::Settings s;
  s.margin_only = true;
  solver::Solver solver;
  solver.setup(a.problem, s);
  solver.solve();
  solver.update(b.problem);  // (sizes anything the first update touches lazily)
  solver.solve();
  g_allocations = 0;
  g_counting = true;
  solver.update(a.problem);
  const solver::Status status = solver.solve().info.status;
  g_counting = false;
  EXPECT_EQ(status, solver::Status::optimal);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(solver.setups(), 1);
}
