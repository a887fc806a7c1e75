#include "grasplmi/report.hpp"

#include <cmath>

#include "grasplmi/analysis.hpp"
#include "json_writer.hpp"

#include <nlohmann/json.hpp>

namespace grasplmi {

using json = nlohmann::json;

namespace {
json vec_json(const Eigen::Ref<const VecX>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    a.push_back(std::isfinite(v[i]) ? json(v[i] == 0.0 ? 0.0 : v[i]) : json());  // no -0, no NaN
  return a;
}
json rows_json(const MatX& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) a.push_back(vec_json(M.row(r).transpose()));
  return a;
}
json number(double v) { return std::isfinite(v) ? json(v == 0.0 ? 0.0 : v) : json(); }
}  // namespace

std::string result_json(const GraspResult& r, int indent) {
  // Written as it goes (batch prints these by the thousand), in the order
  // nlohmann's sorted objects print keys, so that the text is what a
  // json document of these fields would dump.
  detail::JsonWriter w(indent);
  const auto optional_number = [&](const std::optional<double>& v) { v ? w.number(*v) : w.null(); };
  const auto optional_boolean = [&](const std::optional<bool>& v) { v ? w.boolean(*v) : w.null(); };
  const bool closure = r.analysis == Analysis::closure, optimize = r.analysis == Analysis::optimize;
  w.begin_object();
  if (r.certificate) {
    w.key("certificate");
    w.begin_object();
    if (r.certificate->wrench) {
      w.key("wrench");
      w.numbers(*r.certificate->wrench);
    } else {
      w.key("cone_duals");
      w.begin_array();
      for (const auto& v : r.certificate->cone_duals) w.numbers(v);
      w.end_array();
      w.key("limit_duals");
      w.numbers(r.certificate->limit_duals);
      w.key("value");
      w.number(r.certificate->value);
      w.key("y");
      w.numbers(r.certificate->y);
    }
    w.end_object();
  }
  w.key("contacts");
  if (r.x) {
    w.begin_array();
    for (const auto& c : r.contacts) {
      w.begin_object();
      w.key("cone_margin");
      w.number(c.cone_margin);
      w.key("normal");
      w.number(c.normal);
      w.key("tangential");
      w.number(c.tangential);
      w.key("torsion");
      w.number(c.torsion);
      w.key("weighted_tangential");
      w.number(c.weighted_tangential);
      w.end_object();
    }
    w.end_array();
  } else {
    w.null();
  }
  if (!closure) {
    w.key("duality_gap");
    optional_number(r.duality_gap);
  }
  // (equilibrated: null where no method ran, a verdict from the data alone)
  if (r.method != solver::Method::automatic) {
    w.key("equilibrated");
    w.boolean(r.equilibrated);
  }
  w.key("equilibrium_residual");
  optional_number(r.equilibrium_residual);
  if (!closure) {
    w.key("feasible");
    optional_boolean(r.feasible);
  }
  if (closure) {
    w.key("force_closure");
    optional_boolean(r.force_closure);
  }
  // (an entry for a coefficient that the contact's model does not have is NaN: null)
  const auto gradient_object = [&](const GraspGradient& g) {
    const auto rows = [&](const MatX& m) {
      w.begin_array();
      for (Eigen::Index i = 0; i < m.rows(); ++i) w.numbers(VecX(m.row(i).transpose()));
      w.end_array();
    };
    w.begin_object();
    w.key("differentiable");
    w.boolean(g.differentiable);
    if (g.force_lower.size()) {
      w.key("force_bounds");
      w.begin_object();
      w.key("lower");
      w.numbers(g.force_lower);
      w.key("upper");
      w.numbers(g.force_upper);
      w.end_object();
    }
    if (g.joint_positions.size()) {
      w.key("joint_positions");
      w.numbers(g.joint_positions);
    }
    w.key("mu");
    w.numbers(g.mu);
    w.key("mu_torsion");
    w.numbers(g.mu_torsion);
    w.key("normal");
    rows(g.normal);
    w.key("position");
    rows(g.position);
    if (g.tau_min.size()) {
      w.key("tau_max");
      w.numbers(g.tau_max);
      w.key("tau_min");
      w.numbers(g.tau_min);
    }
    if (g.wrench.size()) {
      w.key("wrench");
      w.numbers(g.wrench);
    }
    w.end_object();
  };
  const auto gradient_rows = [&](const char* key, const std::vector<GraspGradient>& rows) {
    if (rows.empty()) return;
    w.key(key);
    w.begin_array();
    for (const GraspGradient& g : rows) gradient_object(g);
    w.end_array();
  };
  gradient_rows("force_jacobian", r.force_jacobian);
  if (r.force_vjp) {
    w.key("force_vjp");
    gradient_object(*r.force_vjp);
  }
  if (r.gradient) {
    w.key("gradient");
    gradient_object(*r.gradient);
  }
  w.key("iterations");
  w.integer(r.iterations);
  if (!optimize || r.margin) {
    w.key("margin");
    optional_number(r.margin);
  }
  w.key("method");
  r.method == solver::Method::automatic ? w.null() : w.string(solver::to_string(r.method));
  if (optimize) {
    w.key("objective");
    optional_number(r.objective);
    if (r.objective_type) {
      w.key("objective_type");
      w.string(to_string(*r.objective_type));
    }
  }
  if (closure) {
    w.key("rank");
    w.integer(r.rank);
  }
  if (r.ray) {
    w.key("ray");
    w.numbers(*r.ray);
  }
  w.key("solve_time_us");
  w.number(r.solve_time_us);
  w.key("status");
  w.string(solver::to_string(r.status));
  if (r.tau) {
    w.key("tau");
    w.numbers(*r.tau);
  }
  gradient_rows("tau_jacobian", r.tau_jacobian);
  w.key("x");
  r.x ? w.numbers(*r.x) : w.null();
  w.end_object();
  return w.text();
}

std::string inspect_json(const GraspProblem& p, int indent) {
  const MatX G = grasp_map(p.contacts);
  const GraspMapAnalysis a = analyze_grasp_map(G, true);
  json out;
  if (!p.name.empty()) out["name"] = p.name;
  out["m"] = G.cols();
  out["rank"] = a.rank;
  out["singular_values"] = vec_json(a.singular_values);
  out["grasp_map"] = rows_json(G);
  out["null_space"] = rows_json(a.null_space);
  json contacts = json::array();
  const auto off = wrench_offsets(p.contacts);
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const Contact& c = p.contacts[i];
    json jc;
    jc["model"] = std::string(to_string(c.model));
    jc["position"] = vec_json(c.position);
    jc["t1"] = vec_json(c.frame.t1);
    jc["t2"] = vec_json(c.frame.t2);
    jc["n"] = vec_json(c.frame.n);
    jc["size"] = lmi_block_size(c.model);
    jc["wrench_size"] = c.size();
    jc["offset"] = off[i];
    if (c.model != ContactModel::frictionless) jc["mu"] = c.mu;
    if (has_torsion(c.model)) jc["mu_torsion"] = c.mu_torsion;
    if (!c.link.empty()) jc["link"] = c.link;
    contacts.push_back(jc);
  }
  out["contacts"] = contacts;
  out["wrench"] = vec_json(p.wrench);
  if (p.hand) {
    const Hand& h = *p.hand;
    json names = json::array();
    for (int j = 0; j < h.joints(); ++j)
      names.push_back(h.joint_names.empty() ? std::to_string(j).insert(0, 1, 'q') : h.joint_names[j]);
    out["joint_names"] = names;
    out["hand_jacobian"] = rows_json(h.jacobian);
    out["tau_min"] = vec_json(h.tau_min);
    out["tau_max"] = vec_json(h.tau_max);
    out["tau_ext"] = vec_json(h.tau_ext);
  }
  const LinearSlacks s = p.slacks();
  out["effort_rows"] = s.size();
  int lmi = s.size();
  for (const auto& c : p.contacts) lmi += lmi_block_size(c.model);
  out["lmi_size"] = lmi;
  const ForceParametrization fp = p.parametrization();
  out["free_variables"] = fp.V.cols();
  out["particular_solution_residual"] = fp.residual;
  return out.dump(indent);
}

std::string trajectory_json(const TrajectoryReport& r, const std::string& csv, int indent) {
  json out;
  out["steps"] = r.steps.empty() ? 0 : static_cast<int>(r.steps.size()) - 1;
  out["failed_steps"] = r.failed_steps;
  out["total_solve_time_us"] = number(r.total_solve_time_us);
  out["paper_total_solve_time_us"] = 945300;  // section V.C: 0.9453 s for the 100 solves
  out["total_iterations"] = r.total_iterations;
  out["max_force_change"] = number(r.max_force_change);
  out["friction_turn_deg"] = r.friction_turn_deg;
  out["friction_net_turn_deg"] = r.friction_net_deg;
  out["paper_friction_turn_deg"] = {{"contact_3", 129.04}, {"contact_4", 305.47}};
  if (!csv.empty()) out["csv"] = csv;
  return out.dump(indent);
}

}  // namespace grasplmi
