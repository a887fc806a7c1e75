#include "standard_form.hpp"

#include <cmath>
#include <limits>

namespace grasplmi::solver::detail {

void StandardForm::setup(int p, const VecX& c, const MatX& A, const VecX& b, const std::vector<Block>& blocks) {
  p_ = p;
  c_ = c;
  A_ = A;
  b_ = b;
  has_null_space_ = false;
  blocks_.clear();
  blocks_.resize(blocks.size());
  nu_ = 0;
  flat_size_ = 0;
  for (size_t j = 0; j < blocks.size(); ++j) {
    const Block& in = blocks[j];
    FormBlock& fb = blocks_[j];
    fb.cone.reset(in.kind, in.size);
    fb.dim = fb.cone.dim();
    fb.vars = in.vars;
    fb.coef = in.coef;
    fb.offset = in.offset;
    fb.in_log_det = in.in_log_det;
    fb.weight = in.weight;
    if (!in.in_log_det) nu_ += in.size;
  }
  // Scalar blocks first in the concatenated vectors: the primal-dual method
  // treats that stretch as one array.
  for (int pass = 0; pass < 2; ++pass)
    for (auto& fb : blocks_)
      if ((fb.dim == 1) == (pass == 0)) {
        fb.flat = flat_size_;
        flat_size_ += fb.dim;
      }
  linear_.setZero(flat_size_);
}

void StandardForm::setup_phase1(const StandardForm& form) {
  const int p = form.p_;
  p_ = p + 1;
  c_.setZero(p_);
  c_[p] = 1;
  A_.setZero(form.A_.rows(), p_);
  A_.leftCols(p) = form.A_;
  b_ = form.b_;
  phase1_null_space(form);
  blocks_.clear();
  blocks_.resize(form.blocks_.size());
  nu_ = 0;
  for (size_t j = 0; j < blocks_.size(); ++j) {
    const FormBlock& in = form.blocks_[j];
    FormBlock& fb = blocks_[j];
    fb.cone.reset(in.cone.kind(), in.cone.size());
    fb.dim = in.dim;
    fb.vars.reserve(in.vars.size() + 1);
    fb.vars = in.vars;
    fb.vars.push_back(p);
    const Eigen::Index cols = in.coef.cols();
    fb.coef.resize(fb.dim, cols + 1);
    fb.coef.leftCols(cols) = in.coef;
    fb.cone.identity(fb.coef.col(cols));
    fb.offset = in.offset;
    fb.in_log_det = false;
    fb.weight = in.weight;
    fb.flat = in.flat;
    nu_ += in.cone.size();
  }
  flat_size_ = form.flat_size_;
  linear_.setZero(flat_size_);
}

void StandardForm::phase1_null_space(const StandardForm& form) {
  // (A's rows have no part in t: Null([A 0]) is Null(A) beside t's axis)
  has_null_space_ = form.has_null_space_;
  if (!has_null_space_) return;
  null_space_.setZero(p_, form.null_space_.cols() + 1);
  null_space_.topLeftCorner(form.p_, form.null_space_.cols()) = form.null_space_;
  null_space_(form.p_, form.null_space_.cols()) = 1;
}

double StandardForm::margin_at(const Eigen::Ref<const VecX>& y, bool with_offsets) {
  double m = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < blocks_.size(); ++j) {
    FormBlock& fb = blocks_[j];
    auto w = linear_.segment(fb.flat, fb.dim);
    if (with_offsets) {
      w = fb.offset;
    } else {
      w.setZero();
    }
    for (size_t a = 0; a < fb.vars.size(); ++a) w.noalias() += y[fb.vars[a]] * fb.coef.col(a);
    m = std::min(m, fb.cone.margin(w));
  }
  return m;
}

double StandardForm::coefficient_size() const {
  double c = 0;
  for (const auto& fb : blocks_)
    if (fb.coef.size()) c = std::max(c, fb.coef.cwiseAbs().maxCoeff());
  return c;
}

bool StandardForm::is_ray(const Eigen::Ref<const VecX>& r) {
  const double rn = r.norm();
  if (!(rn > 0) || !r.allFinite()) return false;
  const double slope = c_.dot(r), tol = 1e-9 * rn * (1.0 + c_.norm());
  if (slope > tol) return false;
  if (A_.rows() > 0 && !((A_ * r).norm() <= 1e-9 * rn)) return false;
  // Along r the objective falls without bound if c'r < 0, or if c'r = 0
  // while some log-det block grows into its cone's interior.
  bool log_det_grows = false;
  double worst = 0;  // the largest violation of a cone along r
  for (size_t j = 0; j < blocks_.size(); ++j) {
    FormBlock& fb = blocks_[j];
    auto w = linear_.segment(fb.flat, fb.dim);
    w.setZero();
    for (size_t a = 0; a < fb.vars.size(); ++a) w.noalias() += r[fb.vars[a]] * fb.coef.col(a);
    const double m = fb.cone.margin(w);
    if (m < -1e-9 * (rn * (1.0 + fb.coef.norm()))) return false;
    worst = std::min(worst, m);
    if (fb.in_log_det && m > 1e-6 * rn * (1.0 + fb.coef.norm())) log_det_grows = true;
  }
  // A descent ray must leave the cones by far less than it lowers the
  // objective: a long r whose cone violation is small next to |r| but not
  // next to its slope proves nothing (a margin bounded by one fixed contact).
  if (slope < -tol && worst < -1e-6 * -slope) return false;
  return slope < -tol || log_det_grows;
}

}  // namespace grasplmi::solver::detail
