#pragma once
// The primal-dual method's Newton (KKT) system, one interface over three
// back ends (as Clarabel's kktsolvers and ECOS's kkt.c). In scaled
// variables dz~ = W dz and rz = W^-T r3, with U~ = W^-T U,
//
//   [ 0   A'  -U~' ] [dx ]   [r1]          [U~'U~  A'] [dx]   [r1 - U~'rz]
//   [ A   0    0   ] [dy ] = [r2]   i.e.   [  A    0 ] [dy] = [    r2    ],
//   [-U~  0   -I   ] [dz~]   [rz]          dz~ = -(U~ dx + rz),
//
// so that (W'W)^-1, whose condition number is the square of W's, is never
// formed. A back end keeps U in its own layout (map, map_transpose), forms
// U~ and M = U~'U~ at each scaling (update), factors [M A'; A 0] with a
// proximal term (factor), and solves it (solve_reduced); solve() refines
// against the unregularized system, the same for all. Back ends:
// - dense (kkt/dense.hpp): one Cholesky factor of M + rho A'A and the Schur
//   complement of A, kernels compiled for 1-6 variables;
// - grouped (kkt/grouped.hpp): each group of variables that blocks tie
//   together (a contact's forces) eliminated onto the shared variables;
// - block elimination (kkt/block_elimination.hpp): the barrier method's
//   (kkt/schur.hpp), for any structure.
// Knows cones only through CompositeCone's W^-T (and, for the block
// elimination's wide blocks, their NT Hessians). Private to the solver.

#include <limits>
#include <memory>

#include "../cones/composite.hpp"
#include "grasplmi/solver/settings.hpp"
#include "../model.hpp"
#include "refinement.hpp"
#include "schur.hpp"

namespace grasplmi::solver::detail {

/// A right side [r1; r2; rz] and a solution [dx; dy; dz~] of the system.
struct KktRhs {
  const VecX& r1;
  const VecX& r2;
  const VecX& rz;
};
struct KktStep {
  VecX& dx;
  VecX& dy;
  VecX& dzt;
  /// Where given, the solve also returns h'dz~ here, for the h that
  /// set_tau_row() named (the embedding's tau row needs it of every solve;
  /// a back end forms it in its pass down dz~, off the step's critical path).
  double* h_dzt = nullptr;
};

struct KktSettings {
  double proximal;        ///< Settings::kkt_proximal
  Refinement refinement;  ///< Settings::kkt_refine_tolerance, kkt_refine_passes
};

class KktSystem {
 public:
  virtual ~KktSystem() = default;
  virtual LinearSolver kind() const = 0;
  /// Reads the model's coefficients again (after an update of the data).
  virtual void load(const ConicModel& model) = 0;
  /// out = U x and out = U'z.
  virtual void map(const VecX& x, VecX& out) const = 0;
  virtual void map_transpose(const VecX& z, VecX& out) const = 0;
  /// ux = U x and utz = U'z (the residuals' two maps; a back end may take
  /// both in one pass).
  virtual void map_pair(const VecX& x, const VecX& z, VecX& ux, VecX& utz) const;
  /// out = U x + a h + b r (the primal row's ds; a back end may take it in
  /// one pass).
  virtual void map_shifted(const VecX& x, double a, const VecX& h, double b, const VecX& r, VecX& out) const;
  /// U~ = W^-T U at the cones' current scaling (null: W = I, the start's
  /// system) and M = U~'U~.
  virtual void update(CompositeCone* cones) = 0;
  /// Factors [M A'; A 0], regularized; false where it is singular.
  virtual bool factor() = 0;
  /// Solves the whole system above with the last factorization, refined
  /// until the residual of rows 1 and 2 is at most the refinement tolerance
  /// times the right side's size, and at most `target` where that is
  /// smaller (the method's own need near the end); false where dx or dy is
  /// not finite (dz~ follows from dx). (The right side must not alias the
  /// solution.)
  bool solve(const KktRhs& rhs, KktStep out, double target = std::numeric_limits<double>::infinity());
  /// Two systems with the same factorization (the method's tau column and
  /// affine direction), each as solve() would; a back end may share their
  /// passes.
  virtual bool solve_pair(const KktRhs& a, KktStep out_a, const KktRhs& b, KktStep out_b, double target);
  void set_settings(const KktSettings& settings) { settings_ = settings; }
  /// The vector h of KktStep::h_dzt (read at each solve; it must outlive
  /// the solves).
  void set_tau_row(const VecX* h) { tau_row_ = h; }

 protected:
  /// Sizes the shared scratch for the model's p, me and n (with
  /// default_step, what the default scaled_step needs too).
  void setup_base(const ConicModel& model, const KktSettings& settings, bool default_step = true);
  /// [M A'; A 0] [dx; dy] = [r; q] with the factorization, once.
  virtual void solve_reduced(const VecX& r, const VecX& q, VecX& dx, VecX& dy) = 0;
  /// out = U~ x and out = U~'v.
  virtual void scaled_map(const VecX& x, VecX& out) const = 0;
  virtual void scaled_map_transpose(const VecX& v, VecX& out) const = 0;
  /// o = -(U~ x + z) where z is given, else o -= U~ x; then t = U~'o (dz~
  /// and the projection refinement needs), and h'o into h_o where given (h:
  /// set_tau_row's); a back end may take them in one pass.
  virtual void scaled_step(const VecX& x, const VecX* z, VecX& o, VecX& t, double* h_o = nullptr) const;
  /// t = U~'rz, returning |rz|_inf (the refinement's scale; a back end may
  /// take both in one pass).
  virtual double project(const VecX& rz, VecX& t) const;

  /// Refines a solution whose U~'dz~ is in t (see solve()); rz_norm: |rz|_inf.
  bool refine_step(const KktRhs& rhs, KktStep out, VecX& t, double target, double rz_norm);

  int p_ = 0, me_ = 0, n_ = 0;
  const MatX* A_ = nullptr;
  const VecX* tau_row_ = nullptr;
  KktSettings settings_{};
  VecX t_, rv_;  // U~'dz~ (U~'rz first) and the reduced right side

 private:
  VecX e1_, e2_, ex_, ey_;
  mutable VecX scratch_;  // (n: scaled_step's default)
};

/// Whether the method runs on x~ (the equality rows eliminated: few free
/// directions left, and the dense back end allowed).
bool runs_reduced(LinearSolver asked, const StandardForm& form);
/// The same for a form of `variables` and `equalities` rows.
bool runs_reduced(LinearSolver asked, int variables, int equalities);
/// The back end for the model's structure: `asked` where it allows it, else
/// the next general one (LinearSolver's documentation). A dense one has
/// the model keep its dense U. The block elimination (set up on the model's
/// form; null where it is not) is for the block-elimination back end.
std::unique_ptr<KktSystem> make_kkt(LinearSolver asked, ConicModel& model, const CompositeCone& cones,
                                    SchurElimination* elimination, const KktSettings& settings);

}  // namespace grasplmi::solver::detail
