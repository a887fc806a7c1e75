// Reading and writing the format's problem JSON. Validation happens here, in
// one pass, so that a bad file is refused before anything is computed.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "grasplmi/hand_model.hpp"
#include "grasplmi/problem.hpp"
#include "problem_reading.hpp"
#include "simdjson_value.hpp"

namespace grasplmi {

using json = nlohmann::json;

std::string_view to_string(ObjectiveType type) {
  switch (type) {
    case ObjectiveType::min_normal: return "min_normal";
    case ObjectiveType::maxdet_cones: return "maxdet_cones";
    case ObjectiveType::maxdet_all: return "maxdet_all";
    case ObjectiveType::min_max_force: return "min_max_force";
    case ObjectiveType::max_margin: return "max_margin";
  }
  return "unknown";
}

std::optional<ObjectiveType> objective_type_from_string(std::string_view name) {
  for (auto t : {ObjectiveType::min_normal, ObjectiveType::maxdet_cones, ObjectiveType::maxdet_all,
                 ObjectiveType::min_max_force, ObjectiveType::max_margin})
    if (to_string(t) == name) return t;
  return std::nullopt;
}

std::optional<solver::Method> method_from_string(std::string_view name) {
  for (auto m : {solver::Method::automatic, solver::Method::primal_dual, solver::Method::barrier})
    if (solver::to_string(m) == name) return m;
  return std::nullopt;
}

std::optional<solver::LinearSolver> linear_solver_from_string(std::string_view name) {
  for (auto l : {solver::LinearSolver::automatic, solver::LinearSolver::dense, solver::LinearSolver::grouped,
                 solver::LinearSolver::block_elimination})
    if (solver::to_string(l) == name) return l;
  return std::nullopt;
}

Objective GraspProblem::objective_or_default() const {
  if (objective) return *objective;
  return Objective{ObjectiveType::maxdet_all, std::vector<double>(contacts.size(), 1.0)};
}

ForceParametrization GraspProblem::parametrization() const {
  const MatX G = grasp_map(contacts);
  if (internal_basis) return internal_basis_parametrization(G, wrench, *internal_basis);
  return admissible_parametrization(G, wrench, admissible_basis);
}

LinearSlacks GraspProblem::slacks() const {
  return effort_slacks(wrench_size(), hand ? &*hand : nullptr, force_bounds ? &*force_bounds : nullptr);
}
void GraspProblem::slacks(LinearSlacks& out) const {
  effort_slacks(wrench_size(), hand ? &*hand : nullptr, force_bounds ? &*force_bounds : nullptr, out);
}

namespace {

const double kInf = std::numeric_limits<double>::infinity();

template <typename J>
std::string describe(const J& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array of " + std::to_string(j.size());
  return "an object";
}

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

/// A field's path, spelled out only for a message: `base.name`.
struct FieldPath {
  const std::string& base;
  const char* name;
};
const std::string& spelled(const std::string& path) { return path; }
std::string spelled(const char* path) { return path; }
std::string spelled(const FieldPath& path) { return path.base + "." + path.name; }

/// The member `key` of an object where it has one: a pointer into
/// nlohmann's document, a handle into simdjson's (one lookup, where
/// contains() and [] make two).
const json* member(const json& object, std::string_view key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}
std::optional<detail::SimdjsonValue> member(const detail::SimdjsonValue& object, std::string_view key) {
  return object.find(key);
}

/// Walks the document keeping the path of each value for error messages.
/// J: nlohmann::json or detail::SimdjsonValue (see parse_problem).
template <typename J>
class Reader {
 public:
  explicit Reader(std::vector<std::string>* warnings) : warnings_(warnings) {}

  void known_fields(const J& obj, const std::string& path, std::initializer_list<std::string_view> known) {
    if (!warnings_) return;  // (nobody to tell)
    for (const auto& field : obj.items()) {
      const std::string_view key = field.key();
      bool ok = false;
      for (const std::string_view k : known) ok = ok || key == k;
      if (!ok)
        warnings_->push_back((path.empty() ? "" : path + ".") + std::string(key) + ": unknown field, ignored");
    }
  }

  void warn(const std::string& text) {
    if (warnings_) warnings_->push_back(text);
  }

  void object(const J& j, const std::string& path) {
    if (!j.is_object()) throw ProblemError(path, "must be an object, got " + describe(j));
  }

  /// Whether number() takes j without a word (so that callers in loops
  /// build an entry's path only where it is at fault).
  static bool fine_number(const J& j) {
    if (!j.is_number()) return false;
    const double v = j.template get<double>();
    return std::isfinite(v) && std::abs(v) <= limits::kMagnitude;
  }

  template <typename Path>
  double number(const J& j, const Path& path) {
    if (!j.is_number()) throw ProblemError(spelled(path), "must be a number, got " + describe(j));
    const double v = j.template get<double>();
    if (!std::isfinite(v)) throw ProblemError(spelled(path), "must be a finite number, got " + number_text(v));
    if (std::abs(v) > limits::kMagnitude)
      throw ProblemError(spelled(path), "must be at most 1e12 in magnitude (the accepted range), got " + number_text(v));
    return v;
  }

  /// A friction coefficient: within [1e-9, 1e9] (beyond, the cone's
  /// arithmetic under- or overflows).
  template <typename Path>
  double friction(const J& j, const Path& path, std::string_view why) {
    const double v = positive(j, path, why);
    if (v < limits::kFrictionMin || v > limits::kFrictionMax)
      throw ProblemError(spelled(path), "must be within [1e-9, 1e9] (the accepted range), got " + number_text(v));
    return v;
  }

  /// A number, or null for "no limit" (returned as `null_value`).
  double number_or_null(const J& j, const std::string& path, double null_value) {
    if (j.is_null()) return null_value;
    return number(j, path);
  }

  template <typename Path>
  double positive(const J& j, const Path& path, std::string_view why = "") {
    const double v = number(j, path);
    if (!(v > 0)) throw ProblemError(spelled(path), "must be > 0" + std::string(why) + ", got " + number_text(v));
    return v;
  }

  template <typename Path>
  VecX vector(const J& j, const Path& path, Eigen::Index expected = -1) {
    if (!j.is_array()) throw ProblemError(spelled(path), "must be an array of numbers, got " + describe(j));
    if (expected >= 0 && static_cast<Eigen::Index>(j.size()) != expected)
      throw ProblemError(spelled(path),
                         "must have " + std::to_string(expected) + " entries, got " + std::to_string(j.size()));
    VecX v(static_cast<Eigen::Index>(j.size()));
    Eigen::Index i = 0;
    for (const auto& e : j) {
      v[i] = fine_number(e) ? e.template get<double>() : number(e, spelled(path) + "[" + std::to_string(i) + "]");
      ++i;
    }
    return v;
  }

  template <typename Path>
  Vec3 vec3(const J& j, const Path& path) {
    return vector(j, path, 3);
  }

  /// A scalar broadcast to `n`, or an array of `n` with null entries meaning
  /// `null_value`.
  VecX scalar_or_vector(const J& j, const std::string& path, Eigen::Index n, double null_value) {
    if (j.is_null()) return VecX::Constant(n, null_value);
    if (j.is_number()) return VecX::Constant(n, number(j, path));
    if (!j.is_array()) throw ProblemError(path, "must be a number or an array of " + std::to_string(n) + " numbers, got " + describe(j));
    if (static_cast<Eigen::Index>(j.size()) != n)
      throw ProblemError(path, "must have " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
    VecX v(n);
    Eigen::Index i = 0;
    for (const auto& e : j) {
      v[i] = fine_number(e) ? e.template get<double>() : number_or_null(e, path + "[" + std::to_string(i) + "]", null_value);
      ++i;
    }
    return v;
  }

  /// A matrix given as a list of `rows` rows of equal length.
  MatX matrix(const J& j, const std::string& path, Eigen::Index rows, const std::string& rows_name) {
    if (!j.is_array()) throw ProblemError(path, "must be an array of " + rows_name + " rows, got " + describe(j));
    if (static_cast<Eigen::Index>(j.size()) != rows)
      throw ProblemError(path, "must have " + std::to_string(rows) + " rows (" + rows_name + "), got " + std::to_string(j.size()));
    Eigen::Index cols = -1;
    MatX out;
    Eigen::Index r = 0;
    for (const auto& row : j) {
      const std::string rp = path + "[" + std::to_string(r) + "]";
      if (!row.is_array()) throw ProblemError(rp, "must be an array of numbers, got " + describe(row));
      if (cols < 0) {
        cols = static_cast<Eigen::Index>(row.size());
        out.resize(rows, cols);
      }
      out.row(r) = vector(row, rp, cols).transpose();
      ++r;
    }
    if (cols < 0) out.resize(0, 0);
    if (out.cols() == 0) throw ProblemError(path, "must have at least one column");
    return out;
  }

 private:
  std::vector<std::string>* warnings_;
};

template <typename J>
Contact read_contact(Reader<J>& rd, const J& j, const std::string& path) {
  rd.object(j, path);
  rd.known_fields(j, path, {"model", "position", "normal", "tangent", "sphere", "mu", "mu_torsion", "link"});
  Contact c;
  const auto jm = member(j, "model");
  if (!jm) throw ProblemError(path + ".model", "is required");
  if (!jm->is_string()) throw ProblemError(path + ".model", "must be a string, got " + describe(*jm));
  const auto model = contact_model_from_string(jm->template get<std::string>());
  if (!model)
    throw ProblemError(path + ".model", "unknown model \"" + jm->template get<std::string>() +
                                            "\"; expected frictionless, point_friction, soft_elliptic or soft_linear");
  c.model = *model;
  const std::string name(to_string(c.model));

  const auto mu = member(j, "mu");
  if (c.model != ContactModel::frictionless) {
    if (!mu) throw ProblemError(path + ".mu", "is required for " + name);
    c.mu = rd.friction(*mu, FieldPath{path, "mu"}, " for " + name);
  } else if (mu) {
    rd.number(*mu, FieldPath{path, "mu"});
    rd.warn(path + ".mu: ignored for frictionless");
  }
  const auto mu_torsion = member(j, "mu_torsion");
  if (has_torsion(c.model)) {
    if (!mu_torsion) throw ProblemError(path + ".mu_torsion", "is required for " + name);
    c.mu_torsion = rd.friction(*mu_torsion, FieldPath{path, "mu_torsion"}, " for " + name);
  } else if (mu_torsion) {
    rd.number(*mu_torsion, FieldPath{path, "mu_torsion"});
    rd.warn(path + ".mu_torsion: ignored for " + name);
  }

  if (const auto link = member(j, "link")) {
    if (!link->is_string() || link->template get<std::string>().empty())
      throw ProblemError(path + ".link", "must be a link name (a non-empty string), got " + describe(*link));
    c.link = link->template get<std::string>();
  }

  const auto sphere = member(j, "sphere");
  const auto position = member(j, "position");
  const auto normal = member(j, "normal");
  const auto tangent = member(j, "tangent");
  if (sphere && (position || normal)) throw ProblemError(path, "give either position + normal or sphere, not both");
  if (sphere) {
    const std::string sp = path + ".sphere";
    const auto& s = *sphere;
    rd.object(s, sp);
    rd.known_fields(s, sp, {"radius", "u", "v"});
    for (const char* k : {"radius", "u", "v"})
      if (!s.contains(k)) throw ProblemError(sp + "." + k, "is required");
    const double r = rd.positive(s["radius"], sp + ".radius");
    const double u = rd.number(s["u"], sp + ".u"), v = rd.number(s["v"], sp + ".v");
    if (tangent) throw ProblemError(path + ".tangent", "cannot be combined with sphere");
    const SpherePoint p = sphere_contact(r, u, v);
    c.position = p.position;
    c.frame = p.frame;
    c.sphere = Vec3(r, u, v);
  } else {
    if (!position) throw ProblemError(path + ".position", "is required (or give sphere)");
    if (!normal) throw ProblemError(path + ".normal", "is required (or give sphere)");
    c.position = rd.vec3(*position, FieldPath{path, "position"});
    const Vec3 n = rd.vec3(*normal, FieldPath{path, "normal"});
    if (!(n.norm() > 1e-12)) throw ProblemError(path + ".normal", "must be a nonzero vector");
    std::optional<Vec3> t;
    if (tangent) t = rd.vec3(*tangent, FieldPath{path, "tangent"});
    try {
      c.frame = frame_from_normal(n, t);
    } catch (const std::invalid_argument& e) {
      throw ProblemError(path + ".tangent", "must not be parallel to the normal");
    }
  }
  return c;
}

/// `tau_ext` must be numbers throughout: a null entry would mean "no load".
template <typename J>
VecX read_tau_ext(Reader<J>& rd, const J& jh, Eigen::Index n) {
  const VecX tau_ext = rd.scalar_or_vector(jh.contains("tau_ext") ? jh["tau_ext"] : J(), "hand.tau_ext", n, 0.0);
  if (jh.contains("tau_ext") && jh["tau_ext"].is_array()) {
    size_t j = 0;
    for (const auto& e : jh["tau_ext"]) {
      if (e.is_null()) throw ProblemError("hand.tau_ext[" + std::to_string(j) + "]", "must be a finite number, got null");
      ++j;
    }
  }
  return tau_ext;
}

template <typename J>
Hand read_jacobian_hand(Reader<J>& rd, const J& jh, Eigen::Index m) {
  rd.known_fields(jh, "hand", {"jacobian", "tau_min", "tau_max", "tau_ext"});
  if (!jh.contains("jacobian")) throw ProblemError("hand.jacobian", "is required (or give hand.urdf)");
  Hand h;
  h.jacobian = rd.matrix(jh["jacobian"], "hand.jacobian", m, "m = " + std::to_string(m));
  const Eigen::Index n = h.jacobian.cols();
  h.tau_min = rd.scalar_or_vector(jh.contains("tau_min") ? jh["tau_min"] : J(), "hand.tau_min", n, -kInf);
  h.tau_max = rd.scalar_or_vector(jh.contains("tau_max") ? jh["tau_max"] : J(), "hand.tau_max", n, kInf);
  h.tau_ext = read_tau_ext(rd, jh, n);
  return h;
}

/// A hand given by its URDF: `J_h`, limits and gravity torques are computed
/// here, once, so that everything downstream sees an ordinary hand.
template <typename J>
Hand read_urdf_hand(Reader<J>& rd, const J& jh, const std::vector<Contact>& contacts, const std::string& base_dir) {
  rd.known_fields(jh, "hand", {"urdf", "base_pose", "joint_positions", "gravity", "tau_min", "tau_max", "tau_ext"});
  if (jh.contains("jacobian")) throw ProblemError("hand", "give either jacobian or urdf, not both");
  if (!jh["urdf"].is_string() || jh["urdf"].template get<std::string>().empty())
    throw ProblemError("hand.urdf", "must be a file path (a non-empty string), got " + describe(jh["urdf"]));
  std::filesystem::path file(jh["urdf"].template get<std::string>());
  if (file.is_relative() && !base_dir.empty()) file = std::filesystem::path(base_dir) / file;
  std::optional<HandModel> model;
  try {
    model = HandModel::from_urdf_file(file.string());
  } catch (const HandModelError& e) {
    throw ProblemError("hand.urdf", e.what());
  }

  HandPlacement place;
  if (jh.contains("base_pose")) {
    const auto& bp = jh["base_pose"];
    rd.object(bp, "hand.base_pose");
    rd.known_fields(bp, "hand.base_pose", {"position", "rpy"});
    const Vec3 xyz = bp.contains("position") ? rd.vec3(bp["position"], "hand.base_pose.position") : Vec3::Zero();
    const Vec3 rpy = bp.contains("rpy") ? rd.vec3(bp["rpy"], "hand.base_pose.rpy") : Vec3::Zero();
    place.base_pose = Pose::from_xyz_rpy(xyz, rpy);
  }
  const int n = model->joints();
  place.joint_positions = VecX::Zero(n);
  if (jh.contains("joint_positions")) {
    const auto& jq = jh["joint_positions"];
    rd.object(jq, "hand.joint_positions");
    for (const auto& field : jq.items()) {
      const std::string name(field.key());
      const std::string path = "hand.joint_positions." + name;
      const int j = model->joint_index(name);
      if (j < 0) {
        std::string names;
        for (const auto& name : model->joint_names()) names += (names.empty() ? "" : ", ") + name;
        throw ProblemError(path, "no moving joint of that name in the URDF (its joints: " + names + ")");
      }
      const double q = rd.number(field.value(), path);
      if (q < model->lower_limits()[j] || q > model->upper_limits()[j])
        rd.warn(path + ": " + number_text(q) + " is outside the URDF's limits [" + number_text(model->lower_limits()[j]) +
                ", " + number_text(model->upper_limits()[j]) + "]");
      place.joint_positions[j] = q;
    }
  }
  if (jh.contains("gravity")) place.gravity = rd.vec3(jh["gravity"], "hand.gravity");

  bool any_link = false;
  for (size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i].link.empty()) continue;
    any_link = true;
    if (!model->has_link(contacts[i].link))
      throw ProblemError("contacts[" + std::to_string(i) + "].link", "no link \"" + contacts[i].link + "\" in " + file.string());
  }
  if (!any_link) rd.warn("hand: no contact names a link, so the hand carries no contact force (J_h = 0)");

  Hand h = hand_from_model(*model, place, contacts);
  if (jh.contains("tau_min")) h.tau_min = rd.scalar_or_vector(jh["tau_min"], "hand.tau_min", n, -kInf);
  if (jh.contains("tau_max")) h.tau_max = rd.scalar_or_vector(jh["tau_max"], "hand.tau_max", n, kInf);
  h.tau_ext += read_tau_ext(rd, jh, n);
  return h;
}

}  // namespace

template <typename J>
int read_facets(const J& j, const std::string& field) {
  if (!j.is_number_integer() || j.template get<long long>() < 3 || j.template get<long long>() > limits::kFacets)
    throw ProblemError(field, "must be a whole number of facets from 3 to 1024, got " + j.dump());
  return static_cast<int>(j.template get<long long>());
}

std::string read_problem_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ProblemError("", "cannot read problem file '" + path + "': no such file");
  if (!std::filesystem::is_regular_file(status))
    throw ProblemError("", "cannot read problem file '" + path + "': not a regular file");
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec || bytes > limits::kFileBytes)
    throw ProblemError("", "problem file '" + path + "' is over 256 MiB, the accepted size");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ProblemError("", "cannot read problem file '" + path + "'");
  std::string text(static_cast<size_t>(bytes), '\0');
  if (!f.read(text.data(), static_cast<std::streamsize>(bytes))) throw ProblemError("", "cannot read problem file '" + path + "'");
  return text;
}

std::string read_problem_stream(std::istream& in) {
  std::string text;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<size_t>(in.gcount()));
    if (text.size() > limits::kFileBytes) throw ProblemError("", "input is over 256 MiB, the accepted size");
  }
  return text;
}

GraspProblem load_problem(const std::string& path, std::vector<std::string>* warnings) {
  return parse_problem(read_problem_file(path), warnings, std::filesystem::path(path).parent_path().string());
}

namespace {

/// The problem in a parsed document (nlohmann's or simdjson's).
template <typename J>
GraspProblem read_problem(const J& doc, std::vector<std::string>* warnings, const std::string& base_dir) {
  Reader<J> rd(warnings);
  rd.object(doc, "problem");
  rd.known_fields(doc, "", {"name", "contacts", "wrench", "force_bounds", "hand", "admissible_basis", "internal_basis",
                            "objective", "solver", "linearize"});
  GraspProblem p;
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) throw ProblemError("name", "must be a string, got " + describe(doc["name"]));
    p.name = doc["name"].template get<std::string>();
  }

  if (!doc.contains("contacts")) throw ProblemError("contacts", "is required");
  const auto& jc = doc["contacts"];
  if (!jc.is_array() || jc.empty()) throw ProblemError("contacts", "must be a non-empty array, got " + describe(jc));
  if (jc.size() > static_cast<size_t>(limits::kContacts))
    throw ProblemError("contacts", "at most 100000 contacts are accepted, got " + std::to_string(jc.size()));
  for (const auto& c : jc) p.contacts.push_back(read_contact(rd, c, "contacts[" + std::to_string(p.contacts.size()) + "]"));
  const Eigen::Index m = p.wrench_size();
  const Eigen::Index k = static_cast<Eigen::Index>(p.contacts.size());

  if (doc.contains("wrench")) p.wrench = rd.vector(doc["wrench"], "wrench", 6);

  if (doc.contains("force_bounds")) {
    const auto& fb = doc["force_bounds"];
    rd.object(fb, "force_bounds");
    rd.known_fields(fb, "force_bounds", {"lower", "upper"});
    ForceBounds b;
    b.lower = rd.scalar_or_vector(fb.contains("lower") ? fb["lower"] : J(), "force_bounds.lower", m, -kInf);
    b.upper = rd.scalar_or_vector(fb.contains("upper") ? fb["upper"] : J(), "force_bounds.upper", m, kInf);
    for (Eigen::Index l = 0; l < m; ++l)
      if (b.lower[l] > b.upper[l])
        rd.warn("force_bounds: lower " + number_text(b.lower[l]) + " > upper " + number_text(b.upper[l]) +
                " for component " + std::to_string(l) + "; no force satisfies them");
    p.force_bounds = b;
  }

  if (doc.contains("hand")) {
    const auto& jh = doc["hand"];
    rd.object(jh, "hand");
    p.hand = jh.contains("urdf") ? read_urdf_hand(rd, jh, p.contacts, base_dir) : read_jacobian_hand(rd, jh, m);
    const Hand& h = *p.hand;
    for (Eigen::Index j = 0; j < h.joints(); ++j)
      if (h.tau_min[j] > h.tau_max[j])
        rd.warn("hand: tau_min " + number_text(h.tau_min[j]) + " > tau_max " + number_text(h.tau_max[j]) + " for joint " +
                (h.joint_names.empty() ? std::to_string(j) : h.joint_names[j]) + "; no force satisfies them");
  }
  if (!p.hand || p.hand->joint_names.empty())
    for (size_t i = 0; i < p.contacts.size(); ++i)
      if (!p.contacts[i].link.empty()) rd.warn("contacts[" + std::to_string(i) + "].link: ignored without hand.urdf");

  const std::string m_rows = "m = " + std::to_string(m);
  if (doc.contains("admissible_basis")) p.admissible_basis = rd.matrix(doc["admissible_basis"], "admissible_basis", m, m_rows);
  if (doc.contains("internal_basis")) {
    p.internal_basis = rd.matrix(doc["internal_basis"], "internal_basis", m, m_rows);
    if (p.admissible_basis) rd.warn("admissible_basis: ignored, internal_basis replaces it");
  }

  if (doc.contains("objective")) {
    const auto& jo = doc["objective"];
    rd.object(jo, "objective");
    rd.known_fields(jo, "objective", {"type", "weights"});
    Objective o;
    if (!jo.contains("type")) throw ProblemError("objective.type", "is required");
    if (!jo["type"].is_string()) throw ProblemError("objective.type", "must be a string, got " + describe(jo["type"]));
    const auto t = objective_type_from_string(jo["type"].template get<std::string>());
    if (!t)
      throw ProblemError("objective.type", "unknown objective \"" + jo["type"].template get<std::string>() +
                                               "\"; expected min_normal, maxdet_cones, maxdet_all, min_max_force or max_margin");
    o.type = *t;
    const VecX w = jo.contains("weights") ? rd.scalar_or_vector(jo["weights"], "objective.weights", k, 1.0) : VecX::Ones(k);
    if (jo.contains("weights") && jo["weights"].is_array()) {
      size_t i = 0;
      for (const auto& e : jo["weights"]) {
        if (e.is_null()) throw ProblemError("objective.weights[" + std::to_string(i) + "]", "must be a finite number, got null");
        ++i;
      }
    }
    for (Eigen::Index i = 0; i < k; ++i)
      if (w[i] < 0)
        throw ProblemError(jo["weights"].is_array() ? "objective.weights[" + std::to_string(i) + "]" : "objective.weights",
                           "must be >= 0, got " + number_text(w[i]));
    o.weights.assign(w.data(), w.data() + k);
    p.objective = o;
  }

  if (doc.contains("linearize")) p.linearize = read_facets(doc["linearize"], "linearize");

  if (doc.contains("solver")) {
    const auto& js = doc["solver"];
    rd.object(js, "solver");
    rd.known_fields(js, "solver", {"abstol", "reltol", "reduced_tol", "max_iterations", "method", "linear_solver",
                                        "equilibrate", "verbose"});
    if (js.contains("verbose")) {
      if (!js["verbose"].is_boolean())
        throw ProblemError("solver.verbose", "must be true or false, got " + js["verbose"].dump());
      p.solver.verbose = js["verbose"].template get<bool>();
    }
    if (js.contains("equilibrate")) {
      if (!js["equilibrate"].is_boolean())
        throw ProblemError("solver.equilibrate", "must be true or false, got " + js["equilibrate"].dump());
      p.solver.equilibrate = js["equilibrate"].template get<bool>();
    }
    if (js.contains("linear_solver")) {
      const auto& l = js["linear_solver"];
      const auto ls = l.is_string() ? linear_solver_from_string(l.template get<std::string>()) : std::nullopt;
      if (!ls)
        throw ProblemError("solver.linear_solver",
                           "must be \"automatic\", \"dense\", \"grouped\" or \"block_elimination\", got " + l.dump());
      p.solver.linear_solver = *ls;
    }
    if (js.contains("method")) {
      const auto& m = js["method"];
      const auto method = m.is_string() ? method_from_string(m.template get<std::string>()) : std::nullopt;
      if (!method)
        throw ProblemError("solver.method", "must be \"automatic\", \"primal_dual\" or \"barrier\", got " + m.dump());
      p.solver.method = *method;
    }
    if (js.contains("abstol")) p.solver.abstol = rd.positive(js["abstol"], "solver.abstol");
    if (js.contains("reltol")) p.solver.reltol = rd.positive(js["reltol"], "solver.reltol");
    if (js.contains("reduced_tol")) {
      p.solver.reduced_tol = rd.positive(js["reduced_tol"], "solver.reduced_tol");
      if (!(p.solver.reduced_tol < 1)) throw ProblemError("solver.reduced_tol", "must be below 1");
    }
    if (js.contains("max_iterations")) {
      const auto& it = js["max_iterations"];
      if (!it.is_number_integer() || it.template get<long long>() < 1 || it.template get<long long>() > limits::kIterations)
        throw ProblemError("solver.max_iterations", "must be a whole number from 1 to 10000, got " + it.dump());
      p.solver.max_iterations = static_cast<int>(it.template get<long long>());
    }
  }
  return p;
}

}  // namespace

GraspProblem parse_problem(std::string_view text, std::vector<std::string>* warnings, const std::string& base_dir) {
  // simdjson first; a document it will not parse, or one that the reader
  // finds fault or anything to warn of in, is read again through nlohmann,
  // whose messages (in its order) are the reference.
  // (a thread keeps its parser's buffers for documents of up to 1 MiB, such
  // as batch lines; a larger one's are given back when it has been read)
  constexpr size_t kKeptParserBytes = 1 << 20;
  thread_local simdjson::dom::parser kept_parser;
  std::optional<simdjson::dom::parser> own_parser;
  if (text.size() > kKeptParserBytes) own_parser.emplace();
  simdjson::dom::parser& parser = own_parser ? *own_parser : kept_parser;
  simdjson::dom::element root;
  if (parser.parse(text.data(), text.size()).get(root) == simdjson::SUCCESS) {
    // (a caller who takes no warnings needs no second reading for them)
    std::vector<std::string> noted;
    try {
      GraspProblem p = read_problem(detail::SimdjsonValue(root), warnings ? &noted : nullptr, base_dir);
      if (noted.empty()) return p;
    } catch (const ProblemError&) {
    }
  }
  return detail::parse_problem_by_nlohmann(text, warnings, base_dir);
}

GraspProblem detail::parse_problem_by_nlohmann(std::string_view text, std::vector<std::string>* warnings,
                                               const std::string& base_dir) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw ProblemError("", std::string("malformed JSON: ") + e.what());
  }
  return read_problem(doc, warnings, base_dir);
}

namespace {
json to_json(const Eigen::Ref<const VecX>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(std::isfinite(v[i]) ? json(v[i]) : json());
  return a;
}
json rows_to_json(const MatX& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) a.push_back(to_json(M.row(r).transpose()));
  return a;
}
}  // namespace

std::string problem_to_json(const GraspProblem& p, int indent) {
  json doc;
  if (!p.name.empty()) doc["name"] = p.name;
  json contacts = json::array();
  for (const auto& c : p.contacts) {
    json jc;
    jc["model"] = std::string(to_string(c.model));
    jc["position"] = to_json(c.position);
    jc["normal"] = to_json(c.frame.n);
    jc["tangent"] = to_json(c.frame.t1);
    if (c.model != ContactModel::frictionless) jc["mu"] = c.mu;
    if (has_torsion(c.model)) jc["mu_torsion"] = c.mu_torsion;
    contacts.push_back(jc);
  }
  doc["contacts"] = contacts;
  doc["wrench"] = to_json(p.wrench);
  if (p.force_bounds) doc["force_bounds"] = {{"lower", to_json(p.force_bounds->lower)}, {"upper", to_json(p.force_bounds->upper)}};
  if (p.hand)
    doc["hand"] = {{"jacobian", rows_to_json(p.hand->jacobian)},
                   {"tau_min", to_json(p.hand->tau_min)},
                   {"tau_max", to_json(p.hand->tau_max)},
                   {"tau_ext", to_json(p.hand->tau_ext)}};
  if (p.admissible_basis) doc["admissible_basis"] = rows_to_json(*p.admissible_basis);
  if (p.internal_basis) doc["internal_basis"] = rows_to_json(*p.internal_basis);
  if (p.objective) doc["objective"] = {{"type", std::string(to_string(p.objective->type))}, {"weights", p.objective->weights}};
  if (p.linearize > 0) doc["linearize"] = p.linearize;
  doc["solver"] = {{"abstol", p.solver.abstol},
                   {"reltol", p.solver.reltol},
                   {"reduced_tol", p.solver.reduced_tol},
                   {"max_iterations", p.solver.max_iterations},
                   {"method", std::string(solver::to_string(p.solver.method))},
                   {"linear_solver", std::string(solver::to_string(p.solver.linear_solver))},
                   {"equilibrate", p.solver.equilibrate},
                   {"verbose", p.solver.verbose}};
  return doc.dump(indent);
}

Objective choose_objective(const GraspProblem& problem, std::string_view type, const std::vector<double>& weights,
                           const std::string& type_field, const std::string& weights_field) {
  Objective obj = problem.objective_or_default();
  if (!type.empty()) {
    const auto t = objective_type_from_string(type);
    if (!t)
      throw ProblemError(type_field, "unknown objective \"" + std::string(type) +
                                         "\"; expected min_normal, maxdet_cones, maxdet_all, min_max_force or max_margin");
    obj.type = *t;
  }
  if (!weights.empty()) {
    const size_t k = problem.contacts.size();
    if (weights.size() != 1 && weights.size() != k)
      throw ProblemError(weights_field, "expected 1 or " + std::to_string(k) + " numbers, got " + std::to_string(weights.size()));
    for (double w : weights) {
      if (!std::isfinite(w)) throw ProblemError(weights_field, "must be finite numbers, got " + number_text(w));
      if (w < 0) throw ProblemError(weights_field, "must be >= 0, got " + number_text(w));
    }
    obj.weights = weights.size() == 1 ? std::vector<double>(k, weights[0]) : weights;
  }
  return obj;
}

std::vector<double> parse_weights(std::string_view text, size_t contacts) {
  std::vector<double> out;
  std::string s(text);
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw ProblemError("--weights", "expected a number or a comma-separated list of numbers, got \"" + s + "\"");
    if (v < 0) throw ProblemError("--weights", "must be >= 0, got " + number_text(v));
    out.push_back(v);
  }
  if (out.size() == 1) return std::vector<double>(contacts, out[0]);
  if (out.size() != contacts)
    throw ProblemError("--weights", "expected 1 or " + std::to_string(contacts) + " numbers, got " + std::to_string(out.size()));
  return out;
}

}  // namespace grasplmi
