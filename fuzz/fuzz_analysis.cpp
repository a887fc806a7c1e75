// libFuzzer target: the whole path, parse -> formulate -> solve -> report,
// for closure, feasibility and optimize. A refused input is fine; a crash, a
// sanitizer report or any exception other than ProblemError is a finding.
// Problems beyond 16 contacts are skipped only to keep the executions fast
// (the accepted ranges themselves are the reader's, fuzzed in full).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "grasplmi/analysis.hpp"
#include "grasplmi/problem.hpp"
#include "grasplmi/report.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace grasplmi;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  GraspProblem p;
  try {
    p = parse_problem(text);
  } catch (const ProblemError&) {
    return 0;
  }
  if (p.contacts.size() > 16 || p.linearize > 64) return 0;
  p.solver.max_iterations = std::min(p.solver.max_iterations, 200);
  try {
    (void)result_json(force_closure(p));
    (void)result_json(force_feasibility(p));
    (void)result_json(force_optimization(p));
  } catch (const ProblemError&) {  // (objective weights that do not fit the contacts)
  }
  return 0;
}
