#pragma once
// Householder QR of a tall matrix with few columns, in plain loops over
// kept storage: the grasp map's G' (m x 6) and the solver's A' (p x the
// equality rows), factored for every problem of a batch or a trajectory,
// where a general factorization's set-up and its m x m factor cost more
// than the arithmetic. Column-major throughout.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace grasplmi::detail {

namespace householder_loops {
inline double dot(const double* a, const double* b, int n) {
  double s0 = 0, s1 = 0;
  int i = 0;
  for (; i + 1 < n; i += 2) s0 += a[i] * b[i], s1 += a[i + 1] * b[i + 1];
  if (i < n) s0 += a[i] * b[i];
  return s0 + s1;
}
/// y -= w (1, v) over y's rows k.. (v's entries below k; v_k = 1 implied)
inline void reflect(double tau, const double* v, int k, int rows, double* y) {
  const double w = tau * (y[k] + dot(v + k + 1, y + k + 1, rows - k - 1));
  y[k] -= w;
  for (int i = k + 1; i < rows; ++i) y[i] -= w * v[i];
}
}  // namespace householder_loops

/// In place, the rows x cols a (rows >= cols): R in its upper triangle;
/// below it, reflector k's vector v (v_k = 1 implied), H_k = I - tau[k] v v',
/// so that a = H_0 ... H_{cols-1} R. tau[k] = 0 where column k has nothing
/// below the diagonal to annihilate (H_k = I).
inline void householder_qr(double* a, int rows, int cols, double* tau) {
  for (int k = 0; k < cols; ++k) {
    double* x = a + static_cast<std::ptrdiff_t>(k) * rows;
    const double alpha = x[k];
    const double sigma = householder_loops::dot(x + k + 1, x + k + 1, rows - k - 1);
    if (!(sigma > std::numeric_limits<double>::min())) {
      tau[k] = 0;
      continue;
    }
    const double beta = -std::copysign(std::sqrt(alpha * alpha + sigma), alpha);
    tau[k] = (beta - alpha) / beta;
    const double scale = 1 / (alpha - beta);
    for (int i = k + 1; i < rows; ++i) x[i] *= scale;
    x[k] = beta;
    for (int j = k + 1; j < cols; ++j)
      householder_loops::reflect(tau[k], x, k, rows, a + static_cast<std::ptrdiff_t>(j) * rows);
  }
}

/// y = Q y for householder_qr's a (the reflectors applied last first).
inline void householder_apply(const double* a, int rows, int reflectors, const double* tau, double* y) {
  for (int k = reflectors - 1; k >= 0; --k)
    if (tau[k] != 0) householder_loops::reflect(tau[k], a + static_cast<std::ptrdiff_t>(k) * rows, k, rows, y);
}

/// Columns first .. first + count - 1 of householder_qr's orthogonal factor
/// Q (rows x rows) into the rows x count Q_out: Q applied to the identity's
/// columns. Reflector k leaves e_j alone for j < k, so it runs only over
/// the columns it changes; no rows x rows factor is formed.
inline void householder_q(const double* a, int rows, int reflectors, const double* tau, int first, int count,
                          double* q_out) {
  for (int c = 0; c < count; ++c)
    for (int i = 0; i < rows; ++i) q_out[static_cast<std::ptrdiff_t>(c) * rows + i] = i == first + c ? 1.0 : 0.0;
  for (int k = reflectors - 1; k >= 0; --k) {
    if (tau[k] == 0) continue;
    const double* v = a + static_cast<std::ptrdiff_t>(k) * rows;
    for (int c = std::max(0, k - first); c < count; ++c)
      householder_loops::reflect(tau[k], v, k, rows, q_out + static_cast<std::ptrdiff_t>(c) * rows);
  }
}

}  // namespace grasplmi::detail
