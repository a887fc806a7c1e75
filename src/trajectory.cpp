#include "grasplmi/trajectory.hpp"
#include "grasp_rank.hpp"

#include <Eigen/SVD>
#include <chrono>
#include <cmath>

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

/// Null(G), at a step's cost of a QR of G' where G has rank 6 well clear.
MatX null_space(const MatX& G) {
  detail::GraspMapRank rank;
  rank.analyze(G, false);
  return rank.null_space(G);
}

/// Null(G) less the direction nearest `out`, orthonormal.
MatX admissible_internal_basis(const MatX& G, const VecX& out) {
  const MatX N = null_space(G);
  VecX e = N.transpose() * out;
  e.normalize();
  // Householder-free: the complement of e in R^r via an SVD of e'.
  Eigen::JacobiSVD<MatX> svd(e.transpose(), Eigen::ComputeFullV);
  return N * svd.matrixV().rightCols(N.cols() - 1);
}
}  // namespace

TrajectoryReport run_trajectory(const GraspProblem& start, const Objective& objective, const TrajectorySetup& setup,
                                const std::function<void(int, int)>& progress) {
  const size_t k = start.contacts.size();
  for (size_t i = 0; i < k; ++i)
    if (!start.contacts[i].sphere)
      throw ProblemError("contacts[" + std::to_string(i) + "]", "a trajectory needs contacts given by sphere coordinates");
  if (setup.increments.size() != 2 * k)
    throw ProblemError("--increments", "expected " + std::to_string(2 * k) + " numbers (u, v per contact), got " +
                                           std::to_string(setup.increments.size()));
  if (setup.steps < 0) throw ProblemError("--steps", "must be >= 0");

  std::optional<VecX> out;
  if (start.internal_basis) out = left_out_direction(grasp_map(start.contacts), *start.internal_basis);

  auto problem_at = [&](int step) {
    GraspProblem p = start;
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
    if (start.internal_basis) {
      const MatX G = grasp_map(p.contacts);
      p.internal_basis = out ? admissible_internal_basis(G, *out) : null_space(G);
    }
    return p;
  };

  TrajectoryReport rep;
  GraspProblem p0 = problem_at(0);
  GraspSequence seq(p0, objective);
  std::vector<double> last_angle(k, 0), turn(k, 0), net(k, 0);
  for (int step = 0; step <= setup.steps; ++step) {
    const GraspProblem p = step == 0 ? p0 : problem_at(step);
    TrajectoryStep ts;
    ts.step = step;
    ts.angle_deg = step * setup.step_deg;
    ts.result = seq.solve(p);
    if (ts.result.status != solver::Status::optimal) ++rep.failed_steps;
    if (step > 0) {
      rep.total_solve_time_us += ts.result.solve_time_us;
      rep.total_iterations += ts.result.iterations;
      const auto& before = rep.steps.back().result.x;
      if (ts.result.x && before)
        rep.max_force_change = std::max(rep.max_force_change, (*ts.result.x - *before).cwiseAbs().maxCoeff());
    }
    const auto off = wrench_offsets(p.contacts);
    for (size_t i = 0; i < k && ts.result.x; ++i) {
      if (p.contacts[i].model == ContactModel::frictionless) continue;
      const VecX& x = *ts.result.x;
      const double a = std::atan2(x[off[i] + 1], x[off[i]]);
      if (step > 0) {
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
    rep.friction_turn_deg.push_back(turn[i] * 180 / kPi);
    rep.friction_net_deg.push_back(net[i] * 180 / kPi);
  }
  return rep;
}

}  // namespace grasplmi
