#include "grasplmi/trajectory.hpp"
#include "grasp_columns.hpp"
#include "grasp_rank.hpp"
#include "sequence_access.hpp"

#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>

namespace grasplmi {

namespace {
constexpr double kPi = 3.14159265358979323846;

Mat3 rot_z(double a) {
  Mat3 r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

/// The unit vector of Null(G0) orthogonal to the given internal basis: the
/// direction the start leaves out (empty when the basis spans it all).
std::optional<VecX> left_out_direction(const MatX& G, const MatX& basis) {
  const MatX N = analyze_grasp_map(G, true).null_space;
  if (basis.cols() >= N.cols()) return std::nullopt;
  // Project the basis onto Null(G), then take the complement within it.
  const MatX B = N.transpose() * basis;  // coordinates in N
  Eigen::JacobiSVD<MatX> svd(B.transpose(), Eigen::ComputeFullV);
  const VecX c = svd.matrixV().col(svd.matrixV().cols() - 1);
  return VecX(N * c);
}

/// What a step forms before its solve, its storage kept from step to step:
/// the grasp map, its QR, Null(G) and the step's internal basis.
struct StepBasis {
  std::vector<int> offsets;
  MatX G, N, basis;
  VecX w, Nw;
  detail::GraspMapRank rank;

  /// Null(G) of the step's contacts, at the cost of a QR of G' where G has
  /// rank 6 well clear; less the direction nearest `out` where given
  /// (orthonormal either way).
  const MatX& internal_basis(const std::vector<Contact>& contacts, const std::optional<VecX>& out) {
    detail::write_grasp_map(contacts, offsets, G);
    rank.analyze(G, true);  // (the step's formulation takes it: G# F too)
    rank.write_null_space(G, N);
    if (!out) return N;
    // The reflection H = I - 2 w w' / w'w with w = e + sign(e_0) e_1 maps
    // the unit e to a multiple of e_1, so H's other columns are an
    // orthonormal basis of e's complement in R^r.
    w.noalias() = N.transpose() * *out;
    w.normalize();
    w[0] += w[0] >= 0 ? 1 : -1;
    const double scale = 2 / w.squaredNorm();
    Nw.noalias() = N * w;
    const Eigen::Index r = N.cols();
    basis.resize(N.rows(), r - 1);
    for (Eigen::Index j = 1; j < r; ++j) basis.col(j - 1) = N.col(j) - (scale * w[j]) * Nw;
    return basis;
  }
};
}  // namespace

void check_trajectory(const GraspProblem& start, const TrajectorySetup& setup) {
  const size_t k = start.contacts.size();
  for (size_t i = 0; i < k; ++i)
    if (!start.contacts[i].sphere)
      throw ProblemError("contacts[" + std::to_string(i) + "]", "a trajectory needs contacts given by sphere coordinates");
  if (setup.increments.size() != 2 * k)
    throw ProblemError("--increments", "expected " + std::to_string(2 * k) + " numbers (u, v per contact), got " +
                                           std::to_string(setup.increments.size()));
  if (setup.steps < 0 || setup.steps > limits::kTrajectorySteps)
    throw ProblemError("--steps", "must be 0 to " + std::to_string(limits::kTrajectorySteps) + ", got " +
                                      std::to_string(setup.steps));
  if (!std::isfinite(setup.step_deg)) throw ProblemError("--step-deg", "must be a finite number of degrees");
  for (double d : setup.increments)
    if (!std::isfinite(d)) throw ProblemError("--increments", "must be finite numbers");
}

TrajectoryReport run_trajectory(const GraspProblem& start, const Objective& objective, const TrajectorySetup& setup,
                                const std::function<void(int, int)>& progress) {
  check_trajectory(start, setup);
  const size_t k = start.contacts.size();

  std::optional<VecX> out;
  if (start.internal_basis) out = left_out_direction(grasp_map(start.contacts), *start.internal_basis);

  StepBasis step_basis;
  step_basis.offsets = wrench_offsets(start.contacts);
  GraspProblem p = start;  // (each step's, written over the last)
  auto form_step = [&](int step) {
    for (size_t i = 0; i < k; ++i) {
      const Vec3 s = *start.contacts[i].sphere;
      const double u = s[1] + step * setup.increments[2 * i], v = s[2] + step * setup.increments[2 * i + 1];
      const SpherePoint sp = sphere_contact(s[0], u, v);
      p.contacts[i].position = sp.position;
      p.contacts[i].frame = sp.frame;
      p.contacts[i].sphere = Vec3(s[0], u, v);
    }
    if (setup.wrench_fixed_in_world) {
      // The object has turned by +angle; a world-fixed wrench, seen from the
      // object, turns by -angle.
      const Mat3 Rt = rot_z(step * setup.step_deg * kPi / 180).transpose();
      p.wrench.head<3>() = Rt * start.wrench.head<3>();
      p.wrench.tail<3>() = Rt * start.wrench.tail<3>();
    }
    if (start.internal_basis) *p.internal_basis = step_basis.internal_basis(p.contacts, out);
  };

  TrajectoryReport rep;
  rep.steps.reserve(static_cast<size_t>(setup.steps) + 1);
  const double none = std::numeric_limits<double>::quiet_NaN();  // (not computed: null in JSON)
  rep.max_force_change = none;
  std::vector<int> measured(k, 0);  // per contact: step pairs whose friction turn was measured
  form_step(0);
  GraspSequence seq(p, objective);
  std::vector<double> last_angle(k, 0), turn(k, 0), net(k, 0);
  for (int step = 0; step <= setup.steps; ++step) {
    if (step > 0) form_step(step);
    TrajectoryStep ts;
    ts.step = step;
    ts.angle_deg = step * setup.step_deg;
    ts.result = detail::SequenceAccess::solve(seq, p, start.internal_basis ? &step_basis.rank : nullptr);
    if (ts.result.status != solver::Status::optimal) ++rep.failed_steps;
    if (step > 0) {
      rep.total_solve_time_us += ts.result.solve_time_us;
      rep.total_iterations += ts.result.iterations;
      const auto& before = rep.steps.back().result.x;
      if (ts.result.x && before) {
        const double change = (*ts.result.x - *before).cwiseAbs().maxCoeff();
        rep.max_force_change = std::isnan(rep.max_force_change) ? change : std::max(rep.max_force_change, change);
      }
    }
    const std::vector<int>& off = step_basis.offsets;
    const bool after_an_x = step > 0 && rep.steps.back().result.x.has_value();
    for (size_t i = 0; i < k && ts.result.x; ++i) {
      if (p.contacts[i].model == ContactModel::frictionless) continue;
      const VecX& x = *ts.result.x;
      const double a = std::atan2(x[off[i] + 1], x[off[i]]);
      if (after_an_x) {
        ++measured[i];
        double d = a - last_angle[i];
        while (d > kPi) d -= 2 * kPi;
        while (d < -kPi) d += 2 * kPi;
        turn[i] += std::abs(d);
        net[i] += d;
      }
      last_angle[i] = a;
    }
    rep.steps.push_back(std::move(ts));
    if (progress) progress(step, setup.steps);
  }
  for (size_t i = 0; i < k; ++i) {
    rep.friction_turn_deg.push_back(measured[i] ? turn[i] * 180 / kPi : none);
    rep.friction_net_deg.push_back(measured[i] ? net[i] * 180 / kPi : none);
  }
  return rep;
}

}  // namespace grasplmi
