#pragma once
/// \file cones.hpp
/// The solver's cones, each with its barrier `phi = -log det`, gradient,
/// Hessian, step-length rule and margin, in the style of Clarabel: a cone is
/// a small type that owns its math. Blocks are given by the vector `w`
/// (length `dim`) that an affine map produces:
/// - nonnegative: `w = [a]`, `a >= 0`; `phi = -log a`.
/// - arrow: `w = [a; u]`, the LMI block `[[a I, u], [u', a]] >= 0`, i.e. the
///   second-order cone `a >= ||u||`. Its eigenvalues are `a` (q - 2 times)
///   and `a +- ||u||`, so `phi = -(q-2) log a - log(a^2 - ||u||^2)`: the log
///   det of the LMI block itself, in closed form (barrier parameter q).
/// - semidefinite: `w` is a q x q symmetric matrix stored column-major
///   (`dim = q*q`); `phi = -log det W`.
///
/// Nothing here knows of grasps.

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <memory>

namespace grasplmi::solver {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

enum class ConeKind { nonnegative, arrow, semidefinite };

/// Vector length of a block's `w` for a cone of matrix size `q`.
inline int cone_dim(ConeKind kind, int q) { return kind == ConeKind::semidefinite ? q * q : q; }

/// Barrier evaluations of one cone of matrix size `q`, with preallocated
/// scratch for the semidefinite case so that nothing allocates per call.
class Cone {
 public:
  Cone() = default;
  Cone(ConeKind kind, int q) { reset(kind, q); }
  /// Makes this a cone of `kind` and size `q`, sizing its scratch.
  void reset(ConeKind kind, int q);

  ConeKind kind() const { return kind_; }
  int size() const { return q_; }          ///< matrix size q (barrier parameter)
  int dim() const { return dim_; }         ///< length of w
  /// The identity direction `e` (adding `t e` adds `t I` to the LMI block).
  void identity(Eigen::Ref<VecX> e) const;
  /// `lambda_min` of the block's matrix.
  double margin(const Eigen::Ref<const VecX>& w);
  /// `log det` of the block's matrix; -infinity outside the open cone.
  double log_det(const Eigen::Ref<const VecX>& w);
  /// Gradient and Hessian of `phi = -log det` at an interior `w`.
  void derivatives(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> grad, Eigen::Ref<MatX> hess);
  /// Largest `alpha` with `w + alpha d` in the closed cone (infinity if none).
  double max_step(const Eigen::Ref<const VecX>& w, const Eigen::Ref<const VecX>& d);
  /// Whether `w` is in the closed cone, with slack `tol` on the margin.
  bool contains(const Eigen::Ref<const VecX>& w, double tol) { return margin(w) >= -tol; }

 private:
  ConeKind kind_ = ConeKind::nonnegative;
  int q_ = 1, dim_ = 1;
  // Scratch of the semidefinite case only, sized by reset().
  struct Scratch {
    MatX W, Winv, D;
    Eigen::LLT<MatX> llt;
    Eigen::SelfAdjointEigenSolver<MatX> eig;
  };
  std::unique_ptr<Scratch> sdp_;
};

}  // namespace grasplmi::solver
