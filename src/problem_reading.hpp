#pragma once
// The problem reader's two ways in (src/problem_io.cpp): parse_problem reads
// through simdjson and falls back to nlohmann; this is the nlohmann reading
// alone, the reference the fast one is held to (tests/test_problem_io.cpp).
#include <string>
#include <string_view>
#include <vector>

#include "grasplmi/problem.hpp"

namespace grasplmi::detail {

GraspProblem parse_problem_by_nlohmann(std::string_view text, std::vector<std::string>* warnings,
                                       const std::string& base_dir);

}  // namespace grasplmi::detail
