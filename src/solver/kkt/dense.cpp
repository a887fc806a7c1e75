#include "dense.hpp"

#include <algorithm>

#include "../lanes.hpp"
#include "../small_dense.hpp"
#include "regularize.hpp"

namespace grasplmi::solver::detail {

namespace {
using lanes::load;
using lanes::RowSums;
using lanes::store;

// Each kernel is one pass down the rows of a tall n x P column-major U
// with P <= 6 fixed at compile time (P = 0: any width, plain column loops),
// its sums in registers.

/// Row i of U x (rows i and i + 1 for Lanes), x's P entries in xc.
template <int P, typename T>
T row_times(const double* __restrict U, int n, int i, const double* xc) {
  T v = load<T>(U + i) * xc[0];
  for (int c = 1; c < P; ++c) v += load<T>(U + c * n + i) * xc[c];
  return v;
}

/// o = U x.
template <int P>
void map_p(const double* __restrict U, int n, int p, const double* x, double* __restrict o) {
  if constexpr (P == 0) {
    std::fill(o, o + n, 0.0);
    for (int c = 0; c < p; ++c) {
      const double xc = x[c];
      const double* uc = U + static_cast<Eigen::Index>(c) * n;
      for (int i = 0; i < n; ++i) o[i] += xc * uc[i];
    }
  } else {
    double xc[P];
    for (int c = 0; c < P; ++c) xc[c] = x[c];
    lanes::rows(0, n, [&](auto tag, int i) { store(o + i, row_times<P, decltype(tag)>(U, n, i, xc)); });
  }
}

/// o = U x + a h + b r.
template <int P>
void map_shifted_p(const double* __restrict U, int n, int p, const double* x, double a, const double* __restrict h,
                   double b, const double* __restrict r, double* __restrict o) {
  if constexpr (P == 0) {
    map_p<0>(U, n, p, x, o);
    for (int i = 0; i < n; ++i) o[i] += a * h[i] + b * r[i];
  } else {
    double xc[P];
    for (int c = 0; c < P; ++c) xc[c] = x[c];
    lanes::rows(0, n, [&](auto tag, int i) {
      using T = decltype(tag);
      const T v = row_times<P, T>(U, n, i, xc);
      store(o + i, v + (a * load<T>(h + i) + b * load<T>(r + i)));
    });
  }
}

/// o = U'v: a dot product down each contiguous column.
void map_transpose_columns(const double* U, int n, int p, const double* v, double* o) {
  for (int c = 0; c < p; ++c) o[c] = dot(U + static_cast<Eigen::Index>(c) * n, v, n);
}

/// ux = U x and utz = U'z, one pass.
template <int P>
void map_pair_p(const double* __restrict U, int n, int p, const double* x, const double* __restrict z,
                double* __restrict ux, double* utz) {
  if constexpr (P == 0) {
    map_p<0>(U, n, p, x, ux);
    map_transpose_columns(U, n, p, z, utz);
  } else {
    double xc[P];
    for (int c = 0; c < P; ++c) xc[c] = x[c];
    RowSums<P> row_sums;  // U'z
    lanes::rows(0, n, [&](auto tag, int i) {
      using T = decltype(tag);
      T* acc = row_sums.of(tag);
      const T zi = load<T>(z + i);
      T v = load<T>(U + i) * xc[0];
      acc[0] += load<T>(U + i) * zi;
      for (int c = 1; c < P; ++c) {
        const T uc = load<T>(U + c * n + i);
        v += uc * xc[c];
        acc[c] += uc * zi;
      }
      store(ux + i, v);
    });
    for (int c = 0; c < P; ++c) utz[c] = row_sums.sum(c);
  }
}

/// M = U'U (both triangles).
template <int P>
void gram_p(const double* __restrict U, int n, int p, double* __restrict M) {
  if constexpr (P == 0) {
    for (int c = 0; c < p; ++c) {
      const double* uc = U + static_cast<Eigen::Index>(c) * n;
      for (int r = c; r < p; ++r) M[c * p + r] = M[r * p + c] = dot(U + static_cast<Eigen::Index>(r) * n, uc, n);
    }
  } else {
    constexpr int G = P * (P + 1) / 2;
    RowSums<G> row_sums;  // the lower triangle, column by column
    lanes::rows(0, n, [&](auto tag, int i) {
      using T = decltype(tag);
      T* acc = row_sums.of(tag);
      T ui[P];
      for (int c = 0; c < P; ++c) ui[c] = load<T>(U + c * n + i);
      int k = 0;
      for (int c = 0; c < P; ++c)
        for (int r = c; r < P; ++r) acc[k++] += ui[r] * ui[c];
    });
    int k = 0;
    for (int c = 0; c < P; ++c)
      for (int r = c; r < P; ++r, ++k) M[c * P + r] = M[r * P + c] = row_sums.sum(k);
  }
}

/// o = -(U x + z) (z given) or o -= U x (z null), then t = U'o and, where
/// h is given, h_o = h'o, one pass.
template <int P>
void step_p(const double* __restrict U, int n, int p, const double* x, const double* __restrict z,
            double* __restrict o, double* t, const double* __restrict h, double* h_o) {
  if constexpr (P == 0) {
    for (int i = 0; i < n; ++i) o[i] = z ? -z[i] : o[i];
    for (int c = 0; c < p; ++c) {
      const double xc = x[c];
      const double* uc = U + static_cast<Eigen::Index>(c) * n;
      for (int i = 0; i < n; ++i) o[i] -= xc * uc[i];
    }
    map_transpose_columns(U, n, p, o, t);
    if (h) *h_o = dot(h, o, n);
  } else {
    double xc[P];
    for (int c = 0; c < P; ++c) xc[c] = x[c];
    RowSums<P + 1> row_sums;  // U'o, h'o
    auto row = [&](auto tag, int i, bool with_h) {
      using T = decltype(tag);
      T* acc = row_sums.of(tag);
      const T v = row_times<P, T>(U, n, i, xc);
      const T oi = z ? T(-(v + load<T>(z + i))) : T(load<T>(o + i) - v);
      store(o + i, oi);
      for (int c = 0; c < P; ++c) acc[c] += load<T>(U + c * n + i) * oi;
      if (with_h) acc[P] += load<T>(h + i) * oi;
    };
    if (h) {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, true); });
      *h_o = row_sums.sum(P);
    } else {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, false); });
    }
    for (int c = 0; c < P; ++c) t[c] = row_sums.sum(c);
  }
}

/// ta = U'va and tb = U'vb (vb null: ta only), with |va|_inf and |vb|_inf, one pass.
template <int P>
void project_p(const double* __restrict U, int n, int p, const double* __restrict va, const double* __restrict vb,
               double* ta, double* tb, double* norms) {
  if constexpr (P == 0) {
    map_transpose_columns(U, n, p, va, ta);
    norms[0] = amax(va, n);
    if (vb) {
      map_transpose_columns(U, n, p, vb, tb);
      norms[1] = amax(vb, n);
    }
  } else {
    RowSums<2 * P + 2> row_sums;  // U'va, U'vb, |va|, |vb|
    auto row = [&](auto tag, int i, bool two) {
      using T = decltype(tag);
      T* acc = row_sums.of(tag);
      const T a = load<T>(va + i);
      const T b = two ? load<T>(vb + i) : T(a);
      acc[2 * P] = lanes::max(acc[2 * P], lanes::abs(a));
      if (two) acc[2 * P + 1] = lanes::max(acc[2 * P + 1], lanes::abs(b));
      for (int c = 0; c < P; ++c) {
        const T uc = load<T>(U + c * n + i);
        acc[c] += uc * a;
        if (two) acc[P + c] += uc * b;
      }
    };
    if (vb) {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, true); });
    } else {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, false); });
    }
    for (int c = 0; c < P; ++c) {
      ta[c] = row_sums.sum(c);
      if (vb) tb[c] = row_sums.sum(P + c);
    }
    norms[0] = row_sums.max(2 * P);
    norms[1] = row_sums.max(2 * P + 1);
  }
}

/// oa = -(U xa + za), ta = U'oa, and the same for b, one pass; where h is
/// given, also ha = h'oa and hb = h'ob.
template <int P>
void step_pair_p(const double* __restrict U, int n, int p, const double* xa, const double* __restrict za,
                 double* __restrict oa, double* ta, const double* xb, const double* __restrict zb,
                 double* __restrict ob, double* tb, const double* __restrict h, double* ha, double* hb) {
  if constexpr (P == 0) {
    step_p<0>(U, n, p, xa, za, oa, ta, h, ha);
    step_p<0>(U, n, p, xb, zb, ob, tb, h, hb);
  } else {
    double ca[P], cb[P];
    for (int c = 0; c < P; ++c) ca[c] = xa[c], cb[c] = xb[c];
    RowSums<2 * P + 2> row_sums;  // U'oa, U'ob, h'oa, h'ob
    auto row = [&](auto tag, int i, bool with_h) {
      using T = decltype(tag);
      T* acc = row_sums.of(tag);
      const T u0 = load<T>(U + i);
      T va = u0 * ca[0], vb = u0 * cb[0];
      for (int c = 1; c < P; ++c) {
        const T uc = load<T>(U + c * n + i);
        va += uc * ca[c];
        vb += uc * cb[c];
      }
      const T a = -(va + load<T>(za + i)), b = -(vb + load<T>(zb + i));
      store(oa + i, a);
      store(ob + i, b);
      for (int c = 0; c < P; ++c) {
        const T uc = load<T>(U + c * n + i);
        acc[c] += uc * a;
        acc[P + c] += uc * b;
      }
      if (with_h) {
        const T hi = load<T>(h + i);
        acc[2 * P] += hi * a;
        acc[2 * P + 1] += hi * b;
      }
    };
    if (h) {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, true); });
      *ha = row_sums.sum(2 * P);
      *hb = row_sums.sum(2 * P + 1);
    } else {
      lanes::rows(0, n, [&](auto tag, int i) { row(tag, i, false); });
    }
    for (int c = 0; c < P; ++c) {
      ta[c] = row_sums.sum(c);
      tb[c] = row_sums.sum(P + c);
    }
  }
}

/// Calls f(std::integral_constant<int, P>) with P = p for 1..6, 0 otherwise.
template <typename F>
auto with_width(int p, F&& f) {
  using std::integral_constant;
  switch (p) {
    case 1: return f(integral_constant<int, 1>{});
    case 2: return f(integral_constant<int, 2>{});
    case 3: return f(integral_constant<int, 3>{});
    case 4: return f(integral_constant<int, 4>{});
    case 5: return f(integral_constant<int, 5>{});
    case 6: return f(integral_constant<int, 6>{});
    default: return f(integral_constant<int, 0>{});
  }
}
}  // namespace

void DenseKkt::setup(const ConicModel& model, const KktSettings& settings) {
  setup_base(model, settings, false);
  Ut_.setZero(n_, p_);
  M_.setZero(p_, p_);
  L_.setZero(p_, p_);
  B_.setZero(p_, me_);
  S_.setZero(me_, me_);
  ata_.setZero(p_, p_);
  tq_.setZero(p_);
  w_.setZero(p_);
  t2_.setZero(p_);
  rv2_.setZero(p_);
  u_.setZero(me_);
}

void DenseKkt::load(const ConicModel& model) {
  U_ = &model.U;
  A_ = model.A;
  if (me_ > 0) {  // (A'A by columns of A: no product's temporary)
    const double* A = A_->data();
    for (int i = 0; i < p_; ++i)
      for (int j = i; j < p_; ++j) ata_(i, j) = ata_(j, i) = dot(A + i * me_, A + j * me_, me_);
  }
}

void DenseKkt::map(const VecX& x, VecX& out) const {
  with_width(p_, [&](auto P) { map_p<decltype(P)::value>(U_->data(), n_, p_, x.data(), out.data()); });
}

void DenseKkt::map_shifted(const VecX& x, double a, const VecX& h, double b, const VecX& r, VecX& out) const {
  with_width(p_, [&](auto P) {
    map_shifted_p<decltype(P)::value>(U_->data(), n_, p_, x.data(), a, h.data(), b, r.data(), out.data());
  });
}

void DenseKkt::map_transpose(const VecX& z, VecX& out) const {
  map_transpose_columns(U_->data(), n_, p_, z.data(), out.data());
}

void DenseKkt::map_pair(const VecX& x, const VecX& z, VecX& ux, VecX& utz) const {
  with_width(p_, [&](auto P) {
    map_pair_p<decltype(P)::value>(U_->data(), n_, p_, x.data(), z.data(), ux.data(), utz.data());
  });
}

double DenseKkt::project(const VecX& rz, VecX& t) const {
  double norms[2];
  with_width(p_, [&](auto P) {
    project_p<decltype(P)::value>(Ut_.data(), n_, p_, rz.data(), nullptr, t.data(), nullptr, norms);
  });
  return norms[0];
}

void DenseKkt::scaled_step(const VecX& x, const VecX* z, VecX& o, VecX& t, double* h_o) const {
  const double* h = h_o ? tau_row_->data() : nullptr;
  with_width(p_, [&](auto P) {
    step_p<decltype(P)::value>(Ut_.data(), n_, p_, x.data(), z ? z->data() : nullptr, o.data(), t.data(), h, h_o);
  });
}

void DenseKkt::scaled_map(const VecX& x, VecX& out) const {
  with_width(p_, [&](auto P) { map_p<decltype(P)::value>(Ut_.data(), n_, p_, x.data(), out.data()); });
}

void DenseKkt::scaled_map_transpose(const VecX& v, VecX& out) const {
  map_transpose_columns(Ut_.data(), n_, p_, v.data(), out.data());
}

bool DenseKkt::solve_pair(const KktRhs& a, KktStep out_a, const KktRhs& b, KktStep out_b, double target) {
  const double* Ut = Ut_.data();
  double norms[2];
  with_width(p_, [&](auto P) {
    project_p<decltype(P)::value>(Ut, n_, p_, a.rz.data(), b.rz.data(), t_.data(), t2_.data(), norms);
  });
  for (int i = 0; i < p_; ++i) {
    rv_[i] = a.r1[i] - t_[i];
    rv2_[i] = b.r1[i] - t2_[i];
  }
  solve_reduced(rv_, a.r2, out_a.dx, out_a.dy);
  solve_reduced(rv2_, b.r2, out_b.dx, out_b.dy);
  // (Both products h'dz~, or neither: the method asks for both.)
  const bool with_h = out_a.h_dzt && out_b.h_dzt;
  double ha = 0, hb = 0;
  with_width(p_, [&](auto P) {
    step_pair_p<decltype(P)::value>(Ut, n_, p_, out_a.dx.data(), a.rz.data(), out_a.dzt.data(), t_.data(),
                                    out_b.dx.data(), b.rz.data(), out_b.dzt.data(), t2_.data(),
                                    with_h ? tau_row_->data() : nullptr, &ha, &hb);
  });
  if (out_a.h_dzt && !with_h) *out_a.h_dzt = dot(tau_row_->data(), out_a.dzt.data(), n_);
  if (out_b.h_dzt && !with_h) *out_b.h_dzt = dot(tau_row_->data(), out_b.dzt.data(), n_);
  if (with_h) *out_a.h_dzt = ha, *out_b.h_dzt = hb;
  return refine_step(a, out_a, t_, target, norms[0]) && refine_step(b, out_b, t2_, target, norms[1]);
}

void DenseKkt::update(CompositeCone* cones) {
  if (!cones) {
    Ut_ = *U_;
  } else {
    cones->mul_w_inv_t_columns(U_->data(), p_, Ut_.data());
  }
  if (p_ > 0) with_width(p_, [&](auto P) { gram_p<decltype(P)::value>(Ut_.data(), n_, p_, M_.data()); });
}

bool DenseKkt::factor() {
  // M_rho = M + rho A'A with rho of M's size, regularized.
  const double big = p_ > 0 ? M_.diagonal().maxCoeff() : 0.0;
  rho_ = me_ > 0 ? std::max(big, 1.0) : 0.0;
  double* M = M_.data();
  if (me_ > 0) {
    const double* ata = ata_.data();
    for (int i = 0; i < p_ * p_; ++i) M[i] += rho_ * ata[i];
  }
  const bool ok = with_width(p_, [&](auto P) {
    return regularized_cholesky<decltype(P)::value>(M, p_, settings_.proximal, L_.data());
  });
  if (!ok) return false;
  if (me_ == 0) return true;
  // B = L^-1 A', so that A M_rho^-1 A' = B'B.
  const double* a = A_->data();
  double* B = B_.data();
  for (int k = 0; k < me_; ++k) {
    double* bk = B + k * p_;
    for (int j = 0; j < p_; ++j) bk[j] = a[j * me_ + k];
    forward_substitute(L_.data(), p_, bk);
  }
  double* S = S_.data();
  for (int k = 0; k < me_; ++k)
    for (int l = k; l < me_; ++l) S[k * me_ + l] = S[l * me_ + k] = dot(B + k * p_, B + l * p_, p_);
  return cholesky(S, me_);
}

void DenseKkt::solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) {
  auto solve_m = [&](double* x) {
    with_width(p_, [&](auto P) { cholesky_solve<decltype(P)::value>(L_.data(), p_, x); });
  };
  if (me_ == 0) {
    dx = r;
    solve_m(dx.data());
    return;
  }
  // M_rho dx + A'dy = r + rho A'q, so t = M_rho^-1 (r + rho A'q),
  // (A M_rho^-1 A') dy = A t - q, and dx = t - L'^-1 (B dy).
  const double* a = A_->data();
  double *t = tq_.data(), *u = u_.data(), *w = w_.data();
  for (int c = 0; c < p_; ++c) t[c] = r[c];
  gemv_t(a, me_, p_, rho_, q.data(), t);
  solve_m(t);
  for (int k = 0; k < me_; ++k) u[k] = -q[k];
  gemv(a, me_, p_, 1.0, t, u);
  cholesky_solve(S_.data(), me_, u);
  for (int k = 0; k < me_; ++k) dy[k] = u[k];
  for (int c = 0; c < p_; ++c) w[c] = 0;
  gemv(B_.data(), p_, me_, 1.0, u, w);
  back_substitute(L_.data(), p_, w);
  for (int c = 0; c < p_; ++c) dx[c] = t[c] - w[c];
}

}  // namespace grasplmi::solver::detail
