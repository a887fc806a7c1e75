#include "nonnegative.hpp"

#include <algorithm>
#include <limits>

#include "../lanes.hpp"

namespace grasplmi::solver::detail {

using lanes::load;
using lanes::store;

void NonnegativeCone::setup(int n) {
  n_ = n;
  w_inv_.setOnes(n);
  inv_lambda_.setOnes(n);
}

double NonnegativeCone::margin(const double* v) const {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_; ++i) m = std::min(m, v[i]);
  return m;
}

void NonnegativeCone::shift(double* v, double t) const {
  for (int i = 0; i < n_; ++i) v[i] += t;
}

bool NonnegativeCone::update_scaling(const double* s, const double* z, double* lambda, const double* a,
                                     double* out_a, const double* b, double* out_b) {
  double* __restrict w_inv = w_inv_.data();
  double* __restrict inv_lambda = inv_lambda_.data();
  lanes::RowSums<1> outside;  // entries not interior
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    const T si = load<T>(s + i), zi = load<T>(z + i);
    *outside.of(tag) += lanes::outside(si, zi);
    // One square root and one division for all three: with q = sqrt(s z),
    // lambda = q and W^-1 = z / q.
    const T q = lanes::sqrt(si * zi);
    const T iq = 1.0 / q;
    const T w = zi * iq;
    store(lambda + i, q);
    store(inv_lambda + i, iq);
    store(w_inv + i, w);
    store(out_a + i, load<T>(a + i) * w);
    store(out_b + i, load<T>(b + i) * w);
  });
  return outside.sum(0) == 0;
}

// (The passes below go through lanes::rows even where they sum nothing:
// as plain loops the compiler must assume that the outputs alias the
// inputs, and leaves them scalar.)

void NonnegativeCone::mul_w_inv(const double* v, double* out) const {
  const double* w_inv = w_inv_.data();
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    store(out + i, load<T>(v + i) * load<T>(w_inv + i));
  });
}

double NonnegativeCone::inverse_step(const double* ds, const double* dz) const {
  // The largest -ds~ / lambda and -dz~ / lambda: no branch (the signs are
  // as good as random) and no division.
  const double* __restrict inv_lambda = inv_lambda_.data();
  lanes::RowSums<1> inverse;
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    T& m = *inverse.of(tag);
    m = lanes::max(m, lanes::max(-load<T>(ds + i), -load<T>(dz + i)) * load<T>(inv_lambda + i));
  });
  return inverse.max(0);
}

double NonnegativeCone::scaled_inverse_step(const double* ds, const double* dzt, double* dst, double* dz) const {
  const double *w_inv = w_inv_.data(), *inv_lambda = inv_lambda_.data();
  lanes::RowSums<1> inverse;
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    const T w = load<T>(w_inv + i), dzti = load<T>(dzt + i);
    const T dsti = load<T>(ds + i) * w;
    store(dst + i, dsti);
    store(dz + i, dzti * w);
    T& m = *inverse.of(tag);
    m = lanes::max(m, lanes::max(-dsti, -dzti) * load<T>(inv_lambda + i));
  });
  return inverse.max(0);
}

double NonnegativeCone::affine_inverse_step(const double* lambda, const double* dz, double* ds) const {
  const double* __restrict inv_lambda = inv_lambda_.data();
  lanes::RowSums<1> inverse;
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    const T dzi = load<T>(dz + i);
    const T dsi = -load<T>(lambda + i) - dzi;
    store(ds + i, dsi);
    T& m = *inverse.of(tag);
    m = lanes::max(m, lanes::max(-dsi, -dzi) * load<T>(inv_lambda + i));
  });
  return inverse.max(0);
}

void NonnegativeCone::combined_shift(const double* lambda, const double* ds, const double* dz, double target,
                                     double* xi) const {
  const double* inv_lambda = inv_lambda_.data();
  lanes::rows(0, n_, [&](auto tag, int i) {
    using T = decltype(tag);
    const T l = load<T>(lambda + i);
    store(xi + i, (target - l * l - load<T>(ds + i) * load<T>(dz + i)) * load<T>(inv_lambda + i));
  });
}

}  // namespace grasplmi::solver::detail
