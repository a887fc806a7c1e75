#pragma once
// A second established SDP solver for the benchmarks: DSDP 5 (Debian's
// libdsdp-dev), on the same SDP form as CSDP. DSDP maximizes b'y subject to
// C - sum y_i A_i >= 0; our min c'y, B0 + sum y_i B_i >= 0 is that with
// b = -c, C = B0, A_i = -B_i. Matrices go in packed lower-triangular form.
#include <stdexcept>
#include <vector>

extern "C" {
#include <dsdp/dsdp5.h>
}

#include "csdp_reference.hpp"  // block_matrix

namespace dsdp_reference {

using grasplmi::solver::Problem;

/// The data DSDP points into (it does not copy): kept alive with the solver.
class Solver {
 public:
  explicit Solver(const Problem& p, double gap_tolerance = 1e-8) : p_(p), tol_(gap_tolerance) {
    if (p.A.rows() != 0) throw std::invalid_argument("dsdp_reference: equality rows not supported");
    // Entries of every (block, variable) matrix, packed i*(i+1)/2 + j for i >= j.
    for (size_t j = 0; j < p.blocks.size(); ++j) {
      const auto& b = p.blocks[j];
      add(static_cast<int>(j), 0, csdp_reference::block_matrix(b, -1), 1.0);
      for (size_t a = 0; a < b.vars.size(); ++a)
        add(static_cast<int>(j), b.vars[a] + 1, csdp_reference::block_matrix(b, static_cast<int>(a)), -1.0);
    }
  }

  /// Solves from scratch; returns DSDP's dual objective in our sign (min c'y).
  double solve(int* status = nullptr) {
    DSDP dsdp;
    SDPCone cone;
    const int k = p_.num_variables;
    DSDPCreate(k, &dsdp);
    DSDPCreateSDPCone(dsdp, static_cast<int>(p_.blocks.size()), &cone);
    for (size_t j = 0; j < p_.blocks.size(); ++j) SDPConeSetBlockSize(cone, static_cast<int>(j), p_.blocks[j].size);
    for (int i = 0; i < k; ++i) DSDPSetDualObjective(dsdp, i + 1, -p_.c[i]);
    for (const auto& e : entries_)
      SDPConeSetASparseVecMat(cone, e.block, e.var, p_.blocks[e.block].size, 1.0, 0, e.index.data(), e.value.data(),
                              static_cast<int>(e.index.size()));
    DSDPSetGapTolerance(dsdp, tol_);
    DSDPSetStandardMonitor(dsdp, 0);
    DSDPSetup(dsdp);
    DSDPSolve(dsdp);
    DSDPTerminationReason reason;
    DSDPStopReason(dsdp, &reason);
    double dobj = 0;
    DSDPGetDObjective(dsdp, &dobj);
    DSDPDestroy(dsdp);
    if (status) *status = static_cast<int>(reason);
    return -dobj;
  }

 private:
  struct Entries {
    int block, var;
    std::vector<int> index;
    std::vector<double> value;
  };
  void add(int block, int var, const grasplmi::solver::MatX& M, double sign) {
    Entries e{block, var, {}, {}};
    for (int i = 0; i < M.rows(); ++i)
      for (int j = 0; j <= i; ++j)
        if (M(i, j) != 0) {
          e.index.push_back(i * (i + 1) / 2 + j);
          e.value.push_back(sign * M(i, j));
        }
    if (!e.index.empty() || var == 0) entries_.push_back(std::move(e));
  }
  const Problem& p_;
  double tol_;
  std::vector<Entries> entries_;
};

}  // namespace dsdp_reference
