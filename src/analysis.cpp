// The grasp problems as conic problems for the solver. Contact forces are
// parametrized as x = x0 + V y: in the plain case x itself (V = I) with
// G x = F as equality rows, so that every cone block touches one contact and
// the solver's elimination keeps a solve linear in the number of contacts;
// with an admissible basis J, x = J y; with the paper's internal basis,
// x = G# F + V z and no equality rows (eq. 32).
#include "grasplmi/analysis.hpp"
#include "grasp_columns.hpp"
#include "face_rank.hpp"
#include "grasp_rank.hpp"
#include "sequence_access.hpp"
#include "solver/sensitivity.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace grasplmi {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Mode { closure, constraints };

/// What each solver block stands for.
struct BlockTag {
  enum Kind { cone_piece, limit_row, force_norm } kind;
  int contact = -1;
  int row = -1;
};

struct Formulation {
  int m = 0, r = 0;
  bool identity = true;
  VecX x0;
  MatX V;
  MatX G;
  detail::GraspMapRank grasp;  // G's rank (and least-norm force)
  int extra = -1;  // min_max_force bound variable
  solver::Problem problem;
  std::vector<BlockTag> tags;
  std::vector<int> offsets;
  LinearSlacks slacks;

  /// The solver's units (plain form only): x = unit .* y, torsions counted
  /// in units of their mu_torsion so that they are of a force's order.
  VecX unit;
  /// Equilibrium's moment rows are divided by this length (see formulate).
  double moment_length = 1;

  VecX force(const Eigen::Ref<const VecX>& y) const {
    if (identity) return y.head(m).cwiseProduct(unit);
    return x0 + V * y.head(r);
  }
  /// Multipliers of the solver's equality rows as those of G x = F (and the
  /// closure's sum n = 1): the moment rows' back in moment units.
  VecX equilibrium_multipliers(const VecX& y_eq) const {
    VecX y = y_eq;
    if (y.size() >= 6) y.segment(3, 3) /= moment_length;
    return y;
  }
  mutable Eigen::ColPivHouseholderQR<MatX> v_qr;  // variables_for's, for V

  /// The solver's variables for contact forces x (least squares with a
  /// basis); the min_max_force bound, if any, at `grow` times the largest
  /// ||x_i|| plus `pad`, so that the point is strictly inside its cones.
  VecX variables_for(const VecX& x, double grow, double pad) const {
    VecX y = VecX::Zero(problem.num_variables);
    if (identity) {
      y.head(m) = x.cwiseQuotient(unit);
    } else {
      // (a warm start's point: with orthonormal columns, as the trajectory's
      // and the null spaces are, V' is V's least-squares solve)
      const double off_orthonormal = (V.transpose() * V - MatX::Identity(r, r)).cwiseAbs().maxCoeff();
      if (off_orthonormal <= 1e-12) {
        y.head(r).noalias() = V.transpose() * (x - x0);
      } else {
        v_qr.compute(V);  // (its storage kept from the last call)
        y.head(r) = v_qr.solve(x - x0);
      }
    }
    if (extra >= 0) {
      double largest = 0;
      for (size_t i = 0; i + 1 < offsets.size(); ++i)
        largest = std::max(largest, x.segment(offsets[i], offsets[i + 1] - offsets[i]).norm());
      y[extra] = grow * largest + pad;
    }
    return y;
  }
};

/// The next block slot of the formulation being written: reused where an
/// earlier formulation left one (a GraspSolver's, whose storage then keeps
/// its size), else appended. Every block comes with its tag, so the tags
/// count the slots written.
solver::Block& next_block(Formulation& f, solver::ConeKind kind, int size, bool in_log_det, BlockTag tag) {
  const size_t j = f.tags.size();
  if (j == f.problem.blocks.size()) f.problem.blocks.emplace_back();
  f.tags.push_back(tag);
  solver::Block& b = f.problem.blocks[j];
  b.kind = kind;
  b.size = size;
  b.in_log_det = in_log_det;
  b.weight = 1.0;
  return b;
}

/// Appends a block `w = map * (x0 + V y)_rows` for x rows [row0, row0 +
/// map.cols()), plus `on_s` times the min_max_force bound where given.
void add_x_block(Formulation& f, solver::ConeKind kind, int size, const Eigen::Ref<const MatX>& map, int row0,
                 bool in_log_det, BlockTag tag, const VecX* on_s = nullptr) {
  solver::Block& b = next_block(f, kind, size, in_log_det, tag);
  const int cols = static_cast<int>(map.cols());
  const int n = f.identity ? cols : f.r;
  b.vars.resize(n + (on_s ? 1 : 0));
  for (int a = 0; a < n; ++a) b.vars[a] = f.identity ? row0 + a : a;
  b.coef.resize(map.rows(), static_cast<Eigen::Index>(b.vars.size()));
  if (f.identity) {
    b.coef.leftCols(n) = map;
    b.offset.setZero(map.rows());
  } else {
    b.coef.leftCols(n).noalias() = map * f.V.middleRows(row0, cols);
    b.offset.noalias() = map * f.x0.segment(row0, cols);
  }
  if (on_s) {
    b.vars.back() = f.extra;
    b.coef.col(n) = *on_s;
  }
}

/// The conic problem of an analysis, written into f: in place where f
/// holds one of the same shape (a GraspSolver's), so that its storage is
/// reused rather than allocated anew.
/// `analysed`: G's analysis where the caller has it already (made with the
/// least-norm force, of the G these contacts give), taken rather than redone.
void formulate(const GraspProblem& p, Mode mode, const std::optional<Objective>& objective, Formulation& f,
               const detail::GraspMapRank* analysed = nullptr) {
  const int k = static_cast<int>(p.contacts.size());
  if (p.linearize > 0) {
    long rows = 0;
    for (const Contact& c : p.contacts)  // (linearized_cone's rows)
      rows += c.model == ContactModel::frictionless ? 1
              : has_torsion(c.model) ? 2L * p.linearize + (c.model == ContactModel::soft_linear ? 1 : 0)
                                     : p.linearize;
    if (rows > limits::kLinearizedRows)
      throw ProblemError("linearize", std::to_string(p.linearize) + " facets on these " + std::to_string(k) +
                                          " contacts make " + std::to_string(rows) + " pyramid rows; at most " +
                                          std::to_string(limits::kLinearizedRows));
  }
  f.offsets.resize(k + 1);
  f.offsets[0] = 0;
  for (int i = 0; i < k; ++i) f.offsets[i + 1] = f.offsets[i] + p.contacts[i].size();
  f.m = f.offsets[k];
  detail::write_grasp_map(p.contacts, f.offsets, f.G);
  if (analysed) {
    f.grasp = *analysed;
  } else {
    // (the least-norm force only for the paper's form, whose x0 it is)
    f.grasp.analyze(f.G, p.internal_basis && mode == Mode::constraints);
  }
  f.extra = -1;
  f.moment_length = 1;
  f.tags.clear();

  const bool closure = mode == Mode::closure;
  const bool min_max = objective && objective->type == ObjectiveType::min_max_force;
  if (p.internal_basis) {
    f.identity = false;
    f.V = *p.internal_basis;
    if (closure) {
      f.x0.setZero(f.m);
    } else {
      f.x0 = f.grasp.least_norm_force(p.wrench);
    }
  } else if (p.admissible_basis) {
    f.identity = false;
    f.V = *p.admissible_basis;
    f.x0.setZero(f.m);
  } else {
    f.identity = true;
    f.x0.setZero(f.m);
  }
  f.r = f.identity ? f.m : static_cast<int>(f.V.cols());
  const int nvar = f.r + (min_max ? 1 : 0);
  if (min_max) f.extra = f.r;
  f.problem.num_variables = nvar;
  f.problem.c.setZero(nvar);

  // Equality rows: G x = F (none with the paper's internal basis, where
  // x0 + V z holds it already), and the closure's sum of normal forces = 1.
  const int equilibrium_rows = p.internal_basis ? 0 : 6;
  MatX& A = f.problem.A;
  VecX& b = f.problem.b;
  A.setZero(equilibrium_rows + (closure ? 1 : 0), nvar);
  b.setZero(A.rows());
  if (equilibrium_rows) {
    if (f.identity) {
      A.topLeftCorner(6, f.r) = f.G;
    } else {
      A.topLeftCorner(6, f.r).noalias() = f.G * f.V;
      // Entries within G V's rounding of zero are zero: with a basis in
      // Null(G), G V is rounding noise, which a relative rank test would
      // count as full rank (and the basis' forces as pinned to 0).
      const double noise = 8 * std::numeric_limits<double>::epsilon() * f.m * f.G.cwiseAbs().maxCoeff() *
                           f.V.cwiseAbs().maxCoeff();
      for (Eigen::Index j = 0; j < f.r; ++j)
        for (int i = 0; i < 6; ++i)
          if (std::abs(A(i, j)) <= noise) A(i, j) = 0;
    }
    if (!closure) b.head(6) = p.wrench;
  }
  if (closure) {
    const int row = equilibrium_rows;
    for (int i = 0; i < k; ++i) {
      const int normal = f.offsets[i] + normal_index(p.contacts[i].model);
      if (f.identity) {
        A(row, normal) = 1;
      } else {
        A.row(row).head(f.r) += f.V.row(normal);
      }
    }
    b[row] = 1;
  }

  // Equilibrium's moment rows in units of the grasp's size L (the farthest
  // contact from the origin): G x = F with its last three rows over L. The
  // same forces solve it, but force and moment rows are now alike in size,
  // so the solver's relative tolerances weigh both the same whatever the
  // units (contacts 1e-6 or 1e6 from the origin).
  if (equilibrium_rows) {
    double L = 0;
    for (const Contact& c : p.contacts) L = std::max(L, c.position.norm());
    if (L > 0) {
      A.middleRows(3, 3) /= L;
      b.segment(3, 3) /= L;
      f.moment_length = L;
    }
  }

  const bool cones_in_L = objective && (objective->type == ObjectiveType::maxdet_cones ||
                                        objective->type == ObjectiveType::maxdet_all);
  const bool limits_in_L = objective && objective->type == ObjectiveType::maxdet_all;

  for (int i = 0; i < k; ++i) {
    if (p.linearize > 0) {
      const MatX facets = linearized_cone(p.contacts[i], p.linearize);
      for (Eigen::Index row = 0; row < facets.rows(); ++row)
        add_x_block(f, solver::ConeKind::nonnegative, 1, facets.row(row), f.offsets[i], cones_in_L,
                    {BlockTag::cone_piece, i, -1});
      continue;
    }
    const FrictionCone cone(p.contacts[i]);
    for (int j = 0; j < cone.piece_count(); ++j) {
      const auto kind = cone.piece_kind(j) == ConePiece::Kind::scalar ? solver::ConeKind::nonnegative
                                                                        : solver::ConeKind::arrow;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4> map(cone.piece_size(j), cone.wrench_size());
      cone.piece_map(j, map);
      add_x_block(f, kind, cone.piece_size(j), map, f.offsets[i], cones_in_L, {BlockTag::cone_piece, i, -1});
    }
  }
  if (mode == Mode::constraints) {
    p.slacks(f.slacks);
  } else {
    f.slacks.clear();
  }
  const LinearSlacks& sl = f.slacks;
  for (int row = 0; row < sl.size(); ++row) {
    const int begin = sl.start[row], count = sl.start[row + 1] - begin;
    solver::Block& blk =
        next_block(f, solver::ConeKind::nonnegative, 1, limits_in_L, {BlockTag::limit_row, -1, row});
    double off = sl.b[row];
    if (f.identity) {
      blk.vars.assign(sl.idx.begin() + begin, sl.idx.begin() + begin + count);
      blk.coef = Eigen::Map<const Eigen::RowVectorXd>(sl.val.data() + begin, count);
    } else {
      blk.vars.resize(f.r);
      for (int v = 0; v < f.r; ++v) blk.vars[v] = v;
      blk.coef.setZero(1, f.r);
      for (int q = begin; q < begin + count; ++q) {
        blk.coef.row(0) += sl.val[q] * f.V.row(sl.idx[q]);
        off += sl.val[q] * f.x0[sl.idx[q]];
      }
    }
    blk.offset.setConstant(1, off);
  }
  if (objective) {
    if (min_max) {
      // ||x_i|| <= s as the arrow block (s, x_i); for a contact of one
      // component (frictionless) the same as the two scalars s -+ x_i >= 0,
      // which the solvers handle in bulk rather than as a cone.
      f.problem.c[f.extra] = 1;
      for (int i = 0; i < k; ++i) {
        const int mi = p.contacts[i].size();
        const BlockTag tag{BlockTag::force_norm, i, -1};
        if (mi == 1) {
          const VecX one = VecX::Ones(1);
          for (double sign : {-1.0, 1.0})
            add_x_block(f, solver::ConeKind::nonnegative, 1, MatX::Constant(1, 1, sign), f.offsets[i], false, tag, &one);
          continue;
        }
        MatX map = MatX::Zero(mi + 1, mi);
        map.bottomRows(mi).setIdentity();
        const VecX on_s = VecX::Unit(mi + 1, 0);
        add_x_block(f, solver::ConeKind::arrow, mi + 1, map, f.offsets[i], false, tag, &on_s);
      }
    } else if (objective->type != ObjectiveType::max_margin) {
      for (int i = 0; i < k; ++i) {
        const int normal = f.offsets[i] + normal_index(p.contacts[i].model);
        if (f.identity) {
          f.problem.c[normal] = objective->weights[i];
        } else {
          f.problem.c.head(f.r) += objective->weights[i] * f.V.row(normal).transpose();
        }
      }
    }
  }
  f.problem.blocks.resize(f.tags.size());
  // Torsions in units of mu_torsion (a length): y = tau / mu_torsion, whose
  // cone entries are then those of a force and whose moment rows are
  // mu_torsion / L, however the lengths are measured.
  f.unit.setOnes(f.m);
  if (f.identity) {
    for (int i = 0; i < k; ++i)
      if (has_torsion(p.contacts[i].model)) f.unit[f.offsets[i] + 3] = p.contacts[i].mu_torsion;
    for (solver::Block& blk : f.problem.blocks)
      for (size_t a = 0; a < blk.vars.size(); ++a)
        if (blk.vars[a] < f.m) blk.coef.col(static_cast<Eigen::Index>(a)) *= f.unit[blk.vars[a]];
    A.leftCols(f.m) = A.leftCols(f.m) * f.unit.asDiagonal();
    f.problem.c.head(f.m) = f.problem.c.head(f.m).cwiseProduct(f.unit);
  }
}

Formulation formulate(const GraspProblem& p, Mode mode, const std::optional<Objective>& objective) {
  Formulation f;
  formulate(p, mode, objective, f);
  return f;
}

solver::Settings settings_for(const GraspProblem& p, const AnalysisOptions& o) {
  if (o.settings) return *o.settings;
  solver::Settings s;
  s.abstol = p.solver.abstol;
  s.reltol = p.solver.reltol;
  s.max_iterations = std::max(p.solver.max_iterations, 1);
  s.method = p.solver.method;
  s.linear_solver = p.solver.linear_solver;
  s.reduced_tol = p.solver.reduced_tol;
  s.equilibrate = p.solver.equilibrate;
  s.verbose = p.solver.verbose;
  return s;
}

void attach_trace(solver::Solver& s, const Formulation& f, const AnalysisOptions& o) {
  if (!o.trace) {  // (a reused solver may hold an earlier call's, whose f and o are gone)
    s.set_callback(nullptr);
    return;
  }
  s.set_callback([&f, &o](const solver::Iterate& it) {
    const VecX x = f.force(it.y);
    o.trace(TraceRow{it.iteration, it.phase1, x, it.objective, it.gap});
  });
}

/// ||G x - F||_inf, formed at the grasp map's fixed six rows.
double equilibrium_residual(const MatX& G, const VecX& x, const Vec6& F) {
  const Vec6 Gx = G * x;
  return (Gx - F).cwiseAbs().maxCoeff();
}

double objective_value(const GraspProblem& p, const Objective& obj, const VecX& x, const Formulation& f) {
  const std::vector<int>& off = f.offsets;
  const int k = static_cast<int>(p.contacts.size());
  // (the log dets only where the objective has them: a log per entry costs
  // more than the rest of the check)
  const bool cone_logs = obj.type == ObjectiveType::maxdet_cones || obj.type == ObjectiveType::maxdet_all;
  const bool limit_logs = obj.type == ObjectiveType::maxdet_all;
  double lin = 0;
  for (int i = 0; i < k; ++i) lin += obj.weights[i] * x[off[i] + normal_index(p.contacts[i].model)];
  double logdet_p = 0, margin = kInf, max_norm = 0;
  for (int i = 0; i < k; ++i) {
    const auto xi = x.segment(off[i], p.contacts[i].size());
    max_norm = std::max(max_norm, xi.norm());
    if (p.linearize > 0) {  // the pyramid's facets are the cone's LMI rows now
      const VecX facet_slacks = linearized_cone(p.contacts[i], p.linearize) * xi;
      for (Eigen::Index j = 0; j < facet_slacks.size(); ++j) {
        logdet_p += facet_slacks[j] > 0 ? std::log(facet_slacks[j]) : -kInf;
        margin = std::min(margin, facet_slacks[j]);
      }
      continue;
    }
    const FrictionCone c(p.contacts[i]);
    if (cone_logs) logdet_p += c.log_det(xi);
    margin = std::min(margin, c.margin(xi));
  }
  double logdet_t = 0;
  for (int j = 0; j < f.slacks.size(); ++j) {
    const double slack = f.slacks.row_value(j, x);
    if (limit_logs) logdet_t += slack > 0 ? std::log(slack) : -kInf;
    margin = std::min(margin, slack);
  }
  switch (obj.type) {
    case ObjectiveType::min_normal: return lin;
    case ObjectiveType::maxdet_cones: return lin - logdet_p;
    case ObjectiveType::maxdet_all: return lin - logdet_p - logdet_t;
    case ObjectiveType::min_max_force: return max_norm;
    case ObjectiveType::max_margin: return -margin;
  }
  return 0;
}

/// What a force x satisfies, measured from x and the problem alone (not
/// through the solver): the smallest cone margin, the smallest slack of the
/// bounds and effort limits, and ||G x - F||_inf; with `own_rounding`, also
/// the smallest of those margins and slacks each over the size of its own
/// terms (1 + the largest |coefficient x entry| that its value sums): how
/// far outside x is in units of each constraint's own rounding.
struct ForceCheck {
  double cone_margin = kInf;
  double slack = kInf;
  double residual = kInf;
  double own_scaled = kInf;
  double margin() const { return std::min(cone_margin, slack); }
};
ForceCheck check_force(const GraspProblem& p, const Formulation& f, const VecX& x, const VecX& wrench,
                       bool own_rounding = false) {
  ForceCheck c;
  if (!x.allFinite()) return c = ForceCheck{-kInf, -kInf, kInf, -kInf};
  const std::vector<int>& off = f.offsets;
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const auto xi = x.segment(off[i], p.contacts[i].size());
    double margin, largest_map = 0;
    if (p.linearize > 0) {
      const MatX facets = linearized_cone(p.contacts[i], p.linearize);
      margin = (facets * xi).minCoeff();
      if (own_rounding) largest_map = facets.cwiseAbs().maxCoeff();
    } else {
      const FrictionCone cone(p.contacts[i]);
      margin = cone.margin(xi);
      for (int j = 0; own_rounding && j < cone.piece_count(); ++j) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4> map(cone.piece_size(j), cone.wrench_size());
        cone.piece_map(j, map);  // (at most 4 x 4: no allocation)
        largest_map = std::max(largest_map, map.cwiseAbs().maxCoeff());
      }
    }
    c.cone_margin = std::min(c.cone_margin, margin);
    if (own_rounding) c.own_scaled = std::min(c.own_scaled, margin / (1 + largest_map * xi.cwiseAbs().maxCoeff()));
  }
  const LinearSlacks& sl = f.slacks;
  for (int r = 0; r < sl.size(); ++r) {
    const double value = sl.row_value(r, x);
    c.slack = std::min(c.slack, value);
    if (!own_rounding) continue;
    double size = 1 + std::abs(sl.b[r]);
    for (int q = sl.start[r]; q < sl.start[r + 1]; ++q) size = std::max(size, 1 + std::abs(sl.val[q] * x[sl.idx[q]]));
    c.own_scaled = std::min(c.own_scaled, value / size);
  }
  c.residual = equilibrium_residual(f.G, x, wrench);
  return c;
}

/// Rounding a check of x must allow: in proportion to the data and to x
/// (`relative`: 1e-9, or the reduced tolerance of an optimal_inaccurate).
double check_tolerance(const GraspProblem& p, const Formulation& f, const VecX& x, double relative) {
  return relative * (1 + p.wrench.cwiseAbs().maxCoeff() + f.G.cwiseAbs().maxCoeff() * x.cwiseAbs().maxCoeff());
}

/// Whether x is a feasible force of the problem (G x = F, every cone, bound
/// and limit), within rounding; `strict`: strictly inside. Equilibrium is
/// held to `relative` of the data's and G x's size; each cone, bound and
/// limit to `relative` of its own terms' (times 1 + |F|), not of the lever
/// arms' in G: the solver weighs the moment rows in units of the grasp's
/// size, and a point far off (a failed solve's: 1e13 in one component) must
/// not make a bound of 10 broken by 100 pass.
bool is_witness(const GraspProblem& p, const Formulation& f, const VecX& x, const VecX& wrench, bool strict,
                double relative = 1e-9) {
  const ForceCheck c = check_force(p, f, x, wrench, !strict);
  const double tol = check_tolerance(p, f, x, relative);
  // With the paper's internal basis G x = F holds only as well as the basis
  // was printed; the residual is reported, not imposed.
  const bool balanced = p.internal_basis || c.residual <= tol;
  if (!balanced) return false;
  if (strict) return c.margin() > 0;
  const double load = 1 + (wrench.size() ? wrench.cwiseAbs().maxCoeff() : 0.0);
  return c.margin() >= -tol && c.own_scaled >= -relative * load;
}

/// The force x and everything reported at it.
void set_force(GraspResult& r, const GraspProblem& p, const Formulation& f, const VecX& x, const VecX& wrench) {
  r.x = x;
  r.equilibrium_residual = equilibrium_residual(f.G, x, wrench);
  r.contacts = contact_forces(p.contacts, x);
  if (p.hand) r.tau = p.hand->joint_efforts(x);
}
void clear_force(GraspResult& r) {
  r.x.reset();
  r.equilibrium_residual.reset();
  r.contacts.clear();
  r.tau.reset();
}

void fill_stats(GraspResult& r, const solver::Result& sr) {
  r.status = sr.info.status;
  r.method = sr.info.method;
  r.equilibrated = sr.info.equilibrated;
  r.iterations = sr.info.iterations;
  r.solve_time_us = sr.info.solve_time_us;
}

bool solved(solver::Status s) { return s == solver::Status::optimal || s == solver::Status::optimal_inaccurate; }

/// How closely a solved answer's x must check out: to rounding, or to the
/// reduced tolerance the status admits.
double witness_tolerance(const GraspProblem& p, solver::Status s) {
  // (a "yes" is true to 1e-6 whatever reduced_tol the user allows the solve:
  // a loose one lets a solve stop early, not an x outside its cones pass)
  return s == solver::Status::optimal_inaccurate ? std::min(p.solver.reduced_tol, 1e-6) : 1e-9;
}

/// A "yes" whose x does not check out is no answer: the solver's verdict is
/// withdrawn (numerical_error) and nothing computed from x is printed.
void withdraw(GraspResult& r) {
  r.status = solver::Status::numerical_error;
  r.feasible.reset();
  r.force_closure.reset();
  r.margin.reset();
  r.objective.reset();
  r.duality_gap.reset();
  r.ray.reset();
  r.certificate.reset();
  clear_force(r);
}

/// The solver's gap as a bound that survives rounding: the primal and dual
/// objectives each carry a few ulps of their size.
double certified_gap(const solver::Info& info) {
  const double eps = std::numeric_limits<double>::epsilon();
  const double size = 1 + std::abs(info.primal_objective) + std::abs(info.dual_objective);
  return std::max(info.gap, 0.0) + 8 * eps * size;
}

/// The solver of an analysis' main solve, kept across the problems a
/// GraspSolver is given: set up on the first, then updated in place for
/// each later one of the same structure under the same settings.
struct SolverWorkspace {
  Formulation formulation;  // written in place for each problem
  solver::Solver sv;
  solver::Settings settings;  // sv's, where ready
  bool ready = false;
};

/// Readies ws.sv for problem P under settings s: updated in place where ws
/// was set up under s (Solver::update leaves it as a setup on P would, and
/// sets up anew where P's structure differs), else set up.
void prepare_solver(SolverWorkspace& ws, const solver::Problem& P, const solver::Settings& s) {
  const bool reuse = ws.ready && ws.settings == s;
  ws.ready = false;  // (until the setup or update succeeds)
  if (reuse) {
    ws.sv.update(P);
  } else {
    ws.sv.setup(P, s);
    ws.settings = s;
  }
  ws.ready = true;
}

/// Readies the workspace's solver for a formulation and runs it; the
/// result is the solver's (no copy).
const solver::Result& solve_formulation(const GraspProblem& p, const Formulation& f, const AnalysisOptions& o,
                                        bool margin_only, GraspResult& r, SolverWorkspace& ws,
                                        const VecX* start = nullptr) {
  solver::Settings s = settings_for(p, o);
  s.margin_only = margin_only;
  s.warm_start = start != nullptr;
  prepare_solver(ws, f.problem, s);
  solver::Solver& sv = ws.sv;
  attach_trace(sv, f, o);
  const solver::Result& sr = start ? sv.solve(*start) : sv.solve();
  fill_stats(r, sr);
  return sr;
}

/// Solves sv's maxdet problem (set up with f's data) with the linear cost
/// scaled by theta, then theta 10 times larger, each from the last point,
/// up to the cost itself: a load of d F >> 1 puts the optimum far out on
/// the log det's slope, where a cold start's first steps stall. Into
/// `out`, iterations and time summed over the runs.
void ramp_maxdet_cost(solver::Solver& sv, const Formulation& f, double theta, solver::Result& out) {
  int iterations = 0;
  double time = 0;
  for (bool first = true;; first = false) {
    theta = std::min(1.0, theta);
    sv.update_linear_cost(f.problem.c * theta);
    out = first ? sv.solve() : sv.solve(out.y);
    iterations += out.info.iterations;
    time += out.info.solve_time_us;
    if (theta == 1.0 || !solved(out.info.status)) break;
    theta *= 10;
  }
  out.info.iterations = iterations;
  out.info.solve_time_us = time;
}

/// Where the ramp above starts for p under obj (1: no ramp).
double maxdet_ramp_start(const GraspProblem& p, const Objective& obj) {
  double d = 0;
  for (double w : obj.weights) d = std::max(d, w);
  const double load = p.wrench.head(3).cwiseAbs().maxCoeff();
  return d * load > 1e3 ? 1e2 / (d * load) : 1.0;
}

/// A maxdet objective d'n - log det. Where the weights are large next to
/// the forces' size (d |x| >> 1: a 1e8 load with unit weights), its optimum
/// sits as close to the cones' boundary as a barrier method's end point at
/// mu = 1 / (d |x|), and Newton from Phase I's point would take that many
/// damped steps. So the weights are raised to d in steps of 10 from where
/// d |x| is 1e2, each solve warm-started at the last one's optimum (the
/// barrier method's own homotopy, applied to the log-det terms). The result
/// is sv's, or the homotopy's last one in `kept` with every step's
/// iterations and time.
const solver::Result& solve_maxdet(const GraspProblem& p, const Formulation& f, const AnalysisOptions& o,
                                   const Objective& obj, GraspResult& r, SolverWorkspace& ws, solver::Result& kept) {
  const double theta = maxdet_ramp_start(p, obj);
  if (theta == 1.0) return solve_formulation(p, f, o, false, r, ws);
  solver::Settings s = settings_for(p, o);
  s.warm_start = true;  // (each step starts from the last)
  prepare_solver(ws, f.problem, s);
  attach_trace(ws.sv, f, o);
  ramp_maxdet_cost(ws.sv, f, theta, kept);
  fill_stats(r, kept);
  return kept;
}

/// Margins this far below zero still count as feasible (rounding).
double feasibility_tolerance(const GraspProblem& p) { return 1e-9 * (1 + p.wrench.cwiseAbs().maxCoeff()); }

/// The contact-force direction of a solver ray (no offset x0).
VecX force_direction(const Formulation& f, const VecX& ray) {
  // (in forces: the solver's torsions are in units of their mu_torsion)
  VecX d = f.identity ? VecX(ray.head(f.m).cwiseProduct(f.unit)) : VecX(f.V * ray.head(f.r));
  if (d.norm() > 0) d /= d.norm();
  return d;
}

/// Whether the unit force direction d is one along which an answer may go
/// on for ever: G d = 0, and d in every cone and on the right side of every
/// bound and limit row (their linear parts), within rounding.
bool is_ray(const GraspProblem& p, const Formulation& f, const VecX& d) {
  constexpr double tol = 1e-7;
  if (!(d.norm() > 0.5) || !d.allFinite()) return false;
  if ((f.G * d).cwiseAbs().maxCoeff() > tol * (1 + f.G.cwiseAbs().maxCoeff())) return false;
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const auto di = d.segment(f.offsets[i], p.contacts[i].size());
    const double m = p.linearize > 0 ? (linearized_cone(p.contacts[i], p.linearize) * di).minCoeff()
                                     : FrictionCone(p.contacts[i]).margin(di);
    if (m < -tol) return false;
  }
  const VecX zero = VecX::Zero(d.size());
  for (int j = 0; j < f.slacks.size(); ++j)
    if (f.slacks.row_value(j, d) - f.slacks.row_value(j, zero) < -tol) return false;
  return true;
}

/// An unbounded answer: its x, where it checks out (strictly, for an
/// unbounded margin), with the ray; else no answer.
void take_unbounded(GraspResult& r, const GraspProblem& p, const Formulation& f, const solver::Result& sr,
                    const VecX& x, bool strict) {
  const VecX ray = force_direction(f, sr.ray);
  if (is_witness(p, f, x, p.wrench, strict) && is_ray(p, f, ray)) {
    r.feasible = true;
    set_force(r, p, f, x, p.wrench);
    r.ray = ray;
  } else {
    r.status = solver::Status::numerical_error;
  }
}

/// Whether the solve's Farkas certificate proves its "no", checked in the
/// solver's variables as the checkers check the printed one: every s_j in
/// its (self-dual) cone, sum coef_j' s_j + A' y_eq = 0 to 1e-6 of its
/// terms' size, and b' y_eq - sum offset_j' s_j > 0. A loose tolerance or a
/// solve cut short can leave multipliers that prove nothing (all zero).
bool farkas_holds(const Formulation& f, const solver::Result& sr) {
  const solver::Problem& P = f.problem;
  const solver::Certificate& d = sr.certificate;
  if (d.s.size() != P.blocks.size() || d.y_eq.size() != P.A.rows()) return false;
  VecX total = P.A.transpose() * d.y_eq;
  double scale = (P.A.size() ? P.A.cwiseAbs().maxCoeff() : 0.0) * (d.y_eq.size() ? d.y_eq.cwiseAbs().maxCoeff() : 0.0);
  double value = P.b.dot(d.y_eq);
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const solver::Block& b = P.blocks[j];
    const VecX& sj = d.s[j];
    if (!sj.allFinite()) return false;
    const double head = sj[0], tail = sj.size() > 1 ? sj.tail(sj.size() - 1).norm() : 0.0;
    if (head < tail - 1e-9 * (1 + std::abs(head))) return false;
    for (size_t a = 0; a < b.vars.size(); ++a) total[b.vars[a]] += b.coef.col(static_cast<Eigen::Index>(a)).dot(sj);
    scale = std::max(scale, b.coef.cwiseAbs().maxCoeff() * sj.cwiseAbs().maxCoeff());
    value -= b.offset.dot(sj);
  }
  const double miss = total.size() ? total.cwiseAbs().maxCoeff() : 0.0;
  return std::isfinite(value) && value > 0 && miss <= 1e-6 * scale;
}

/// The Farkas multipliers of a Phase I dual, grouped as the format reports them.
Certificate farkas(const Formulation& f, const solver::Result& sr, int contacts) {
  Certificate c;
  const solver::Certificate& d = sr.certificate;
  c.y = f.equilibrium_multipliers(d.y_eq);
  c.cone_duals.assign(contacts, VecX());
  c.limit_duals = VecX::Zero(f.slacks.size());
  double value = f.problem.b.dot(d.y_eq);  // (the scaled rows' own: the same number)
  for (size_t j = 0; j < f.tags.size(); ++j) {
    const BlockTag& t = f.tags[j];
    value -= f.problem.blocks[j].offset.dot(d.s[j]);
    if (t.kind == BlockTag::cone_piece) {
      VecX& v = c.cone_duals[t.contact];
      const Eigen::Index n0 = v.size();
      v.conservativeResize(n0 + d.s[j].size());
      v.tail(d.s[j].size()) = d.s[j];
    } else if (t.kind == BlockTag::limit_row) {
      c.limit_duals[t.row] = d.s[j][0];
    }
  }
  c.value = value;
  return c;
}


/// A "no" with its certificate, where the certificate proves it; else no
/// verdict at all (a loose tolerance or a solve cut short can leave
/// multipliers that prove nothing).
void answer_no(GraspResult& r, const Formulation& f, const solver::Result& sr, int contacts) {
  r.feasible = false;
  r.certificate = farkas(f, sr, contacts);
  if (!farkas_holds(f, sr)) withdraw(r);
}
}  // namespace

std::vector<ContactForce> contact_forces(const std::vector<Contact>& contacts, const Eigen::Ref<const VecX>& x) {
  Eigen::Index m = 0;
  for (const Contact& c : contacts) m += c.size();
  if (x.size() != m)
    throw std::invalid_argument("contact_forces: x has " + std::to_string(x.size()) + " entries, the contacts " +
                                std::to_string(m));
  std::vector<ContactForce> out;
  out.reserve(contacts.size());
  Eigen::Index at = 0;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const FrictionCone cone(contacts[i]);
    const auto xi = x.segment(at, contacts[i].size());
    at += contacts[i].size();
    ContactForce c;
    c.normal = xi[normal_index(contacts[i].model)];
    if (contacts[i].model != ContactModel::frictionless) c.tangential = std::hypot(xi[0], xi[1]);
    if (has_torsion(contacts[i].model)) c.torsion = xi[3];
    c.weighted_tangential = cone.weighted_tangential(xi);
    c.cone_margin = cone.margin(xi);
    out.push_back(c);
  }
  return out;
}

/// The closure margin above which the x that attains it counts as strictly
/// internal: 1e-9, the solver's accuracy, scaled by the smallest friction
/// coefficient below 1 among the cones whose margin it scales. The point
/// and soft_linear cones' arrows have mu n on the diagonal, so their margin
/// is at most mu times the normal force (soft_elliptic's arrow has n, and a
/// frictionless contact's margin is n): with mu = 1e-9 every margin is below
/// an absolute 1e-9, and a grasp whose internal force sits strictly inside
/// such thin cones would be called open, with a certificate that no check
/// could confirm. (1e-15: rounding's floor.)
static double strict_margin(const GraspProblem& p) {
  double thinnest = 1;
  for (const Contact& c : p.contacts)
    if (c.model == ContactModel::point_friction || c.model == ContactModel::soft_linear) thinnest = std::min(thinnest, c.mu);
  return std::max(1e-9 * thinnest, 1e-15);
}

/// The analyses on the problem as given (no force units, no second
/// method), each of whose main solve runs in `ws` where given (a
/// GraspSolver's), else in a workspace of its own.
namespace {
constexpr double kGradientTolerance = 1e-13;

/// How a block's slack w (or a dual s) sits in its cone: inside, at the
/// apex (zero), or on the boundary away from it. `tol` is absolute.
enum class Place { interior, apex, boundary };
Place place_in_cone(solver::ConeKind kind, const VecX& w, double tol) {
  if (kind == solver::ConeKind::nonnegative) return w[0] > tol ? Place::interior : Place::apex;
  const double r = w.tail(w.size() - 1).norm();
  if (std::abs(w[0]) + r <= tol) return Place::apex;
  return w[0] - r > tol ? Place::interior : Place::boundary;
}

/// Whether the answer's value is differentiable at the solve's answer: each
/// block strictly complementary (slack w and dual s_j not both on the
/// boundary of their cones, unless both on it away from the apex, as a
/// second-order cone allows), the solution unique (no direction with A dy =
/// 0 that keeps every active slack on its face: zero at an apex, on its ray
/// on a boundary) and its multipliers unique (no nonzero (y_eq, s) on the
/// dual faces with sum coef_j' s_j + A' y_eq = 0). The three together are
/// the conditions under which the solution and its multipliers are smooth in
/// the data (Alizadeh, Haeberly and Overton's nondegeneracy). For a margin
/// (`margin`: max t with B_j(y) - t e_j in K_j) the slacks are less t and
/// the directions take dt too. A log-det block's slack is inside its cone
/// and its dual is fixed by it; its objective makes the solution unique.
bool value_differentiable(const Formulation& f, const solver::Result& sr, bool margin) {
  const solver::Problem& P = f.problem;
  const int n = P.num_variables + (margin ? 1 : 0);  // (dy, and dt for a margin)
  bool log_det = false;
  std::vector<VecX> w(P.blocks.size());
  double w_scale = 0, s_scale = 0;
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const solver::Block& b = P.blocks[j];
    log_det = log_det || b.in_log_det;
    w[j] = b.offset;
    for (size_t a = 0; a < b.vars.size(); ++a) w[j] += sr.y[b.vars[a]] * b.coef.col(static_cast<Eigen::Index>(a));
    if (margin) w[j][0] -= sr.info.margin;
    w_scale = std::max(w_scale, w[j].cwiseAbs().maxCoeff());
    s_scale = std::max(s_scale, sr.s[j].cwiseAbs().maxCoeff());
  }
  const double w_tol = 1e-6 * std::max(w_scale, 1e-300), s_tol = 1e-6 * std::max(s_scale, 1e-300);
  MatX A = MatX::Zero(P.A.rows(), n);
  A.leftCols(P.num_variables) = P.A;
  // The active faces: rows that a direction (dy, dt) must keep at 0, and
  // the directions their multipliers may take, each over the block's
  // variables (and t).
  std::vector<detail::SparseVector> primal_rows, dual_columns;
  const auto over_block = [&](const solver::Block& b, const VecX& entries_per_var, double on_t) {
    detail::SparseVector v;
    v.index = b.vars;
    v.value.assign(entries_per_var.data(), entries_per_var.data() + entries_per_var.size());
    if (margin && on_t != 0) {
      v.index.push_back(n - 1);
      v.value.push_back(on_t);
    }
    return v;
  };
  for (size_t j = 0; j < P.blocks.size(); ++j) {
    const solver::Block& b = P.blocks[j];
    if (b.kind == solver::ConeKind::semidefinite) return false;  // (no grasp block is one)
    if (b.in_log_det) continue;
    const Place pw = place_in_cone(b.kind, w[j], w_tol), ps = place_in_cone(b.kind, sr.s[j], s_tol);
    const bool strict = (pw == Place::interior && ps == Place::apex) || (pw == Place::apex && ps == Place::interior) ||
                        (pw == Place::boundary && ps == Place::boundary);
    if (!strict) return false;
    if (pw == Place::interior) continue;  // (its dual is 0: no face to move on)
    const int q = static_cast<int>(w[j].size());
    // d w = coef dy - e_0 dt: row r over the block's variables is coef's row r.
    if (pw == Place::apex) {  // w must stay 0; s moves over the whole cone
      for (int r = 0; r < q; ++r) {
        primal_rows.push_back(over_block(b, b.coef.row(r).transpose(), r == 0 ? -1.0 : 0.0));
        dual_columns.push_back(primal_rows.back());
      }
    } else {  // w stays on its ray; s moves along its own ray (w reflected)
      const VecX hat = w[j].normalized();
      const MatX off_ray = MatX::Identity(q, q) - hat * hat.transpose();
      const MatX rows = off_ray * b.coef;
      for (int r = 0; r < q; ++r) primal_rows.push_back(over_block(b, rows.row(r).transpose(), -off_ray(r, 0)));
      VecX s_hat = w[j];
      s_hat.tail(q - 1) = -s_hat.tail(q - 1);
      s_hat.normalize();
      dual_columns.push_back(over_block(b, b.coef.transpose() * s_hat, -s_hat[0]));
    }
  }
  // The variables every contact's blocks share: t and min_max_force's bound;
  // with a basis, every one (each block depends on all of them).
  std::vector<int> shared;
  if (!f.identity) {
    shared.resize(n);
    std::iota(shared.begin(), shared.end(), 0);
  } else {
    if (margin) shared.push_back(n - 1);
    if (f.extra >= 0) shared.push_back(f.extra);
  }
  return (log_det || detail::full_column_rank(A, primal_rows, n, shared)) &&
         detail::independent_columns(A, dual_columns, n, shared);
}

/// Contact c's force f = R (t1, t2, n components) in the object frame and
/// its torsion about n (0 for a model without), from its components xi.
struct ContactLoad {
  Vec3 force;
  double torsion;
};
ContactLoad load_of(const Contact& c, const Eigen::Ref<const VecX>& xi) {
  const Vec3& n = c.frame.n;
  if (c.model == ContactModel::frictionless) return {xi[0] * n, 0.0};
  return {xi[0] * c.frame.t1 + xi[1] * c.frame.t2 + xi[2] * n, has_torsion(c.model) ? xi[3] : 0.0};
}

/// Whether p's hand carries the derivatives that a URDF gives
/// (hand_from_model), each of its size: then J_h and tau_ext move with q,
/// and J_h with its contacts.
bool hand_from_urdf(const GraspProblem& p) {
  if (!p.hand || p.hand->jacobian_dq.empty()) return false;
  const Hand& h = *p.hand;
  const Eigen::Index n = h.joints(), m = h.jacobian.rows();
  if (static_cast<Eigen::Index>(h.jacobian_dq.size()) != n || h.tau_ext_dq.rows() != n || h.tau_ext_dq.cols() != n ||
      h.contact_twists.size() != p.contacts.size())
    return false;
  for (const MatX& d : h.jacobian_dq)
    if (d.rows() != m || d.cols() != n) return false;
  for (const MatX& t : h.contact_twists)
    if (t.size() != 0 && (t.rows() != 6 || t.cols() != n)) return false;
  return true;
}

/// The terms of w'tau_h, tau_h = J_h' x (+ tau_ext), from J_h following its
/// contacts (a URDF hand's): contact i adds v_l' f_i + w_l' m_i to tau_h,l,
/// so a shift dp (v_l gains w_l x dp) adds dp' (f_i x w) and a frame turn
/// (f_i, m_i turned) adds turn' (f_i x v + m_i x w), (v; w) = sum_l w_l
/// (v_l; w_l); into g's positions and normals.
void add_hand_contact_terms(GraspGradient& g, const GraspProblem& p, const std::vector<int>& offsets, const VecX& on_tau_h,
                            const VecX& x) {
  const std::vector<MatX>& twists = p.hand->contact_twists;
  for (size_t i = 0; i < p.contacts.size(); ++i) {
    const MatX& T = twists[i];
    if (T.size() == 0) continue;
    const Contact& c = p.contacts[i];
    const Vec3& n = c.frame.n;
    const ContactLoad load = load_of(c, x.segment(offsets[i], c.size()));
    const Vec3& force = load.force;
    const Vec3 moment = load.torsion * n;
    const Vec3 v = T.topRows<3>() * on_tau_h, w = T.bottomRows<3>() * on_tau_h;
    g.position.row(static_cast<Eigen::Index>(i)) += force.cross(w).transpose();
    const Vec3 turn = force.cross(v) + moment.cross(w);
    g.normal.row(static_cast<Eigen::Index>(i)) += turn.cross(n).transpose();
  }
}

/// The derivative in every datum of a' (G x - F) + sum_j sigma_j' B_j(x)
/// with a (6: G's force and moment rows, moment rows in moment units),
/// sigma (one per block) and x held, in GraspGradient's layout (NaN where
/// the datum does not exist). `data_terms`: with the terms of F and of the
/// slack rows' offsets (the bounds and limits); without them their entries
/// are 0. The Lagrangian's derivative, and the sensitivity's, are such sums.
GraspGradient lagrangian_derivative(const GraspProblem& p, const Formulation& f, const VecX& a,
                                    const std::vector<VecX>& sigma, const VecX& x, bool data_terms, bool constraints) {
  const int k = static_cast<int>(p.contacts.size());
  GraspGradient g;
  g.position = MatX::Zero(k, 3);
  g.normal = MatX::Zero(k, 3);
  const double none = std::numeric_limits<double>::quiet_NaN();  // (no such datum)
  g.mu = VecX::Zero(k);
  g.mu_torsion = VecX::Zero(k);
  for (int i = 0; i < k; ++i) {
    if (p.contacts[i].model == ContactModel::frictionless) g.mu[i] = none;
    if (!has_torsion(p.contacts[i].model)) g.mu_torsion[i] = none;
  }
  const Vec3 a_force = a.head<3>(), a_moment = a.segment<3>(3);
  if (constraints) g.wrench = data_terms ? VecX(-a.head(6)) : VecX::Zero(6);
  for (int i = 0; i < k; ++i) {
    const Contact& c = p.contacts[i];
    const Vec3& n = c.frame.n;
    const auto [force, torsion] = load_of(c, x.segment(f.offsets[i], c.size()));
    // A shift dp: G_i x_i gains (0, dp x f).
    g.position.row(i) = force.cross(a_moment).transpose();
    // A turn dw of the contact frame: f gains dw x f, the torsion axis dw x n.
    const Vec3 turn = force.cross(a_force) + force.cross(a_moment.cross(c.position)) + torsion * n.cross(a_moment);
    // A unit normal's change dn (orthogonal to n) is the turn n x dn.
    g.normal.row(i) = turn.cross(n).transpose();
  }
  // The slack rows' sources, in effort_slacks' order: the joints' finite
  // tau_min (slack tau_h - tau_min), their finite tau_max (tau_max - tau_h),
  // the finite lower bounds (x_l - lower_l), the finite upper ones.
  struct Source {
    VecX* entry;
    int index;
    double slope;  // d slack / d datum
  };
  std::vector<Source> sources;
  // (a lower limit's rows, then the upper one's: 0 where finite, NaN where not)
  const auto rows_of = [&](const VecX& lower, const VecX& upper, VecX& d_lower, VecX& d_upper) {
    d_lower = VecX::Constant(lower.size(), none);
    d_upper = VecX::Constant(upper.size(), none);
    for (Eigen::Index l = 0; l < lower.size(); ++l)
      if (std::isfinite(lower[l])) sources.push_back({&d_lower, static_cast<int>(l), -1}), d_lower[l] = 0;
    for (Eigen::Index l = 0; l < upper.size(); ++l)
      if (std::isfinite(upper[l])) sources.push_back({&d_upper, static_cast<int>(l), 1}), d_upper[l] = 0;
  };
  if (p.hand && constraints) rows_of(p.hand->tau_min, p.hand->tau_max, g.tau_min, g.tau_max);
  // With a URDF hand the effort rows move with q: tau_h = J_h(q)' x +
  // tau_ext(q), its derivative in q_k (dJ_h/dq_k)' x + dtau_ext/dq_k.
  const bool with_q = constraints && hand_from_urdf(p);
  MatX tau_h_dq;  // n x n: column k, d tau_h / d q_k at this x (its offset part with the data terms)
  if (with_q) {
    const int n = p.hand->joints();
    g.joint_positions = VecX::Zero(n);
    tau_h_dq = data_terms ? p.hand->tau_ext_dq : MatX::Zero(n, n);
    for (int q = 0; q < n; ++q) tau_h_dq.col(q) += p.hand->jacobian_dq[q].transpose() * x;
  }
  if (p.force_bounds && constraints)
    rows_of(p.force_bounds->lower, p.force_bounds->upper, g.force_lower, g.force_upper);
  // The cones' maps: sigma against each map's derivative at x_i; the slack
  // rows' sigma against their offsets' slopes.
  std::vector<int> piece(k, 0);
  VecX on_tau_h = VecX::Zero(p.hand && constraints ? p.hand->joints() : 0);  // tau_h's multipliers
  for (size_t j = 0; j < f.tags.size(); ++j) {
    const BlockTag& tag = f.tags[j];
    if (tag.kind == BlockTag::limit_row) {
      const Source& src = sources.at(tag.row);
      if (data_terms) (*src.entry)[src.index] += sigma[j][0] * src.slope;
      // (an effort row's slack is tau_h - tau_min or tau_max - tau_h: -slope times tau_h)
      if (src.entry == &g.tau_min || src.entry == &g.tau_max) {
        on_tau_h[src.index] -= sigma[j][0] * src.slope;
        if (with_q) g.joint_positions -= sigma[j][0] * src.slope * tau_h_dq.row(src.index).transpose();
      }
      continue;
    }
    if (tag.kind != BlockTag::cone_piece) continue;
    const int i = tag.contact;
    const Contact& c = p.contacts[i];
    const FrictionCone cone(c);
    const int pj = piece[i]++;
    const auto xi = x.segment(f.offsets[i], c.size());
    MatX d(cone.piece_size(pj), cone.wrench_size());
    cone.piece_map_derivative(pj, false, d);
    g.mu[i] += sigma[j].dot(d * xi);
    if (has_torsion(c.model)) {
      cone.piece_map_derivative(pj, true, d);
      g.mu_torsion[i] += sigma[j].dot(d * xi);
    }
  }
  // (a URDF hand's J_h follows the contacts: the effort rows see them too)
  if (with_q) add_hand_contact_terms(g, p, f.offsets, on_tau_h, x);
  return g;
}

/// A gradient's entries in the geometry and coefficients (positions,
/// normals, mu, mu_torsion, joint positions) times `geometry`, those in the
/// forces' data (wrench, bounds, limits) times `force_data`.
void scale_gradient(GraspGradient& g, double geometry, double force_data) {
  g.position *= geometry;
  g.normal *= geometry;
  g.mu *= geometry;
  g.mu_torsion *= geometry;
  for (VecX* data : {&g.wrench, &g.force_lower, &g.force_upper, &g.tau_min, &g.tau_max}) *data *= force_data;
  g.joint_positions *= geometry;  // (J_h(q) is geometry; tau_ext(q) was divided by s with the forces)
}

/// g - h, entry by entry (the same layout).
GraspGradient difference_of(GraspGradient g, const GraspGradient& h) {
  g.position -= h.position;
  g.normal -= h.normal;
  g.mu -= h.mu;
  g.mu_torsion -= h.mu_torsion;
  g.wrench -= h.wrench;
  g.force_lower -= h.force_lower;
  g.force_upper -= h.force_upper;
  g.tau_min -= h.tau_min;
  g.tau_max -= h.tau_max;
  g.joint_positions -= h.joint_positions;
  return g;
}

/// The gradient of the answer's value at its force x (format:
/// GraspGradient). The value is the optimum of a Lagrangian L = (objective
/// or t) + sign (u' (G x - F) + sum_j s_j' B_j(x)) with u the multipliers of
/// G x = F (moment rows in moment units) and s_j the blocks' duals; its
/// derivative in a datum is L's at the solution: sign (u' (dG x - dF) +
/// sum_j s_j' dB_j x). `sign` is +1 for a margin (max t, the solver's duals
/// of the margin problem) and -1 for an objective minimized. A log-det
/// block's dual is the solver's w B_j^-1, so maxdet objectives take the
/// same sum. `constraints`: whether the value depends on F, the bounds and
/// the limits (not the closure's, whose forces are internal and unbounded).
GraspGradient answer_gradient(const GraspProblem& p, const Formulation& f, const solver::Result& sr, const VecX& x,
                              double sign, bool margin, bool constraints) {
  GraspGradient g = lagrangian_derivative(p, f, f.equilibrium_multipliers(sr.y_eq), sr.s, x, true, constraints);
  scale_gradient(g, sign, sign);
  g.differentiable = value_differentiable(f, sr, margin);
  return g;
}

/// The sensitivity of the force x* (and, with a hand, of tau = J_h' x* +
/// tau_ext) that `o` asks for, into r (GraspResult::force_vjp and
/// force_jacobian). For a cotangent v, d(v'x*)/d datum is the difference
/// of two Lagrangian derivatives (solver/sensitivity.hpp): one with the
/// solution's multipliers (u, s) at the adjoint's direction lambda_x, less
/// one with the adjoint's (lambda_eq, sigma) at x*. Plain form only (no
/// basis): the formulation's variables are x in units `f.unit`.
void answer_sensitivity(GraspResult& r, const GraspProblem& p, const Formulation& f, const solver::Result& sr,
                        const VecX& x, bool margin, bool constraints, const AnalysisOptions& o) {
  if (!o.force_cotangent && !o.tau_cotangent && !o.force_jacobian) return;
  const int m = f.m;
  solver::detail::SolutionAdjoint adjoint;
  const bool differentiable =
      r.gradient && r.gradient->differentiable && adjoint.factor(f.problem, sr, margin, f.unit, 1e-6);
  const VecX u = f.equilibrium_multipliers(sr.y_eq);
  // (NaN throughout where x* has no derivative: the layout stays)
  const auto derivative_of = [&](const VecX& v_x) {
    VecX v = VecX::Zero(f.problem.num_variables);
    v.head(m) = v_x;
    solver::detail::SolutionAdjoint::Multipliers lambda;
    if (differentiable && adjoint.solve(v, lambda)) {
      const VecX direction = lambda.x.head(m);
      GraspGradient g = difference_of(
          lagrangian_derivative(p, f, u, sr.s, direction, false, constraints),
          lagrangian_derivative(p, f, f.equilibrium_multipliers(lambda.equality), lambda.sigma, x, true, constraints));
      g.differentiable = true;
      return g;
    }
    GraspGradient g = lagrangian_derivative(p, f, u, sr.s, x, true, constraints);
    scale_gradient(g, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());
    g.differentiable = false;
    return g;
  };
  // A URDF hand's tau = J_h(q, contacts)' x* + tau_ext(q) also moves with
  // q and the contacts themselves, not only through x*: w'tau's derivative
  // in q_k gains w' ((dJ_h/dq_k)' x* + dtau_ext/dq_k), and its derivatives
  // in the contacts' positions and normals J_h's own (closure's rows too,
  // whose x* no limit sees).
  const auto with_tau_explicit = [&](GraspGradient& g, const VecX& w) {
    if (!g.differentiable || !hand_from_urdf(p)) return;
    const int n = p.hand->joints();
    if (g.joint_positions.size() == 0) g.joint_positions = VecX::Zero(n);
    for (int k = 0; k < n; ++k)
      g.joint_positions[k] += w.dot(p.hand->jacobian_dq[k].transpose() * x + p.hand->tau_ext_dq.col(k));
    add_hand_contact_terms(g, p, f.offsets, w, x);
  };
  if (o.force_cotangent || o.tau_cotangent) {
    VecX v = VecX::Zero(m);
    if (o.force_cotangent) v += *o.force_cotangent;
    if (o.tau_cotangent) v += p.hand->jacobian * *o.tau_cotangent;
    r.force_vjp = derivative_of(v);
    if (o.tau_cotangent) with_tau_explicit(*r.force_vjp, *o.tau_cotangent);
  }
  if (o.force_jacobian) {
    r.force_jacobian.clear();
    for (int i = 0; i < m; ++i) r.force_jacobian.push_back(derivative_of(VecX::Unit(m, i)));
    r.tau_jacobian.clear();
    for (int l = 0; p.hand && l < p.hand->joints(); ++l) {
      r.tau_jacobian.push_back(derivative_of(p.hand->jacobian.col(l)));
      with_tau_explicit(r.tau_jacobian.back(), VecX::Unit(p.hand->joints(), l));
    }
  }
}

/// The value's gradient and the force's sensitivity that `o` asks for, into r.
void answer_gradients(GraspResult& r, const GraspProblem& p, const Formulation& f, const solver::Result& sr,
                      const VecX& x, double sign, bool margin, bool constraints, const AnalysisOptions& o) {
  r.gradient = answer_gradient(p, f, sr, x, sign, margin, constraints);
  answer_sensitivity(r, p, f, sr, x, margin, constraints, o);
}
}  // namespace

static GraspResult closure_as_given(const GraspProblem& p, const AnalysisOptions& o, SolverWorkspace* ws) {
  // (a workspace of its own only where the caller keeps none)
  std::optional<SolverWorkspace> own;
  SolverWorkspace& w = ws ? *ws : own.emplace();
  Formulation& f = w.formulation;
  formulate(p, Mode::closure, std::nullopt, f);
  GraspResult r;
  r.analysis = Analysis::closure;
  const detail::GraspMapRank& ga = f.grasp;
  r.rank = ga.rank();
  const solver::Result& sr = solve_formulation(p, f, o, true, r, w);
  const VecX zero = VecX::Zero(6);  // internal forces: F = 0
  const VecX x = f.force(sr.y);
  bool internal_exists = false;
  // (A margin below zero is attained outside the cones: what x must show is
  // equilibrium and that margin.)
  const ForceCheck at_x = check_force(p, f, x, zero);
  const auto attains_margin = [&] {
    const double rel = witness_tolerance(p, sr.info.status);
    const double tol = check_tolerance(p, f, x, rel);
    // (the cone rows' residuals are relative to the margin's own size too)
    return (p.internal_basis || at_x.residual <= tol) &&
           std::abs(at_x.margin() - sr.info.margin) <= tol + 10 * rel * std::abs(sr.info.margin);
  };
  if (solved(sr.info.status) && attains_margin()) {
    // (the margin x attains, not the solver's figure for it: they differ
    // within the solve's tolerance)
    r.margin = at_x.margin();
    set_force(r, p, f, x, zero);
    internal_exists = *r.margin > strict_margin(p);
    // A "yes" is x's to show; a "no" the dual bound's to prove (the solve's
    // margin plus its certified gap, at most the threshold). Between them,
    // within the solve's accuracy of the threshold, there is no verdict.
    if (!internal_exists && sr.info.margin + certified_gap(sr.info) > strict_margin(p)) {
      r.status = solver::Status::numerical_error;
      r.margin.reset();
      clear_force(r);
    } else if (o.gradient) {
      answer_gradients(r, p, f, sr, x, 1, true, false, o);
    }
  } else if (solved(sr.info.status)) {
    r.status = solver::Status::numerical_error;  // an x that does not check out: no margin
  } else if (sr.info.status == solver::Status::unbounded) {
    const VecX ray = force_direction(f, sr.ray);
    if (is_witness(p, f, x, zero, true) && is_ray(p, f, ray)) {
      set_force(r, p, f, x, zero);  // margin null; the witness is strictly internal
      r.ray = ray;
      internal_exists = true;
    } else {
      r.status = solver::Status::numerical_error;  // a witness or ray that does not check out
    }
  }
  // (infeasible: no internal force has sum n_i = 1; failed solves: nothing
  // computed. Both leave margin and x null.)
  // A verdict where the solve reached one; rank < 6 decides by itself.
  const bool decided = solved(r.status) || sr.info.status == solver::Status::infeasible || internal_exists;
  if (decided) r.feasible = internal_exists;
  if (ga.rank() < 6) {
    r.force_closure = false;
  } else if (decided) {
    r.force_closure = internal_exists;
  }
  if (r.force_closure == false) {
    Certificate c;
    if (ga.rank() < 6) {
      c.wrench = Vec6(ga.range_complement().col(0));
    } else if (!p.internal_basis && (solved(r.status) || sr.info.status == solver::Status::infeasible)) {
      // From the dual: for every admissible cone force x, u' G x <= 0, so the
      // wrench u is out of reach. Inconsistent equality rows (no internal
      // force with sum n = 1 at all) leave their multipliers in the
      // certificate.
      const VecX y_eq =
          f.equilibrium_multipliers(sr.info.status == solver::Status::infeasible ? sr.certificate.y_eq : sr.y_eq);
      Vec6 u = y_eq.head(6);
      if (u.norm() > 0) c.wrench = Vec6(u.normalized());
    }
    if (!c.wrench && !f.identity) {
      // Every admissible force is x = V z (an internal basis, or an
      // admissible one whose equilibrium rows vanish: a basis in Null(G)); a
      // unit wrench orthogonal to G V, where G V is short of rank 6, is out
      // of reach of all of them.
      const MatX GV = f.G * f.V;
      Eigen::JacobiSVD<MatX> svd(GV, Eigen::ComputeFullU);
      const VecX& sv = svd.singularValues();
      const double largest = sv.size() ? sv[0] : 0.0;
      const bool short_of_6 = sv.size() < 6 || !(sv[5] > kRankTolerance * std::max(largest, 1e-300)) ||
                              largest <= 64 * std::numeric_limits<double>::epsilon() * f.G.cwiseAbs().maxCoeff() *
                                             (1 + f.V.cwiseAbs().maxCoeff());
      if (short_of_6) c.wrench = Vec6(svd.matrixU().col(5));
    }
    if (c.wrench) r.certificate = c;
  }
  return r;
}

/// A margin solve's answer, raised to the zero force's where that is
/// better: under a zero wrench within the bounds and limits, x = 0 has
/// margin 0 (it sits at every cone's apex), so the optimum is >= 0. A
/// barrier method's Phase I that creeps up to a margin of 0 from below
/// would otherwise give a "no" it cannot certify. The gap stays a bound:
/// the solve's dual bound minus 0.
struct MarginAnswer {
  VecX x;
  double margin;  // the margin x attains
  double gap;     // bounds the distance from `margin` to the optimum
  double bound;   // a proven upper bound on the optimum: the solve's margin plus its certified gap
  bool zero_force = false;  // raised to x = 0's margin (not the solve's point)
};
static MarginAnswer margin_answer(const GraspProblem& p, const Formulation& f, const solver::Result& sr) {
  const double solved_margin = sr.info.margin, gap = certified_gap(sr.info);
  MarginAnswer a{f.force(sr.y), solved_margin, gap, solved_margin + gap};
  // The margin that x attains (the smallest lambda_min and slack at x), not
  // the solver's figure for it: they differ within the solve's tolerance
  // (optimal_inaccurate's is wide), and the gap grows by that difference.
  // A "no" is the bound's to prove, not x's margin's.
  const double at_x = check_force(p, f, a.x, p.wrench).margin();
  if (std::isfinite(at_x)) {
    a.margin = at_x;
    a.gap = gap + std::abs(at_x - solved_margin);
  }
  if (a.margin >= 0 || !p.wrench.isZero(0)) return a;
  const VecX zero = VecX::Zero(a.x.size());
  if (!is_witness(p, f, zero, p.wrench, false)) return a;
  a.gap = std::max(a.bound, 0.0) + 8 * std::numeric_limits<double>::epsilon();
  a.margin = 0;
  a.x = zero;
  a.zero_force = true;
  return a;
}

/// An optimum's answer at the solve's point, for optimize and a sequence's
/// steps alike: under max_margin x is the closest force, a "no" (with its
/// certificate) where the dual bound proves it; any other answer stands only
/// where x checks out (else it is withdrawn). Returns the force it is at.
static VecX answer_optimum(GraspResult& r, const GraspProblem& p, const Formulation& f, const solver::Result& sr,
                           const Objective& obj, const AnalysisOptions* gradient = nullptr) {
  const bool margin_only = obj.type == ObjectiveType::max_margin;
  const bool maxdet = obj.type == ObjectiveType::maxdet_cones || obj.type == ObjectiveType::maxdet_all;
  const double tol = feasibility_tolerance(p);
  const MarginAnswer a =
      margin_only ? margin_answer(p, f, sr) : MarginAnswer{f.force(sr.y), 0, certified_gap(sr.info), 0};
  set_force(r, p, f, a.x, p.wrench);
  if (margin_only) {
    r.margin = a.margin;
    if (a.bound < -tol && a.margin < -tol) {
      r.status = solver::Status::infeasible;
      answer_no(r, f, sr, static_cast<int>(p.contacts.size()));
      return a.x;
    }
  }
  r.feasible = true;
  r.objective = objective_value(p, obj, a.x, f);
  r.duality_gap = a.gap;
  if (!is_witness(p, f, a.x, p.wrench, maxdet, witness_tolerance(p, sr.info.status))) {
    withdraw(r);
  } else if (gradient && !a.zero_force) {
    // (max_margin's objective is minus the margin of its margin problem)
    answer_gradients(r, p, f, sr, a.x, -1, margin_only, true, *gradient);
  }
  return a.x;
}

static GraspResult feasibility_as_given(const GraspProblem& p, const AnalysisOptions& o, SolverWorkspace* ws) {
  // (a workspace of its own only where the caller keeps none)
  std::optional<SolverWorkspace> own;
  SolverWorkspace& w = ws ? *ws : own.emplace();
  Formulation& f = w.formulation;
  formulate(p, Mode::constraints, std::nullopt, f);
  GraspResult r;
  r.analysis = Analysis::feasibility;
  r.rank = f.grasp.rank();
  const solver::Result& sr = solve_formulation(p, f, o, true, r, w);
  const double tol = feasibility_tolerance(p);
  const VecX x = f.force(sr.y);
  switch (sr.info.status) {
    case solver::Status::unbounded:
      take_unbounded(r, p, f, sr, x, true);
      break;
    case solver::Status::optimal:
    case solver::Status::optimal_inaccurate: {
      const MarginAnswer a = margin_answer(p, f, sr);
      r.margin = a.margin;
      r.duality_gap = a.gap;
      set_force(r, p, f, a.x, p.wrench);
      if (a.bound < -tol && a.margin < -tol) {  // proven: no force reaches -tol
        r.feasible = false;
        r.status = solver::Status::infeasible;
      } else if (is_witness(p, f, a.x, p.wrench, false, witness_tolerance(p, sr.info.status))) {
        r.feasible = true;
      } else {
        withdraw(r);  // neither proven: no verdict
      }
      // (not at the zero force's margin, which the solve's multipliers are not of)
      if (o.gradient && r.margin && !a.zero_force) {
        answer_gradients(r, p, f, sr, a.x, 1, true, true, o);
      }
      break;
    }
    case solver::Status::infeasible:  // A y = b itself inconsistent: no x at all
      r.feasible = false;
      break;
    default:
      // Not solved: the point found still proves feasibility if it is one
      // (checked here from x, not through the solver); the margin was not
      // computed.
      if (is_witness(p, f, x, p.wrench, false)) {
        r.feasible = true;
        set_force(r, p, f, x, p.wrench);
      }
  }
  if (r.feasible == false && r.status == solver::Status::infeasible)
    answer_no(r, f, sr, static_cast<int>(p.contacts.size()));
  return r;
}

/// Min_normal's and min_max_force's objectives are >= 0 wherever the forces
/// lie in their cones (normal forces are >= 0 there, norms always), so a
/// feasible x of objective v is within v of the optimum. Where v is within
/// the tolerance of 0, that settles a solve that could not end: the optimum
/// at the cones' apex with no interior around it, whose dual optimum is not
/// attained, defeats both methods. Tries the solver's x, and x = 0 where
/// the wrench is zero.
static bool settled_by_zero_bound(GraspResult& r, const GraspProblem& p, const Formulation& f, const Objective& obj,
                                  const VecX& x, const AnalysisOptions& o) {
  if (obj.type != ObjectiveType::min_normal && obj.type != ObjectiveType::min_max_force) return false;
  const double tol = settings_for(p, o).abstol;
  std::vector<VecX> candidates{x};
  if (p.wrench.isZero(0)) candidates.push_back(VecX::Zero(x.size()));
  for (const VecX& candidate : candidates) {
    if (!is_witness(p, f, candidate, p.wrench, false)) continue;
    const double v = objective_value(p, obj, candidate, f);
    if (!(v <= tol)) continue;
    set_force(r, p, f, candidate, p.wrench);
    r.status = solver::Status::optimal;
    r.feasible = true;
    r.objective = v;
    // v - 0, and the rounding of v's own sum (exactly 0 for x = 0)
    double largest_weight = 1;
    for (double w : obj.weights) largest_weight = std::max(largest_weight, w);
    const double size = candidate.size() ? candidate.cwiseAbs().maxCoeff() : 0.0;
    r.duality_gap = std::max(v, 0.0) + 4 * std::numeric_limits<double>::epsilon() *
                                           static_cast<double>(candidate.size()) * size * largest_weight;
    return true;
  }
  return false;
}

/// A maxdet objective whose constraints may have no interior: the
/// feasibility problem, solved by the primal-dual method, decides. No
/// interior makes it "infeasible" (the format), `feasible` still saying
/// whether a non-strict point exists. False where that is not settled.
static bool settled_without_interior(GraspResult& r, const GraspProblem& p, const Formulation& f,
                                     const AnalysisOptions& o) {
  const GraspResult feas = feasibility_as_given(p, o, nullptr);
  r.iterations += feas.iterations;
  r.solve_time_us += feas.solve_time_us;
  const bool decided = solved(feas.status) || feas.status == solver::Status::infeasible;
  if (!decided || (feas.margin && *feas.margin > feasibility_tolerance(p))) return false;
  r.status = solver::Status::infeasible;
  r.feasible = feas.feasible;
  if (feas.feasible == true) {
    set_force(r, p, f, *feas.x, p.wrench);
  } else {
    r.certificate = feas.certificate;
  }
  return true;
}

static GraspResult optimization_as_given(const GraspProblem& p, const std::optional<Objective>& objective_in,
                                         const AnalysisOptions& o, SolverWorkspace* ws) {
  const Objective obj = objective_in ? *objective_in : p.objective_or_default();
  if (obj.weights.size() != p.contacts.size())
    throw ProblemError("objective.weights", "expected " + std::to_string(p.contacts.size()) + " weights, got " +
                                                std::to_string(obj.weights.size()));
  // (a workspace of its own only where the caller keeps none)
  std::optional<SolverWorkspace> own;
  SolverWorkspace& w = ws ? *ws : own.emplace();
  Formulation& f = w.formulation;
  formulate(p, Mode::constraints, obj, f);
  GraspResult r;
  r.analysis = Analysis::optimize;
  r.objective_type = obj.type;
  r.rank = f.grasp.rank();
  const bool maxdet = obj.type == ObjectiveType::maxdet_cones || obj.type == ObjectiveType::maxdet_all;
  std::optional<VecX> start;
  int feasibility_iterations = 0;
  double feasibility_time = 0;
  if (obj.type == ObjectiveType::min_max_force && settings_for(p, o).method == solver::Method::barrier) {
    // The bound s on the force norms is free above, so a Phase I on this
    // problem would chase s upward; the feasibility problem (Remark 4)
    // decides feasibility and gives the strictly feasible start instead.
    // (The primal-dual method needs no start: it solves the problem as is.)
    GraspResult feas = feasibility_as_given(p, o, nullptr);
    if (feas.feasible != true || (feas.margin && !(*feas.margin > 0))) {
      feas.analysis = Analysis::optimize;
      feas.objective_type = obj.type;
      // A feasible problem without interior is beyond the barrier method.
      if (feas.feasible == true) feas.status = solver::Status::numerical_error;
      feas.margin.reset();
      feas.duality_gap.reset();
      // (a "no" keeps its Farkas certificate: it proves the optimization's too)
      if (feas.feasible != true) clear_force(feas);
      return feas;
    }
    start = f.variables_for(*feas.x, 1.1, 1e-6);
    feasibility_iterations = feas.iterations;
    feasibility_time = feas.solve_time_us;
  }
  // The zero wrench held by no force at all: where x = 0 meets the bounds
  // and limits, it is min_normal's and min_max_force's optimum (their
  // objectives are >= 0 on the cones), with no method to run.
  if (p.wrench.isZero(0) && settled_by_zero_bound(r, p, f, obj, VecX::Zero(f.G.cols()), o)) return r;
  const bool margin_only = obj.type == ObjectiveType::max_margin;
  solver::Result kept;
  const solver::Result& sr = maxdet ? solve_maxdet(p, f, o, obj, r, w, kept)
                                    : solve_formulation(p, f, o, margin_only, r, w, start ? &*start : nullptr);
  r.iterations += feasibility_iterations;  // both phases, as the trace shows them
  r.solve_time_us += feasibility_time;
  const VecX x = f.force(sr.y);
  switch (sr.info.status) {
    case solver::Status::optimal:
    case solver::Status::optimal_inaccurate:
    {
      answer_optimum(r, p, f, sr, obj, o.gradient ? &o : nullptr);
      // (a maxdet optimum that does not check out: rounding let the barrier
      // method into constraints with no interior)
      if (maxdet && r.status == solver::Status::numerical_error) settled_without_interior(r, p, f, o);
      break;
    }
    case solver::Status::unbounded:
      // The objective has no lower bound; x (when it checks out) is a
      // feasible force, strictly so for an unbounded margin.
      take_unbounded(r, p, f, sr, x, margin_only);
      break;
    case solver::Status::infeasible:
      answer_no(r, f, sr, static_cast<int>(p.contacts.size()));
      break;
    case solver::Status::no_interior:
      // Feasible perhaps, but with no strictly feasible point. The format (docs/problem-format.md): a
      // maxdet objective then has no solution ("infeasible", `feasible`
      // saying whether a non-strict point exists); a barrier method cannot
      // reach the others' optimum on the boundary.
      r.status = maxdet ? solver::Status::infeasible : solver::Status::numerical_error;
      if (!maxdet && settled_by_zero_bound(r, p, f, obj, x, o)) break;
      if (is_witness(p, f, x, p.wrench, false)) {
        r.feasible = true;
        set_force(r, p, f, x, p.wrench);
      } else if (maxdet && !settled_without_interior(r, p, f, o)) {
        r.status = solver::Status::numerical_error;  // (no verdict: nothing settled it)
      }
      break;
    default:
      // The barrier method's Phase I creeps towards a margin of zero where
      // the constraints have no interior; the feasibility problem settles it.
      if (maxdet && settled_without_interior(r, p, f, o)) break;
      // Not solved: a force that checks out is reported with its objective
      // (but no gap); otherwise nothing.
      if (settled_by_zero_bound(r, p, f, obj, x, o)) break;
      if (is_witness(p, f, x, p.wrench, maxdet)) {
        r.feasible = true;
        set_force(r, p, f, x, p.wrench);
        r.objective = objective_value(p, obj, x, f);
      }
  }
  return r;
}

/// Under `automatic`, an answer that did not check out from x (the analysis
/// withdrew it: numerical_error) or ran out of iterations is tried again by
/// the other method: the barrier method after the primal-dual one, and the
/// primal-dual method alone after a barrier run (the solver's own fallback
/// from a primal-dual run that stopped short to one that claimed more, as
/// a barrier method's answer in equilibrated units that the original
/// units refute). The better of the two stands, with both runs' iterations.
template <typename Analyse>
GraspResult checked_by_second_method(const GraspProblem& p, const AnalysisOptions& o, Analyse analyse,
                                     SolverWorkspace* ws) {
  GraspResult r = analyse(p, o, ws);
  const solver::Settings s = settings_for(p, o);
  const bool failed = r.status == solver::Status::numerical_error || r.status == solver::Status::max_iterations;
  const bool ran = r.method == solver::Method::primal_dual || r.method == solver::Method::barrier;
  // (log-det objectives run the barrier method under either setting: no second method)
  const bool log_det = r.objective_type && (*r.objective_type == ObjectiveType::maxdet_cones ||
                                            *r.objective_type == ObjectiveType::maxdet_all);
  if (!failed || !ran || log_det || s.method != solver::Method::automatic) return r;
  AnalysisOptions other = o;
  other.settings = s;
  other.settings->method =
      r.method == solver::Method::primal_dual ? solver::Method::barrier : solver::Method::primal_dual;
  GraspResult b = analyse(p, other, nullptr);
  b.iterations += r.iterations;
  b.solve_time_us += r.solve_time_us;
  const bool b_failed = b.status == solver::Status::numerical_error || b.status == solver::Status::max_iterations;
  if (!b_failed) return b;
  r.iterations = b.iterations;  // (both runs')
  r.solve_time_us = b.solve_time_us;
  return r;
}

/// The force scale a problem is solved in: its wrench's size (else its
/// bounds'), where that is far from one. The solver's absolute tolerances
/// and its Newton systems then see data of order one however the forces
/// are measured (newtons or kilonewtons, a 1e-8 or a 1e8 load); answers come
/// back in the problem's units.
static double force_scale(const GraspProblem& p) {
  // (moments count as the forces that make them at the grasp's size)
  double L = 0;
  for (const Contact& c : p.contacts) L = std::max(L, c.position.norm());
  double s = p.wrench.head(3).cwiseAbs().maxCoeff();
  if (L > 0) s = std::max(s, p.wrench.tail(3).cwiseAbs().maxCoeff() / L);
  if (!(s > 0) && p.force_bounds) {
    for (const VecX* v : {&p.force_bounds->lower, &p.force_bounds->upper})
      for (Eigen::Index j = 0; j < v->size(); ++j)
        if (std::isfinite((*v)[j])) s = std::max(s, std::abs((*v)[j]));
  }
  return (s > 1e3 || (s > 0 && s < 1e-3)) ? s : 1.0;
}

/// The problem with every force divided by s: x = s x'. Equilibrium, bounds
/// and effort limits are linear in x, so F, bounds and limits are divided
/// by s. A maxdet objective d'n - log det D(x) is s d'n' - log det D'(x') -
/// Q log s (Q: the total size of its log-det blocks), so weights s d keep
/// the optimum at x' = x / s; the linear objectives and margins scale by s.
static GraspProblem in_force_units(const GraspProblem& p, double s) {
  GraspProblem q = p;
  q.wrench /= s;
  if (q.force_bounds) {
    q.force_bounds->lower /= s;
    q.force_bounds->upper /= s;
  }
  if (q.hand) {
    q.hand->tau_min /= s;
    q.hand->tau_max /= s;
    q.hand->tau_ext /= s;
    q.hand->tau_ext_dq /= s;
  }
  return q;
}

/// A result found in force units of s, back in the problem's.
static GraspResult from_force_units(GraspResult r, const GraspProblem& p, double s, bool maxdet, double log_det_size) {
  if (r.x) {
    const VecX x = *r.x * s;
    const MatX G = grasp_map(p.contacts);
    r.x = x;
    r.equilibrium_residual = (G * x - p.wrench).cwiseAbs().maxCoeff();
    r.contacts = contact_forces(p.contacts, x);
    if (p.hand) r.tau = p.hand->joint_efforts(x);
  }
  if (r.feasible == true && r.x) {
    // A "yes" is checked again in the problem's own units: the scaled
    // problem's rounding (1 + ...) is s newtons here, which would pass an x
    // outside its cones where s is far from the forces' size.
    const Formulation f = formulate(p, Mode::constraints, std::nullopt);
    // (witness_tolerance is 1e-9 for an unsolved status; strictly inside only
    // for a solved maxdet optimum, as the answer was checked in scaled units)
    if (!is_witness(p, f, *r.x, p.wrench, maxdet && solved(r.status), witness_tolerance(p, r.status))) {
      withdraw(r);
      return r;
    }
  }
  if (r.margin) *r.margin *= s;
  if (r.objective) *r.objective = maxdet ? *r.objective - log_det_size * std::log(s) : *r.objective * s;
  if (r.duality_gap && !maxdet) *r.duality_gap *= s;
  if (r.certificate) r.certificate->value *= s;
  if (r.gradient) {
    // The value is kappa times the scaled problem's (plus a constant): its
    // derivatives in the geometry and the coefficients kappa times theirs,
    // in the forces' data (F, bounds, limits, all divided by s) kappa / s.
    const double kappa = maxdet ? 1.0 : s;
    scale_gradient(*r.gradient, kappa, kappa / s);
  }
  // x* is s times the scaled problem's: so are its derivatives in the
  // geometry; in the forces' data, divided by s, they are the scaled ones.
  if (r.force_vjp) scale_gradient(*r.force_vjp, s, 1);
  for (auto* rows : {&r.force_jacobian, &r.tau_jacobian})
    for (GraspGradient& g : *rows) scale_gradient(g, s, 1);
  return r;
}

/// Options whose trace reports in the problem's units.
static AnalysisOptions traced_in_units(const AnalysisOptions& o, double s, bool maxdet, double log_det_size) {
  AnalysisOptions scaled = o;
  if (o.trace)
    scaled.trace = [trace = o.trace, s, maxdet, log_det_size](const TraceRow& row) {
      const VecX x = row.x * s;
      const bool phase1_or_linear = row.phase1 || !maxdet;
      trace(TraceRow{row.iteration, row.phase1, x,
                     phase1_or_linear ? row.objective * s : row.objective - log_det_size * std::log(s),
                     phase1_or_linear ? row.gap * s : row.gap});
    };
  return scaled;
}

/// The options an analysis runs under: where a gradient is asked, the
/// problem checked for one and the solve tightened. A gradient is as exact
/// as the multipliers: at the default 1e-9 a few 1e-6 relative, so the solve
/// runs to 1e-13 (or the caller's tighter tolerances).
static AnalysisOptions options_for_gradient(const GraspProblem& p, const AnalysisOptions& o) {
  const bool sensitivity = o.force_cotangent || o.tau_cotangent || o.force_jacobian;
  if (!o.gradient && !sensitivity) return o;
  if (sensitivity) {
    if (p.admissible_basis)
      throw ProblemError("admissible_basis", "no force sensitivity with an admissible_basis: x* is given in the contacts' own components only");
    const Eigen::Index m = grasp_map(p.contacts).cols();
    if (o.force_cotangent && o.force_cotangent->size() != m)
      throw ProblemError("force_cotangent", "expected " + std::to_string(m) + " numbers (one per force component), got " +
                                                std::to_string(o.force_cotangent->size()));
    if (o.tau_cotangent && (!p.hand || o.tau_cotangent->size() != p.hand->joints()))
      throw ProblemError("tau_cotangent", p.hand ? "expected " + std::to_string(p.hand->joints()) +
                                                       " numbers (one per joint), got " +
                                                       std::to_string(o.tau_cotangent->size())
                                                 : std::string("a cotangent of tau needs a hand"));
    for (const auto* v : {&o.force_cotangent, &o.tau_cotangent})
      if (*v && !(*v)->allFinite())
        throw ProblemError(v == &o.force_cotangent ? "force_cotangent" : "tau_cotangent", "must be finite numbers");
  }
  if (p.linearize > 0)
    throw ProblemError("linearize", "no gradient with linearized cones: a pyramid's value depends on the tangent frames");
  if (p.internal_basis)
    throw ProblemError("internal_basis", "no gradient with an internal_basis: it is data apart from the contacts");
  AnalysisOptions exact = o;
  exact.gradient = true;  // (a sensitivity comes with the value's gradient)
  solver::Settings s = settings_for(p, o);
  s.abstol = std::min(s.abstol, kGradientTolerance);
  s.reltol = std::min(s.reltol, kGradientTolerance);
  exact.settings = s;
  return exact;
}

static GraspResult feasibility_in(const GraspProblem& p, const AnalysisOptions& o_in, SolverWorkspace* ws) {
  const AnalysisOptions o = options_for_gradient(p, o_in);
  const double s = force_scale(p);
  if (s == 1.0) return checked_by_second_method(p, o, feasibility_as_given, ws);
  return from_force_units(
      checked_by_second_method(in_force_units(p, s), traced_in_units(o, s, false, 0), feasibility_as_given, ws), p, s,
      false, 0);
}

/// An objective in force units of size s (in_force_units): maxdet weights
/// times s, so that the optimum stays at x / s; `log_det_size`, the total
/// size of its log-det blocks, is what the objective's value shifts by
/// (times log s) on the way back.
struct ObjectiveInUnits {
  Objective objective;
  bool maxdet = false;
  double log_det_size = 0;
};
static ObjectiveInUnits objective_in_units(const GraspProblem& p, const Objective& obj, double s) {
  ObjectiveInUnits u{obj};
  u.maxdet = obj.type == ObjectiveType::maxdet_cones || obj.type == ObjectiveType::maxdet_all;
  if (!u.maxdet) return u;
  for (double& d : u.objective.weights) d *= s;
  for (const Contact& c : p.contacts)
    u.log_det_size += p.linearize > 0 ? static_cast<double>(linearized_cone(c, p.linearize).rows()) : lmi_block_size(c.model);
  if (obj.type == ObjectiveType::maxdet_all) u.log_det_size += p.slacks().size();
  return u;
}

static GraspResult optimization_in(const GraspProblem& p, const std::optional<Objective>& objective_in,
                                   const AnalysisOptions& o_in, SolverWorkspace* ws) {
  const AnalysisOptions o = options_for_gradient(p, o_in);
  const auto optimize_as_given = [&objective_in](const GraspProblem& q, const AnalysisOptions& oq,
                                                 SolverWorkspace* wq) {
    return optimization_as_given(q, objective_in, oq, wq);
  };
  const double s = force_scale(p);
  if (s == 1.0) return checked_by_second_method(p, o, optimize_as_given, ws);
  const ObjectiveInUnits u = objective_in_units(p, objective_in ? *objective_in : p.objective_or_default(), s);
  GraspResult r = checked_by_second_method(
      in_force_units(p, s), traced_in_units(o, s, u.maxdet, u.log_det_size),
      [&u](const GraspProblem& q, const AnalysisOptions& oq, SolverWorkspace* wq) {
        return optimization_as_given(q, u.objective, oq, wq);
      },
      ws);
  return from_force_units(std::move(r), p, s, u.maxdet, u.log_det_size);
}

static GraspResult closure_in(const GraspProblem& p, const AnalysisOptions& o, SolverWorkspace* ws) {
  return checked_by_second_method(p, options_for_gradient(p, o), closure_as_given, ws);
}

namespace {
// The one-shot calls keep a workspace per thread for grasps of up to this
// many contacts: a planner scoring one hand's candidates through
// force_closure and the like then pays a setup once, as through a
// GraspSolver. Larger grasps, whose setup is a small part of the call, do
// not hold their storage after it.
constexpr size_t kKeptContacts = 64;

/// A gradient is its value's: none where the value (the margin; optimize's
/// objective) was not found, whichever path the answer took.
GraspResult only_a_values_gradient(GraspResult r) {
  const bool valued = r.analysis == Analysis::optimize ? r.objective.has_value() : r.margin.has_value();
  if (!valued) {
    r.gradient.reset();
    r.force_vjp.reset();
    r.force_jacobian.clear();
    r.tau_jacobian.clear();
  }
  return r;
}

struct ThreadWorkspace {
  SolverWorkspace workspace;
  bool in_use = false;
};
thread_local ThreadWorkspace thread_workspace;

/// Runs analysis(ws) on this thread's workspace, or on none (a workspace of
/// the call's own) where the grasp is large or the workspace is in use: a
/// trace callback that analyses another grasp must not write over the solve
/// that calls it.
template <typename Analysis_>
GraspResult on_thread_workspace(const GraspProblem& p, Analysis_&& analysis) {
  ThreadWorkspace& t = thread_workspace;
  if (t.in_use || p.contacts.size() > kKeptContacts) return only_a_values_gradient(analysis(nullptr));
  t.in_use = true;
  struct Release {
    ThreadWorkspace& t;
    ~Release() { t.in_use = false; }
  } release{t};
  return only_a_values_gradient(analysis(&t.workspace));
}
}  // namespace

GraspResult force_feasibility(const GraspProblem& p, const AnalysisOptions& o) {
  return on_thread_workspace(p, [&](SolverWorkspace* ws) { return feasibility_in(p, o, ws); });
}

GraspResult force_optimization(const GraspProblem& p, const std::optional<Objective>& objective_in,
                               const AnalysisOptions& o) {
  return on_thread_workspace(p, [&](SolverWorkspace* ws) { return optimization_in(p, objective_in, o, ws); });
}

GraspResult force_closure(const GraspProblem& p, const AnalysisOptions& o) {
  return on_thread_workspace(p, [&](SolverWorkspace* ws) { return closure_in(p, o, ws); });
}

// ---------------------------------------------------------------------------
struct GraspSolver::Impl {
  Analysis analysis;
  std::optional<Objective> objective;
  AnalysisOptions options;
  SolverWorkspace workspace;
  GraspResult result;
};

GraspSolver::GraspSolver(Analysis analysis, std::optional<Objective> objective, AnalysisOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->analysis = analysis;
  impl_->objective = std::move(objective);
  impl_->options = std::move(options);
}
GraspSolver::~GraspSolver() = default;
GraspSolver::GraspSolver(GraspSolver&&) noexcept = default;
GraspSolver& GraspSolver::operator=(GraspSolver&&) noexcept = default;

const GraspResult& GraspSolver::solve(const GraspProblem& problem) {
  Impl& s = *impl_;
  switch (s.analysis) {
    case Analysis::closure: s.result = closure_in(problem, s.options, &s.workspace); break;
    case Analysis::feasibility: s.result = feasibility_in(problem, s.options, &s.workspace); break;
    case Analysis::optimize: s.result = optimization_in(problem, s.objective, s.options, &s.workspace); break;
  }
  s.result = only_a_values_gradient(std::move(s.result));
  return s.result;
}

int GraspSolver::setups() const { return impl_->workspace.sv.setups(); }

ConicForm conic_form(const GraspProblem& p, Analysis analysis, const std::optional<Objective>& objective) {
  const std::optional<Objective> obj =
      analysis == Analysis::optimize ? std::optional<Objective>(objective ? *objective : p.objective_or_default())
                                     : std::nullopt;
  Formulation f = formulate(p, analysis == Analysis::closure ? Mode::closure : Mode::constraints, obj);
  ConicForm c;
  c.problem = std::move(f.problem);
  c.margin_only = analysis != Analysis::optimize || obj->type == ObjectiveType::max_margin;
  c.identity = f.identity;
  c.unit = f.unit;
  c.x0 = f.x0;
  c.V = f.V;
  c.m = f.m;
  return c;
}

// ---------------------------------------------------------------------------
struct GraspSequence::Impl {
  AnalysisOptions options;
  /// Every step solved in force units of the first's size (in_force_units),
  /// as a single call would solve it, and answered back in the problem's;
  /// units.objective is the objective in those units.
  double scale = 1;
  ObjectiveInUnits units;
  Formulation f, next;  // the last step's and the one being formed (swapped)
  solver::Solver solver;
  solver::Result ramped;  // a cold maxdet step's, where its cost is ramped
  GraspResult result;
  VecX last_x;
  bool have_last = false;
};

GraspSequence::GraspSequence(const GraspProblem& first, const Objective& objective, const AnalysisOptions& options)
    : impl_(new Impl) {
  impl_->scale = force_scale(first);
  impl_->units = objective_in_units(first, objective, impl_->scale);
  impl_->options = impl_->scale == 1.0 ? options
                                        : traced_in_units(options, impl_->scale, impl_->units.maxdet,
                                                          impl_->units.log_det_size);
  impl_->f = formulate(impl_->scale == 1.0 ? first : in_force_units(first, impl_->scale), Mode::constraints,
                       impl_->units.objective);
  solver::Settings s = settings_for(first, options);
  s.margin_only = objective.type == ObjectiveType::max_margin;
  s.warm_start = true;  // (each step starts from the last answer)
  impl_->solver.setup(impl_->f.problem, s);
  attach_trace(impl_->solver, impl_->f, impl_->options);
}
GraspSequence::~GraspSequence() { delete impl_; }
GraspSequence::GraspSequence(GraspSequence&& o) noexcept : impl_(o.impl_) { o.impl_ = nullptr; }
GraspSequence& GraspSequence::operator=(GraspSequence&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}

const GraspResult& GraspSequence::solve(const GraspProblem& p) { return detail::SequenceAccess::solve(*this, p, nullptr); }

const GraspResult& detail::SequenceAccess::solve(GraspSequence& sequence, const GraspProblem& p_given,
                                                 const GraspMapRank* analysed) {
  GraspSequence::Impl& s = *sequence.impl_;
  const Objective& objective = s.units.objective;
  std::optional<GraspProblem> in_units;  // (only where the forces are far from 1)
  if (s.scale != 1.0) in_units = in_force_units(p_given, s.scale);
  const GraspProblem& p = in_units ? *in_units : p_given;
  Formulation& next = s.next;
  formulate(p, Mode::constraints, objective, next, analysed);
  try {
    s.solver.update_data(next.problem);
  } catch (const std::invalid_argument&) {
    throw ProblemError("", "GraspSequence: the problem's shape changed; start a new sequence");
  }
  std::swap(s.f, s.next);
  const solver::Result* sr;
  const double theta = s.units.maxdet ? maxdet_ramp_start(p, objective) : 1.0;
  // A cold start as a single call makes it: a maxdet cost ramped up.
  const auto cold = [&]() -> const solver::Result& {
    if (theta == 1.0) return s.solver.solve();
    ramp_maxdet_cost(s.solver, s.f, theta, s.ramped);
    return s.ramped;
  };
  int warm_iterations = 0;
  double warm_time = 0;
  // (a maxdet cost that needs the ramp from cold is ramped at every step:
  // the last answer is outside the next step's cones or equilibrium, and
  // Phase I's early stop leaves the main problem far out on the cost's
  // slope, where damped Newton steps gain a constant each: on the paper's
  // ball at 1e5 times its load, from 24,600 to 13,300 of an optimum near
  // 9,400 in 500 iterations, where the ramp from cold takes about 120)
  if (s.have_last && theta == 1.0) {
    const VecX y0 = s.f.variables_for(s.last_x, 1.01, 1e-9);
    sr = &s.solver.solve(y0);
    // (a warm start that does not reach an answer: the step again from cold)
    if (!solved(sr->info.status) && sr->info.status != solver::Status::infeasible &&
        sr->info.status != solver::Status::unbounded) {
      warm_iterations = sr->info.iterations;
      warm_time = sr->info.solve_time_us;
      sr = &cold();
    }
  } else {
    sr = &cold();
  }
  GraspResult& r = s.result;
  r = GraspResult{};
  r.analysis = Analysis::optimize;
  r.objective_type = objective.type;
  r.rank = s.f.grasp.rank();
  fill_stats(r, *sr);
  r.iterations += warm_iterations;
  r.solve_time_us += warm_time;
  const VecX x = s.f.force(sr->y);
  // (as a single optimization answers)
  if (solved(sr->info.status)) {
    s.last_x = answer_optimum(r, p, s.f, *sr, objective);
    s.have_last = true;
  } else if (sr->info.status == solver::Status::unbounded) {
    take_unbounded(r, p, s.f, *sr, x, objective.type == ObjectiveType::max_margin);  // (no objective: -inf)
  } else if (sr->info.status == solver::Status::infeasible) {
    answer_no(r, s.f, *sr, static_cast<int>(p.contacts.size()));
  } else if (is_witness(p, s.f, x, p.wrench, false)) {
    set_force(r, p, s.f, x, p.wrench);
    r.feasible = true;
    r.objective = objective_value(p, objective, x, s.f);
  }
  if (in_units) r = from_force_units(std::move(r), p_given, s.scale, s.units.maxdet, s.units.log_det_size);
  return r;
}

}  // namespace grasplmi
