// libFuzzer target: the problem reader. Any input must parse or be refused
// with ProblemError; anything else (a crash, a sanitizer report, another
// exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "grasplmi/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    grasplmi::GraspProblem p = grasplmi::parse_problem(text);
    (void)grasplmi::problem_to_json(p);  // and it writes back
  } catch (const grasplmi::ProblemError&) {
  }
  return 0;
}
