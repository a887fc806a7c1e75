#include "equilibration.hpp"

#include <algorithm>
#include <cmath>

namespace grasplmi::solver::detail {

namespace {

// One pass changes no scale by more than this, and no scale ends beyond
// kTotal (Clarabel's bounds): equilibration balances, it must not turn a
// structurally zero column into noise.
constexpr double kPass = 1e4;
constexpr double kTotal = 1e12;
// Where every norm is this close to 1, another pass would change the scales
// by less than a part in 1e3 (Ruiz 2001 stops on the same test).
constexpr double kConverged = 1e-3;

double clamped(double value, double bound) { return std::clamp(value, 1 / bound, bound); }

}  // namespace

void Equilibration::compute(const Problem& problem, bool margin_only, int passes) {
  const int p = problem.num_variables;
  const int nb = static_cast<int>(problem.blocks.size());
  D_ = VecX::Ones(p);
  E_.assign(nb, 1.0);
  sigma_ = 1;
  uniform_ = margin_only;
  bool has_log_det = false;
  for (const Block& b : problem.blocks) has_log_det = has_log_det || b.in_log_det;

  // Largest entry of every variable's column of each block, fixed data:
  // block j's from column_max[first[j]] on.
  // (scratch kept from call to call: an update allocates nothing here)
  std::vector<int>& first = first_;
  std::vector<double>& column_max = column_max_;
  first.assign(nb + 1, 0);
  for (int j = 0; j < nb; ++j) first[j + 1] = first[j] + static_cast<int>(problem.blocks[j].vars.size());
  column_max.resize(first[nb]);
  for (int j = 0; j < nb; ++j) {
    const MatX& coef = problem.blocks[j].coef;
    for (Eigen::Index a = 0; a < coef.cols(); ++a) column_max[first[j] + a] = coef.col(a).cwiseAbs().maxCoeff();
  }
  VecX& equality_max = equality_max_;
  if (problem.A.rows()) {
    equality_max.noalias() = problem.A.cwiseAbs().colwise().maxCoeff().transpose();
  } else {
    equality_max.setZero(p);
  }
  VecX& column_norm = column_norm_;
  std::vector<double>& block_norm = block_norm_;
  column_norm.resize(p);
  block_norm.resize(nb);
  // Ruiz's test: every column and block at most kConverged from 1 ends the
  // passes (balanced data takes one).
  const auto balanced = [](double norm) { return norm == 0 || std::abs(norm - 1) <= kConverged; };
  for (int pass = 0; pass < passes; ++pass) {
    column_norm = equality_max.cwiseProduct(D_);
    double all_blocks = 0;
    for (int j = 0; j < nb; ++j) {
      const Block& b = problem.blocks[j];
      block_norm[j] = 0;
      for (size_t a = 0; a < b.vars.size(); ++a) {
        const double entry = E_[j] * D_[b.vars[a]] * column_max[first[j] + a];
        column_norm[b.vars[a]] = std::max(column_norm[b.vars[a]], entry);
        block_norm[j] = std::max(block_norm[j], entry);
      }
      all_blocks = std::max(all_blocks, block_norm[j]);
    }
    bool converged = true;
    for (int i = 0; i < p && converged; ++i) converged = balanced(column_norm[i]);
    for (int j = 0; j < nb && converged; ++j)  // (log-det blocks keep their scale of 1: no test)
      converged = balanced(uniform_ ? all_blocks : block_norm[j]) || (!uniform_ && problem.blocks[j].in_log_det);
    if (converged) break;
    for (int i = 0; i < p; ++i)
      if (column_norm[i] > 0) D_[i] = clamped(D_[i] * clamped(1 / std::sqrt(column_norm[i]), kPass), kTotal);
    for (int j = 0; j < nb; ++j) {
      const double norm = uniform_ ? all_blocks : block_norm[j];
      if (norm > 0 && (uniform_ || !problem.blocks[j].in_log_det))  // (Phase I has no log-det terms)
        E_[j] = clamped(E_[j] * clamped(1 / std::sqrt(norm), kPass), kTotal);
    }
  }
  if (!margin_only && !has_log_det) {
    const double cost = problem.c.size() ? problem.c.cwiseProduct(D_).cwiseAbs().maxCoeff() : 0.0;
    if (cost > 0) sigma_ = clamped(1 / cost, 1e6);
  }
}

double Equilibration::objective_scale() const { return uniform_ ? (E_.empty() ? 1.0 : E_[0]) : sigma_; }

double Equilibration::spread() const {
  double out = 1;
  if (D_.size()) out = D_.maxCoeff() / D_.minCoeff();
  if (!E_.empty()) {
    const auto [lo, hi] = std::minmax_element(E_.begin(), E_.end());
    out = std::max({out, *hi / *lo, *hi, 1 / *lo});
  }
  return out;
}

void Equilibration::apply(const Problem& problem, Problem& out) const {
  apply_cost(problem.c, out.c);
  apply_equality(problem.A, out.A);
  for (size_t j = 0; j < out.blocks.size(); ++j) apply_block(static_cast<int>(j), problem.blocks[j], out.blocks[j]);
}

void Equilibration::apply_block(int j, const Block& block, Block& out) const {
  for (size_t a = 0; a < block.vars.size(); ++a) out.coef.col(a) = (E_[j] * D_[block.vars[a]]) * block.coef.col(a);
  out.offset = E_[j] * block.offset;
}

void Equilibration::to_user(const Result& scaled, Result& user) const {
  // The scaled Lagrangian is sigma times the user's when s_j = E_j s^_j /
  // sigma and y_eq = y^_eq / sigma (the equality rows are not scaled); a
  // Farkas certificate is one up to a positive factor, and a ray maps as a
  // point does.
  to_user(scaled.y, user.y);
  const double objective = objective_scale();  // (sigma, or a margin problem's block scale)
  for (size_t j = 0; j < user.s.size(); ++j) {
    user.s[j] = (E_[j] / objective) * scaled.s[j];
    user.certificate.s[j] = E_[j] * scaled.certificate.s[j];
  }
  user.y_eq = scaled.y_eq / objective;
  user.certificate.y_eq = scaled.certificate.y_eq;
  to_user(scaled.ray, user.ray);
  if (user.ray.norm() > 0) user.ray /= user.ray.norm();
  const double setup_time = user.info.setup_time_us;
  user.info = scaled.info;
  user.info.setup_time_us = setup_time;
  user.info.primal_objective /= objective;
  user.info.dual_objective /= objective;
  user.info.gap /= objective;
  // Phase I's margin weighs the blocks by their scales: it is E times the
  // user's only with one scale for all.
  if (!uniform_) {
    user.info.margin = 0;
  } else if (std::isfinite(user.info.margin)) {
    user.info.margin /= objective;
  }
  user.info.equilibrated = true;
}

}  // namespace grasplmi::solver::detail
