// Solver speed on the paper's example (every objective) and on random grasps
// of 4 to 1000 contacts, in one run on one machine, against CSDP and DSDP on
// the same SDP form and GLPK on the 8-facet linearized LP; and the paper's
// 100-step trajectory. bench/report.py prints medians and ratios.
#include <benchmark/benchmark.h>

#include <fstream>
#include <random>
#include <sstream>

#include "../tests/csdp_reference.hpp"
#include "../tests/dsdp_reference.hpp"
#include "../tests/example_files.hpp"
#include "../tests/glpk_reference.hpp"
#include "grasplmi/analysis.hpp"
#include "grasplmi/trajectory.hpp"

using namespace grasplmi;

namespace {
/// k point contacts with friction on a unit sphere, squeezed inward, with
/// force bounds; feasible for the wrench of a small weight.
GraspProblem random_grasp(int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  GraspProblem p;
  for (int i = 0; i < k; ++i) {
    Vec3 d;
    do d = Vec3(U(rng), U(rng), U(rng));
    while (d.norm() < 0.2 || d.norm() > 1);
    d.normalize();
    Contact c;
    c.model = ContactModel::point_friction;
    c.position = d;
    c.frame = frame_from_normal(-d);
    c.mu = 0.5;
    p.contacts.push_back(c);
  }
  p.wrench << 0, 0, 0.1 * k / 4.0, 0, 0, 0;
  const int m = p.wrench_size();
  p.force_bounds = ForceBounds{VecX::Constant(m, -10), VecX::Constant(m, 10)};
  p.objective = Objective{ObjectiveType::min_normal, std::vector<double>(k, 1.0)};
  return p;
}

void run_grasplmi(benchmark::State& state, const ConicForm& form,
                  solver::Method method = solver::Method::automatic,
                  solver::LinearSolver linear_solver = solver::LinearSolver::automatic, double tolerance = 0) {
  solver::Settings s;
  s.margin_only = form.margin_only;
  s.method = method;
  s.linear_solver = linear_solver;
  if (tolerance > 0) s.abstol = s.reltol = s.feastol = tolerance;
  solver::Solver solver;
  solver.setup(form.problem, s);
  int iterations = 0;
  for (auto _ : state) {
    const auto& r = solver.solve();
    benchmark::DoNotOptimize(r.y.data());
    iterations = r.info.iterations;
    if (r.info.status != solver::Status::optimal) state.SkipWithError("not optimal");
  }
  state.counters["solver_iterations"] = iterations;
}

/// The whole library call a planner pays for each grasp: formulation, rank
/// analysis, setup, solve and the answer's checks.
/// The whole call again and again on one thread: after the first, through
/// the thread's workspace (up to 64 contacts; larger grasps set up each call).
void run_whole_call(benchmark::State& state, const GraspProblem& p, Analysis analysis) {
  for (auto _ : state) {
    const GraspResult r = analysis == Analysis::feasibility ? force_feasibility(p) : force_optimization(p);
    benchmark::DoNotOptimize(r.iterations);
    if (!r.feasible) state.SkipWithError("no answer");
  }
}

/// The whole call as the first of its shape: a new GraspSolver each time
/// (formulation, setup and solve from nothing).
void run_cold_call(benchmark::State& state, const GraspProblem& p, Analysis analysis) {
  for (auto _ : state) {
    GraspSolver fresh(analysis);
    const GraspResult& r = fresh.solve(p);
    benchmark::DoNotOptimize(r.iterations);
    if (!r.feasible) state.SkipWithError("no answer");
  }
}

/// CSDP's setup and solve (easy_sdp, which reads param.csdp each call:
/// CSDP's library offers no other way to set its parameters); its data are
/// built, and its working folder entered, outside the timed loop.
void run_csdp(benchmark::State& state, const ConicForm& form) {
  const csdp_reference::Prepared prepared(form.problem);
  const csdp_reference::QuietFolder quiet;
  for (auto _ : state) {
    const auto a = prepared.solve();
    benchmark::DoNotOptimize(a.dual);
    if (a.status != 0) state.SkipWithError("CSDP did not solve it");
  }
}

/// grasplmi's setup and solve from the conic problem: the span CSDP's and
/// DSDP's rows time.
void run_grasplmi_setup_solve(benchmark::State& state, const ConicForm& form) {
  solver::Settings s;
  s.margin_only = form.margin_only;
  s.warm_start = false;
  for (auto _ : state) {
    solver::Solver solver;
    solver.setup(form.problem, s);
    const auto& r = solver.solve();
    benchmark::DoNotOptimize(r.y.data());
    if (r.info.status != solver::Status::optimal) state.SkipWithError("not optimal");
  }
}

void run_dsdp(benchmark::State& state, const ConicForm& form) {
  dsdp_reference::Solver dsdp(form.problem);
  for (auto _ : state) {
    int status = 0;
    benchmark::DoNotOptimize(dsdp.solve(&status));
    if (status != 1) state.SkipWithError("DSDP did not converge");
  }
}

/// GLPK's simplex from its standard basis each time (no warm start), the
/// way a tool would solve a fresh grasp.
void run_glpk(benchmark::State& state, const GraspProblem& p, int facets) {
  glp_prob* lp = glpk_reference::build(p, facets);
  glp_scale_prob(lp, GLP_SF_AUTO);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.tm_lim = 5000;  // ms: its simplex cycles on some large degenerate grasps
  for (auto _ : state) {
    glp_std_basis(lp);
    if (glp_simplex(lp, &parm) != 0) {
      state.SkipWithError("GLPK: simplex failed or ran out of time (5 s)");
      break;
    }
    benchmark::DoNotOptimize(glp_get_obj_val(lp));
  }
  if (glp_get_status(lp) != GLP_OPT) state.SkipWithError("GLPK: not optimal");
  glp_delete_prob(lp);
}

void register_paper() {
  static std::vector<std::pair<std::string, ConicForm>> forms;
  const GraspProblem paper = example_files::load("paper_ball.json");
  forms.emplace_back("paper/feasibility_margin", conic_form(paper, Analysis::feasibility));
  for (auto t : {ObjectiveType::min_normal, ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all,
                 ObjectiveType::min_max_force, ObjectiveType::max_margin}) {
    Objective o{t, std::vector<double>(4, t == ObjectiveType::maxdet_all ? 0.01 : 0.6)};
    forms.emplace_back("paper/" + std::string(to_string(t)), conic_form(paper, Analysis::optimize, o));
  }
  for (auto& [name, form] : forms) {
    benchmark::RegisterBenchmark(("grasplmi/" + name).c_str(), [&form = form](benchmark::State& s) { run_grasplmi(s, form); });
    // CSDP has no log-det objective: it is a peer for the linear objectives.
    const bool linear = name.find("maxdet") == std::string::npos;
    // The barrier method on the same linear problems: the primal-dual method's own peer.
    if (linear)
      benchmark::RegisterBenchmark(("grasplmi_barrier/" + name).c_str(), [&form = form](benchmark::State& s) {
        run_grasplmi(s, form, solver::Method::barrier);
      });
    if (form.problem.A.rows() == 0 && !form.margin_only && linear) {
      benchmark::RegisterBenchmark(("csdp/" + name).c_str(), [&form = form](benchmark::State& s) { run_csdp(s, form); });
      benchmark::RegisterBenchmark(("grasplmi_setup_solve/" + name).c_str(),
                                   [&form = form](benchmark::State& s) { run_grasplmi_setup_solve(s, form); });
      // grasplmi at CSDP's tolerances (1e-8 on the gap and the residuals;
      // grasplmi's defaults are 1e-9): the two at equal accuracy.
      benchmark::RegisterBenchmark(("grasplmi_tol8/" + name).c_str(), [&form = form](benchmark::State& s) {
        run_grasplmi(s, form, solver::Method::automatic, solver::LinearSolver::automatic, 1e-8);
      });
      benchmark::RegisterBenchmark(("dsdp/" + name).c_str(), [&form = form](benchmark::State& s) { run_dsdp(s, form); });
    }
  }
  // The 8-facet LP of the paper's example (x-space, min_normal): GLPK and ours.
  static GraspProblem paper_lp = paper;
  paper_lp.internal_basis.reset();
  paper_lp.objective = Objective{ObjectiveType::min_normal, std::vector<double>(4, 0.6)};
  paper_lp.linearize = 8;
  static ConicForm paper_lp_form = conic_form(paper_lp, Analysis::optimize);
  benchmark::RegisterBenchmark("grasplmi/paper_lp8/min_normal", [](benchmark::State& s) { run_grasplmi(s, paper_lp_form); });
  benchmark::RegisterBenchmark("glpk/paper_lp8/min_normal", [](benchmark::State& s) { run_glpk(s, paper_lp, 8); });
  // The paper's trajectory: 100 warm-started maxdet2 solves (plus the start).
  benchmark::RegisterBenchmark("grasplmi/trajectory/100_steps", [paper](benchmark::State& s) {
    const Objective o = paper.objective_or_default();
    for (auto _ : s) benchmark::DoNotOptimize(run_trajectory(paper, o, TrajectorySetup{}).total_iterations);
  });
  // Whole calls on the paper's example (its min_normal and the margin).
  static GraspProblem paper_min_normal = paper;
  paper_min_normal.objective = Objective{ObjectiveType::min_normal, std::vector<double>(4, 0.6)};
  benchmark::RegisterBenchmark("grasplmi_whole/paper/min_normal", [](benchmark::State& s) {
    run_whole_call(s, paper_min_normal, Analysis::optimize);
  });
  benchmark::RegisterBenchmark("grasplmi_whole/paper/feasibility_margin", [](benchmark::State& s) {
    run_whole_call(s, paper_min_normal, Analysis::feasibility);
  });
  benchmark::RegisterBenchmark("grasplmi_cold/paper/min_normal", [](benchmark::State& s) {
    run_cold_call(s, paper_min_normal, Analysis::optimize);
  });
  benchmark::RegisterBenchmark("grasplmi_cold/paper/feasibility_margin", [](benchmark::State& s) {
    run_cold_call(s, paper_min_normal, Analysis::feasibility);
  });
  static std::vector<std::pair<int, GraspProblem>> problems;
  static std::vector<std::pair<int, ConicForm>> grasps;
  for (int k : {4, 16, 64, 256, 1000, 4000}) {
    problems.emplace_back(k, random_grasp(k, 7));
    grasps.emplace_back(k, conic_form(problems.back().second, Analysis::optimize));
  }
  for (auto& [k, p] : problems)
    benchmark::RegisterBenchmark(("grasplmi_whole/random_min_normal/contacts:" + std::to_string(k)).c_str(),
                                 [&p = p](benchmark::State& s) { run_whole_call(s, p, Analysis::optimize); });
  for (auto& [k, p] : problems)
    benchmark::RegisterBenchmark(("grasplmi_cold/random_min_normal/contacts:" + std::to_string(k)).c_str(),
                                 [&p = p](benchmark::State& s) { run_cold_call(s, p, Analysis::optimize); });
  for (auto& [k, form] : grasps) {
    benchmark::RegisterBenchmark(("grasplmi/random_min_normal/contacts:" + std::to_string(k)).c_str(),
                                 [&form = form](benchmark::State& s) { run_grasplmi(s, form); });
    if (k > 1000) continue;  // (the peers below at the sizes they manage)
    if (k <= 16)
      benchmark::RegisterBenchmark(("grasplmi_barrier/random_min_normal/contacts:" + std::to_string(k)).c_str(),
                                   [&form = form](benchmark::State& s) { run_grasplmi(s, form, solver::Method::barrier); });
    // The primal-dual method with the general block elimination rather than
    // the grouped one: the grouped elimination's own peer.
    benchmark::RegisterBenchmark(("grasplmi_elimination/random_min_normal/contacts:" + std::to_string(k)).c_str(),
                                 [&form = form](benchmark::State& s) {
                                   run_grasplmi(s, form, solver::Method::primal_dual,
                                                solver::LinearSolver::block_elimination);
                                 });
  }
  // The same grasps as 8-facet LPs: GLPK, and grasplmi's own solver.
  static std::vector<std::pair<int, GraspProblem>> lps;
  static std::vector<std::pair<int, ConicForm>> lp_forms;
  for (int k : {4, 16, 64, 256, 1000}) {
    GraspProblem p = random_grasp(k, 7);
    p.linearize = 8;
    lps.emplace_back(k, p);
    lp_forms.emplace_back(k, conic_form(p, Analysis::optimize));
  }
  for (size_t i = 0; i < lps.size(); ++i) {
    const std::string suffix = "random_lp8/contacts:" + std::to_string(lps[i].first);
    benchmark::RegisterBenchmark(("glpk/" + suffix).c_str(), [i](benchmark::State& s) { run_glpk(s, lps[i].second, 8); });
    benchmark::RegisterBenchmark(("grasplmi/" + suffix).c_str(), [i](benchmark::State& s) { run_grasplmi(s, lp_forms[i].second); });
  }
  // The same grasps in the paper's form x = G# F + V z (no equality rows),
  // which CSDP takes; dense in z (cost ~ k^3 for both), so only small ones.
  static std::vector<std::pair<int, ConicForm>> reduced;
  for (int k : {4, 16}) {
    GraspProblem p = random_grasp(k, 7);
    p.internal_basis = analyze_grasp_map(grasp_map(p.contacts), true).null_space;
    reduced.emplace_back(k, conic_form(p, Analysis::optimize));
  }
  for (auto& [k, form] : reduced) {
    const std::string suffix = "random_min_normal_z/contacts:" + std::to_string(k);
    benchmark::RegisterBenchmark(("grasplmi/" + suffix).c_str(), [&form = form](benchmark::State& s) { run_grasplmi(s, form); });
    benchmark::RegisterBenchmark(("grasplmi_setup_solve/" + suffix).c_str(),
                                 [&form = form](benchmark::State& s) { run_grasplmi_setup_solve(s, form); });
    benchmark::RegisterBenchmark(("csdp/" + suffix).c_str(), [&form = form](benchmark::State& s) { run_csdp(s, form); });
    benchmark::RegisterBenchmark(("dsdp/" + suffix).c_str(), [&form = form](benchmark::State& s) { run_dsdp(s, form); });
  }
}
}  // namespace

int main(int argc, char** argv) {
  register_paper();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
