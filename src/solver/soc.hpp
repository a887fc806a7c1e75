#pragma once
// The second-order cone {[a; u] : a >= |u|} (the arrow block) in plain loops
// over raw arrays. Its blocks have 2-7 entries, too few for expression
// templates to pay their set-up; Cone and the primal-dual method's hot loop
// share these kernels. Private to the solver.
//
// Nesterov-Todd scaling: W = eta [w0, w1'; w1, I + w1 w1' / (1 + w0)] with
// w0^2 - |w1|^2 = 1 (Vandenberghe, "The CVXOPT linear and quadratic cone
// program solvers", 2010); W is symmetric and W^-1 = J W J / eta^2 with
// J = diag(1, -1, ..., -1).

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace grasplmi::solver::soc {

// Each kernel takes the block's length d; with D > 0 it is d, fixed at
// compile time (with_dim picks it for the lengths contacts give), so that
// its loops unroll.

template <int D = 0>
inline double tail_norm(const double* v, int d) {
  if (D > 0) d = D;
  double s = 0;
  for (int i = 1; i < d; ++i) s += v[i] * v[i];
  return std::sqrt(s);
}

/// a - |u|: the smallest eigenvalue of the arrow block.
template <int D = 0>
inline double margin(const double* v, int d) {
  return v[0] - tail_norm<D>(v, d);
}

/// Smallest positive root of `g t^2 + 2 b t + s` (s >= 0), or +inf.
inline double first_positive_root(double s, double b, double g) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (g == 0.0) return b < 0 ? -s / (2 * b) : inf;
  const double disc = b * b - g * s;
  if (disc < 0) return inf;  // only when g > 0: the quadratic stays positive
  // Stable roots r1 = qq / g and r2 = s / qq, qq = -(b + sign(b) sqrt(disc)).
  // For b < 0, qq > 0 and r2, where positive, is the smaller positive one
  // whatever the sign of g (r1 r2 = s / g); for b >= 0, r2 <= 0. So one
  // division where the point is interior (s > 0), not two.
  const double qq = -(b + std::copysign(std::sqrt(disc), b));
  if (b < 0) {
    const double r2 = s / qq;
    if (r2 > 0) return r2;
  }
  const double r1 = qq / g;
  return r1 > 0 ? r1 : inf;
}

/// Largest t with w + t dw in the closed cone (+inf if none).
template <int D = 0>
inline double max_step(const double* w, const double* dw, int d) {
  if (D > 0) d = D;
  // (a + t da)^2 - |u + t du|^2 stays positive up to its first positive
  // root; the cone's a > 0 side cannot be left without crossing it.
  double uu = 0, ud = 0, dd = 0;
  for (int i = 1; i < d; ++i) uu += w[i] * w[i], ud += w[i] * dw[i], dd += dw[i] * dw[i];
  const double un = std::sqrt(uu);
  const double s = (w[0] - un) * (w[0] + un);
  double t = first_positive_root(std::max(s, 0.0), w[0] * dw[0] - ud, dw[0] * dw[0] - dd);
  // (Through the apex into -K: only a double root allows it; the division
  // only where a(t) < 0.)
  if (dw[0] < 0 && !(w[0] + t * dw[0] >= 0)) t = std::min(t, -w[0] / dw[0]);
  return t;
}

/// The NT scaling at interior s (primal) and z (dual): wbar (d entries),
/// eta and 1 / eta. False if either point is not interior.
template <int D = 0>
inline bool nt_scaling(const double* s, const double* z, int d, double* wbar, double& eta, double& inv_eta,
                       double& inv_lambda_norm) {
  if (D > 0) d = D;
  const double sn = tail_norm<D>(s, d), zn = tail_norm<D>(z, d);
  if (!(s[0] - sn > 0) || !(z[0] - zn > 0)) return false;
  // sqrt of the hyperbolic norms s'Js, z'Jz, factored to keep digits. Two
  // divisions in all (g, 1 / gamma): eta = sqrt(ss / zs) = ss sqrt(g) and
  // 1 / eta = zs sqrt(g) with g = 1 / (ss zs); divisions and square roots
  // share one slow unit, and the iteration waits on this chain.
  const double ss = std::sqrt((s[0] - sn) * (s[0] + sn));
  const double zs = std::sqrt((z[0] - zn) * (z[0] + zn));
  const double g = 1.0 / (ss * zs);
  double sz = 0;
  for (int i = 0; i < d; ++i) sz += s[i] * z[i];
  const double gamma = std::sqrt(0.5 * (1.0 + sz * g));  // sbar'zbar >= 1
  const double half_g = 0.5 * g / gamma;
  const double ks = half_g * zs, kz = half_g * ss;  // 1 / (2 gamma ss), 1 / (2 gamma zs)
  double w1 = 0;
  for (int i = 1; i < d; ++i) {
    wbar[i] = s[i] * ks - z[i] * kz;
    w1 += wbar[i] * wbar[i];
  }
  // wbar' J wbar = 1 exactly: w0 from w1 rather than from its own formula.
  wbar[0] = std::sqrt(1.0 + w1);
  const double rg = std::sqrt(g);
  eta = ss * rg;
  inv_eta = zs * rg;
  // lambda = W z has lambda'J lambda = sqrt(s'Js z'Jz) = ss zs = 1 / g.
  inv_lambda_norm = rg;
  return true;
}
template <int D = 0>
inline bool nt_scaling(const double* s, const double* z, int d, double* wbar, double& eta) {
  double inv_eta, inv_lambda_norm;
  return nt_scaling<D>(s, z, d, wbar, eta, inv_eta, inv_lambda_norm);
}

/// 1 / (the largest t with l + t dl in the cone), negative or 0 where every
/// t >= 0 stays, for interior l with k = 1 / sqrt(l'Jl) and c = 1 / (k l0 + 1)
/// given. The quadratic representation of l^-1/2 maps l to the identity e
/// and the cone onto itself, and dl to rho = k (rho0; rho1) with
/// rho0 = a = k (l0 dl0 - l1'dl1) and rho1 = dl1 - k c (a + dl0) l1; e + t rho
/// stays in the cone while t (|rho1| - rho0) <= 1. One square root and no
/// division, where max_step() takes a square root and a division.
template <int D = 0>
inline double inverse_step(const double* l, int d, double k, double c, const double* dl) {
  if (D > 0) d = D;
  double dot = 0;
  for (int i = 1; i < d; ++i) dot += l[i] * dl[i];
  const double a = k * (l[0] * dl[0] - dot);
  const double f = k * c * (a + dl[0]);
  double vv = 0;
  for (int i = 1; i < d; ++i) {
    const double v = dl[i] - f * l[i];
    vv += v * v;
  }
  return k * (std::sqrt(vv) - a);
}

/// o = f [w0, g w1'; g w1, I + w1 w1' / (1 + w0)] x: W x with (f, g) =
/// (eta, 1), W^-1 x with (1 / eta, -1). o must not alias x.
/// (r = 1 / (1 + w0), where the caller keeps it: no division.)
template <int D = 0>
inline void scale(const double* w, int d, double f, double g, double r, const double* x, double* o) {
  if (D > 0) d = D;
  double dot = 0;
  for (int i = 1; i < d; ++i) dot += w[i] * x[i];
  dot *= g;
  const double k = g * (dot * r + x[0]);
  o[0] = f * (w[0] * x[0] + dot);
  for (int i = 1; i < d; ++i) o[i] = f * (x[i] + k * w[i]);
}
template <int D = 0>
inline void scale(const double* w, int d, double f, double g, const double* x, double* o) {
  scale<D>(w, d, f, g, 1.0 / (1.0 + w[0]), x, o);
}

/// (W'W)^-1 = W^-2 = (2 J w w' J - J) / eta^2 into the column-major d x d
/// array H of leading dimension ld.
inline void nt_hessian(const double* w, int d, double eta, double* H, int ld) {
  const double k = 1.0 / (eta * eta);
  H[0] = k * (2 * w[0] * w[0] - 1);
  for (int i = 1; i < d; ++i) H[i] = H[i * ld] = -2 * k * w[0] * w[i];
  for (int j = 1; j < d; ++j)
    for (int i = 1; i < d; ++i) H[j * ld + i] = 2 * k * w[i] * w[j] + (i == j ? k : 0.0);
}

/// The Jordan product o = x o y = [x'y; x0 y1 + y0 x1] (o must not alias x or y).
template <int D = 0>
inline void jordan_product(const double* x, const double* y, int d, double* o) {
  if (D > 0) d = D;
  double dot = 0;
  for (int i = 0; i < d; ++i) dot += x[i] * y[i];
  for (int i = 1; i < d; ++i) o[i] = x[0] * y[i] + y[0] * x[i];
  o[0] = dot;
}

/// o with l o o = y, for interior l, in closed form (o must not alias y).
template <int D = 0>
inline void divide(const double* l, int d, const double* y, double* o) {
  if (D > 0) d = D;
  double nn = 0, dot = 0;
  for (int i = 1; i < d; ++i) nn += l[i] * l[i], dot += l[i] * y[i];
  const double ln = std::sqrt(nn);
  const double rho = (l[0] - ln) * (l[0] + ln);
  const double o0 = (l[0] * y[0] - dot) / rho, inv_l0 = 1.0 / l[0];
  for (int i = 1; i < d; ++i) o[i] = (y[i] - o0 * l[i]) * inv_l0;
  o[0] = o0;
}

/// Calls f(std::integral_constant<int, D>) with D = d for the lengths of
/// contacts' cones (2-7), 0 (any length) otherwise.
template <typename F>
inline void with_dim(int d, F&& f) {
  switch (d) {
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 5: return f(std::integral_constant<int, 5>{});
    case 6: return f(std::integral_constant<int, 6>{});
    case 7: return f(std::integral_constant<int, 7>{});
    default: return f(std::integral_constant<int, 0>{});
  }
}

}  // namespace grasplmi::solver::soc
