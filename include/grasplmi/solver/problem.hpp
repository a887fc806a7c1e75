#pragma once
/// \file problem.hpp
/// The conic problem the solver takes (see solver.hpp): its blocks and data.

#include <vector>

#include "grasplmi/solver/cones.hpp"

namespace grasplmi::solver {

/// One constraint block `B_j(y) >= 0`, through `w = offset + coef * y[vars]`.
struct Block {
  ConeKind kind = ConeKind::nonnegative;
  int size = 1;                 ///< matrix size q (nonnegative: 1)
  std::vector<int> vars;        ///< the variables it depends on
  MatX coef;                    ///< dim x vars.size()
  VecX offset;                  ///< dim
  bool in_log_det = false;      ///< whether `weight * log det B_j^-1` is in the objective
  double weight = 1.0;          ///< w_j > 0 when in_log_det
};

/// The problem data.
struct Problem {
  int num_variables = 0;
  VecX c;              ///< num_variables
  MatX A;              ///< equality rows x num_variables (may have 0 rows)
  VecX b;
  std::vector<Block> blocks;
};

}  // namespace grasplmi::solver
