#include "kkt.hpp"

#include <cmath>

#include "../small_dense.hpp"
#include "block_elimination.hpp"
#include "dense.hpp"
#include "grouped.hpp"

namespace grasplmi::solver::detail {

namespace {
double inf_norm(const VecX& v) { return amax(v.data(), static_cast<int>(v.size())); }

// Problems of at most this many variables use the dense back end (its
// kernels compiled for each width); so do problems of at most kDenseMax
// that the grouped elimination does not take.
constexpr int kDenseVariables = 6;
constexpr int kDenseMax = 256;
// Problems with equality rows that leave at most this many free directions
// are solved in them (x = x0 + N x~) on the dense back end. Closure of k
// point contacts (3k + 1 variables, 7 rows): k = 4 went from 113 to 19 us,
// k = 5 from 117 (grouped) to 31, k = 6 from 74 to 48; at k = 8 (18 free)
// the grouped elimination is as fast, and beyond it faster.
constexpr int kReducedVariables = 16;
// Larger ones use the grouped elimination where no group of variables tied
// together by blocks is larger than this (the block elimination otherwise).
constexpr int kGroupVariables = 16;
}  // namespace

void KktSystem::setup_base(const ConicModel& model, const KktSettings& settings, bool default_step) {
  p_ = model.p;
  me_ = model.me;
  n_ = model.n;
  A_ = model.A;
  settings_ = settings;
  for (VecX* v : {&t_, &rv_, &e1_, &ex_}) v->setZero(p_);
  for (VecX* v : {&e2_, &ey_}) v->setZero(me_);
  if (default_step) scratch_.setZero(n_);
}

void KktSystem::map_pair(const VecX& x, const VecX& z, VecX& ux, VecX& utz) const {
  map(x, ux);
  map_transpose(z, utz);
}

void KktSystem::map_shifted(const VecX& x, double a, const VecX& h, double b, const VecX& r, VecX& out) const {
  map(x, out);
  out += a * h + b * r;
}

void KktSystem::scaled_step(const VecX& x, const VecX* z, VecX& o, VecX& t, double* h_o) const {
  if (z) {
    scaled_map(x, o);
    o = -(o + *z);
  } else {
    scaled_map(x, scratch_);
    o -= scratch_;
  }
  scaled_map_transpose(o, t);
  if (h_o) *h_o = dot(tau_row_->data(), o.data(), n_);
}

bool KktSystem::solve(const KktRhs& rhs, KktStep out, double target) {
  // Reduced solve, then dz~ = -(U~ dx + rz); refined against rows 1 and 2
  // of the whole system (row 3 holds by construction): forming U~'U~,
  // whose scales range from 1/mu to mu near the end, loses digits.
  const double rz_norm = project(rhs.rz, t_);
  for (int i = 0; i < p_; ++i) rv_[i] = rhs.r1[i] - t_[i];
  solve_reduced(rv_, rhs.r2, out.dx, out.dy);
  scaled_step(out.dx, &rhs.rz, out.dzt, t_, out.h_dzt);
  return refine_step(rhs, out, t_, target, rz_norm);
}

double KktSystem::project(const VecX& rz, VecX& t) const {
  scaled_map_transpose(rz, t);
  return inf_norm(rz);
}

bool KktSystem::solve_pair(const KktRhs& a, KktStep out_a, const KktRhs& b, KktStep out_b, double target) {
  return solve(a, out_a, target) && solve(b, out_b, target);
}

bool KktSystem::refine_step(const KktRhs& rhs, KktStep out, VecX& t, double target, double rz_norm) {
  // (Plain loops: these vectors have a few entries, where an expression's
  // set-up costs more than its arithmetic.)
  const double size = inf_norm(rhs.r1) + (me_ > 0 ? inf_norm(rhs.r2) : 0.0) + rz_norm;
  double* e1 = e1_.data();
  double* e2 = e2_.data();
  refine(
      settings_.refinement, std::min(settings_.refinement.tolerance * size, target),
      [&] {
        // e1 = r1 - (A'dy - U~'dz~), e2 = r2 - A dx
        for (int i = 0; i < p_; ++i) e1[i] = rhs.r1[i] + t[i];
        if (me_ == 0) return amax(e1, p_);
        for (int k = 0; k < me_; ++k) e2[k] = rhs.r2[k];
        gemv_t(A_->data(), me_, p_, -1.0, out.dy.data(), e1);
        gemv(A_->data(), me_, p_, -1.0, out.dx.data(), e2);
        return amax(e1, p_) + amax(e2, me_);
      },
      [&] {
        solve_reduced(e1_, e2_, ex_, ey_);
        for (int i = 0; i < p_; ++i) out.dx[i] += ex_[i];
        for (int k = 0; k < me_; ++k) out.dy[k] += ey_[k];
        scaled_step(ex_, nullptr, out.dzt, t, out.h_dzt);
      });
  return std::isfinite(detail::dot(out.dx.data(), out.dx.data(), p_) + detail::dot(out.dy.data(), out.dy.data(), me_));
}

bool runs_reduced(LinearSolver asked, const StandardForm& form) {
  return runs_reduced(asked, form.num_variables(), form.num_equalities());
}

bool runs_reduced(LinearSolver asked, int p, int me) {
  return me > 0 && (asked == LinearSolver::automatic || asked == LinearSolver::dense) && p - me <= kReducedVariables;
}

std::unique_ptr<KktSystem> make_kkt(LinearSolver asked, ConicModel& model, const CompositeCone& cones,
                                    SchurElimination* elimination, const KktSettings& settings) {
  using LS = LinearSolver;
  const int p = model.p;
  auto dense = [&] {
    model.keep_dense_map();
    auto kkt = std::make_unique<DenseKkt>();
    kkt->setup(model, settings);
    return std::unique_ptr<KktSystem>(std::move(kkt));
  };
  if (model.reduced() || (asked == LS::dense && p <= kDenseMax) || (asked == LS::automatic && p <= kDenseVariables))
    return dense();
  if (asked != LS::block_elimination) {
    auto grouped = std::make_unique<GroupedKktSystem>();
    if (grouped->setup(model, cones, settings, kGroupVariables)) return grouped;
  }
  // Not grouped (blocks that touch most variables, as the paper's z-form
  // of a large grasp, or a hand's effort rows that tie every contact
  // together): the dense back end, whose one Cholesky factor of at most
  // 256 variables is both cheaper and more accurate than the block
  // elimination's nested Schur complements.
  if (asked == LS::automatic && p <= kDenseMax) return dense();
  if (!elimination) return nullptr;
  auto kkt = std::make_unique<BlockEliminationKkt>();
  kkt->setup(model, cones, *elimination, settings);
  return kkt;
}

}  // namespace grasplmi::solver::detail
