#pragma once
// Dense LMI blocks (a q x q symmetric matrix stored column-major, q >= 2:
// the paper's exact cones of soft contacts, or any block the user gives),
// each a Cone (cone.hpp) that owns its NT scaling W(Z) = R'ZR and its
// factorizations' scratch. W is not symmetric as an operator, so the primal
// side takes W^-T and the dual side W^-1. See family.hpp for the
// operations. Private to the solver.

#include <vector>

#include "../cone.hpp"

namespace grasplmi::solver::detail {

class SemidefiniteCones {
 public:
  /// A q x q block at flat entries [flat, flat + q^2).
  void add(int flat, int q);
  int count() const { return static_cast<int>(blocks_.size()); }
  double degree() const { return degree_; }

  double margin(const double* v);
  void shift(double* v, double t) const;
  bool update_scaling(const double* s, const double* z, double* lambda);
  void mul_w_inv_t(const double* v, double* out);
  void mul_w_inv(const double* v, double* out);
  void mul_w_inv_t_block(int k, const double* v, double* out);
  void nt_hessian_block(int k, double* H, int ld) const;
  double inverse_step(const double* lambda, const double* ds, const double* dz);
  double scaled_inverse_step(const double* lambda, const double* ds, const double* dzt, double* dst, double* dz);
  void combined_shift(const double* lambda, const double* ds, const double* dz, double target, double* xi);

 private:
  struct Lmi {
    int f, d;
    Cone cone;
    VecX dc, g;  // scratch of combined_shift
  };
  std::vector<Lmi> blocks_;
  double degree_ = 0;
};

}  // namespace grasplmi::solver::detail
