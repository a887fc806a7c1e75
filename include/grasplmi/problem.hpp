#pragma once
/// \file problem.hpp
/// A grasp problem as the format (`grasp-problem.md`) defines it, and reading
/// and writing it as JSON. Every bad input the format lists is refused here,
/// before anything is computed, with a `ProblemError` naming the field.

#include <istream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "grasplmi/grasp.hpp"
#include "grasplmi/solver/solver.hpp"

namespace grasplmi {

/// The objectives of section IV (docs/problem-format.md, `objective.type`).
enum class ObjectiveType {
  min_normal,     ///< Opt. Problems 1, 2: sum d_i n_i
  maxdet_cones,   ///< Opt. Problem 3 (maxdet1): sum d_i n_i + log det P^-1
  maxdet_all,     ///< Opt. Problem 4 (maxdet2): sum d_i n_i + log det D^-1
  min_max_force,  ///< Remark 2, eq. (44): max_i ||x_i||
  max_margin,     ///< Opt. Problem 5, eq. (47): -lambda_min(D)
};
std::string_view to_string(ObjectiveType type);
std::optional<ObjectiveType> objective_type_from_string(std::string_view name);

/// Objective and its per-contact weights `d_i` on the normal components.
struct Objective {
  ObjectiveType type = ObjectiveType::maxdet_all;
  std::vector<double> weights;  ///< one per contact
};

/// Solver options of the problem file (`solver`).
struct SolverOptions {
  double abstol = 1e-9;
  double reltol = 1e-9;
  double reduced_tol = 1e-6;  ///< `optimal_inaccurate` within this (solver::Settings)
  int max_iterations = 500;  // iterations in all; 8-25 on most grasps (the barrier method: 10-60)
  /// `"automatic"` (primal-dual for linear objectives, barrier for maxdet
  /// and warm starts), `"primal_dual"` or `"barrier"`.
  solver::Method method = solver::Method::automatic;
  /// the primal-dual method's KKT back end (solver::LinearSolver)
  solver::LinearSolver linear_solver = solver::LinearSolver::automatic;
  /// Ruiz equilibration where the data is badly scaled or a solve stops
  /// short (solver::Settings::equilibrate)
  bool equilibrate = true;
  /// the iteration table on stderr (solver::Settings::verbose; `--verbose`)
  bool verbose = false;
};
/// The method named `name`, if it is one.
std::optional<solver::Method> method_from_string(std::string_view name);
/// The linear solver named `name`, if it is one.
std::optional<solver::LinearSolver> linear_solver_from_string(std::string_view name);

/// One grasp problem: everything a problem file says.
struct GraspProblem {
  std::string name;
  std::vector<Contact> contacts;
  Vec6 wrench = Vec6::Zero();
  std::optional<ForceBounds> force_bounds;
  std::optional<Hand> hand;
  std::optional<MatX> admissible_basis;  ///< m x r
  std::optional<MatX> internal_basis;    ///< m x r; replaces admissible_basis
  std::optional<Objective> objective;    ///< as given in the file
  SolverOptions solver;
  /// When > 0, every friction cone is replaced by its inscribed pyramid of
  /// this many facets (`linearized_cone`): the LP baseline the paper
  /// compares against. `--linearize N`, or `"linearize": N` in the file.
  int linearize = 0;

  int wrench_size() const { return total_wrench_size(contacts); }
  /// The objective to optimize when none is named elsewhere: the file's, else
  /// `maxdet_all` with unit weights.
  Objective objective_or_default() const;
  /// The force parametrization the file asks for: the internal basis if
  /// given, else the admissible subspace.
  ForceParametrization parametrization() const;
  /// The rows of `T(x)`: effort limits of the hand and force bounds.
  LinearSlacks slacks() const;
  void slacks(LinearSlacks& out) const;  ///< the same, written into `out`
};

/// A bad problem: `field()` is the format's path to it (`contacts[2].mu`).
class ProblemError : public std::invalid_argument {
 public:
  ProblemError(std::string field, const std::string& what)
      : std::invalid_argument(field.empty() ? what : field + ": " + what), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// The accepted ranges of a problem (docs/problem-format.md): beyond
/// them a problem is refused with the field named, before anything is
/// solved, so that no input can exhaust memory or time or overflow.
namespace limits {
inline constexpr double kMagnitude = 1e12;       ///< |every number| (positions, wrench, bounds, J_h, ...)
inline constexpr double kFrictionMin = 1e-9;     ///< mu, mu_torsion
inline constexpr double kFrictionMax = 1e9;
inline constexpr int kContacts = 100000;
inline constexpr int kFacets = 1024;             ///< linearize
/// The pyramids' facet rows of all contacts together (contacts x facets,
/// doubled for soft contacts): beyond this an LP's memory outgrows a
/// workstation's (1,000 soft contacts at 1,024 facets: 2M rows, 4 GB).
inline constexpr long kLinearizedRows = 1L << 18;
inline constexpr int kIterations = 10000;        ///< solver.max_iterations
inline constexpr int kTrajectorySteps = 1000000; ///< a trajectory's --steps
inline constexpr std::size_t kFileBytes = 256u << 20;  ///< a problem file, or one batch line
}  // namespace limits

/// Reads a problem from JSON text. Throws ProblemError on any bad input;
/// fields the format does not know are appended to `warnings` (if given).
/// A relative `hand.urdf` path is taken relative to `base_dir` (the problem
/// file's folder; empty: the working directory). A URDF hand is resolved
/// here into `J_h`, limits and `tau_ext` (gravity torques included).
GraspProblem parse_problem(std::string_view json_text, std::vector<std::string>* warnings = nullptr,
                           const std::string& base_dir = "");

/// The text of a problem file: a regular file of at most limits::kFileBytes
/// (directories, devices and larger files are refused with ProblemError).
std::string read_problem_file(const std::string& path);
/// The whole of a stream, refused past limits::kFileBytes.
std::string read_problem_stream(std::istream& in);

/// Reads a problem file; relative URDF paths are taken from its folder.
GraspProblem load_problem(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Writes a problem as JSON in the format's format (contacts as position,
/// normal and tangent, so that the frame is kept exactly). A URDF hand is
/// written as what it resolved to (`jacobian`, limits, `tau_ext`), so the
/// output stands alone.
std::string problem_to_json(const GraspProblem& problem, int indent = 2);

/// The objective a front end asks for: `type` by name (empty: the
/// problem's, else maxdet_all) and `weights` (empty: the problem's; one
/// number for every contact, or one per contact). Errors name `type_field`
/// and `weights_field` (the command line's `--objective`, `--weights`).
Objective choose_objective(const GraspProblem& problem, std::string_view type, const std::vector<double>& weights,
                           const std::string& type_field = "--objective", const std::string& weights_field = "--weights");

/// Parses per-contact weights from a command-line value: one number, or a
/// comma-separated list of one number per contact.
std::vector<double> parse_weights(std::string_view text, size_t contacts);

}  // namespace grasplmi
