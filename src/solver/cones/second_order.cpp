#include "second_order.hpp"

#include <algorithm>
#include <limits>

#include "../soc.hpp"

namespace grasplmi::solver::detail {

template <typename F>
void SecondOrderCones::each(F&& f) const {
  for (const Run& run : runs_)
    soc::with_dim(run.d, [&](auto D) {
      for (int k = run.first; k < run.last; ++k) f(D, cones_[k]);
    });
}

template <typename F>
void SecondOrderCones::each_mutable(F&& f) {
  for (const Run& run : runs_)
    soc::with_dim(run.d, [&](auto D) {
      for (int k = run.first; k < run.last; ++k) f(D, cones_[k]);
    });
}

void SecondOrderCones::add(int flat, int dim) {
  if (runs_.empty() || runs_.back().d != dim) runs_.push_back({count(), count(), dim});
  cones_.push_back({flat, dim});
  runs_.back().last = count();
}

void SecondOrderCones::setup(int n) {
  wbar_.setZero(n);
  jordan_.setZero(n);
}

double SecondOrderCones::margin(const double* v) const {
  double m = std::numeric_limits<double>::infinity();
  each([&](auto D, const Arrow& c) { m = std::min(m, soc::margin<decltype(D)::value>(v + c.f, c.d)); });
  return m;
}

void SecondOrderCones::shift(double* v, double t) const {
  for (const Arrow& c : cones_) v[c.f] += t;
}

bool SecondOrderCones::update_scaling(const double* s, const double* z, double* lambda) {
  // The scalings first, one cone after the other, so that their chains of
  // square roots and divisions (which share one slow unit) overlap; then
  // lambda = W z, which waits on each.
  double* wbar = wbar_.data();
  bool interior = true;
  each_mutable([&](auto D, Arrow& c) {
    constexpr int k = decltype(D)::value;
    interior = soc::nt_scaling<k>(s + c.f, z + c.f, c.d, wbar + c.f, c.eta, c.inv_eta, c.lam_k) && interior;
    c.r = 1.0 / (1.0 + wbar[c.f]);
  });
  if (!interior) return false;
  each_mutable([&](auto D, Arrow& c) {
    soc::scale<decltype(D)::value>(wbar + c.f, c.d, c.eta, 1.0, c.r, z + c.f, lambda + c.f);
    c.lam_c = 1.0 / (c.lam_k * lambda[c.f] + 1.0);
  });
  return true;
}

void SecondOrderCones::mul_w_inv_pair(const double* a, double* out_a, const double* b, double* out_b) const {
  const double* wbar = wbar_.data();
  each([&](auto D, const Arrow& c) {
    constexpr int k = decltype(D)::value;
    soc::scale<k>(wbar + c.f, c.d, c.inv_eta, -1.0, c.r, a + c.f, out_a + c.f);
    soc::scale<k>(wbar + c.f, c.d, c.inv_eta, -1.0, c.r, b + c.f, out_b + c.f);
  });
}

void SecondOrderCones::mul_w_inv_columns(const double* V, int n, int p, double* out) const {
  const double* wbar = wbar_.data();
  each([&](auto D, const Arrow& c) {
    for (int k = 0; k < p; ++k) {
      const Eigen::Index at = static_cast<Eigen::Index>(k) * n + c.f;
      soc::scale<decltype(D)::value>(wbar + c.f, c.d, c.inv_eta, -1.0, c.r, V + at, out + at);
    }
  });
}

void SecondOrderCones::mul_w_inv_block(int k, const double* v, double* out) const {
  const Arrow& c = cones_[k];
  soc::with_dim(c.d, [&](auto D) {
    soc::scale<decltype(D)::value>(wbar_.data() + c.f, c.d, c.inv_eta, -1.0, c.r, v, out);
  });
}

void SecondOrderCones::nt_hessian_block(int k, double* H, int ld) const {
  const Arrow& c = cones_[k];
  soc::nt_hessian(wbar_.data() + c.f, c.d, c.eta, H, ld);
}

double SecondOrderCones::inverse_step(const double* lambda, const double* ds, const double* dz) const {
  double inverse = 0;
  each([&](auto D, const Arrow& c) {
    constexpr int k = decltype(D)::value;
    const double* l = lambda + c.f;
    inverse = std::max({inverse, soc::inverse_step<k>(l, c.d, c.lam_k, c.lam_c, ds + c.f),
                        soc::inverse_step<k>(l, c.d, c.lam_k, c.lam_c, dz + c.f)});
  });
  return inverse;
}

double SecondOrderCones::scaled_inverse_step(const double* lambda, const double* ds, const double* dzt, double* dst,
                                             double* dz) const {
  const double* wbar = wbar_.data();
  double inverse = 0;
  each([&](auto D, const Arrow& c) {
    constexpr int k = decltype(D)::value;
    const int f = c.f;
    soc::scale<k>(wbar + f, c.d, c.inv_eta, -1.0, c.r, ds + f, dst + f);  // (W symmetric: W^-T = W^-1)
    soc::scale<k>(wbar + f, c.d, c.inv_eta, -1.0, c.r, dzt + f, dz + f);
    inverse = std::max({inverse, soc::inverse_step<k>(lambda + f, c.d, c.lam_k, c.lam_c, dst + f),
                        soc::inverse_step<k>(lambda + f, c.d, c.lam_k, c.lam_c, dzt + f)});
  });
  return inverse;
}

void SecondOrderCones::combined_shift(const double* lambda, const double* ds, const double* dz, double target,
                                      double* xi) {
  double* dc = jordan_.data();
  each([&](auto D, const Arrow& c) {
    constexpr int k = decltype(D)::value;
    const int f = c.f, d = k > 0 ? k : c.d;
    if constexpr (k > 0) {
      // (The known length: both products and their difference in
      // registers, no scratch written and read back.)
      double a[k], g[k];
      soc::jordan_product<k>(lambda + f, lambda + f, k, a);
      soc::jordan_product<k>(ds + f, dz + f, k, g);
      for (int i = 0; i < k; ++i) a[i] = -a[i] - g[i];
      a[0] += target;
      soc::divide<k>(lambda + f, k, a, xi + f);
    } else {
      double* second = xi + f;  // (the general length: xi's entries as scratch)
      soc::jordan_product<k>(lambda + f, lambda + f, d, dc + f);
      soc::jordan_product<k>(ds + f, dz + f, d, second);
      for (int i = 0; i < d; ++i) dc[f + i] = -dc[f + i] - second[i];
      dc[f] += target;
      soc::divide<k>(lambda + f, d, dc + f, xi + f);
    }
  });
}

}  // namespace grasplmi::solver::detail
