#pragma once
// Two doubles handled as one value, for the dense back end's passes down
// the rows: the compiler does not vectorize them itself, since each sums
// or takes maxima across rows and may not reorder floating-point sums.
// Here the even and the odd rows keep their own sums, combined at the end.
// GCC and Clang map Lanes to one SSE2 register on x86-64 (its baseline,
// so no flags and no dispatch) and to NEON on ARM64; other compilers get a
// plain pair. Each kernel is written once, generic in its value type, and
// runs on Lanes down the row pairs and on double for an odd last row.
// Private to the solver.

#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace grasplmi::solver::detail::lanes {

#if defined(__GNUC__) || defined(__clang__)
using Lanes = double __attribute__((vector_size(2 * sizeof(double))));
using Mask = long long __attribute__((vector_size(2 * sizeof(long long))));

inline Lanes splat(double a) { return Lanes{a, a}; }
/// max(a, b) as std::max has it (a where the comparison fails).
inline Lanes max(Lanes a, Lanes b) {
#if defined(__SSE2__)
  // maxpd(b, a) is b > a ? b : a per lane, NaN included: one instruction,
  // where the comparison and select below take four.
  return reinterpret_cast<Lanes>(_mm_max_pd(reinterpret_cast<__m128d>(b), reinterpret_cast<__m128d>(a)));
#elif defined(__clang__)
  const Mask m = a < b;
  return reinterpret_cast<Lanes>((m & reinterpret_cast<Mask>(b)) | (~m & reinterpret_cast<Mask>(a)));
#else
  return a < b ? b : a;
#endif
}
inline Lanes abs(Lanes a) {
  constexpr long long magnitude = 0x7fffffffffffffffLL;
  return reinterpret_cast<Lanes>(reinterpret_cast<Mask>(a) & Mask{magnitude, magnitude});
}
inline double sum(Lanes a) { return a[0] + a[1]; }
inline double max_of(Lanes a) { return a[0] < a[1] ? a[1] : a[0]; }
inline Lanes sqrt(Lanes a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  return Lanes{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}
#else
struct Lanes {
  double v[2];
  double operator[](int i) const { return v[i]; }
  friend Lanes operator+(Lanes a, Lanes b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
  friend Lanes operator-(Lanes a, Lanes b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
  friend Lanes operator*(Lanes a, Lanes b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
  friend Lanes operator*(Lanes a, double b) { return {{a.v[0] * b, a.v[1] * b}}; }
  friend Lanes operator*(double b, Lanes a) { return a * b; }
  friend Lanes operator-(Lanes a) { return {{-a.v[0], -a.v[1]}}; }
  friend Lanes operator/(Lanes a, Lanes b) { return {{a.v[0] / b.v[0], a.v[1] / b.v[1]}}; }
  friend Lanes operator+(Lanes a, double b) { return {{a.v[0] + b, a.v[1] + b}}; }
  friend Lanes operator+(double b, Lanes a) { return a + b; }
  friend Lanes operator-(Lanes a, double b) { return {{a.v[0] - b, a.v[1] - b}}; }
  friend Lanes operator-(double b, Lanes a) { return {{b - a.v[0], b - a.v[1]}}; }
  friend Lanes operator/(double b, Lanes a) { return {{b / a.v[0], b / a.v[1]}}; }
  Lanes& operator+=(Lanes b) { return *this = *this + b; }
  Lanes& operator-=(Lanes b) { return *this = *this - b; }
};
inline Lanes splat(double a) { return {{a, a}}; }
inline Lanes max(Lanes a, Lanes b) { return {{a.v[0] < b.v[0] ? b.v[0] : a.v[0], a.v[1] < b.v[1] ? b.v[1] : a.v[1]}}; }
inline Lanes abs(Lanes a) { return {{std::abs(a.v[0]), std::abs(a.v[1])}}; }
inline double sum(Lanes a) { return a.v[0] + a.v[1]; }
inline double max_of(Lanes a) { return a.v[0] < a.v[1] ? a.v[1] : a.v[0]; }
inline Lanes sqrt(Lanes a) { return {{std::sqrt(a.v[0]), std::sqrt(a.v[1])}}; }
#endif

// The same operations on one double, so that a kernel's body serves both.
inline double max(double a, double b) { return a < b ? b : a; }
inline double abs(double a) { return std::abs(a); }
inline double sqrt(double a) { return std::sqrt(a); }

/// A kernel's K running sums (or maxima), one set for the row pairs and
/// one for an odd last row: of(tag) is the set a row of the tag's type
/// adds to (rows() passes the tag); sum(k) and max(k) combine both at the
/// end.
template <int K>
struct RowSums {
  Lanes pairs[K] = {};
  double last[K] = {};
  Lanes* of(Lanes) { return pairs; }
  double* of(double) { return last; }
  double sum(int k) const { return lanes::sum(pairs[k]) + last[k]; }
  double max(int k) const { return lanes::max(max_of(pairs[k]), last[k]); }
};

/// The value of type T at p (two consecutive doubles for Lanes).
template <typename T>
inline T load(const double* p) {
  if constexpr (sizeof(T) == sizeof(double)) {
    return *p;
  } else {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
}
inline void store(double* p, double v) { *p = v; }
inline void store(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }

/// 1 where a > 0 and b > 0 fail (either, or a NaN), else 0.
inline double outside(double a, double b) { return a > 0 && b > 0 ? 0.0 : 1.0; }
#if defined(__GNUC__) || defined(__clang__)
inline Lanes outside(Lanes a, Lanes b) {
  const Mask in = (a > 0) & (b > 0);
  return reinterpret_cast<Lanes>(~in & reinterpret_cast<Mask>(splat(1.0)));
}
#else
inline Lanes outside(Lanes a, Lanes b) { return {{outside(a.v[0], b.v[0]), outside(a.v[1], b.v[1])}}; }
#endif

/// Calls row(Lanes{}, i) for the row pairs of [first, last) from first,
/// then row(0.0, last - 1) where one row is left.
template <typename Row>
inline void rows(int first, int last, Row&& row) {
  int i = first;
  for (; i + 1 < last; i += 2) row(Lanes{}, i);
  if (i < last) row(0.0, i);
}

}  // namespace grasplmi::solver::detail::lanes
