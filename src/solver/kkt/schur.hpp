#pragma once
// The block elimination of
//
//     K = [ sum_j rho_j U_j' H_j U_j   A' ]     (U_j: block j's coefficients,
//         [ A                          0  ]      H_j: a Hessian of its cone)
//
// for any structure: the variables that only a few blocks tie together
// form groups, eliminated one by one onto the coupling system of the shared
// ("global") variables, the equality rows and the auxiliary rows of wide
// blocks (a block touching many variables enters as sigma_j = rho_j H_j U_j
// dy, with -(rho_j H_j)^-1 on its diagonal), whose Schur complement is
// factored by LU. The barrier method's Newton systems (rho_j: the log-det
// weight or mu, H_j the barrier's Hessian) and the block-elimination back
// end of the primal-dual method (rho_j = 1, U_j'H_j U_j given per block,
// H_j the NT Hessian of the wide blocks) both solve with it. Knows blocks
// only as the standard form's (variables, coefficients, dimension).
// Private to the solver.

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <vector>

#include "../standard_form.hpp"

namespace grasplmi::solver::detail {

/// The barrier method's proximal term on the global variables' diagonal
/// (relative to each entry): 1e-13, larger than the primal-dual method's
/// Settings::kkt_proximal, since its refinement takes at most 2 passes.
constexpr double kBarrierProximal = 1e-13;

class SchurElimination {
 public:
  /// Groups the form's variables (with the rank check of each group's
  /// blocks) and sizes everything.
  void setup(const StandardForm& form);

  /// H_j, which the caller fills before factor() (a 1 x 1 for a scalar).
  MatX& hessian(int j) { return blocks_[j].H; }
  const MatX& hessian(int j) const { return blocks_[j].H; }
  /// U_j'H_j U_j (vars x vars), which the caller fills for factor(given_k).
  MatX& gram(int j) { return blocks_[j].K; }
  /// Whether block j enters through auxiliary rows (it wants H_j, not U_j'H_j U_j).
  bool wide(int j) const { return blocks_[j].cls == Eliminated::wide; }

  /// Assembles and factors K from the H_j (or, with given_k, the given
  /// U_j'H_j U_j of all but the wide blocks), with rho_j = FormBlock::rho(mu);
  /// the global variables' diagonal shifted by `proximal` (relative).
  /// False where K is singular.
  bool factor(double mu, bool given_k = false, double proximal = kBarrierProximal);
  /// Solves K [dy; sol_eq] = [rv; r_eq] with the last factorization,
  /// refined against the unshifted K (`refine` passes at most); false when
  /// the result is not finite.
  bool solve(const VecX& rv, const VecX& r_eq, VecX& dy, VecX& sol_eq, double mu, int refine = 2);

 private:
  struct Eliminated {
    enum Class { local, wide, global_only } cls = local;
    int group = -1;
    int aux = -1;  // wide: start of its rows in the coupling vector
    MatX H, K;
    MatX Hinv;              // wide only
    Eigen::LLT<MatX> llt;  // wide only
  };
  struct Group {
    std::vector<int> vars;
    MatX H, B, X;
    VecX r, u;
    Eigen::LLT<MatX> llt;
  };
  void classify();
  /// Solves K [dy; sol] = [rv; rc] with the factorization of the last factor().
  void solve_factored(const VecX& rv, const VecX& rc, VecX& dy, VecX& sol);
  /// res_v_, res_c_ = rhs - K [dy; sol].
  void kkt_residual(const VecX& dy, const VecX& sol, double mu);

  const StandardForm* form_ = nullptr;
  int p_ = 0, me_ = 0, nG_ = 0, nc_ = 0;
  std::vector<Eliminated> blocks_;
  std::vector<Group> groups_;
  std::vector<int> var_group_, var_local_, var_global_;
  std::vector<int> globals_;
  VecX rc_, sol_, dsol_, rhs_c_, res_c_, rhs_v_, res_v_, ddy_, prox_;
  // Scratch shared by the blocks (a set-up allocates per block only what
  // each keeps: its H_j and U_j'H_j U_j): H_j U_j, a block's variables' dy
  // and K_j's product with it, and block vectors at their flat entries.
  MatX Hc_;
  VecX yv_, kv_, w_, s_;
  MatX C_, S_;
  Eigen::PartialPivLU<MatX> lu_;
  bool given_k_ = false;
};

}  // namespace grasplmi::solver::detail
