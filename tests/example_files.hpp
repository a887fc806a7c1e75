#pragma once
// The problem files in examples/, for tests and benchmarks (built with
// GRASPLMI_SOURCE_DIR pointing at the source tree).
#include <fstream>
#include <sstream>
#include <string>

#include "grasplmi/problem.hpp"

namespace example_files {

inline std::string read(const std::string& name) {
  std::ifstream f(std::string(GRASPLMI_SOURCE_DIR) + "/examples/" + name);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline grasplmi::GraspProblem load(const std::string& name) { return grasplmi::parse_problem(read(name)); }

}  // namespace example_files
