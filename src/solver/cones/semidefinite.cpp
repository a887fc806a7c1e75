#include "semidefinite.hpp"

#include <algorithm>
#include <limits>

namespace grasplmi::solver::detail {

namespace {
using CMapV = Eigen::Map<const VecX>;
using MapV = Eigen::Map<VecX>;
}  // namespace

void SemidefiniteCones::add(int flat, int q) {
  blocks_.push_back({flat, q * q, Cone(ConeKind::semidefinite, q), VecX::Zero(q * q), VecX::Zero(q * q)});
  degree_ += q;
}

double SemidefiniteCones::margin(const double* v) {
  double m = std::numeric_limits<double>::infinity();
  for (Lmi& b : blocks_) m = std::min(m, b.cone.margin(CMapV(v + b.f, b.d)));
  return m;
}

void SemidefiniteCones::shift(double* v, double t) const {
  for (const Lmi& b : blocks_) {
    const int q = b.cone.size();
    for (int i = 0; i < q; ++i) v[b.f + i * q + i] += t;
  }
}

bool SemidefiniteCones::update_scaling(const double* s, const double* z, double* lambda) {
  for (Lmi& b : blocks_) {
    if (!b.cone.nt_scaling(CMapV(s + b.f, b.d), CMapV(z + b.f, b.d))) return false;
    MapV(lambda + b.f, b.d) = b.cone.lambda();
  }
  return true;
}

void SemidefiniteCones::mul_w_inv_t(const double* v, double* out) {
  for (Lmi& b : blocks_) b.cone.mul_w_inv_t(CMapV(v + b.f, b.d), MapV(out + b.f, b.d));
}

void SemidefiniteCones::mul_w_inv(const double* v, double* out) {
  for (Lmi& b : blocks_) b.cone.mul_w_inv(CMapV(v + b.f, b.d), MapV(out + b.f, b.d));
}

void SemidefiniteCones::mul_w_inv_t_block(int k, const double* v, double* out) {
  Lmi& b = blocks_[k];
  b.cone.mul_w_inv_t(CMapV(v, b.d), MapV(out, b.d));
}

void SemidefiniteCones::nt_hessian_block(int k, double* H, int ld) const {
  const Lmi& b = blocks_[k];
  Eigen::Map<MatX, 0, Eigen::OuterStride<>> view(H, b.d, b.d, Eigen::OuterStride<>(ld));
  b.cone.nt_hessian(view);
}

double SemidefiniteCones::inverse_step(const double* lambda, const double* ds, const double* dz) {
  double inverse = 0;
  for (Lmi& b : blocks_) {
    const CMapV l(lambda + b.f, b.d);
    const double a = std::min(b.cone.max_step(l, CMapV(ds + b.f, b.d)), b.cone.max_step(l, CMapV(dz + b.f, b.d)));
    inverse = std::max(inverse, 1.0 / a);  // (1 / inf = 0: every step stays)
  }
  return inverse;
}

double SemidefiniteCones::scaled_inverse_step(const double* lambda, const double* ds, const double* dzt, double* dst,
                                              double* dz) {
  mul_w_inv_t(ds, dst);
  mul_w_inv(dzt, dz);
  return inverse_step(lambda, dst, dzt);
}

void SemidefiniteCones::combined_shift(const double* lambda, const double* ds, const double* dz, double target,
                                       double* xi) {
  for (Lmi& b : blocks_) {
    const CMapV l(lambda + b.f, b.d);
    b.cone.jordan_product(l, l, b.dc);
    b.cone.jordan_product(CMapV(ds + b.f, b.d), CMapV(dz + b.f, b.d), b.g);
    b.dc = -b.dc - b.g;
    const int q = b.cone.size();
    for (int i = 0; i < q; ++i) b.dc[i * q + i] += target;
    b.cone.lambda_divide(b.dc, MapV(xi + b.f, b.d));
  }
}

}  // namespace grasplmi::solver::detail
