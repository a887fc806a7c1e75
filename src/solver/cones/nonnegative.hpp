#pragma once
// The nonnegative cone of every scalar block (normal forces, bounds, the
// rows of a linearized cone): one stretch [0, n) at the head of the flat
// vectors. Its Nesterov-Todd scaling is diagonal, W = sqrt(s / z), lambda =
// sqrt(s z), and every operation is one pass down the stretch, two entries
// at a time (lanes.hpp). See family.hpp for the operations. Private to the
// solver.

#include <Eigen/Core>

namespace grasplmi::solver::detail {

class NonnegativeCone {
 public:
  void setup(int n);
  int size() const { return n_; }
  double degree() const { return n_; }

  double margin(const double* v) const;
  void shift(double* v, double t) const;
  /// The scaling and lambda, and out_a = W^-1 a, out_b = W^-1 b, in one pass.
  bool update_scaling(const double* s, const double* z, double* lambda, const double* a, double* out_a,
                      const double* b, double* out_b);
  /// W^-T = W^-1 (diagonal): one function for both sides.
  void mul_w_inv(const double* v, double* out) const;
  double inverse_step(const double* ds, const double* dz) const;
  double scaled_inverse_step(const double* ds, const double* dzt, double* dst, double* dz) const;
  /// ds = -lambda - dz (the affine step's ds~, from its dz~ alone), then
  /// inverse_step(ds, dz), in one pass.
  double affine_inverse_step(const double* lambda, const double* dz, double* ds) const;
  void combined_shift(const double* lambda, const double* ds, const double* dz, double target, double* xi) const;
  /// W^-1 of entry i.
  double w_inv(int i) const { return w_inv_[i]; }

 private:
  int n_ = 0;
  Eigen::VectorXd w_inv_, inv_lambda_;  // sqrt(z / s) and 1 / sqrt(s z)
};

}  // namespace grasplmi::solver::detail
