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
  has_nonnegative_ = scalars > 0;
  has_second_order_ = arrows > 0;
  has_semidefinite_ = semidefinite_.count() > 0;
  lambda_.setZero(n);
}

double CompositeCone::margin(const double* v) {
  double m = std::numeric_limits<double>::infinity();
  if (has_nonnegative_) m = std::min(m, nonnegative_.margin(v));
  if (has_second_order_) m = std::min(m, second_order_.margin(v));
  if (has_semidefinite_) m = std::min(m, semidefinite_.margin(v));
  return m;
}

void CompositeCone::shift(double* v, double t) const {
  if (has_nonnegative_) nonnegative_.shift(v, t);
  if (has_second_order_) second_order_.shift(v, t);
  if (has_semidefinite_) semidefinite_.shift(v, t);
}

bool CompositeCone::update_scaling(const VecX& s, const VecX& z, const double* a, double* out_a, const double* b,
                                   double* out_b) {
  double* lambda = lambda_.data();
  if (has_nonnegative_ && !nonnegative_.update_scaling(s.data(), z.data(), lambda, a, out_a, b, out_b)) return false;
  if (has_second_order_) {
    if (!second_order_.update_scaling(s.data(), z.data(), lambda)) return false;
    second_order_.mul_w_inv_pair(a, out_a, b, out_b);
  }
  if (has_semidefinite_) {
    if (!semidefinite_.update_scaling(s.data(), z.data(), lambda)) return false;
    semidefinite_.mul_w_inv_t(a, out_a);
    semidefinite_.mul_w_inv_t(b, out_b);
  }
  return true;
}

void CompositeCone::mul_w_inv_t_columns(const double* V, int p, double* out) {
  const Eigen::Index n = n_;
  if (has_nonnegative_)
    for (int c = 0; c < p; ++c) nonnegative_.mul_w_inv(V + c * n, out + c * n);
  if (has_second_order_) second_order_.mul_w_inv_columns(V, n_, p, out);
  if (has_semidefinite_)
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

namespace {
/// The larger of two inverse steps, NaN where either is.
double larger(double a, double b) { return std::isnan(a) || b < a ? a : b; }
/// The step length from the largest inverse step (NaN: no step).
double from_inverse(double inverse) {
  if (std::isnan(inverse)) return 0;
  return inverse > 0 ? 1.0 / inverse : std::numeric_limits<double>::infinity();
}
}  // namespace

double CompositeCone::step_length(const VecX& ds, const VecX& dzt, VecX& dst, VecX& dz) {
  const double* l = lambda_.data();
  double inverse = 0;
  if (has_nonnegative_)
    inverse = larger(inverse, nonnegative_.scaled_inverse_step(ds.data(), dzt.data(), dst.data(), dz.data()));
  if (has_second_order_)
    inverse = larger(inverse, second_order_.scaled_inverse_step(l, ds.data(), dzt.data(), dst.data(), dz.data()));
  if (has_semidefinite_)
    inverse = larger(inverse, semidefinite_.scaled_inverse_step(l, ds.data(), dzt.data(), dst.data(), dz.data()));
  return from_inverse(inverse);
}

double CompositeCone::affine_step_length(const VecX& dz, VecX& ds) {
  const double* l = lambda_.data();
  const int n1 = nonnegative_.size();
  for (int i = n1; i < n_; ++i) ds[i] = -l[i] - dz[i];
  double inverse = 0;
  if (has_nonnegative_) inverse = larger(inverse, nonnegative_.affine_inverse_step(l, dz.data(), ds.data()));
  if (has_second_order_) inverse = larger(inverse, second_order_.inverse_step(l, ds.data(), dz.data()));
  if (has_semidefinite_) inverse = larger(inverse, semidefinite_.inverse_step(l, ds.data(), dz.data()));
  return from_inverse(inverse);
}

void CompositeCone::combined_shift(const VecX& ds, const VecX& dz, double target, VecX& xi) {
  const double* l = lambda_.data();
  if (has_nonnegative_) nonnegative_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
  if (has_second_order_) second_order_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
  if (has_semidefinite_) semidefinite_.combined_shift(l, ds.data(), dz.data(), target, xi.data());
}

}  // namespace grasplmi::solver::detail
