#pragma once
/// \file grasp.hpp
/// The grasp model of sections II and III: the grasp map (eq. 1), the hand
/// with its effort limits and external joint load (eqs. 9, 11, 12), the
/// admissible subspace (eq. 10), the internal-force parametrization
/// (eqs. 28, 32) and the LMIs `P(x)`, `T(x)`, `D(x)` (eqs. 13, 26, 27).
/// Plain data and free functions; nothing here knows of any solver.

#include <optional>
#include <string>
#include <vector>

#include "grasplmi/contact.hpp"
#include "grasplmi/friction_cone.hpp"

namespace grasplmi {

/// Offsets of each contact's `x_i` within the stacked `x`; the last entry is `m`.
std::vector<int> wrench_offsets(const std::vector<Contact>& contacts);
/// `m = sum m_i`.
int total_wrench_size(const std::vector<Contact>& contacts);

/// The grasp map `G` (6 x m), eq. (1).
MatX grasp_map(const std::vector<Contact>& contacts);

/// Relative threshold on singular values used for `rank G` (docs/problem-format.md).
inline constexpr double kRankTolerance = 1e-9;

/// What the singular values and the null space say about `G`.
struct GraspMapAnalysis {
  int rank = 0;
  VecX singular_values;  ///< descending, length min(6, m)
  /// Orthonormal basis of Null(G), m x (m - rank): the trailing columns of the
  /// complete Householder QR factor of G' (as LAPACK's geqrf gives it, which
  /// is the form the paper printed). Empty unless asked for: it is m x m
  /// work and memory, where the rest is linear in m.
  MatX null_space;
  /// Orthonormal basis of the orthogonal complement of Range(G), 6 x (6 - rank).
  MatX range_complement;
  /// The singular vectors of the rank nonzero singular values:
  /// G = range * diag(singular_values.head(rank)) * row_space'
  /// (range 6 x rank, row_space m x rank, both orthonormal; row_space
  /// empty where the analysis was asked without it).
  MatX range;
  MatX row_space;
  /// The least-norm x with G x = F where F lies in Range(G) (else the
  /// least-norm least-squares one): G# F, linear in m. Needs the row space
  /// (std::logic_error without it).
  VecX least_norm_force(const Eigen::Ref<const VecX>& F) const;
};
/// Rank, singular values and vectors of the grasp map at O(m) cost: a QR of
/// G' (m x 6) and the SVD of its 6 x 6 triangle, never an m x m factor
/// (unless the null space is asked for). Without `with_row_space` the right
/// singular vectors are not formed: the rank, the singular values and the
/// range cost about half as much.
GraspMapAnalysis analyze_grasp_map(const MatX& G, bool with_null_space = false, bool with_row_space = true);

/// The hand: `tau_h = J_h' x + tau_ext` must lie in `[tau_min, tau_max]`.
/// Unlimited sides are +-infinity.
struct Hand {
  MatX jacobian;  ///< J_h, m x n
  VecX tau_min;   ///< n
  VecX tau_max;   ///< n
  VecX tau_ext;   ///< n
  std::vector<std::string> joint_names;  ///< n names when the hand came from a URDF, else empty
  /// With a hand from a URDF: d J_h / d q_k (one m x n matrix per joint) and
  /// d tau_ext / d q (n x n, column k), the contact points held where they
  /// are; empty otherwise (a hand given by its Jacobian has no q).
  std::vector<MatX> jacobian_dq;
  MatX tau_ext_dq;
  /// With a hand from a URDF: per contact, the 6 x n velocities [v; w] (the
  /// object frame's axes) of its point fixed on its link, so that tau_h's
  /// part from contact i is v' f_i + w' m_i with f_i, m_i its force and
  /// torsion moment in the object frame (empty for a contact not on the
  /// hand): what J_h's dependence on the contact's position and frame is.
  std::vector<MatX> contact_twists;
  int joints() const { return static_cast<int>(jacobian.cols()); }
  /// `J_h' x + tau_ext`.
  VecX joint_efforts(const Eigen::Ref<const VecX>& x) const { return jacobian.transpose() * x + tau_ext; }
};

/// Per-component bounds on `x` (the paper's stand-in for effort limits);
/// infinite entries are absent bounds.
struct ForceBounds {
  VecX lower;
  VecX upper;
};

/// The diagonal of `T(x)` (eq. 26) as `slack(x) = A x + b`, one row per
/// finite limit: effort lower limits, effort upper limits, then force lower
/// bounds, then force upper bounds.
struct LinearSlacks {
  /// Row r is `slack_r = sum_k val[k] x[idx[k]] + b[r]` over k in
  /// [start[r], start[r + 1]): compressed rows, since a force bound touches
  /// one component and an effort limit the contacts its joint moves.
  std::vector<int> start{0};
  std::vector<int> idx;
  std::vector<double> val;
  std::vector<double> b;
  int size() const { return static_cast<int>(b.size()); }
  /// No rows (the storage is kept for the next rows written).
  void clear() {
    start.assign(1, 0);
    idx.clear();
    val.clear();
    b.clear();
  }
  /// Appends a row `slack = sum_k coef[k] x[var[k]] + offset` entry by entry:
  /// `add_entry` for each term, then `end_row` with the offset.
  void add_entry(int var, double coef) {
    idx.push_back(var);
    val.push_back(coef);
  }
  void end_row(double offset) {
    b.push_back(offset);
    start.push_back(static_cast<int>(idx.size()));
  }
  double row_value(int r, const Eigen::Ref<const VecX>& x) const {
    double s = b[r];
    for (int k = start[r]; k < start[r + 1]; ++k) s += val[k] * x[idx[k]];
    return s;
  }
  VecX evaluate(const Eigen::Ref<const VecX>& x) const {
    VecX s(size());
    for (int r = 0; r < size(); ++r) s[r] = row_value(r, x);
    return s;
  }
};
LinearSlacks effort_slacks(int m, const Hand* hand, const ForceBounds* bounds);
/// The same rows written into `out`, whose storage is reused.
void effort_slacks(int m, const Hand* hand, const ForceBounds* bounds, LinearSlacks& out);

/// `P(x) = blockdiag(P_1, ..., P_k)` (eq. 13), dense.
MatX cone_lmi(const std::vector<Contact>& contacts, const Eigen::Ref<const VecX>& x);
/// `T(x) = diag(slacks)` (eq. 26).
MatX effort_lmi(const LinearSlacks& slacks, const Eigen::Ref<const VecX>& x);
/// `D(x) = blockdiag(P(x), T(x))` (eq. 27).
MatX grasp_lmi(const std::vector<Contact>& contacts, const LinearSlacks& slacks, const Eigen::Ref<const VecX>& x);

/// Every force satisfying `G x = F` within the admissible subspace, as
/// `x = x0 + V z` (eqs. 28, 32).
struct ForceParametrization {
  VecX x0;  ///< a particular solution (G# F when everything is admissible)
  MatX V;   ///< m x r basis of the admissible internal forces (or the given basis)
  /// `||G x0 - F||_inf`: nonzero when F is outside the admissible range.
  double residual = 0.0;
  VecX force(const Eigen::Ref<const VecX>& z) const { return x0 + V * z; }
};

/// The parametrization from an admissible basis `J` (eq. 10; empty optional
/// for all of R^m): `x0 = J (G J)# F`, `V = J N(G J)` orthonormalized.
ForceParametrization admissible_parametrization(const MatX& G, const Vec6& F, const std::optional<MatX>& admissible);
/// The paper's example form: `x0 = G# F`, `V` exactly as given (eq. 32 with
/// the correction term zero).
ForceParametrization internal_basis_parametrization(const MatX& G, const Vec6& F, const MatX& internal_basis);

/// Moore-Penrose pseudo-inverse with the format's rank threshold.
MatX pseudo_inverse(const MatX& A);

}  // namespace grasplmi
