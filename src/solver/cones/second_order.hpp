#pragma once
// Second-order cones {[a; u] : a >= |u|} (the paper's arrow blocks, a point
// or soft contact's friction cone), batched by dimension: consecutive cones
// of one length form a run, and each operation walks a run with the kernels
// of soc.hpp compiled for that length (2-7; others take the general loop).
// NT scaling: W = eta [w0, w1'; w1, I + w1 w1' / (1 + w0)], symmetric, so
// W^-T = W^-1. See family.hpp for the operations. Private to the solver.

#include <Eigen/Core>
#include <vector>

namespace grasplmi::solver::detail {

class SecondOrderCones {
 public:
  void reserve(int cones) { cones_.reserve(cones); }
  /// A cone at flat entries [flat, flat + dim).
  void add(int flat, int dim);
  /// Sizes the scaling's storage for flat vectors of n entries.
  void setup(int n);
  int count() const { return static_cast<int>(cones_.size()); }
  double degree() const { return 2.0 * count(); }

  double margin(const double* v) const;
  void shift(double* v, double t) const;
  bool update_scaling(const double* s, const double* z, double* lambda);
  /// W^-1 (= W^-T) on two vectors at once.
  void mul_w_inv_pair(const double* a, double* out_a, const double* b, double* out_b) const;
  /// The same on each of the p columns (length n, column-major) of V.
  void mul_w_inv_columns(const double* V, int n, int p, double* out) const;
  /// W^-1 of cone k on its own d entries (v, out point at them).
  void mul_w_inv_block(int k, const double* v, double* out) const;
  /// (W'W)^-1 of cone k into the d x d column-major H of leading dimension ld.
  void nt_hessian_block(int k, double* H, int ld) const;
  double inverse_step(const double* lambda, const double* ds, const double* dz) const;
  double scaled_inverse_step(const double* lambda, const double* ds, const double* dzt, double* dst, double* dz) const;
  void combined_shift(const double* lambda, const double* ds, const double* dz, double target, double* xi);

 private:
  struct Arrow {
    int f, d;
    // eta and 1 / eta; r = 1 / (1 + w0); for steps measured from lambda,
    // lam_k = 1 / sqrt(lambda'J lambda) and lam_c = 1 / (lam_k lambda0 + 1).
    double eta = 1, inv_eta = 1, r = 0.5, lam_k = 1, lam_c = 0.5;
  };
  struct Run {
    int first, last, d;
  };
  /// Calls f(D, cone) for every cone, D its length as a compile-time
  /// constant (0: any).
  template <typename F>
  void each(F&& f) const;
  template <typename F>
  void each_mutable(F&& f);
  std::vector<Arrow> cones_;
  std::vector<Run> runs_;
  Eigen::VectorXd wbar_, jordan_;  // wbar at each cone's flat entries; scratch
};

}  // namespace grasplmi::solver::detail
