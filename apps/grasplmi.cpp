// The grasplmi command: parse the command line, read the problem, call the
// library, print its JSON. Bad input exits 2 with one message on stderr and
// nothing on stdout.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>

#include "grasplmi/analysis.hpp"
#include "grasplmi/batch.hpp"
#include "grasplmi/check.hpp"
#include "grasplmi/problem.hpp"
#include "grasplmi/report.hpp"
#include "grasplmi/trajectory.hpp"

#include <unistd.h>

namespace {

constexpr int kBadInput = 2;
constexpr int kInternalError = 3;

std::string read_input(const std::string& path) {
  return path == "-" ? grasplmi::read_problem_stream(std::cin) : grasplmi::read_problem_file(path);
}

grasplmi::GraspProblem load(const std::string& path) {
  std::vector<std::string> warnings;
  // Relative URDF paths are read from the problem file's folder (stdin: from here).
  const std::string base_dir = path == "-" ? "" : std::filesystem::path(path).parent_path().string();
  grasplmi::GraspProblem p = grasplmi::parse_problem(read_input(path), &warnings, base_dir);
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  return p;
}

/// `--trace FILE.csv`: one row per interior-point iterate with, per contact,
/// the normal force, the weighted tangential norm and the torsion.
class TraceWriter {
 public:
  TraceWriter(const std::string& path, const grasplmi::GraspProblem& p) : out_(path), contacts_(p.contacts) {
    if (!out_) throw grasplmi::ProblemError("--trace", "cannot write '" + path + "'");
    out_ << "iteration,phase";
    for (size_t i = 0; i < contacts_.size(); ++i)
      out_ << ",normal_" << i + 1 << ",weighted_tangential_" << i + 1 << ",torsion_" << i + 1;
    out_ << ",objective,gap\n";
    out_.precision(12);
  }
  void operator()(const grasplmi::TraceRow& row) {
    out_ << row.iteration << "," << (row.phase1 ? "feasibility" : "optimization");
    for (const auto& c : grasplmi::contact_forces(contacts_, row.x))
      out_ << "," << c.normal << "," << c.weighted_tangential << "," << c.torsion;
    out_ << "," << row.objective << ",";
    if (std::isfinite(row.gap)) out_ << row.gap;
    out_ << "\n";
  }

 private:
  std::ofstream out_;
  std::vector<grasplmi::Contact> contacts_;
};

grasplmi::Objective chosen_objective(const grasplmi::GraspProblem& problem, const std::string& objective,
                                     const std::string& weights) {
  return grasplmi::choose_objective(problem, objective,
                                    weights.empty() ? std::vector<double>() : grasplmi::parse_weights(weights, problem.contacts.size()));
}

/// The comma-separated numbers of option `name` (a ProblemError naming it
/// where one is not a number).
std::vector<double> numbers_of(const std::string& name, const std::string& text) {
  if (text.empty()) throw grasplmi::ProblemError(name, "expected comma-separated numbers, got none");
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw grasplmi::ProblemError(name, "expected comma-separated numbers, got \"" + text + "\"");
    }
  }
  return out;
}

int run_trajectory_command(const grasplmi::GraspProblem& problem, const std::string& objective,
                           const std::string& weights, int steps, double step_deg,
                           const std::optional<std::string>& increments,
                           bool world, const std::string& csv) {
  grasplmi::TrajectorySetup setup;
  setup.steps = steps;
  setup.step_deg = step_deg;
  setup.wrench_fixed_in_world = world;
  if (increments) setup.increments = numbers_of("--increments", *increments);
  // (everything checked before the CSV is created: a refused run writes nothing)
  grasplmi::check_trajectory(problem, setup);
  const grasplmi::Objective chosen = chosen_objective(problem, objective, weights);
  std::ofstream out(csv);
  if (!out) throw grasplmi::ProblemError("--csv", "cannot write '" + csv + "'");
  const bool tty = isatty(2);
  const auto rep = grasplmi::run_trajectory(problem, chosen, setup,
                                            [tty](int step, int total) {
                                              if (tty) std::cerr << "\rtrajectory: step " << step << "/" << total << std::flush;
                                              if (tty && step == total) std::cerr << "\n";
                                            });
  const size_t k = problem.contacts.size();
  out << "step,angle_deg,status";
  for (size_t l = 0; l < static_cast<size_t>(problem.wrench_size()); ++l) out << ",x" << l;
  for (size_t i = 0; i < k; ++i) out << ",normal_" << i + 1 << ",tangential_" << i + 1 << ",torsion_" << i + 1;
  out << ",objective,iterations,solve_time_us\n";
  out.precision(17);  // (every digit: a force of 1e-12 is not 0)
  for (const auto& s : rep.steps) {
    out << s.step << "," << s.angle_deg << "," << grasplmi::solver::to_string(s.result.status);
    // (empty cells: what a failed step did not compute)
    for (int l = 0; l < problem.wrench_size(); ++l) {
      out << ",";
      if (s.result.x) out << (*s.result.x)[l];
    }
    if (s.result.x) {
      for (const auto& c : s.result.contacts) out << "," << c.normal << "," << c.tangential << "," << c.torsion;
    } else {
      for (size_t i = 0; i < k; ++i) out << ",,,";
    }
    out << ",";
    if (s.result.objective) out << *s.result.objective;
    out << "," << s.result.iterations << "," << s.result.solve_time_us << "\n";
  }
  std::cout << grasplmi::trajectory_json(rep, csv) << "\n";
  return 0;
}

/// A progress line on stderr, redrawn in place (only on a terminal).
class ProgressBar {
 public:
  void operator()(size_t done, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - start_).count();
    std::cerr << "\rbatch: " << done << " problems";
    if (fraction >= 0) {
      const int width = 30, filled = static_cast<int>(fraction * width + 0.5);
      std::cerr << " [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
                << static_cast<int>(fraction * 100 + 0.5) << "%";
    }
    if (seconds > 0) std::cerr << ", " << static_cast<long>(done / seconds) << "/s" << std::flush;
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

int run_batch_command(const std::string& path, grasplmi::Analysis analysis, int threads, int linearize) {
  std::ifstream file_in;
  std::istream* in = &std::cin;
  std::optional<size_t> size;
  std::string base_dir;
  if (path != "-") {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::cerr << "error: cannot read problem file '" << path << "': not a regular file\n";
      return kBadInput;
    }
    file_in.open(path, std::ios::binary);
    if (!file_in) {
      std::cerr << "error: cannot read problem file '" << path << "'\n";
      return kBadInput;
    }
    in = &file_in;
    const auto bytes = std::filesystem::file_size(path, ec);
    if (!ec) size = static_cast<size_t>(bytes);
    base_dir = std::filesystem::path(path).parent_path().string();
  }
  std::ios::sync_with_stdio(false);
  const bool tty = isatty(2);
  ProgressBar bar;
  grasplmi::BatchOptions options;
  options.analysis = analysis;
  options.threads = threads;
  options.base_dir = base_dir;
  options.linearize = linearize;
  options.input_size = size;
  // Redraw at most ~20 times a second: a terminal is slower than the solver.
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  options.progress = [&](size_t done, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty || now - last < std::chrono::milliseconds(50)) return;
    last = now;
    bar(done, fraction);
  };
  const grasplmi::BatchSummary s = grasplmi::run_batch(*in, std::cout, options);
  if (tty) bar(s.lines, size ? 1.0 : -1.0);
  if (tty) std::cerr << "\n";
  if (s.errors) std::cerr << "batch: " << s.errors << " of " << s.lines << " lines refused\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grasplmi: grasp analysis as linear matrix inequality problems (Han, Trinkle, Li 2000).\n"
      "Reads a grasp problem (JSON, see docs/problem-format.md) and prints one JSON object on stdout.\n"
      "Exit status: 0 when the problem was analysed (whatever the verdict), 2 on bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grasplmi 0.1.0");

  std::string file, trace, objective, weights;
  const std::string file_help = "problem file (JSON), or - for standard input";
  const std::string trace_help =
      "write every interior-point iterate as CSV: per contact the normal force, the weighted tangential\n"
      "norm and the torsion, then the objective and the certified gap (the data of the paper's Figs. 1-5)";

  auto* inspect = app.add_subcommand(
      "inspect",
      "Print the grasp model: m, rank and singular values of the grasp map G, G itself, an orthonormal\n"
      "null-space basis (m rows), each contact's frame (t1, t2, n), position, model and LMI block size.");
  inspect->add_option("FILE", file, file_help)->required();

  // The three analyses share FILE and --trace.
  int linearize = 0;
  const std::string linearize_help =
      "replace every friction cone by its inscribed pyramid of N facets (N >= 3) and solve the LP: the\n"
      "linearization the paper argues against, as a baseline (soft contacts: 2N facets, see docs/design.md)";
  auto add_linearize = [&](CLI::App* sub) {
    sub->add_option("--linearize", linearize, linearize_help)->check(CLI::Range(3, grasplmi::limits::kFacets));
  };
  std::string method;
  auto add_method = [&](CLI::App* sub) {
    sub->add_option("--method", method,
                    "interior-point method: automatic (primal-dual for linear objectives, barrier for maxdet\n"
                    "and warm starts) | primal_dual | barrier (overrides the file's solver.method)")
        ->check(CLI::IsMember({"automatic", "primal_dual", "barrier"}));
  };
  bool verbose = false;
  auto analysis = [&](const char* name, const char* help) {
    auto* sub = app.add_subcommand(name, help);
    sub->add_option("FILE", file, file_help)->required();
    sub->add_option("--trace", trace, trace_help);
    sub->add_flag("--verbose", verbose, "print the solver's iteration table on stderr (overrides solver.verbose)");
    add_linearize(sub);
    add_method(sub);
    return sub;
  };
  auto* closure = analysis(
      "closure",
      "Problem 1, force closure: true iff rank G = 6 and an admissible strictly internal force exists.\n"
      "margin = max lambda_min(P(x)) over admissible internal forces with sum of normal forces 1;\n"
      "a 'no' carries a unit wrench that no admissible cone force can produce.");
  bool gradient = false;
  closure->add_flag("--gradient", gradient,
                    "add the margin's gradient with respect to each contact's position, unit normal, mu and\n"
                    "mu_torsion (from the solve's multipliers; exact cones, no internal_basis)");
  auto* feasibility = analysis(
      "feasibility",
      "Problem 2, force feasibility: is there an admissible x with G x = F, in the friction cones and\n"
      "within the effort limits and force bounds (D(x) >= 0)? margin = max lambda_min(D(x)) (null when\n"
      "unbounded); a 'no' carries the Farkas multipliers that prove it.");
  auto* optimize = analysis(
      "optimize",
      "Problem 3, force optimization with an objective of section IV. Linear objectives: the primal-dual\n"
      "method (homogeneous embedding, no start needed); maxdet: the barrier method from the point its\n"
      "feasibility phase found (Remark 4). Default objective: the file's, else maxdet_all.");
  optimize->add_option("--objective", objective,
                       "min_normal | maxdet_cones | maxdet_all | min_max_force | max_margin (overrides the file)");
  optimize->add_option("--weights", weights,
                       "weights d_i on the normal forces: one number, or one per contact separated by commas");
  feasibility->add_flag("--gradient", gradient,
                        "add the margin's gradient with respect to each contact's position, unit normal, mu and\n"
                        "mu_torsion, the wrench, the force bounds and the joints' effort limits (from the solve's\n"
                        "multipliers; exact cones, no internal_basis)");
  optimize->add_flag("--gradient", gradient,
                     "add the optimal objective's gradient with respect to each contact's position, unit normal,\n"
                     "mu and mu_torsion, the wrench, the force bounds and the joints' effort limits (from the\n"
                     "solve's multipliers; exact cones, no internal_basis)");

  bool force_jacobian = false;
  std::optional<std::string> force_cotangent, tau_cotangent;  // (given, even empty, or not)
  for (CLI::App* sub : {closure, feasibility, optimize}) {
    sub->add_flag("--force-jacobian", force_jacobian,
                  "add the Jacobian of the force found, x*, in the same data as --gradient (and of tau with a\n"
                  "hand): force_jacobian[i] is x*_i's gradient (implicit differentiation at the solution)");
    sub->add_option("--force-cotangent", force_cotangent,
                    "comma-separated v (one number per force component): add force_vjp, the gradient of v'x*");
    sub->add_option("--tau-cotangent", tau_cotangent,
                    "comma-separated w (one number per joint, with a hand): force_vjp adds w'tau's gradient");
  }

  auto* trajectory = app.add_subcommand(
      "trajectory",
      "The manipulation of section V.C: the object turns about z in --steps steps of --step-deg while\n"
      "the contacts' sphere coordinates change by --increments; the force optimization (the file's\n"
      "objective, default maxdet_all) is solved at every step, warm-started from the last. Writes the\n"
      "forces along the motion as CSV and prints a JSON report: total solve time, largest step-to-step\n"
      "change of any force component, how far each contact's friction direction turns.");
  trajectory->add_option("FILE", file, file_help + " (contacts given by sphere coordinates)")->required();
  int steps = 100;
  double step_deg = 1.8;
  std::optional<std::string> increments;  // (given, even empty, or not: the paper's)
  std::string csv = "trajectory.csv", wrench_frame = "world";
  trajectory->add_option("--steps", steps, "number of steps after the start")->capture_default_str();
  trajectory->add_option("--step-deg", step_deg, "rotation about z per step, degrees")->capture_default_str();
  trajectory->add_option("--increments", increments,
                         "per-step increments of (u, v) of every contact, comma-separated (default: the paper's)");
  trajectory->add_option("--wrench-frame", wrench_frame, "frame in which the wrench stays fixed: world | object")
      ->check(CLI::IsMember({"world", "object"}))
      ->capture_default_str();
  trajectory->add_option("--csv", csv, "where to write the forces along the motion")->capture_default_str();
  trajectory->add_option("--objective", objective, "objective (overrides the file)");
  trajectory->add_option("--weights", weights, "weights d_i: one number or one per contact");
  add_linearize(trajectory);

  auto* batch = app.add_subcommand(
      "batch",
      "Many problems, one per line (JSON Lines), solved on every core. Prints one result per line, in input\n"
      "order: the single command's JSON on one line, or {\"line\": N, \"error\": \"...\"} for a bad line (the\n"
      "rest go on). Memory stays flat however long the input. Progress on stderr when it is a terminal.");
  batch->add_option("FILE", file, "problems, one JSON object per line, or - for standard input")->required();
  std::string batch_analysis = "optimize";
  int threads = 0;
  batch->add_option("--analysis", batch_analysis,
                    "closure | feasibility | optimize (optimize: each problem's own objective, else maxdet_all)")
      ->check(CLI::IsMember({"closure", "feasibility", "optimize"}))
      ->capture_default_str();
  batch->add_option("--threads", threads, "workers (0: one per core)")->check(CLI::NonNegativeNumber)->capture_default_str();
  add_linearize(batch);

  auto* check = app.add_subcommand(
      "check",
      "Check a result against its problem without the solver, from its x, margin, objective and\n"
      "certificate alone (the model's grasp map, cones and limits). Prints each violation of the result\n"
      "contract on a line of its own and exits 1; prints nothing and exits 0 when the result holds.");
  std::string result_file, check_analysis;
  check->add_option("FILE", file, file_help)->required();
  check->add_option("RESULT", result_file, "the result (JSON, as closure, feasibility or optimize print it), or -")
      ->required();
  check->add_option("--analysis", check_analysis, "closure | feasibility | optimize (default: read from the result)")
      ->check(CLI::IsMember({"closure", "feasibility", "optimize"}));
  check->add_option("--weights", weights, "the weights the result was computed with, where given apart from FILE");
  add_linearize(check);  // (the pyramids the result was computed with, where given apart from FILE)

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }

  if (batch->parsed()) {
    try {
      return run_batch_command(file, *grasplmi::analysis_from_string(batch_analysis), threads, linearize);
    } catch (const std::exception& e) {
      std::cerr << "internal error: " << e.what() << "\n";
      return kInternalError;
    }
  }

  try {
    grasplmi::GraspProblem problem = load(file);
    if (linearize > 0) problem.linearize = linearize;
    if (!method.empty()) problem.solver.method = *grasplmi::method_from_string(method);
    if (verbose) problem.solver.verbose = true;
    if (inspect->parsed()) {
      std::cout << grasplmi::inspect_json(problem) << "\n";
      return 0;
    }
    if (check->parsed()) {
      if (result_file == "-" && file == "-") throw grasplmi::ProblemError("RESULT", "FILE and RESULT cannot both be -");
      const std::string result = read_input(result_file);
      std::optional<std::vector<double>> w;
      if (!weights.empty()) w = grasplmi::parse_weights(weights, problem.contacts.size());
      std::optional<grasplmi::Analysis> a;
      if (!check_analysis.empty()) a = grasplmi::analysis_from_string(check_analysis);
      const std::vector<std::string> faults = grasplmi::check_result(problem, result, a, w);
      for (const auto& f : faults) std::cout << f << "\n";
      return faults.empty() ? 0 : 1;
    }
    if (trajectory->parsed()) return run_trajectory_command(problem, objective, weights, steps, step_deg, increments,
                                                            wrench_frame == "world", csv);
    grasplmi::AnalysisOptions options;
    options.gradient = gradient;
    options.force_jacobian = force_jacobian;
    const auto vector_of = [](const std::string& name, const std::string& text) {
      const std::vector<double> v = numbers_of(name, text);
      return grasplmi::VecX(Eigen::Map<const grasplmi::VecX>(v.data(), static_cast<Eigen::Index>(v.size())));
    };
    if (force_cotangent) options.force_cotangent = vector_of("--force-cotangent", *force_cotangent);
    if (tau_cotangent) options.tau_cotangent = vector_of("--tau-cotangent", *tau_cotangent);
    std::unique_ptr<TraceWriter> writer;
    if (!trace.empty()) {
      writer = std::make_unique<TraceWriter>(trace, problem);
      options.trace = [&writer](const grasplmi::TraceRow& row) { (*writer)(row); };
    }
    grasplmi::GraspResult result;
    if (closure->parsed()) {
      result = grasplmi::force_closure(problem, options);
    } else if (feasibility->parsed()) {
      result = grasplmi::force_feasibility(problem, options);
    } else {
      const grasplmi::Objective obj = chosen_objective(problem, objective, weights);
      result = grasplmi::force_optimization(problem, obj, options);
    }
    std::cout << grasplmi::result_json(result) << "\n";
  } catch (const grasplmi::ProblemError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    // The last resort: a fault of grasplmi itself, never of the input (the
    // corpus and the fuzzers check that nothing reaches it).
    std::cerr << "internal error: " << e.what() << "\n";
    return kInternalError;
  }
  return 0;
}
