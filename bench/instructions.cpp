// The whole library call, repeated, for instruction counts under callgrind
// (bench/instructions.sh runs it for N and 2N calls and takes the
// difference, which setup, loading and the first call's page faults leave
// out): the paper's example under three objectives and random grasps of 16
// and 1000 point contacts under min_normal. With `solve`, the conic problem
// is formed and the Solver set up once, and only its solve is repeated;
// with `reuse`, the whole call goes through one GraspSolver (set up on the
// first call, updated in place on the others), as the plain calls go
// through their thread's workspace; with `cold`, every call is the first of
// its shape (a new GraspSolver each: formulation, setup and solve from
// nothing). `paper_trajectory` is the trajectory of section V.C, a call
// one run (the start and 100 warm-started steps), its solves counted apart
// by instructions.sh. `k4_closure`, `k16_closure`, `k64_closure` and `k256_closure` are the
// closure of those grasps, with `gradient` the margin's gradient too.
//
//   bench_instructions PROBLEM CALLS [solve | reuse | cold | gradient]     PROBLEM: paper_min_normal |
//     paper_min_max_force | paper_maxdet_all | k16_min_normal | k1000_min_normal | paper_trajectory |
//     k4_closure | k16_closure | k64_closure | k256_closure
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "example_files.hpp"
#include "grasplmi/analysis.hpp"
#include "grasplmi/solver/solver.hpp"
#include "grasplmi/trajectory.hpp"

using namespace grasplmi;

namespace {

/// k point contacts at random on the unit ball, normals inward, mu 0.6,
/// holding a unit weight within bounds: the same grasp on every run.
GraspProblem sphere_grasp(int k) {
  std::mt19937 rng(20261216);
  std::normal_distribution<double> g;
  GraspProblem p;
  for (int i = 0; i < k; ++i) {
    Vec3 x(g(rng), g(rng), g(rng));
    x.normalize();
    Contact c;
    c.model = ContactModel::point_friction;
    c.mu = 0.6;
    c.position = x;
    c.frame = frame_from_normal(-x);
    p.contacts.push_back(c);
  }
  p.wrench << 0, 0, 1, 0, 0, 0;
  p.force_bounds = ForceBounds{VecX::Constant(3 * k, -5), VecX::Constant(3 * k, 5)};
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 4 ? argv[3] : "";
  if ((argc != 3 && argc != 4) ||
      (argc == 4 && mode != "solve" && mode != "reuse" && mode != "cold" && mode != "gradient")) {
    std::fprintf(stderr, "usage: bench_instructions PROBLEM CALLS [solve | reuse | cold | gradient]\n");
    return 2;
  }
  const bool solve_only = mode == "solve";
  const std::string name = argv[1];
  const int calls = std::atoi(argv[2]);
  GraspProblem p;
  ObjectiveType type = ObjectiveType::min_normal;
  if (name == "paper_trajectory") {
    if (!mode.empty()) return 2;
    const GraspProblem paper = example_files::load("paper_ball.json");
    int failed = 0;
    for (int i = 0; i < calls; ++i)
      failed += run_trajectory(paper, paper.objective_or_default(), TrajectorySetup{}).failed_steps;
    return failed == 0 ? 0 : 1;
  }
  if (name == "k4_closure" || name == "k16_closure" || name == "k64_closure" || name == "k256_closure") {
    if (!mode.empty() && mode != "gradient") return 2;
    const GraspProblem grasp = sphere_grasp(std::atoi(name.c_str() + 1));
    AnalysisOptions options;
    options.gradient = mode == "gradient";
    int answered = 0;
    for (int i = 0; i < calls; ++i) {
      const GraspResult r = force_closure(grasp, options);
      answered += r.margin && (r.gradient.has_value() == options.gradient);
    }
    return answered == calls ? 0 : 1;
  }
  if (mode == "gradient") return 2;
  if (name.rfind("paper_", 0) == 0) {
    p = example_files::load("paper_ball.json");
    const std::string objective = name.substr(6);
    if (objective == "min_max_force") type = ObjectiveType::min_max_force;
    else if (objective == "maxdet_all") type = ObjectiveType::maxdet_all;
    else if (objective != "min_normal") return 2;
  } else if (name == "k16_min_normal") {
    p = sphere_grasp(16);
  } else if (name == "k1000_min_normal") {
    p = sphere_grasp(1000);
  } else {
    std::fprintf(stderr, "unknown problem %s\n", name.c_str());
    return 2;
  }
  const Objective objective{type, std::vector<double>(p.contacts.size(), type == ObjectiveType::maxdet_all ? 0.01 : 1.0)};
  int solved = 0;
  if (solve_only) {
    const ConicForm form = conic_form(p, Analysis::optimize, objective);
    solver::Settings settings;
    settings.margin_only = form.margin_only;
    solver::Solver solver;
    solver.setup(form.problem, settings);
    for (int i = 0; i < calls; ++i) solved += solver.solve().info.status == solver::Status::optimal;
  } else if (mode == "reuse") {
    GraspSolver grasp_solver(Analysis::optimize, objective);
    for (int i = 0; i < calls; ++i) solved += grasp_solver.solve(p).status == solver::Status::optimal;
  } else if (mode == "cold") {
    for (int i = 0; i < calls; ++i)
      solved += GraspSolver(Analysis::optimize, objective).solve(p).status == solver::Status::optimal;
  } else {
    for (int i = 0; i < calls; ++i) solved += force_optimization(p, objective).status == solver::Status::optimal;
  }
  if (solved != calls) {
    std::fprintf(stderr, "%s: %d of %d calls optimal\n", name.c_str(), solved, calls);
    return 1;
  }
  return 0;
}
