#include "grasplmi/check.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "grasplmi/friction_cone.hpp"
#include "grasplmi/grasp.hpp"
#include "grasplmi/report.hpp"

namespace grasplmi {

namespace {

using json = nlohmann::json;

std::string text(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

bool is_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

/// The checks of one result; `faults` collects what fails.
class Checker {
 public:
  Checker(const GraspProblem& p, const json& r, Analysis a, const std::vector<double>& weights)
      : p_(p), r_(r), analysis_(a), weights_(weights), G_(grasp_map(p.contacts)), slacks_(p.slacks()) {
    F_ = a == Analysis::closure ? Vec6::Zero() : p.wrench;
    m_ = static_cast<int>(G_.cols());
    offsets_ = wrench_offsets(p.contacts);
  }

  std::vector<std::string> run();

 private:
  void fault(std::string s) { faults_.push_back(std::move(s)); }
  auto piece(const VecX& x, size_t i) const { return x.segment(offsets_[i], p_.contacts[i].size()); }

  double tolerance(const VecX& x) const {
    const double xs = x.size() ? x.cwiseAbs().maxCoeff() : 0.0;
    return 1e-7 * (1 + F_.cwiseAbs().maxCoeff() + G_.cwiseAbs().maxCoeff() * xs);
  }
  /// Contact i's cone as the problem solves it: the exact cone, or under
  /// `linearize` its pyramid, whose facets' slacks are then its LMI rows
  /// (the margin the smallest, the log det their logs' sum).
  double piece_margin(size_t i, const VecX& x) const {
    if (p_.linearize > 0) return (linearized_cone(p_.contacts[i], p_.linearize) * piece(x, i)).minCoeff();
    return FrictionCone(p_.contacts[i]).margin(piece(x, i));
  }
  double piece_log_det(size_t i, const VecX& x) const {
    if (p_.linearize == 0) return FrictionCone(p_.contacts[i]).log_det(piece(x, i));
    const VecX facets = linearized_cone(p_.contacts[i], p_.linearize) * piece(x, i);
    double sum = 0;
    for (Eigen::Index j = 0; j < facets.size(); ++j)
      sum += facets[j] > 0 ? std::log(facets[j]) : -std::numeric_limits<double>::infinity();
    return sum;
  }
  double cone_margin(const VecX& x) const {
    double m = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < p_.contacts.size(); ++i) m = std::min(m, piece_margin(i, x));
    return m;
  }
  double margin_at(const VecX& x, bool with_limits) const {
    double m = cone_margin(x);
    if (with_limits && slacks_.size()) m = std::min(m, slacks_.evaluate(x).minCoeff());
    return m;
  }
  std::optional<double> objective_at(const VecX& x) const;
  void check_figures(const VecX& x);
  void check_witness(const VecX& x, bool strict);
  void check_subspace(const VecX& x, double tol);
  void check_closure_certificate();
  void check_farkas_certificate();

  const GraspProblem& p_;
  const json& r_;
  Analysis analysis_;
  std::vector<double> weights_;
  MatX G_;
  LinearSlacks slacks_;
  Vec6 F_;
  int m_ = 0;
  std::vector<int> offsets_;
  std::vector<std::string> faults_;
};

void Checker::check_figures(const VecX& x) {
  const double tol = tolerance(x);
  const double residual = (G_ * x - F_).cwiseAbs().maxCoeff();
  const json& er = r_["equilibrium_residual"];
  if (!is_number(er) || std::abs(er.get<double>() - residual) > tol)
    fault("equilibrium_residual " + er.dump() + " is not ||G x - F|| = " + text(residual));
  const json& contacts = r_["contacts"];
  if (!contacts.is_array() || contacts.size() != p_.contacts.size())
    return fault("contacts should have one entry per contact where x is given");
  for (size_t i = 0; i < p_.contacts.size(); ++i) {
    const Contact& c = p_.contacts[i];
    const double want = FrictionCone(c).margin(piece(x, i));
    const json& got = contacts[i].contains("cone_margin") ? contacts[i]["cone_margin"] : json();
    if (!is_number(got) || std::abs(got.get<double>() - want) > tol)
      fault("contacts[" + std::to_string(i) + "].cone_margin " + got.dump() + " is not lambda_min(P_i) = " + text(want));
    const json& n = contacts[i].contains("normal") ? contacts[i]["normal"] : json();
    if (!is_number(n) || std::abs(n.get<double>() - x[offsets_[i] + normal_index(c.model)]) > tol)
      fault("contacts[" + std::to_string(i) + "].normal is not x's");
  }
}

void Checker::check_subspace(const VecX& x, double tol) {
  MatX V;
  VecX rest;
  if (p_.internal_basis && analysis_ != Analysis::closure) {
    V = *p_.internal_basis;
    // (G# F with the format's rank rule, singular values above 1e-9 of the
    // largest: a near-singular G's full inverse is another x0)
    rest = x - analyze_grasp_map(G_, false).least_norm_force(VecX(F_));
  } else if (p_.admissible_basis) {
    V = *p_.admissible_basis;
    rest = x;
  } else {
    return;
  }
  const double off = V.cols() == 0 ? (rest.size() ? rest.cwiseAbs().maxCoeff() : 0.0)
                                   : (V * V.completeOrthogonalDecomposition().solve(rest) - rest).cwiseAbs().maxCoeff();
  if (off > tol) fault("x leaves the admissible subspace by " + text(off));
}

void Checker::check_witness(const VecX& x, bool strict) {
  const double tol = tolerance(x);
  const double residual = (G_ * x - F_).cwiseAbs().maxCoeff();
  if (!p_.internal_basis && residual > tol) fault("||G x - F|| = " + text(residual) + " for a 'yes'");
  const double margin = margin_at(x, analysis_ != Analysis::closure);
  if (!std::isfinite(margin) || margin < (strict ? 0.0 : -tol))
    fault("x is outside a cone, bound or limit by " + text(-margin) + " for a 'yes'");
  // Each cone, bound and limit to its own terms too: x's size times G's
  // largest entry is a lever arm, which would pass a cone broken by 0.5 N
  // on contacts 1e6 m out.
  if (!strict) {
    const double own = 1e-7 * (1 + F_.cwiseAbs().maxCoeff());
    for (size_t i = 0; i < p_.contacts.size(); ++i) {
      double largest_map = 1;
      if (p_.linearize > 0) {
        largest_map = linearized_cone(p_.contacts[i], p_.linearize).cwiseAbs().maxCoeff();
      } else {
        for (const ConePiece& pc : FrictionCone(p_.contacts[i]).pieces())
          largest_map = std::max(largest_map, pc.map.cwiseAbs().maxCoeff());
      }
      const double m = piece_margin(i, x);
      if (m < -own * (1 + largest_map * piece(x, i).cwiseAbs().maxCoeff()))
        fault("contact " + std::to_string(i) + "'s x is outside its cone by " + text(-m) + " for a 'yes'");
    }
    if (analysis_ != Analysis::closure)
      for (int r = 0; r < slacks_.size(); ++r) {
        double size = 1 + std::abs(slacks_.b[r]);
        for (int k = slacks_.start[r]; k < slacks_.start[r + 1]; ++k)
          size = std::max(size, 1 + std::abs(slacks_.val[k] * x[slacks_.idx[k]]));
        const double v = slacks_.row_value(r, x);
        if (v < -own * size) fault("row " + std::to_string(r) + " of T(x) is broken by " + text(-v) + " for a 'yes'");
      }
  }
  check_subspace(x, tol);
  if (analysis_ == Analysis::closure) {
    double total = 0;
    for (size_t i = 0; i < p_.contacts.size(); ++i) total += x[offsets_[i] + normal_index(p_.contacts[i].model)];
    if (std::abs(total - 1) > tol) fault("a closure x should have normal forces summing to 1, not " + text(total));
  }
}

std::optional<double> Checker::objective_at(const VecX& x) const {
  ObjectiveType type = p_.objective_or_default().type;
  if (r_.contains("objective_type") && r_["objective_type"].is_string()) {
    const auto t = objective_type_from_string(r_["objective_type"].get<std::string>());
    if (t) type = *t;
  }
  if (weights_.size() != p_.contacts.size()) return std::nullopt;
  double linear = 0, log_det = 0, max_norm = 0;
  for (size_t i = 0; i < p_.contacts.size(); ++i) {
    const auto xi = piece(x, i);
    linear += weights_[i] * xi[normal_index(p_.contacts[i].model)];
    max_norm = std::max(max_norm, xi.norm());
    log_det += piece_log_det(i, x);
  }
  switch (type) {
    case ObjectiveType::min_normal: return linear;
    case ObjectiveType::min_max_force: return max_norm;
    case ObjectiveType::max_margin: return -margin_at(x, true);
    case ObjectiveType::maxdet_cones: return linear - log_det;
    case ObjectiveType::maxdet_all: {
      const VecX s = slacks_.evaluate(x);
      for (Eigen::Index j = 0; j < s.size(); ++j) log_det += s[j] > 0 ? std::log(s[j]) : -std::numeric_limits<double>::infinity();
      return linear - log_det;
    }
  }
  return std::nullopt;
}

/// The edges of a contact's inscribed pyramid of `facets` facets (whose
/// facet rows linearized_cone gives): the vertices (mu cos 2 pi k / N, mu sin
/// 2 pi k / N, 1) on the friction circle, and for a soft contact also the
/// pure torsions +-mu_torsion at n = 1 (both soft pyramids are n >= |t|_poly
/// / mu + |tau| / mu_torsion, a sum of norms); frictionless: the normal.
std::vector<VecX> pyramid_edges(const Contact& c, int facets) {
  if (c.model == ContactModel::frictionless) return {VecX::Ones(1)};
  std::vector<VecX> edges;
  for (int k = 0; k < facets; ++k) {
    VecX r = VecX::Zero(c.size());
    const double phi = 2 * M_PI * k / facets;
    r << c.mu * std::cos(phi), c.mu * std::sin(phi), 1, VecX::Zero(c.size() - 3);
    edges.push_back(r);
  }
  if (has_torsion(c.model))
    for (double sign : {-1.0, 1.0}) edges.push_back((VecX(4) << 0, 0, 1, sign * c.mu_torsion).finished());
  return edges;
}

void Checker::check_closure_certificate() {
  const json& cert = r_.contains("certificate") ? r_["certificate"] : json();
  if (!cert.is_object() || !cert.contains("wrench")) return fault("a closure 'no' should carry certificate.wrench");
  const json& w = cert["wrench"];
  if (!w.is_array() || w.size() != 6) return fault("certificate.wrench should be a unit 6-vector");
  Vec6 u;
  for (int k = 0; k < 6; ++k) {
    if (!is_number(w[k])) return fault("certificate.wrench should be a unit 6-vector");
    u[k] = w[k].get<double>();
  }
  if (std::abs(u.norm() - 1) > 1e-6) return fault("certificate.wrench should be a unit 6-vector");
  if (p_.admissible_basis || p_.internal_basis) return;  // (out of reach of the admissible forces only)
  const double scale = G_.cwiseAbs().maxCoeff();
  Eigen::JacobiSVD<MatX> svd(G_);
  const VecX& sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k) rank += sv[k] > 1e-9 * sv[0];
  const VecX g = -(G_.transpose() * u);
  if (rank < 6) {
    if (g.cwiseAbs().maxCoeff() > 1e-6 * scale)
      fault("certificate.wrench should be orthogonal to the range of G when rank < 6");
    return;
  }
  // u' G x <= 0 for every cone force x: -G_i' u lies in each dual cone.
  const double slack = 1e-6 * (1 + scale);
  for (size_t i = 0; i < p_.contacts.size(); ++i) {
    const Contact& c = p_.contacts[i];
    const auto gi = piece(g, i);
    if (p_.linearize > 0) {  // (a pyramid: g_i' r >= 0 on each of its edges r)
      for (const VecX& r : pyramid_edges(c, p_.linearize))
        if (gi.dot(r) < -slack * (1 + r.cwiseAbs().maxCoeff()))
          return fault("certificate.wrench is reachable by a pyramid force");
      continue;
    }
    bool ok = true;
    switch (c.model) {
      case ContactModel::frictionless: ok = gi[0] >= -slack; break;
      case ContactModel::point_friction: ok = gi[2] >= c.mu * std::hypot(gi[0], gi[1]) - slack; break;
      case ContactModel::soft_elliptic:
        ok = gi[2] >= std::hypot(c.mu * std::hypot(gi[0], gi[1]), c.mu_torsion * gi[3]) - slack;
        break;
      case ContactModel::soft_linear:
        ok = gi[2] >= std::max(c.mu * std::hypot(gi[0], gi[1]), c.mu_torsion * std::abs(gi[3])) - slack;
        break;
    }
    if (!ok) return fault("certificate.wrench is reachable by a cone force");
  }
}

void Checker::check_farkas_certificate() {
  // With each cone piece and limit row written w = M x + g, the multipliers
  // satisfy sum M' s + G' y = 0 on the admissible forces, s in the dual
  // cones, and value = y'F - sum g's > 0.
  const json& cert = r_.contains("certificate") ? r_["certificate"] : json();
  if (!cert.is_object() || !cert.contains("y"))
    return fault("a feasibility 'no' should carry certificate.y, cone_duals, limit_duals, value");
  if (p_.internal_basis || p_.linearize > 0) return;  // (checked for the plain and admissible-basis forms)
  const json &jy = cert["y"], &jduals = cert.contains("cone_duals") ? cert["cone_duals"] : json::array(),
             &jlam = cert.contains("limit_duals") ? cert["limit_duals"] : json::array();
  if (!jy.is_array() || jy.size() != 6 || !jduals.is_array() || jduals.size() != p_.contacts.size() || !jlam.is_array())
    return fault("certificate: y should have 6 entries and cone_duals one list per contact");
  Vec6 y;
  for (int k = 0; k < 6; ++k) {
    if (!is_number(jy[k])) return fault("certificate: y should be 6 numbers");
    y[k] = jy[k].get<double>();
  }
  VecX total = G_.transpose() * y;
  double scale = G_.cwiseAbs().maxCoeff() * (1 + y.cwiseAbs().maxCoeff());
  for (size_t i = 0; i < p_.contacts.size(); ++i) {
    const std::vector<ConePiece> pieces = FrictionCone(p_.contacts[i]).pieces();
    const json& s_i = jduals[i];
    int width = 0;
    for (const ConePiece& pc : pieces) width += pc.size();
    if (!s_i.is_array() || static_cast<int>(s_i.size()) != width)
      return fault("certificate: cone_duals do not match the contacts' LMI pieces");
    int k = 0;
    for (const ConePiece& pc : pieces) {
      VecX s(pc.size());
      for (int j = 0; j < pc.size(); ++j) {
        if (!is_number(s_i[k + j])) return fault("certificate: cone_duals should be numbers");
        s[j] = s_i[k + j].get<double>();
      }
      k += pc.size();
      const double head = s[0], tail = pc.size() > 1 ? s.tail(pc.size() - 1).norm() : 0.0;
      const bool inside = pc.kind == ConePiece::Kind::scalar ? head >= -1e-9 * (1 + std::abs(head))
                                                             : head >= tail - 1e-9 * (1 + std::abs(head));
      if (!inside) return fault("certificate: a cone dual is outside the dual cone");
      total.segment(offsets_[i], p_.contacts[i].size()) += pc.map.transpose() * s;
      scale = std::max(scale, pc.map.cwiseAbs().maxCoeff() * s.cwiseAbs().maxCoeff());
    }
  }
  if (static_cast<int>(jlam.size()) != slacks_.size())
    return fault("certificate: limit_duals should have " + std::to_string(slacks_.size()) + " entries (rows of T(x))");
  double value = y.dot(F_);
  for (int row = 0; row < slacks_.size(); ++row) {
    if (!is_number(jlam[row])) return fault("certificate: limit_duals should be numbers");
    const double lam = jlam[row].get<double>();
    if (lam < -1e-9 * (1 + std::abs(lam))) return fault("certificate: a limit dual is negative");
    for (int k = slacks_.start[row]; k < slacks_.start[row + 1]; ++k) {
      total[slacks_.idx[k]] += lam * slacks_.val[k];
      scale = std::max(scale, std::abs(slacks_.val[k] * lam));
    }
    value -= slacks_.b[row] * lam;
  }
  if (p_.admissible_basis) total = p_.admissible_basis->transpose() * total;
  const double miss = total.size() ? total.cwiseAbs().maxCoeff() : 0.0;
  if (miss > 1e-6 * scale) return fault("certificate: sum M's + G'y misses 0 by " + text(miss));
  if (!(value > 0)) return fault("certificate: y'F - sum g's = " + text(value) + " is not positive");
  if (!cert.contains("value") || !is_number(cert["value"]) || std::abs(value - cert["value"].get<double>()) > 1e-6 * (1 + std::abs(value)))
    fault("certificate.value " + (cert.contains("value") ? cert["value"].dump() : std::string("(none)")) +
          " is not y'F - sum g's = " + text(value));
}

std::vector<std::string> Checker::run() {
  static const char* const kStatuses[] = {"optimal", "optimal_inaccurate", "infeasible", "unbounded", "max_iterations",
                                          "numerical_error"};
  std::vector<const char*> required = {"status", "x", "equilibrium_residual", "contacts", "iterations", "solve_time_us"};
  switch (analysis_) {
    case Analysis::closure: required.insert(required.end(), {"force_closure", "rank", "margin"}); break;
    case Analysis::feasibility: required.insert(required.end(), {"feasible", "margin", "duality_gap"}); break;
    case Analysis::optimize: required.insert(required.end(), {"feasible", "objective", "duality_gap"}); break;
  }
  for (const char* key : required)
    if (!r_.contains(key)) fault(std::string("missing key '") + key + "'");
  if (!faults_.empty()) return faults_;
  const std::string status = r_["status"].is_string() ? r_["status"].get<std::string>() : "";
  bool known = false;
  for (const char* s : kStatuses) known = known || status == s;
  if (!known) fault("status " + r_["status"].dump() + " is not one of the contract's");
  const bool solved = status == "optimal" || status == "optimal_inaccurate";
  const bool failed = status == "max_iterations" || status == "numerical_error";
  for (const char* key : {"margin", "objective", "duality_gap", "equilibrium_residual"})
    if (r_.contains(key) && !r_[key].is_null() && !is_number(r_[key])) fault(std::string(key) + " should be a finite number or null");

  // x, when given, and the figures printed from it
  std::optional<VecX> x;
  const json& jx = r_["x"];
  if (!jx.is_null()) {
    if (!jx.is_array() || static_cast<int>(jx.size()) != m_) {
      fault("x should be null or a list of " + std::to_string(m_) + " numbers");
      return faults_;
    }
    VecX v(m_);
    for (int i = 0; i < m_; ++i) {
      if (!is_number(jx[i])) {
        fault("x should be null or a list of " + std::to_string(m_) + " numbers");
        return faults_;
      }
      v[i] = jx[i].get<double>();
    }
    x = v;
    check_figures(*x);
  } else if (!r_["contacts"].is_null() || !r_["equilibrium_residual"].is_null()) {
    fault("contacts and equilibrium_residual should be null without x");
  }
  const json gap = r_.contains("duality_gap") ? r_["duality_gap"] : json();
  if (is_number(gap)) {
    // (exactly 0 only where it is exact: the zero force, whose min_normal or
    // min_max_force is 0, the cones' own bound on them)
    const std::string type = r_.contains("objective_type") && r_["objective_type"].is_string()
                                 ? r_["objective_type"].get<std::string>()
                                 : "";
    const bool exact_zero = analysis_ == Analysis::optimize && (type == "min_normal" || type == "min_max_force") &&
                            r_["objective"] == json(0.0) && x && x->isZero(0);
    const double g = gap.get<double>();
    if (g < 0 || (g == 0 && !exact_zero)) fault("duality_gap " + gap.dump() + " is not a bound that allows for rounding");
  }

  // the verdict, and what it must carry
  const json& verdict = analysis_ == Analysis::closure ? r_["force_closure"] : r_["feasible"];
  if (verdict.is_null()) {
    if (!failed) fault("only a failed solve may leave the verdict null");
    for (const char* key : {"margin", "objective", "duality_gap", "x"})
      if (r_.contains(key) && !r_[key].is_null()) fault(std::string(key) + " printed without a verdict");
    return faults_;
  }
  if (!verdict.is_boolean()) {
    fault("the verdict should be true, false or null");
    return faults_;
  }
  const bool yes = verdict.get<bool>();
  if (yes) {
    if (!x) {
      fault("a 'yes' should carry its witness x");
      return faults_;
    }
    check_witness(*x, status == "unbounded");
  }
  const json margin = r_.contains("margin") ? r_["margin"] : json();
  if (analysis_ == Analysis::closure) {
    if (yes) {
      Eigen::JacobiSVD<MatX> svd(G_);
      const VecX& sv = svd.singularValues();
      int rank = 0;
      for (Eigen::Index k = 0; k < sv.size(); ++k) rank += sv[k] > 1e-9 * sv[0];
      if (rank < 6) fault("force_closure with rank G = " + std::to_string(rank) + " < 6");
    }
    if (!margin.is_null() && !x) fault("a closure margin should come with the x that attains it");
    if (yes && is_number(margin) && margin.get<double>() <= 0) fault("force_closure with a margin that is not positive");
    if (!yes && !failed) check_closure_certificate();
  }
  if (analysis_ == Analysis::feasibility) {
    if (status == "unbounded" && (!margin.is_null() || !yes)) fault("an unbounded margin is null with feasible true");
    if (solved && margin.is_null()) fault("a solved feasibility should print its margin");
    if (!yes && !failed) {
      if (status != "infeasible") fault("a feasibility 'no' should have status infeasible, not " + status);
      if (!r_.contains("certificate")) {
        fault("a feasibility 'no' should carry its certificate");
      } else {
        check_farkas_certificate();
      }
      if (is_number(margin) && margin.get<double>() >= 0) fault("a feasibility 'no' with a margin that is not negative");
    }
  }
  if (is_number(margin) && x && (solved || status == "infeasible")) {
    const double at_x = margin_at(*x, analysis_ != Analysis::closure), m = margin.get<double>();
    if (std::abs(at_x - m) > 10 * tolerance(*x) + 1e-6 * std::abs(m))
      fault("margin " + margin.dump() + " is not that of its x (" + text(at_x) + ")");
  }
  if (analysis_ == Analysis::optimize) {
    const json& objective = r_["objective"];
    if (!yes && (!objective.is_null() || !gap.is_null()))
      fault("an infeasible optimize should have null objective and duality_gap");
    if (is_number(objective)) {
      if (!x) {
        fault("an objective without the x it is the value at");
      } else if (const auto want = objective_at(*x); want) {
        if (!std::isfinite(*want) || !(std::abs(*want - objective.get<double>()) <= 1e-6 * (1 + std::abs(*want))))
          fault("objective " + objective.dump() + " is not its value at x (" + text(*want) + ")");
      }
    }
    if (solved && yes && (objective.is_null() || gap.is_null()))
      fault("a solved optimize should print its objective and duality_gap");
  }
  return faults_;
}

}  // namespace

std::vector<std::string> check_result(const GraspProblem& problem, const std::string& result_json,
                                      std::optional<Analysis> analysis, const std::optional<std::vector<double>>& weights) {
  json r;
  try {
    r = json::parse(result_json);
  } catch (const json::exception& e) {
    return {std::string("the result is not JSON: ") + e.what()};
  }
  if (!r.is_object()) return {"the result is not a JSON object"};
  if (!analysis) {
    analysis = r.contains("force_closure") ? Analysis::closure
               : r.contains("objective_type") ? Analysis::optimize
                                              : Analysis::feasibility;
  }
  std::vector<double> w = weights ? *weights : problem.objective_or_default().weights;
  if (w.size() == 1 && problem.contacts.size() > 1) w.assign(problem.contacts.size(), w[0]);
  return Checker(problem, r, *analysis, w).run();
}

std::vector<std::string> check_result(const GraspProblem& problem, const GraspResult& result,
                                      const std::optional<std::vector<double>>& weights) {
  return check_result(problem, result_json(result), result.analysis, weights);
}

}  // namespace grasplmi
