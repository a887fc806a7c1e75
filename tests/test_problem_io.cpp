#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "example_files.hpp"
#include "grasplmi/problem.hpp"

using namespace grasplmi;

namespace {
using example_files::read;

std::string field_of(const std::string& text) {
  try {
    parse_problem(text);
  } catch (const ProblemError& e) {
    return e.field();
  }
  return "<accepted>";
}
}  // namespace

TEST(ProblemIo, ReadsThePaperExample) {
  std::vector<std::string> warnings;
  const GraspProblem p = parse_problem(read("paper_ball.json"), &warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(p.contacts.size(), 4u);
  EXPECT_EQ(p.wrench_size(), 9);
  EXPECT_EQ(p.contacts[2].model, ContactModel::soft_elliptic);
  EXPECT_DOUBLE_EQ(p.contacts[2].mu_torsion, 0.669);
  ASSERT_TRUE(p.internal_basis.has_value());
  EXPECT_EQ(p.internal_basis->rows(), 9);
  EXPECT_EQ(p.internal_basis->cols(), 2);
  ASSERT_TRUE(p.force_bounds.has_value());
  EXPECT_EQ(p.force_bounds->upper, VecX::Constant(9, 10));
  ASSERT_TRUE(p.objective.has_value());
  EXPECT_EQ(p.objective->type, ObjectiveType::maxdet_all);
  EXPECT_EQ(p.objective->weights, std::vector<double>(4, 0.01));
  EXPECT_EQ(p.slacks().size(), 18);
}

TEST(ProblemIo, WriteThenReadGivesTheSameProblem) {
  std::string text = read("paper_ball.json");
  // Add a hand with an unlimited side, so that nulls round-trip too.
  text.insert(text.rfind('}'),
              ", \"hand\": {\"jacobian\": [[1],[0],[0],[0],[0],[0],[0],[0],[2]], \"tau_min\": [null], \"tau_max\": [3]}");
  text.insert(text.rfind('}'), ", \"solver\": {\"method\": \"barrier\", \"max_iterations\": 77}");
  const GraspProblem a = parse_problem(text);
  const GraspProblem b = parse_problem(problem_to_json(a));
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_EQ(a.contacts[i].model, b.contacts[i].model);
    EXPECT_LT((a.contacts[i].position - b.contacts[i].position).norm(), 1e-15);
    EXPECT_LT((a.contacts[i].frame.rotation() - b.contacts[i].frame.rotation()).norm(), 1e-14);
    EXPECT_EQ(a.contacts[i].mu, b.contacts[i].mu);
  }
  EXPECT_EQ(a.wrench, b.wrench);
  EXPECT_EQ(*a.internal_basis, *b.internal_basis);
  EXPECT_EQ(a.hand->jacobian, b.hand->jacobian);
  EXPECT_TRUE(std::isinf(b.hand->tau_min[0]));
  EXPECT_EQ(b.hand->tau_max[0], 3);
  EXPECT_EQ(a.objective->weights, b.objective->weights);
  EXPECT_EQ(b.solver.method, solver::Method::barrier);
  EXPECT_EQ(b.solver.max_iterations, 77);
}

TEST(ProblemIo, BadInputNamesTheField) {
  const std::string c = R"({"model": "point_friction", "position": [1,0,0], "normal": [-1,0,0], "mu": 0.5})";
  auto with = [&](const std::string& extra) { return "{\"contacts\": [" + c + "]" + extra + "}"; };
  EXPECT_EQ(field_of("{\"contacts\": [1,2"), "");
  EXPECT_EQ(field_of("{}"), "contacts");
  EXPECT_EQ(field_of(R"({"contacts": []})"), "contacts");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "glue", "position": [0,0,0], "normal": [1,0,0]}]})"), "contacts[0].model");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "point_friction", "position": [0,0,0], "normal": [1,0,0], "mu": -0.1}]})"),
            "contacts[0].mu");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "point_friction", "position": [0,0,0], "normal": [1,0,0]}]})"),
            "contacts[0].mu");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "soft_linear", "position": [0,0,0], "normal": [1,0,0], "mu": 1}]})"),
            "contacts[0].mu_torsion");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "frictionless", "position": [0,0,0], "normal": [0,0,0]}]})"),
            "contacts[0].normal");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "frictionless", "position": [0,0], "normal": [1,0,0]}]})"),
            "contacts[0].position");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "frictionless", "position": [0,0,"a"], "normal": [1,0,0]}]})"),
            "contacts[0].position[2]");
  EXPECT_EQ(field_of(R"({"contacts": [{"model": "frictionless", "sphere": {"radius": 0, "u": 0, "v": 0}}]})"),
            "contacts[0].sphere.radius");
  EXPECT_EQ(field_of(with(R"(, "wrench": [1,2,3])")), "wrench");
  EXPECT_EQ(field_of(with(R"(, "wrench": [1,2,3,4,5,1e999])")), "");  // number overflow: malformed
  EXPECT_EQ(field_of(with(R"(, "force_bounds": {"lower": [1, 2]})")), "force_bounds.lower");
  EXPECT_EQ(field_of(with(R"(, "hand": {"jacobian": [[1],[2]]})")), "hand.jacobian");
  EXPECT_EQ(field_of(with(R"(, "hand": {"jacobian": [[1],[2],[3]], "tau_max": [1, 2]})")), "hand.tau_max");
  EXPECT_EQ(field_of(with(R"(, "admissible_basis": [[1],[2]])")), "admissible_basis");
  EXPECT_EQ(field_of(with(R"(, "internal_basis": [[1,0],[2],[0,1]])")), "internal_basis[1]");
  EXPECT_EQ(field_of(with(R"(, "objective": {"type": "max_joy"})")), "objective.type");
  EXPECT_EQ(field_of(with(R"(, "objective": {"type": "min_normal", "weights": -1})")), "objective.weights");
  EXPECT_EQ(field_of(with(R"(, "solver": {"max_iterations": 0})")), "solver.max_iterations");
  EXPECT_EQ(field_of(with(R"(, "solver": {"method": "simplex"})")), "solver.method");
  EXPECT_EQ(field_of(with(R"(, "solver": {"method": 2})")), "solver.method");
  EXPECT_EQ(field_of(with("")), "<accepted>");
}

TEST(ProblemIo, UnknownFieldsAreWarnings) {
  std::vector<std::string> warnings;
  parse_problem(R"({"contacts": [{"model": "frictionless", "position": [1,0,0], "normal": [-1,0,0], "colour": 3}],
                  "speed": 1})",
                &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("speed"), std::string::npos);
  EXPECT_NE(warnings[1].find("contacts[0].colour"), std::string::npos);
}

TEST(ProblemIo, Weights) {
  EXPECT_EQ(parse_weights("0.5", 3), std::vector<double>(3, 0.5));
  EXPECT_EQ(parse_weights("1,2,3", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_THROW(parse_weights("1,2", 3), ProblemError);
  EXPECT_THROW(parse_weights("x", 3), ProblemError);
  EXPECT_THROW(parse_weights("-1", 3), ProblemError);
}

// ---------------------------------------------------------------------------
// parse_problem reads through simdjson and falls back to nlohmann (for what
// simdjson refuses, and for any error or warning); both readings must give
// the same problem, the same warnings and the same error, field and words.

#include <filesystem>

#include "../src/problem_reading.hpp"
#include "../src/simdjson_value.hpp"

namespace {

/// What a reading gives: the problem as the format writes it and the
/// warnings, or the error's field and message.
template <typename Read>
std::string outcome(Read read, const std::string& text, const std::string& dir) {
  std::vector<std::string> warnings;
  try {
    const GraspProblem p = read(text, &warnings, dir);
    std::string out = problem_to_json(p, -1);
    for (const auto& w : warnings) out += "\nwarning: " + w;
    return out;
  } catch (const ProblemError& e) {
    return "error at " + e.field() + ": " + e.what();
  }
}

void expect_readings_agree(const std::string& text, const std::string& what, const std::string& dir = "") {
  const auto fast = [](const std::string& t, std::vector<std::string>* w, const std::string& d) {
    return parse_problem(t, w, d);
  };
  const auto reference = [](const std::string& t, std::vector<std::string>* w, const std::string& d) {
    return detail::parse_problem_by_nlohmann(t, w, d);
  };
  EXPECT_EQ(outcome(fast, text, dir), outcome(reference, text, dir)) << what << ":\n" << text;
}

}  // namespace

TEST(ProblemIo, BothReadersGiveTheSameProblemsForEveryFileOfTheProject) {
  int files = 0;
  for (const char* folder : {"/examples", "/tests/instances"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(GRASPLMI_SOURCE_DIR) + folder)) {
      if (entry.path().extension() != ".json" || entry.path().filename() == "expected.json") continue;
      std::ifstream f(entry.path());
      std::stringstream s;
      s << f.rdbuf();
      expect_readings_agree(s.str(), entry.path().string(), entry.path().parent_path().string());
      ++files;
    }
  }
  EXPECT_GE(files, 40);
}

TEST(ProblemIo, BothReadersAgreeOnOddButValidJsonAndOnEveryFault) {
  const std::string contact =
      R"({"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 0.5})";
  const std::string two = "[" + contact + ", " + contact + "]";
  const std::vector<std::string> texts = {
           // numbers written every way JSON allows, integers among them
           R"({"contacts": [{"model": "point_friction", "position": [1E0, -0, 0.0], "normal": [-1, -0.0, 0e5],
               "mu": 1}], "wrench": [0, 0, 123456789012, -4294967296, 1e-320, 5e-1]})",
           // a repeated key: the last counts
           "{\"contacts\": " + two + ", \"contacts\": [" + contact + "]}",
           "{\"contacts\": [" + contact + "], \"wrench\": [1, 0, 0, 0, 0, 0], \"wrench\": [0, 0, 1, 0, 0, 0]}",
           // names in UTF-8 and escapes
           "{\"name\": \"gr\\u00e4sp \\\"\\u2713\\\" \xc3\xa4\", \"contacts\": [" + contact + "]}",
           // unknown fields (warnings, in the reference's order)
           "{\"zeta\": 1, \"contacts\": [" + contact + "], \"alpha\": {\"x\": [1, 2]}}",
           // faults: every kind of refusal must name the same field in the same words
           "{\"contacts\": [" + contact + "], \"wrench\": [0, 0, \"1\", 0, 0, 0]}",
           "{\"contacts\": [{\"model\": \"point_friction\", \"position\": [1, 0, 0], \"normal\": [0, 0, 0], \"mu\": 1}]}",
           R"({"contacts": []})",
           R"({"contacts": [{"model": "soft"}]})",
           R"({"contacts": [{"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 1e400}]})",
           R"({"contacts": [)",
           R"({"contacts": [1]} trailing)",
           "\xef\xbb\xbf{\"contacts\": [" + contact + "]}",
           "{\"name\": \"\xff\", \"contacts\": [" + contact + "]}",
           R"({"name": "\ud800", "contacts": []})",
           std::string(2000, '[') + std::string(2000, ']'),
           R"({"contacts": [{"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 0.5}],
               "solver": {"max_iterations": 18446744073709551615}})",
           R"({"contacts": [{"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 0.5}],
               "linearize": 8, "solver": {"max_iterations": 40, "method": "barrier", "verbose": false}})",
           "",
           "null",
  };
  for (const std::string& text : texts) expect_readings_agree(text, "crafted");
}

TEST(ProblemIo, SimdjsonValueAnswersAsNlohmannDoes) {
  simdjson::dom::parser parser;
  const std::string text = R"({"a": 1, "b": [1, 2.5, null], "a": 18446744073709551615, "c": {}, "d": "x"})";
  simdjson::dom::element root;
  ASSERT_EQ(parser.parse(text).get(root), simdjson::SUCCESS);
  const detail::SimdjsonValue doc(root);
  EXPECT_TRUE(doc.is_object());
  EXPECT_EQ(doc.size(), 5u);  // (nlohmann would count 4: it keeps one "a")
  EXPECT_TRUE(doc["a"].is_number_integer());
  EXPECT_EQ(doc["a"].get<double>(), 18446744073709551615.0);  // the last "a"
  EXPECT_TRUE(doc.contains("c") && doc["c"].is_object() && doc["c"].empty());
  EXPECT_FALSE(doc.contains("e"));
  EXPECT_TRUE(doc["e"].is_null());
  EXPECT_TRUE(detail::SimdjsonValue().is_null() && detail::SimdjsonValue().empty());
  std::vector<double> b;
  for (const auto& e : doc["b"]) b.push_back(e.is_null() ? -1 : e.get<double>());
  EXPECT_EQ(b, (std::vector<double>{1, 2.5, -1}));
  EXPECT_EQ(doc["b"].size(), 3u);
  int none = 0;
  for (const auto& e : doc["d"]) none += e.is_null() ? 1 : 2;  // not an array: nothing
  EXPECT_EQ(none, 0);
  std::string keys;
  for (const auto& m : doc.items()) keys += m.key();
  EXPECT_EQ(keys, "abacd");
  EXPECT_EQ(doc["d"].get<std::string>(), "x");
}

TEST(ProblemIo, SimdjsonValueCountsArraysPastSimdjsonsOwnCount) {
  // simdjson's size() stops at 0xFFFFFF; the reader sizes a matrix by its
  // first row's count, so the count must be exact beyond it too.
  const size_t n = 0xFFFFFF + 3;
  std::string text = "[";
  text.reserve(2 * n + 2);
  for (size_t i = 0; i < n; ++i) text += i ? ",0" : "0";
  text += "]";
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  ASSERT_EQ(parser.parse(text).get(root), simdjson::SUCCESS);
  EXPECT_EQ(detail::SimdjsonValue(root).size(), n);
  size_t walked = 0;
  for (const auto& e : detail::SimdjsonValue(root)) walked += e.is_number() ? 1 : 0;
  EXPECT_EQ(walked, n);
}
