#pragma once
// The problem as the primal-dual method runs it, read from the standard
// form's blocks (standard_form.hpp):
//
//     minimize c'x  s.t.  A x = b,  s = h + U x in K
//
// with U the blocks' coefficients stacked in flat order (block j's rows
// [flat_j, flat_j + dim_j)) and h their offsets. Where the equality rows
// leave few free directions, the method runs on x~ with x = x0 + N x~
// (x0 = A'b, N an orthonormal basis of A's null space; A's rows are
// orthonormal, the Solver reduces them): then U becomes U N, h becomes
// h + U x0, c becomes N'c, and no equality rows remain. The model maps the
// point and the multipliers back. Private to the solver.

#include <vector>

#include "standard_form.hpp"

namespace grasplmi::solver::detail {

class ConicModel {
 public:
  /// One block of U: its flat rows, the variables it touches and their
  /// columns (dim x vars, in the standard form: the model keeps pointers).
  struct BlockMap {
    int flat, dim;
    const std::vector<int>* vars;
    const MatX* coef;
  };

  /// Sizes the model for the form's structure; with `reduce`, on x~
  /// (where U is kept as a dense matrix too).
  void setup(const StandardForm& form, bool reduce);
  /// Keeps U as a dense matrix too (the dense back end reads it).
  void keep_dense_map() { U.resize(n, p); }
  /// Reads c, b, h (and the dense U, reduced where asked) from the form.
  void load(const StandardForm& form);

  // As the method runs it.
  int p = 0, me = 0, n = 0;
  VecX c, b, h;
  const MatX* A = nullptr;  // me x p, orthonormal rows (none where reduced)
  std::vector<BlockMap> blocks;
  MatX U;  // n x p, where reduced or kept (keep_dense_map)
  // The sizes of the terms of each equation, for relative residuals.
  double bnorm = 0, hnorm = 0, cnorm = 0, anorm = 0, unorm = 0;
  // The objective's constant part, c'x0 (0 unless reduced).
  double cx0 = 0;

  bool reduced() const { return reduced_; }
  int original_variables() const { return po_; }
  int original_equalities() const { return meo_; }
  /// xo = scale x, in the form's variables (reduced: N scale x, plus x0
  /// where shift).
  void original_x(const VecX& x, double scale, bool shift, VecX& xo) const;
  /// The form's equality multipliers from the block duals zo (reduced
  /// only): c = U'z + A'y_eq, or 0 = U'z + A'y_eq for a certificate
  /// (with_cost false).
  void original_multipliers(const VecX& zo, bool with_cost, VecX& yo);

 private:
  const StandardForm* form_ = nullptr;
  bool reduced_ = false;
  int po_ = 0, meo_ = 0;
  MatX Uo_, N_;  // reduced: the form's U (n x po) and the null-space basis
  VecX x0_, tmp_;
};

}  // namespace grasplmi::solver::detail
