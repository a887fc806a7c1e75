#pragma once
// The barrier method's Newton machinery on a standard form: Newton steps on
//
//     F_mu(y) = c'y + sum_j rho_j phi_j(w_j),  w_j = B_j(y),  s.t.  A y = b,
//
// rho_j the block's log-det weight (blocks in L) or mu (the others), with
// the block elimination (kkt/schur.hpp) solving each Newton system; the
// merit for the line search, the largest step, and the dual point each step
// certifies. Private to the solver.

#include "../kkt/schur.hpp"
#include "../standard_form.hpp"

namespace grasplmi::solver::detail {

class BarrierNewton {
 public:
  /// Sizes the point's workspace; the form and the elimination (set up on
  /// it) must outlive this object's use.
  void setup(StandardForm& form, SchurElimination& elimination);
  StandardForm& form() { return *form_; }
  const StandardForm& form() const { return *form_; }

  /// Fills w_j at y; returns the smallest block margin.
  double evaluate(const Eigen::Ref<const VecX>& y);
  /// The primal objective c'y + sum_L w_j phi_j at the last evaluated y.
  double objective(const Eigen::Ref<const VecX>& y);
  /// F_mu at y + alpha dy, from the w_j and d_j of the last Newton step.
  double merit(double alpha, double mu);
  /// The Newton step at the last evaluated y (w_j must be interior).
  /// Returns false when the KKT system is singular. Fills dy, the equality
  /// multipliers and the d_j.
  bool newton(const Eigen::Ref<const VecX>& y, double mu);
  /// The largest step keeping every block in its closed cone.
  double max_step();
  /// From the last Newton step: the dual point, and the certified gap
  /// (primal - dual), or +inf when the dual point is outside the cones.
  double certificate(double mu);

  /// Newton decrement squared of the last step.
  double decrement() const { return lambda2_; }
  const VecX& dy() const { return dy_; }
  const VecX& y_eq() const { return y_eq_; }
  /// Block j's dual point s_j of the last certificate.
  auto dual(int j) const { return s_.segment(form_->block(j).flat, form_->block(j).dim); }

 private:
  /// A block's entries [flat, flat + dim) of a flat vector.
  static auto at(VecX& v, const FormBlock& fb) { return v.segment(fb.flat, fb.dim); }

  StandardForm* form_ = nullptr;
  SchurElimination* elimination_ = nullptr;
  // Every block's vectors at the point, concatenated as the form lays them
  // out: w_j = B_j(y), the step d_j = B_j's linear part at dy, the
  // barrier's gradient g_j, the dual s_j, and scratch.
  VecX w_, d_, g_, s_, wt_;
  VecX y_newton_;  // the point of the last newton(): the certificate's bound needs it
  VecX grad_, dy_, y_eq_, resid_, rhs_v_;
  double lambda2_ = 0;
};

}  // namespace grasplmi::solver::detail
