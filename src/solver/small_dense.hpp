#pragma once
// Plain loops over raw arrays for the primal-dual method's small dense
// pieces: vectors of a few dozen entries and matrices of a few rows, where
// an expression's or a general factorization's set-up costs more than the
// arithmetic. Private to the solver.

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace grasplmi::solver::detail {

/// max |v_i|. Two running maxima and four running sums (in dot) break the
/// dependency chains.
inline double amax(const double* v, int n) {
  if (n < 8) {
    double m = 0;
    for (int i = 0; i < n; ++i) m = std::max(m, std::abs(v[i]));
    return m;
  }
  double m0 = 0, m1 = 0;
  int i = 0;
  for (; i + 2 <= n; i += 2) {
    m0 = std::max(m0, std::abs(v[i]));
    m1 = std::max(m1, std::abs(v[i + 1]));
  }
  if (i < n) m0 = std::max(m0, std::abs(v[i]));
  return std::max(m0, m1);
}
inline double dot(const double* a, const double* b, int n) {
  if (n < 8) {  // (a block's few entries: the running sums would not pay)
    double s = 0;
    for (int i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
  }
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

/// y += a x (x and y do not overlap: the compiler may vectorize).
inline void axpy(double a, const double* __restrict x, double* __restrict y, int n) {
  for (int i = 0; i < n; ++i) y[i] += a * x[i];
}
/// o = y + a x (o overlaps neither, or is y itself).
inline void axpy_into(const double* y, double a, const double* __restrict x, double* o, int n) {
  for (int i = 0; i < n; ++i) o[i] = y[i] + a * x[i];
}

/// In-place Cholesky factor L (lower triangle) of the n x n column-major
/// positive definite matrix in a, with 1 / L_jj in place of each diagonal
/// entry: the substitutions then multiply, and a solve is no chain of 2n
/// dependent divisions (some 15 cycles each). False if a pivot is not
/// positive. N > 0 fixes n = N at compile time.
template <int N = 0>
inline bool cholesky(double* a, int n) {
  if (N > 0) n = N;
  for (int j = 0; j < n; ++j) {
    double d = a[j * n + j];
    for (int k = 0; k < j; ++k) d -= a[k * n + j] * a[k * n + j];
    if (!(d > 0)) return false;
    const double inv = 1.0 / std::sqrt(d);
    a[j * n + j] = inv;
    for (int i = j + 1; i < n; ++i) {
      double v = a[j * n + i];
      for (int k = 0; k < j; ++k) v -= a[k * n + i] * a[k * n + j];
      a[j * n + i] = v * inv;
    }
  }
  return true;
}
/// x = L^-1 x and x = L'^-1 x with the factor of cholesky(); N > 0 fixes
/// n = N at compile time (the loops unroll).
template <int N = 0>
inline void forward_substitute(const double* L, int n, double* x) {
  if (N > 0) n = N;
  for (int i = 0; i < n; ++i) {
    double v = x[i];
    for (int k = 0; k < i; ++k) v -= L[k * n + i] * x[k];
    x[i] = v * L[i * n + i];
  }
}
template <int N = 0>
inline void back_substitute(const double* L, int n, double* x) {
  if (N > 0) n = N;
  for (int i = n - 1; i >= 0; --i) {
    double v = x[i];
    for (int k = i + 1; k < n; ++k) v -= L[i * n + k] * x[k];
    x[i] = v * L[i * n + i];
  }
}
/// x = (L L')^-1 x: both halves.
template <int N = 0>
inline void cholesky_solve(const double* L, int n, double* x) {
  forward_substitute<N>(L, n, x);
  back_substitute<N>(L, n, x);
}

/// y += s A x and y += s A'x for the m x n column-major A (the few
/// equality rows: a general product's set-up would cost more). Up to 8 rows
/// (a grasp's 6 or 7) with the row count fixed at compile time, the sums in
/// registers.
template <int M>
void gemv_rows(const double* __restrict A, int n, double s, const double* __restrict x, double* __restrict y) {
  double acc[M] = {};
  for (int j = 0; j < n; ++j) {
    const double xj = x[j];
    const double* a = A + static_cast<long>(j) * M;
    for (int i = 0; i < M; ++i) acc[i] += a[i] * xj;
  }
  for (int i = 0; i < M; ++i) y[i] += s * acc[i];
}
template <int M>
void gemv_t_rows(const double* __restrict A, int n, double s, const double* __restrict x, double* __restrict y) {
  double xr[M];
  for (int i = 0; i < M; ++i) xr[i] = s * x[i];
  for (int j = 0; j < n; ++j) {
    const double* a = A + static_cast<long>(j) * M;
    double v = 0;
    for (int i = 0; i < M; ++i) v += a[i] * xr[i];
    y[j] += v;
  }
}
/// Calls f(std::integral_constant<int, m>) for the row counts compiled as
/// fixed (a grasp's 6 or 7); false for the others.
template <typename F>
bool with_fixed_rows(int m, F&& f) {
  switch (m) {
    case 6: return f(std::integral_constant<int, 6>{}), true;
    case 7: return f(std::integral_constant<int, 7>{}), true;
    default: return false;
  }
}
inline void gemv(const double* A, int m, int n, double s, const double* x, double* y) {
  if (m == 0 || with_fixed_rows(m, [&](auto M) { gemv_rows<decltype(M)::value>(A, n, s, x, y); })) return;
  for (int j = 0; j < n; ++j) {
    const double xj = s * x[j];
    const double* a = A + static_cast<long>(j) * m;
    for (int i = 0; i < m; ++i) y[i] += a[i] * xj;
  }
}
inline void gemv_t(const double* A, int m, int n, double s, const double* x, double* y) {
  if (m == 0 || with_fixed_rows(m, [&](auto M) { gemv_t_rows<decltype(M)::value>(A, n, s, x, y); })) return;
  for (int j = 0; j < n; ++j) y[j] += s * dot(A + static_cast<long>(j) * m, x, m);
}

/// N (p x q column-major, q = p - m): an orthonormal basis of the null
/// space of the m x p column-major A, whose rows must be orthonormal.
/// Gram-Schmidt, twice, of the unit vectors that stick out furthest from
/// what is already spanned. w: p entries of scratch.
inline void null_space_basis(const double* A, int m, int p, double* N, double* w) {
  for (int k = 0; k < p - m; ++k) {
    int best = 0;
    double outside = -1;
    for (int j = 0; j < p; ++j) {
      double r = 1;
      for (int i = 0; i < m; ++i) r -= A[j * m + i] * A[j * m + i];
      for (int c = 0; c < k; ++c) r -= N[c * p + j] * N[c * p + j];
      if (r > outside) outside = r, best = j;
    }
    for (int j = 0; j < p; ++j) w[j] = j == best ? 1.0 : 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < m; ++i) {
        double d = 0;
        for (int j = 0; j < p; ++j) d += A[j * m + i] * w[j];
        for (int j = 0; j < p; ++j) w[j] -= d * A[j * m + i];
      }
      for (int c = 0; c < k; ++c) {
        const double d = dot(N + c * p, w, p);
        for (int j = 0; j < p; ++j) w[j] -= d * N[c * p + j];
      }
    }
    const double norm = std::sqrt(dot(w, w, p));
    for (int j = 0; j < p; ++j) N[k * p + j] = w[j] / norm;
  }
}

/// In-place LU factor with partial pivoting of the n x n column-major a (L
/// unit lower, U upper; row k swapped with piv[k]). False at a zero pivot.
inline bool lu_factor(double* a, int n, int* piv) {
  for (int k = 0; k < n; ++k) {
    int p = k;
    double best = std::abs(a[k * n + k]);
    for (int i = k + 1; i < n; ++i)
      if (std::abs(a[k * n + i]) > best) best = std::abs(a[k * n + i]), p = i;
    piv[k] = p;
    if (!(best > 0)) return false;
    if (p != k)
      for (int j = 0; j < n; ++j) std::swap(a[j * n + k], a[j * n + p]);
    const double inv = 1.0 / a[k * n + k];
    for (int i = k + 1; i < n; ++i) a[k * n + i] *= inv;
    for (int j = k + 1; j < n; ++j) {
      const double f = a[j * n + k];
      for (int i = k + 1; i < n; ++i) a[j * n + i] -= a[k * n + i] * f;
    }
  }
  return true;
}
/// x = A^-1 x with the factor of lu_factor().
inline void lu_solve(const double* a, int n, const int* piv, double* x) {
  for (int k = 0; k < n; ++k)
    if (piv[k] != k) std::swap(x[k], x[piv[k]]);
  for (int k = 0; k < n; ++k)
    for (int i = k + 1; i < n; ++i) x[i] -= a[k * n + i] * x[k];
  for (int k = n - 1; k >= 0; --k) {
    x[k] /= a[k * n + k];
    for (int i = 0; i < k; ++i) x[i] -= a[k * n + i] * x[k];
  }
}

}  // namespace grasplmi::solver::detail
