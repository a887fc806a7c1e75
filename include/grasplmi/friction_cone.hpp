#pragma once
/// \file friction_cone.hpp
/// Friction cones as domain types (eqs. 4-8), their LMI blocks `P_i`
/// (eqs. 14-17) and the equivalent second-order-cone form.
///
/// Every LMI block of the format is block diagonal in arrow matrices
/// `A(a, u) = [[a I, u], [u', a]]` and scalars. An arrow matrix has the
/// eigenvalues `a` (multiplicity q - 2) and `a +- ||u||`, so `A >= 0` iff
/// `a >= ||u||`, `lambda_min(A) = a - ||u||` and
/// `log det A = (q - 2) log a + log(a^2 - ||u||^2)`. That is why the LMI and
/// SOC forms describe the same set and why every margin has a closed form.

#include <vector>

#include "grasplmi/contact.hpp"

namespace grasplmi {

/// One piece of a cone's block-diagonal structure, linear in `x_i`:
/// `w = map * x_i` with `w = [a; u]`. A `scalar` piece is the 1x1 block `[a]`
/// (`a >= 0`); an `arrow` piece is the block `A(a, u)` (`a >= ||u||`).
struct ConePiece {
  enum class Kind { scalar, arrow };
  Kind kind;
  MatX map;  ///< (1 + len(u)) x m_i
  int size() const { return static_cast<int>(map.rows()); }
};

/// The friction cone of one contact: `FC_i` of eq. (4).
struct FrictionCone {
  ContactModel model = ContactModel::point_friction;
  double mu = 0.0;
  double mu_torsion = 0.0;

  FrictionCone() = default;
  FrictionCone(ContactModel m, double mu_, double mu_t) : model(m), mu(mu_), mu_torsion(mu_t) {}
  explicit FrictionCone(const Contact& c) : model(c.model), mu(c.mu), mu_torsion(c.mu_torsion) {}

  int wrench_size() const { return grasplmi::wrench_size(model); }
  int block_size() const { return lmi_block_size(model); }

  /// Whether `x_i` satisfies the format's cone inequality, evaluated directly
  /// from the table's formula (not through `P_i`), with slack `tol`.
  bool contains(const Eigen::Ref<const VecX>& x, double tol = 0.0) const;
  /// `lambda_min(P_i(x_i))`, in closed form.
  double margin(const Eigen::Ref<const VecX>& x) const;
  /// `P_i(x_i)`, exactly as the format writes it out.
  MatX lmi_block(const Eigen::Ref<const VecX>& x) const;
  /// `log det P_i(x_i)`, closed form; -infinity outside the open cone.
  double log_det(const Eigen::Ref<const VecX>& x) const;
  /// The second-order-cone form: `P_i` is the block diagonal of these pieces
  /// in this order (each arrow laid out `[[a I, u], [u', a]]`).
  std::vector<ConePiece> pieces() const;
  /// The same pieces one at a time, without building the list: how many,
  /// piece j's kind and size (its map's rows), and its map written into `m`
  /// (size(j) x wrench_size()).
  int piece_count() const;
  ConePiece::Kind piece_kind(int j) const;
  int piece_size(int j) const;
  void piece_map(int j, Eigen::Ref<MatX> m) const;
  /// The derivative of piece j's map with respect to `mu` (or, where
  /// `torsion`, `mu_torsion`), the same shape: the maps are rational in the
  /// coefficients, so a margin's gradient needs no finite difference.
  void piece_map_derivative(int j, bool torsion, Eigen::Ref<MatX> m) const;
  /// The weighted tangential norm `||x_it||_w` of eq. (4) scaled to force
  /// units: the smallest normal force that would hold `x_i`'s friction.
  double weighted_tangential(const Eigen::Ref<const VecX>& x) const;
};

/// The linearized friction cone most grasp tools use, which the paper
/// argues against: rows `L` (facets x m_i) with `L x_i >= 0` the inscribed
/// pyramid, so every force it admits is in the exact cone. The tangential
/// disc `||t|| <= mu n` becomes the regular `facets`-gon with vertices on
/// the circle at angles `2 pi k / facets` from `t1`. Soft contacts (both
/// models) get `2 facets` rows, the soft_linear cone with its disc made a
/// polygon, which lies inside the elliptic cone too. Rows are scaled like
/// the LMI blocks' eigenvalues (the format's table), so a facet's slack is never
/// above the exact `lambda_min(P_i)`: with `c = cos(pi / facets)` and `d_k`
/// the facet normals, point_friction `mu n - d_k' t / c`; soft_elliptic
/// `n - d_k' t / (mu c) -+ tau / mu_torsion`; soft_linear `mu n -+ mu tau /
/// mu_torsion - d_k' t / c` and the row `n`; frictionless the row `n`.
MatX linearized_cone(const Contact& contact, int facets);

/// `lambda_min` and `log det` of an arrow block `A(w_0, w_{1:})` of size q.
double arrow_margin(const Eigen::Ref<const VecX>& w);
double arrow_log_det(const Eigen::Ref<const VecX>& w);
/// The dense arrow matrix `[[a I, u], [u', a]]` for `w = [a; u]`.
MatX arrow_matrix(const Eigen::Ref<const VecX>& w);

}  // namespace grasplmi
