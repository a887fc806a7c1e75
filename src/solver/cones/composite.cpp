#include "composite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grasplmi::solver::detail {

void CompositeCone::setup(const std::vector<ConeBlockSpec>& blocks, int n) {
  n_ = n;
  nonnegative_ = NonnegativeCone();
  second_order_ = SecondOrderCones();
  semidefinite_ = SemidefiniteCones();
  refs_.clear();
  refs_.reserve(blocks.size());
  int scalars = 0, arrows = 0;
  for (const ConeBlockSpec& b : blocks) arrows += b.family == ConeRef::second_order;
  second_order_.reserve(arrows);
  for (const ConeBlockSpec& b : blocks) {
    switch (b.family) {
      case ConeRef::nonnegative: refs_.push_back({ConeRef::nonnegative, b.flat}); ++scalars; break;
      case ConeRef::second_order:
        refs_.push_back({ConeRef::second_order, second_order_.count()});
        second_order_.add(b.flat, b.dim);
        break;
      case ConeRef::semidefinite:
        refs_.push_back({ConeRef::semidefinite, semidefinite_.count()});
        semidefinite_.add(b.flat, static_cast<int>(std::lround(std::sqrt(b.dim))));
        break;
    }
  }
  nonnegative_.setup(scalars);
  second_order_.setup(n);
  lambda_.setZero(n);
}

double CompositeCone::margin(const double* v) {
  return std::min({nonnegative_.margin(v), second_order_.margin(v), semidefinite_.margin(v)});
}

void CompositeCone::shift(double* v, double t) const {
  nonnegative_.shift(v, t);
  second_order_.shift(v, t);
  semidefinite_.shift(v, t);
}

bool CompositeCone::update_scaling(const VecX& s, const VecX& z) {
  double* lambda = lambda_.data();
  return nonnegative_.update_scaling(s.data(), z.data(), lambda) &&
         second_order_.update_scaling(s.data(), z.data(), lambda) &&
         semidefinite_.update_scaling(s.data(), z.data(), lambda);
}

void CompositeCone::mul_w_inv_t(const double* a, double* out_a, const double* b, double* out_b) {
  nonnegative_.mul_w_inv_pair(a, out_a, b, out_b);
  second_order_.mul_w_inv_pair(a, out_a, b, out_b);
  semidefinite_.mul_w_inv_t(a, out_a);
  semidefinite_.mul_w_inv_t(b, out_b);
}

void CompositeCone::scale_direction(const double* ds, double* dst, const double* dzt, double* dz) {
  nonnegative_.mul_w_inv_pair(ds, dst, dzt, dz);
  second_order_.mul_w_inv_pair(ds, dst, dzt, dz);  // (W symmetric: W^-T = W^-1)
  semidefinite_.mul_w_inv_t(ds, dst);
  semidefinite_.mul_w_inv(dzt, dz);
}

void CompositeCone::mul_w_inv_t_columns(const double* V, int p, double* out) {
  const Eigen::Index n = n_;
  for (int c = 0; c < p; ++c) nonnegative_.mul_w_inv(V + c * n, out + c * n);
  second_order_.mul_w_inv_columns(V, n_, p, out);
  for (int c = 0; c < p; ++c) semidefinite_.mul_w_inv_t(V + c * n, out + c * n);
}

void CompositeCone::mul_w_inv_t_block(ConeRef c, const double* v, double* out) {
  switch (c.family) {
    case ConeRef::nonnegative: *out = *v * nonnegative_.w_inv(c.index); return;
    case ConeRef::second_order: second_order_.mul_w_inv_block(c.index, v, out); return;
    case ConeRef::semidefinite: semidefinite_.mul_w_inv_t_block(c.index, v, out); return;
  }
}

void CompositeCone::nt_hessian_block(ConeRef c, double* H, int ld) const {
  switch (c.family) {
    case ConeRef::nonnegative: {
      const double w = nonnegative_.w_inv(c.index);
      *H = w * w;
      return;
    }
    case ConeRef::second_order: second_order_.nt_hessian_block(c.index, H, ld); return;
    case ConeRef::semidefinite: semidefinite_.nt_hessian_block(c.index, H, ld); return;
  }
}

double CompositeCone::step_length(const VecX& ds, const VecX& dz) {
  const double* l = lambda_.data();
  const double inverse = std::max({nonnegative_.inverse_step(ds.data(), dz.data()),
                                   second_order_.inverse_step(l, ds.data(), dz.data()),
                                   semidefinite_.inverse_step(l, ds.data(), dz.data())});
  if (std::isnan(inverse)) return 0;
  return inverse > 0 ? 1.0 / inverse : std::numeric_limits<double>::infinity();
}

double CompositeCone::affine_step_length(const VecX& dz, VecX& ds) {
  const double* l = lambda_.data();
  const int n1 = nonnegative_.size();
  for (int i = n1; i < n_; ++i) ds[i] = -l[i] - dz[i];
  const double inverse = std::max({nonnegative_.affine_inverse_step(l, dz.data(), ds.data()),
                                   second_order_.inverse_step(l, ds.data(), dz.data()),
                                   semidefinite_.inverse_step(l, ds.data(), dz.data())});
  if (std::isnan(inverse)) return 0;
  return inverse > 0 ? 1.0 / inverse : std::numeric_limits<double>::infinity();
}

void CompositeCone::combined_shift(const VecX& ds, const VecX& dz, double target, VecX& xi) {
  const double* l = lambda_.data();
  nonnegative_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
  second_order_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
  semidefinite_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
}

}  // namespace grasplmi::solver::detail
