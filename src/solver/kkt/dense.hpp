#pragma once
// The dense back end: U as one n x p column-major matrix, M = U~'U~, and
// with equality rows M_rho = M + rho A'A (positive definite whenever the
// KKT matrix is nonsingular, since A has orthonormal rows) factored by
// Cholesky, then the Schur complement A M_rho^-1 A'. For few variables (the
// paper's example has 2), where the passes down U's rows are the whole
// cost, the kernels are compiled for each width up to 6 and handle two rows
// at a time (lanes.hpp), and the pairs of products the method and the
// refinement ask for together (U x with U'z; U~ x with U~' of the result)
// take one pass. Private to the solver.

#include "kkt.hpp"

namespace grasplmi::solver::detail {

class DenseKkt final : public KktSystem {
 public:
  void setup(const ConicModel& model, const KktSettings& settings);
  LinearSolver kind() const override { return LinearSolver::dense; }
  void load(const ConicModel& model) override;
  void map(const VecX& x, VecX& out) const override;
  void map_transpose(const VecX& z, VecX& out) const override;
  void map_pair(const VecX& x, const VecX& z, VecX& ux, VecX& utz) const override;
  void map_shifted(const VecX& x, double a, const VecX& h, double b, const VecX& r, VecX& out) const override;
  void update(CompositeCone* cones) override;
  bool factor() override;
  /// The tau column and the affine direction: both projections U~'rz in
  /// one pass, both dz~ with their projections in another.
  bool solve_pair(const KktRhs& a, KktStep out_a, const KktRhs& b, KktStep out_b, double target) override;

 protected:
  void solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) override;
  void scaled_map(const VecX& x, VecX& out) const override;
  void scaled_map_transpose(const VecX& v, VecX& out) const override;
  void scaled_step(const VecX& x, const VecX* z, VecX& o, VecX& t, double* h_o) const override;
  double project(const VecX& rz, VecX& t) const override;

 private:
  const MatX* U_ = nullptr;  // the model's
  // U~ (n x p); M (p x p) and its factor L; B = L^-1 A' (p x me); the
  // Schur complement B'B (then its factor); A'A.
  MatX Ut_, M_, L_, B_, S_, ata_;
  VecX tq_, u_, w_, t2_, rv2_;
  double rho_ = 0;
};

}  // namespace grasplmi::solver::detail
