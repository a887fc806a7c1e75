#include "spans.hpp"

#include <algorithm>
#include <numeric>
#include <type_traits>

#include "../small_dense.hpp"

namespace grasplmi::solver::detail {

namespace {
/// One block's map o = U x[v] and its transpose o[v] += U'z (U: d x nv,
/// column-major), with D, NV > 0 fixing d and nv at compile time.
template <int D, int NV>
void span_map_one(const double* __restrict u, const int* v, int d, int nv, const double* x, double* __restrict o) {
  if (D > 0) d = D;
  if (NV > 0) nv = NV;
  for (int r = 0; r < d; ++r) o[r] = 0;
  for (int a = 0; a < nv; ++a) {
    const double xa = x[v[a]];
    const double* ua = u + a * d;
    for (int r = 0; r < d; ++r) o[r] += ua[r] * xa;
  }
}
template <int D, int NV>
void span_map_transpose_one(const double* __restrict u, const int* v, int d, int nv, const double* __restrict z,
                            double* o) {
  if (D > 0) d = D;
  if (NV > 0) nv = NV;
  for (int a = 0; a < nv; ++a) o[v[a]] += dot(u + a * d, z, d);
}
/// Calls f(D, NV) (std::integral_constant) with D = d and NV = nv for the
/// shapes contacts give (a cone of 3-5 entries on its forces, perhaps with a
/// margin or bound variable; a scalar on a few), 0 and 0 otherwise.
template <typename F>
void with_span_shape(int d, int nv, F&& f) {
  using std::integral_constant;
  switch (d * 16 + nv) {
    case 1 * 16 + 2: return f(integral_constant<int, 1>{}, integral_constant<int, 2>{});
    case 1 * 16 + 3: return f(integral_constant<int, 1>{}, integral_constant<int, 3>{});
    case 1 * 16 + 4: return f(integral_constant<int, 1>{}, integral_constant<int, 4>{});
    case 3 * 16 + 3: return f(integral_constant<int, 3>{}, integral_constant<int, 3>{});
    case 3 * 16 + 4: return f(integral_constant<int, 3>{}, integral_constant<int, 4>{});
    case 4 * 16 + 4: return f(integral_constant<int, 4>{}, integral_constant<int, 4>{});
    case 4 * 16 + 5: return f(integral_constant<int, 4>{}, integral_constant<int, 5>{});
    case 5 * 16 + 5: return f(integral_constant<int, 5>{}, integral_constant<int, 5>{});
    default: return f(integral_constant<int, 0>{}, integral_constant<int, 0>{});
  }
}
}  // namespace

void BlockSpans::setup(const ConicModel& model, const CompositeCone& cones) {
  p_ = model.p;
  const int nb = static_cast<int>(model.blocks.size());
  std::vector<int> order(nb);
  std::iota(order.begin(), order.end(), 0);
  auto single = [&](int j) { return model.blocks[j].dim == 1 && model.blocks[j].vars->size() == 1; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (single(a) != single(b)) return single(a);
    return model.blocks[a].flat < model.blocks[b].flat;
  });
  spans_.clear();
  runs_.clear();
  vars_.clear();
  single_flat_.clear();
  singles_ = 0;
  widest_ = 0;
  int len = 0;
  for (int j : order) {
    const ConicModel::BlockMap& bm = model.blocks[j];
    const int nv = static_cast<int>(bm.vars->size());
    if (single(j)) {
      ++singles_;
      single_flat_.push_back(bm.flat);
    }
    spans_.push_back({j, bm.flat, bm.dim, nv, static_cast<int>(vars_.size()), len, cones.ref(j)});
    vars_.insert(vars_.end(), bm.vars->begin(), bm.vars->end());
    len += bm.dim * nv;
    widest_ = std::max(widest_, nv);
  }
  for (int k = singles_; k < count(); ++k) {
    const Span& sp = spans_[k];
    if (runs_.empty() || runs_.back().dim != sp.dim || runs_.back().nv != sp.nv) runs_.push_back({k, k, sp.dim, sp.nv});
    runs_.back().last = k + 1;
  }
  coef_.setZero(len);
  scaled_.setZero(len);
}

void BlockSpans::load(const ConicModel& model) {
  for (const Span& sp : spans_) {
    const MatX& coef = *model.blocks[sp.block].coef;
    std::copy(coef.data(), coef.data() + coef.size(), coef_.data() + sp.coef);
  }
}

void BlockSpans::map_with(const VecX& coef, const VecX& x, VecX& out) const {
  const double* U = coef.data();
  const int* V = vars_.data();
  const int* F = single_flat_.data();
  const double* xx = x.data();
  double* o = out.data();
  for (int k = 0; k < singles_; ++k) o[F[k]] = U[k] * xx[V[k]];  // (their coef and var offsets are k)
  for (const Run& run : runs_)
    with_span_shape(run.dim, run.nv, [&](auto D, auto NV) {
      for (int k = run.first; k < run.last; ++k) {
        const Span& sp = spans_[k];
        span_map_one<decltype(D)::value, decltype(NV)::value>(U + sp.coef, V + sp.var, sp.dim, sp.nv, xx, o + sp.flat);
      }
    });
}

void BlockSpans::map_transpose_with(const VecX& coef, const VecX& z, VecX& out) const {
  const double* U = coef.data();
  const int* V = vars_.data();
  const int* F = single_flat_.data();
  const double* zz = z.data();
  double* o = out.data();
  std::fill(o, o + p_, 0.0);
  for (int k = 0; k < singles_; ++k) o[V[k]] += U[k] * zz[F[k]];
  for (const Run& run : runs_)
    with_span_shape(run.dim, run.nv, [&](auto D, auto NV) {
      for (int k = run.first; k < run.last; ++k) {
        const Span& sp = spans_[k];
        span_map_transpose_one<decltype(D)::value, decltype(NV)::value>(U + sp.coef, V + sp.var, sp.dim, sp.nv,
                                                                        zz + sp.flat, o);
      }
    });
}

void BlockSpans::scale(CompositeCone* cones) {
  if (!cones) {
    scaled_ = coef_;
    return;
  }
  const double* u = coef_.data();
  double* us = scaled_.data();
  for (const Span& sp : spans_)
    for (int a = 0; a < sp.nv; ++a) cones->mul_w_inv_t_block(sp.cone, u + sp.coef + a * sp.dim, us + sp.coef + a * sp.dim);
}

void BlockSpans::gram(int k, double* K) const {
  const Span& sp = spans_[k];
  const double* us = scaled_.data() + sp.coef;
  for (int c = 0; c < sp.nv; ++c)
    for (int r = c; r < sp.nv; ++r) K[c * sp.nv + r] = K[r * sp.nv + c] = dot(us + r * sp.dim, us + c * sp.dim, sp.dim);
}

}  // namespace grasplmi::solver::detail
