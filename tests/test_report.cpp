// The results' JSON, written as it goes (src/json_writer.hpp), against the
// document of the same fields that nlohmann::json builds: the text must
// read back as that document, number for number, for every kind of result,
// pretty and on one line; and where the numbers are ones whose shortest
// text nlohmann prints alike, it must be that document's dump byte for
// byte (the layout: key order, separators, indentation, empty containers).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "grasplmi/analysis.hpp"
#include "grasplmi/report.hpp"

using namespace grasplmi;
using json = nlohmann::json;

namespace {

json number(double v) { return std::isfinite(v) ? json(v == 0.0 ? 0.0 : v) : json(); }
json optional_number(const std::optional<double>& v) { return v ? number(*v) : json(); }
json vec_json(const Eigen::Ref<const VecX>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
  return a;
}

/// The format's result (grasp-problem format, "Output") as a document.
json result_document(const GraspResult& r) {
  json out;
  out["status"] = std::string(solver::to_string(r.status));
  if (r.analysis == Analysis::closure) {
    out["force_closure"] = r.force_closure ? json(*r.force_closure) : json();
    out["rank"] = r.rank;
  }
  if (r.analysis != Analysis::optimize || r.margin) out["margin"] = optional_number(r.margin);
  if (r.analysis != Analysis::closure) {
    out["feasible"] = r.feasible ? json(*r.feasible) : json();
    out["duality_gap"] = optional_number(r.duality_gap);
  }
  out["x"] = r.x ? vec_json(*r.x) : json();
  if (r.ray) out["ray"] = vec_json(*r.ray);
  if (r.analysis == Analysis::optimize) {
    out["objective"] = optional_number(r.objective);
    if (r.objective_type) out["objective_type"] = std::string(to_string(*r.objective_type));
  }
  out["equilibrium_residual"] = optional_number(r.equilibrium_residual);
  if (r.tau) out["tau"] = vec_json(*r.tau);
  json contacts = json::array();
  for (const auto& c : r.contacts)
    contacts.push_back({{"normal", number(c.normal)},
                        {"tangential", number(c.tangential)},
                        {"torsion", number(c.torsion)},
                        {"weighted_tangential", number(c.weighted_tangential)},
                        {"cone_margin", number(c.cone_margin)}});
  out["contacts"] = r.x ? contacts : json();
  if (r.certificate) {
    json cert;
    if (r.certificate->wrench) {
      cert["wrench"] = vec_json(*r.certificate->wrench);
    } else {
      cert["y"] = vec_json(r.certificate->y);
      json cones = json::array();
      for (const auto& v : r.certificate->cone_duals) cones.push_back(vec_json(v));
      cert["cone_duals"] = cones;
      cert["limit_duals"] = vec_json(r.certificate->limit_duals);
      cert["value"] = number(r.certificate->value);
    }
    out["certificate"] = cert;
  }
  out["iterations"] = r.iterations;
  out["method"] = r.method == solver::Method::automatic ? json() : json(std::string(solver::to_string(r.method)));
  if (r.method != solver::Method::automatic) out["equilibrated"] = r.equilibrated;
  out["solve_time_us"] = number(r.solve_time_us);
  return out;
}

void expect_same_document(const GraspResult& r, const std::string& what, bool same_bytes = false) {
  const json document = result_document(r);
  for (int indent : {-1, 0, 2, 4}) {
    const std::string text = result_json(r, indent);
    EXPECT_EQ(json::parse(text), document) << what << ", indent " << indent << ":\n" << text;
    if (indent < 0) EXPECT_EQ(text.find_first_of(" \n"), std::string::npos) << what;
    if (same_bytes) EXPECT_EQ(text, document.dump(indent)) << what << ", indent " << indent;
  }
}

}  // namespace

TEST(Report, ResultTextReadsBackAsItsDocumentForEveryAnalysisOfTheExamples) {
  for (const char* name : {"paper_ball.json", "paper_ball_closure.json", "paper_ball_last_not_admissible.json",
                           "allegro_sphere_0.2kg.json", "allegro_sphere_2kg.json"}) {
    const GraspProblem p = load_problem(std::string(GRASPLMI_SOURCE_DIR) + "/examples/" + name);
    expect_same_document(force_closure(p), std::string(name) + ", closure");
    expect_same_document(force_feasibility(p), std::string(name) + ", feasibility");
    for (ObjectiveType t : {ObjectiveType::min_normal, ObjectiveType::min_max_force, ObjectiveType::maxdet_all})
      expect_same_document(force_optimization(p, Objective{t, std::vector<double>(p.contacts.size(), 1.0)}),
                       std::string(name) + ", " + std::string(to_string(t)));
  }
}

TEST(Report, ResultTextReadsBackAsItsDocumentForEveryField) {
  // Every optional field set, and the numbers the format prints specially.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  GraspResult r;
  r.analysis = Analysis::feasibility;
  r.status = solver::Status::infeasible;
  r.method = solver::Method::barrier;
  r.equilibrated = true;
  r.feasible = false;
  r.margin = -0.25;
  r.x = VecX(4);
  *r.x << -0.0, 1e-300, nan, 123456789.125;
  r.ray = VecX::Constant(2, -inf);
  r.tau = VecX::LinSpaced(3, -1, 1);
  r.equilibrium_residual = 3e-17;
  r.contacts.resize(2);
  r.contacts[1].normal = 1.0 / 3;
  r.contacts[1].cone_margin = -0.0;
  Certificate c;
  c.y = VecX::Constant(6, 0.5);
  c.cone_duals = {VecX::Ones(3), VecX(0)};
  c.limit_duals = VecX(0);
  c.value = 0.125;
  r.certificate = c;
  r.iterations = 17;
  r.solve_time_us = 12.5;
  expect_same_document(r, "feasibility, every field", true);

  r.analysis = Analysis::closure;
  r.force_closure = std::nullopt;
  r.rank = 5;
  r.certificate->wrench = Vec6::Unit(2);
  expect_same_document(r, "closure with a wrench", true);

  r.analysis = Analysis::optimize;
  r.objective = std::nullopt;
  r.objective_type = ObjectiveType::maxdet_cones;
  r.margin.reset();
  r.method = solver::Method::automatic;
  r.x.reset();
  r.certificate.reset();
  expect_same_document(r, "optimize without x", true);
  r.margin = 0.5;
  r.objective = -1.5;
  expect_same_document(r, "optimize with a margin", true);

  // Numbers whose shortest text nlohmann prints otherwise (2e+10 against
  // 20000000000.0): the same values.
  r.x = VecX(6);
  *r.x << 2e10, 1e14, 1e21, 5e-324, -1.7976931348623157e308, 0.1 + 0.2;
  expect_same_document(r, "extreme numbers");
}
