#include "grasplmi/report.hpp"

#include <nlohmann/json.hpp>

namespace grasplmi {

using json = nlohmann::json;

namespace {
json vec_json(const Eigen::Ref<const VecX>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i] == 0.0 ? 0.0 : v[i]);  // no -0 in output
  return a;
}
json rows_json(const MatX& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) a.push_back(vec_json(M.row(r).transpose()));
  return a;
}
}  // namespace

std::string inspect_json(const GraspProblem& p, int indent) {
  const MatX G = grasp_map(p.contacts);
  const GraspMapAnalysis a = analyze_grasp_map(G);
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
    contacts.push_back(jc);
  }
  out["contacts"] = contacts;
  out["wrench"] = vec_json(p.wrench);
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

}  // namespace grasplmi
