// libFuzzer target: the problem reader. Any input must parse or be refused
// with ProblemError; anything else (a crash, a sanitizer report, another
// exception) is a finding. The reading (simdjson, falling back to nlohmann)
// must also give what the nlohmann reading alone gives: the same problem and
// warnings, or the same error in the same words; a difference aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "../src/problem_reading.hpp"
#include "grasplmi/problem.hpp"

namespace {

template <typename Read>
std::string outcome(Read read, std::string_view text) {
  std::vector<std::string> warnings;
  try {
    std::string out = grasplmi::problem_to_json(read(text, &warnings), -1);  // (and it writes back)
    for (const auto& w : warnings) out += "\nwarning: " + w;
    return out;
  } catch (const grasplmi::ProblemError& e) {
    return "error at " + e.field() + ": " + e.what();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string read = outcome(
      [](std::string_view t, std::vector<std::string>* w) { return grasplmi::parse_problem(t, w); }, text);
  const std::string reference = outcome(
      [](std::string_view t, std::vector<std::string>* w) {
        return grasplmi::detail::parse_problem_by_nlohmann(t, w, "");
      },
      text);
  if (read != reference) {
    std::fprintf(stderr, "the readings differ:\n%s\n---- nlohmann alone:\n%s\n", read.c_str(), reference.c_str());
    std::abort();
  }
  return 0;
}
