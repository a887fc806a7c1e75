#include "grasplmi/solver/solver.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "../condition_bound.hpp"
#include "../householder.hpp"
#include "equilibration.hpp"
#include "methods/barrier.hpp"
#include "methods/primal_dual.hpp"

namespace grasplmi::solver {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Data whose Ruiz scales spread over more than kScaledFirst is solved in
// equilibrated units from the start: its relative residuals, dominated by
// the largest entries, would pass answers that are wrong in the smallest
// (a column scaled by 1e-6 against one by 1e6). A solve that stops short
// tries equilibrated units where they differ from the given ones by more
// than kScaledFallback. Between the two, the given units stand: grasp
// problems, already in the analyses' units, spread up to about 1e5, and
// their answers are checked from x.
constexpr double kScaledFirst = 1e6;
// Singular values of A below this times the largest count as zero: those
// rows are dependent.
constexpr double kEqualityRankTolerance = 1e-12;
constexpr double kScaledFallback = 10;
// When rounding stops a solve short of its tolerance, a certified point
// whose relative gap is within this still counts as solved (its true gap is
// reported).
using Clock = std::chrono::steady_clock;
double micros_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}
}  // namespace

std::string_view to_string(Status status) {
  switch (status) {
    case Status::optimal: return "optimal";
    case Status::optimal_inaccurate: return "optimal_inaccurate";
    case Status::infeasible: return "infeasible";
    case Status::unbounded: return "unbounded";
    case Status::max_iterations: return "max_iterations";
    case Status::numerical_error: return "numerical_error";
    case Status::no_interior: return "no_interior";
    case Status::not_solved: return "not_solved";
  }
  return "unknown";
}

std::string_view to_string(Method method) {
  switch (method) {
    case Method::automatic: return "automatic";
    case Method::primal_dual: return "primal_dual";
    case Method::barrier: return "barrier";
  }
  return "unknown";
}

std::string_view to_string(LinearSolver linear_solver) {
  switch (linear_solver) {
    case LinearSolver::automatic: return "automatic";
    case LinearSolver::dense: return "dense";
    case LinearSolver::grouped: return "grouped";
    case LinearSolver::block_elimination: return "block_elimination";
  }
  return "unknown";
}

void Settings::validate() const {
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("solver settings: " + field + " " + what);
  };
  if (!(abstol >= 0) || !std::isfinite(abstol)) bad("abstol", "must be a finite number >= 0");
  if (!(reltol >= 0) || !std::isfinite(reltol)) bad("reltol", "must be a finite number >= 0");
  if (abstol == 0 && reltol == 0) bad("abstol/reltol", "cannot both be 0");
  if (!(feastol > 0) || !(feastol < 1)) bad("feastol", "must be a number in (0, 1)");
  if (max_iterations < 1) bad("max_iterations", "must be >= 1");
  if (!(reduced_tol > 0) || !(reduced_tol < 1)) bad("reduced_tol", "must be a number in (0, 1)");
  if (!(mu_factor > 1) || !std::isfinite(mu_factor)) bad("mu_factor", "must be > 1");
  if (!(kkt_proximal > 0) || !(kkt_proximal < 1e-4)) bad("kkt_proximal", "must be a number in (0, 1e-4)");
  if (!(kkt_refine_tolerance > 0) || !(kkt_refine_tolerance < 1)) bad("kkt_refine_tolerance", "must be a number in (0, 1)");
  if (kkt_refine_passes < 0) bad("kkt_refine_passes", "must be >= 0");
}

struct Solver::Impl {
  /// One problem the methods solve (the main one, or Phase I's, augmented
  /// by t): its standard form, and the block elimination with the barrier
  /// method's Newton steps on it, built where a method will use them (the
  /// groups' rank checks cost more than a small grasp's whole solve).
  struct Instance {
    detail::StandardForm form;
    detail::SchurElimination elimination;
    detail::BarrierNewton newton;
    bool eliminated = false;
    void prepare_elimination() {
      elimination.setup(form);
      newton.setup(form, elimination);
      eliminated = true;
    }
  };

  Problem problem;
  Settings settings;
  Result result;
  Callback callback;
  Instance main, phase1;
  bool phase1_formed = false;  // Phase I's form follows the main one's data
  bool instances_built = false;  // for this setup's problem (updates then only write data)
  bool set_up = false;            // a setup went through
  // Which block eliminations build_instances built (the rest come from a
  // fallback to the barrier method after setup).
  bool main_eliminated_at_setup = false, phase1_eliminated_at_setup = false;
  int builds = 0;                 // build_instances' calls
  int setups = 0;                 // setup's (Solver::setups)
  detail::PrimalDual pd_main, pd_phase1;
  bool has_log_det = false;
  // Equality rows reduced to an orthonormal basis of A's row space:
  // A_r = V_r', b_r = S_r^-1 U_r' b; multipliers map back by U_r S_r^-1.
  MatX eq_map;      // me x r
  VecX eq_residual; // component of b outside Range(A)
  bool eq_consistent = true;
  MatX eq_rows;     // A_r (r x p)
  VecX eq_rhs;      // b_r
  MatX eq_null_space;  // Null(A_r)'s orthonormal basis, where eq_has_null_space
  bool eq_has_null_space = false;
  MatX eq_qr, eq_q;  // A' = Q R (householder_qr's storage) and Q's columns
  VecX eq_tau;
  VecX y, y1, ycb, eq_tmp;
  VecX y_start;  // solve(y_start)'s start (apart from ycb, which the callback overwrites)
  detail::BarrierMethod barrier_method;
  // Badly scaled data is solved in equilibrated units by a solver of its
  // own (`equilibrated_first`, decided at setup; updates pass through the
  // same scaling); any other solve that stops short tries them once more.
  detail::Equilibration scaling;
  std::unique_ptr<Solver> scaled;
  bool equilibrated_first = false;
  Problem scaled_problem;  // (updates write into it: no allocation)
  VecX ycb_user;           // an equilibrated iterate or start in the other units
  int p = 0;

  /// The rows reduced through A' = Q R where the bound proves A of full
  /// row rank (as the SVD's count would find it): A = R' Q1', so A_r = Q1',
  /// b_r = R^-T b, multipliers map back by R^-1, and every b is consistent.
  /// False, with nothing written, where it does not. Written into kept
  /// storage: an update of the same problem's data allocates nothing here.
  bool reduce_equality_by_qr() {
    const MatX& A = problem.A;
    const int me = static_cast<int>(A.rows());
    if (me > p || !A.allFinite()) return false;
    eq_qr = A.transpose();
    eq_tau.resize(me);
    grasplmi::detail::householder_qr(eq_qr.data(), p, me, eq_tau.data());
    if (!grasplmi::detail::full_rank_by_bound(eq_qr.topRows(me), kEqualityRankTolerance, eq_map)) return false;
    // Q's leading columns are the reduced rows, its trailing ones Null(A):
    // the whole Q only where the primal-dual method will run on Null(A)
    // (few free directions), Q1 alone otherwise (p may be thousands).
    const bool with_null_space = detail::runs_reduced(settings.linear_solver, p, me);
    eq_q.resize(p, with_null_space ? p : me);
    grasplmi::detail::householder_q(eq_qr.data(), p, me, eq_tau.data(), 0, static_cast<int>(eq_q.cols()), eq_q.data());
    eq_rows = eq_q.leftCols(me).transpose();
    eq_has_null_space = with_null_space;
    if (with_null_space) eq_null_space = eq_q.rightCols(p - me);
    eq_rhs.noalias() = eq_map.transpose() * problem.b;
    eq_residual.setZero(me);
    eq_consistent = true;
    return true;
  }

  void reduce_equality() {
    const MatX& A = problem.A;
    const int me = static_cast<int>(A.rows());
    eq_has_null_space = false;
    if (me == 0) {
      eq_rows.setZero(0, p);
      eq_rhs.setZero(0);
      eq_map.setZero(0, 0);
      eq_residual.setZero(0);
      eq_consistent = true;
    } else if (!reduce_equality_by_qr()) {
      Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const VecX& sv = svd.singularValues();
      int r = 0;
      for (int i = 0; i < sv.size(); ++i)
        if (sv[i] > kEqualityRankTolerance * sv[0] && sv[i] > 0) ++r;
      const MatX U = svd.matrixU().leftCols(r);
      eq_rows = svd.matrixV().leftCols(r).transpose();
      eq_rhs = sv.head(r).cwiseInverse().asDiagonal() * (U.transpose() * problem.b);
      eq_map = U * sv.head(r).cwiseInverse().asDiagonal();
      eq_residual = problem.b - U * (U.transpose() * problem.b);
      eq_consistent = eq_residual.norm() <= 1e-10 * (1 + problem.b.norm());
    }
    const MatX& Ar = eq_rows;
    const VecX& br = eq_rhs;
    const MatX* N = eq_has_null_space ? &eq_null_space : nullptr;
    if (instances_built && main.form.A().rows() == Ar.rows()) {  // (an update of the same problem's data)
      main.form.A() = Ar;
      main.form.b() = br;
      main.form.set_null_space(N);
      if (phase1_formed) {
        phase1.form.A().leftCols(p) = Ar;
        phase1.form.b() = br;
        phase1.form.phase1_null_space(main.form);
      }
    } else {
      build_instances(Ar, br, N);
    }
  }

  /// Whether P differs from the problem set up in its data only.
  bool same_structure(const Problem& P) const {
    if (P.num_variables != p || P.A.rows() != problem.A.rows() || P.A.cols() != problem.A.cols() ||
        P.b.size() != problem.b.size() || P.c.size() != problem.c.size() || P.blocks.size() != problem.blocks.size())
      return false;
    for (size_t j = 0; j < P.blocks.size(); ++j) {
      const Block &x = P.blocks[j], &y = problem.blocks[j];
      if (x.kind != y.kind || x.size != y.size || x.vars != y.vars || x.in_log_det != y.in_log_det ||
          x.weight != y.weight || x.coef.rows() != y.coef.rows() || x.coef.cols() != y.coef.cols() ||
          x.offset.size() != y.offset.size())
        return false;
    }
    return true;
  }

  /// The data of P, a problem of the structure set up, into `problem`.
  void take_data(const Problem& P) {
    problem.c = P.c;
    problem.A = P.A;
    problem.b = P.b;
    for (size_t j = 0; j < P.blocks.size(); ++j) {
      problem.blocks[j].coef = P.blocks[j].coef;
      problem.blocks[j].offset = P.blocks[j].offset;
    }
  }

  /// Block j's data, as they stand in `problem`, into the forms.
  void write_block(int j) {
    const Block& b = problem.blocks[j];
    main.form.block(j).coef = b.coef;
    main.form.block(j).offset = b.offset;
    if (phase1_formed) {
      phase1.form.block(j).coef.leftCols(b.coef.cols()) = b.coef;
      phase1.form.block(j).offset = b.offset;
    }
  }

  void form_phase1() {
    phase1.form.setup_phase1(main.form);
    phase1_formed = true;
  }

  /// Everything the barrier method runs on: at setup where the settings
  /// let it run from there, else on the rare path where a primal-dual solve
  /// falls back to it.
  void prepare_barrier() {
    if (!phase1_formed) form_phase1();
    if (!main.eliminated) main.prepare_elimination();
    if (!phase1.eliminated) phase1.prepare_elimination();
  }

  /// (null_space: Null(Ar)'s orthonormal basis where the reduction has one)
  void build_instances(const MatX& Ar, const VecX& br, const MatX* null_space) {
    has_log_det = false;
    for (const auto& b : problem.blocks) has_log_det = has_log_det || b.in_log_det;
    // What these settings can run (run() below): the barrier method needs
    // both instances whole; otherwise only one instance's primal-dual
    // method runs (Phase I's for a margin, even from a warm start; the main
    // one's otherwise), and Phase I's form waits until a method needs it.
    // The block elimination is built only where a method will use it: its
    // groups' rank checks cost more than a small grasp's whole solve. A
    // warm start under `automatic` runs the barrier method, so it is built
    // for one unless Settings::warm_start says none will come.
    const bool warm_barrier = settings.method == Method::automatic && settings.warm_start;
    const bool barrier_may_run = settings.method == Method::barrier ||
                                 (!settings.margin_only && (has_log_det || warm_barrier));
    const bool main_pd = !settings.margin_only && !has_log_det && settings.method != Method::barrier;
    const bool phase1_pd = settings.margin_only && settings.method != Method::barrier;
    main.form.setup(p, problem.c, Ar, br, problem.blocks);
    main.form.set_null_space(null_space);
    instances_built = true;
    ++builds;
    phase1_formed = main.eliminated = phase1.eliminated = false;
    if (barrier_may_run) {
      prepare_barrier();
    } else if (phase1_pd) {
      form_phase1();
    }
    pd_main = detail::PrimalDual{};
    pd_phase1 = detail::PrimalDual{};
    auto setup_pd = [&](Instance& I, detail::PrimalDual& pd) {
      pd.setup(I.form, I.eliminated ? &I.elimination : nullptr, settings);
      if (pd.linear_solver() == LinearSolver::block_elimination && !I.eliminated) {
        I.prepare_elimination();
        pd.setup(I.form, &I.elimination, settings);
      }
    };
    if (main_pd) setup_pd(main, pd_main);
    if (phase1_pd) setup_pd(phase1, pd_phase1);
    main_eliminated_at_setup = main.eliminated;
    phase1_eliminated_at_setup = phase1.eliminated;
  }

  /// Runs the primal-dual method on one instance, reporting each iterate.
  Status primal_dual(Instance& I, detail::PrimalDual& pd, bool ph1) {
    result.info.method = Method::primal_dual;
    result.info.linear_solver = pd.linear_solver();
    const int before = result.info.iterations;
    // (iterates reported only where someone listens: each report maps x
    // back to the form's variables. Impl lives behind a pointer that moves
    // of Solver swap: `this` stays valid.)
    pd.observe = nullptr;
    if (callback)
      pd.observe = [this, ph1](const VecX& x, double obj, double gap, double mu) {
        notify(result.info.iterations, ph1, x, ph1 ? x[p] : 0.0, obj, gap, mu);
      };
    const Status o = pd.solve(I.form, settings, result.info.iterations, result.info.phase_times);
    if (ph1) result.info.phase1_iterations += result.info.iterations - before;
    return o;
  }

  void copy_duals(const Instance& I, const detail::PrimalDual& pd, std::vector<VecX>& s, VecX& y_eq) {
    for (size_t j = 0; j < s.size(); ++j) {
      const auto& bw = I.form.blocks()[j];
      s[j] = pd.z().segment(bw.flat, bw.dim);
    }
    if (eq_map.cols() > 0) {
      y_eq.noalias() = eq_map * pd.y_eq();
    } else {
      y_eq.setZero();
    }
  }

  static void validate_problem(const Problem& P) {
    if (P.num_variables < 0) throw std::invalid_argument("problem: num_variables must be >= 0");
    if (P.c.size() != P.num_variables)
      throw std::invalid_argument("problem.c: expected " + std::to_string(P.num_variables) + " entries, got " +
                                  std::to_string(P.c.size()));
    if (P.A.cols() != P.num_variables || P.A.rows() != P.b.size())
      throw std::invalid_argument("problem.A: expected " + std::to_string(P.b.size()) + " x " +
                                  std::to_string(P.num_variables) + ", got " + std::to_string(P.A.rows()) + " x " +
                                  std::to_string(P.A.cols()));
    for (size_t j = 0; j < P.blocks.size(); ++j) {
      const Block& b = P.blocks[j];
      const auto bad = [j](const std::string& what) {  // (the name is built on this path only)
        throw std::invalid_argument("problem.blocks[" + std::to_string(j) + "]" + what);
      };
      if (b.size < 1) bad(".size: must be >= 1");
      if (b.kind == ConeKind::nonnegative && b.size != 1) bad(".size: must be 1 for nonnegative");
      const int dim = cone_dim(b.kind, b.size);
      if (b.coef.rows() != dim || b.coef.cols() != static_cast<Eigen::Index>(b.vars.size()))
        bad(".coef: expected " + std::to_string(dim) + " x " + std::to_string(b.vars.size()));
      if (b.offset.size() != dim) bad(".offset: expected " + std::to_string(dim) + " entries");
      for (int v : b.vars)
        if (v < 0 || v >= P.num_variables) bad(".vars: index out of range");
      if (b.in_log_det && !(b.weight > 0)) bad(".weight: must be > 0");
      if (!b.coef.allFinite() || !b.offset.allFinite()) bad(": data must be finite");
    }
    if (!P.c.allFinite() || !P.A.allFinite() || !P.b.allFinite())
      throw std::invalid_argument("problem: c, A and b must be finite");
  }

  void allocate_result() {
    result.y.resize(p);
    result.s.resize(problem.blocks.size());
    result.certificate.s.resize(problem.blocks.size());
    for (size_t j = 0; j < problem.blocks.size(); ++j) {
      const int dim = cone_dim(problem.blocks[j].kind, problem.blocks[j].size);
      result.s[j].resize(dim);
      result.certificate.s[j].resize(dim);
    }
    result.y_eq.resize(problem.A.rows());
    result.certificate.y_eq.resize(problem.A.rows());
    result.ray.resize(p);
    y.resize(p);
    y1.resize(p + 1);
    ycb.resize(p);
    y_start.resize(p);
    eq_tmp.resize(main.form.A().rows());
    barrier_method.setup(p + 1);
    barrier_method.observe = [this](int it, bool ph1, const VecX& yy, double obj, double gap, double mu) {
      notify(it, ph1, yy, ph1 ? yy[p] : 0.0, obj, gap, mu);
    };
  }

  void notify(int it, bool ph1, const VecX& yy, double t, double obj, double gap, double mu) {
    if (!callback) return;
    ycb = yy.head(p);
    callback(Iterate{it, ph1, ycb, t, obj, gap, mu});
  }

  /// A Phase I dual bound above this proves infeasibility.
  double infeasibility_tolerance(double t) const { return detail::phase1_infeasibility_tolerance(settings.abstol, t); }

  /// The barrier method on one instance from an interior point (yy
  /// updated); its gap and primal objective in gap_out and primal_out.
  detail::BarrierMethod::Outcome barrier(Instance& I, VecX& yy, bool ph1, bool stop_at_interior,
                                         bool stop_at_infeasible, double& gap_out, double& primal_out) {
    const detail::BarrierMethod::Task task{ph1, stop_at_interior, stop_at_infeasible};
    const auto o = barrier_method.run(I.newton, yy, task, settings, result.info.iterations, result.info.phase1_iterations,
                                      result.info.phase_times);
    gap_out = barrier_method.gap();
    primal_out = barrier_method.primal();
    return o;
  }

  /// Certifies an unbounded margin and gives its witness. The ray r
  /// (projected onto A r = 0) must lie strictly inside the cones, by a
  /// margin of its own above rounding: a ray that only grazes them (a grasp
  /// whose internal forces reach a margin of 0 and no more) lets the margin
  /// rise towards a finite limit at infinity, and would be mistaken for one.
  /// The witness starts from the least-norm solution y0 of A y = b: the
  /// margin is concave, so margin(y0 + a r) >= margin(y0) + a margin_lin(r);
  /// the step aims at a margin as large as the distance y0 lies outside (at
  /// least 1 in the data's units), and doubles while rounding keeps the point
  /// from being strictly feasible. Leaves y unchanged and returns false if
  /// the ray or the point fails.
  bool certify_unbounded_margin(const VecX& r_in, VecX& y_out) {
    const MatX& Ar = main.form.A();
    VecX r = r_in;
    if (Ar.rows() > 0) r.noalias() -= Ar.transpose() * (Ar * r);
    const double lin = main.form.margin_at(r, false);
    const double size = main.form.coefficient_size() * r.cwiseAbs().maxCoeff();
    if (!(lin > 1e-8 * size)) return false;
    VecX y0 = Ar.rows() > 0 ? VecX(Ar.transpose() * main.form.b()) : VecX(VecX::Zero(p));
    const double m0 = main.form.margin_at(y0);
    if (!std::isfinite(m0)) return false;
    if (m0 > 0) return y_out = y0, true;
    const double target = std::max(1.0, -m0);
    double a = (target - m0) / lin;
    for (int tries = 0; tries < 60 && std::isfinite(a); ++tries, a *= 2) {
      VecX y = y0 + a * r;
      const double m = main.form.margin_at(y);
      if (m > 0 && std::isfinite(m)) return y_out = y, true;
    }
    return false;
  }

  void copy_duals(const Instance& I, std::vector<VecX>& s, VecX& y_eq) {
    for (size_t j = 0; j < s.size(); ++j) s[j] = I.newton.dual(static_cast<int>(j));
    if (eq_map.cols() > 0) {
      y_eq.noalias() = eq_map * I.newton.y_eq();
    } else {
      y_eq.setZero();
    }
  }

  /// A second method's run after a first that stopped short with `first`:
  /// it gets its own iteration budget, the better answer stands (kept from
  /// the first run where the second is no better), with both runs'
  /// iterations. (The copy of the result is made on this rare path only.)
  template <typename Run>
  Status better_of(Status first, Run second) {
    Info& info = result.info;
    const Result first_result = result;
    const int first_iterations = info.iterations;
    info.iterations = 0;
    const Status st = second();
    const int iterations = info.iterations + first_iterations;
    if (standing(st) > standing(first)) result = first_result;
    result.info.iterations = iterations;
    return standing(st) <= standing(first) ? st : first;
  }

  /// What a primal-dual run reports: the point, objectives, gap, duals.
  Status take_primal_dual(const Instance& I, const detail::PrimalDual& pd, Status o) {
    Info& info = result.info;
    result.y = pd.x().head(p);
    info.primal_objective = pd.primal_objective();
    info.dual_objective = pd.dual_objective();
    info.gap = pd.gap();
    info.primal_residual = pd.primal_residual();
    info.dual_residual = pd.dual_residual();
    copy_duals(I, pd, result.s, result.y_eq);
    if (o == Status::optimal || o == Status::optimal_inaccurate || o == Status::max_iterations) return o;
    return Status::numerical_error;
  }

  /// The primal-dual method where it applies (nothing where it does not:
  /// log-det terms, or a warm start under `automatic`).
  std::optional<Status> run_primal_dual(const VecX* start) {
    Info& info = result.info;
    const bool pd_allowed = settings.method != Method::barrier;
    if (pd_allowed && settings.margin_only) {
      const Status o = primal_dual(phase1, pd_phase1, true);
      const VecX& x = pd_phase1.x();
      if (o == Status::unbounded) {
        result.ray = x.head(p);
        if (result.ray.norm() > 0) result.ray /= result.ray.norm();
        info.margin_unbounded = true;
        info.margin = kInf;
        if (!certify_unbounded_margin(result.ray, result.y)) return (Status::numerical_error);
        return (Status::unbounded);
      }
      if (o == Status::infeasible) return (Status::numerical_error);  // t free: cannot happen
      info.margin = -x[p];
      const Status st = take_primal_dual(phase1, pd_phase1, o);
      const bool solved = st == Status::optimal || st == Status::optimal_inaccurate;
      if (solved && info.dual_objective > infeasibility_tolerance(x[p]))
        copy_duals(phase1, pd_phase1, result.certificate.s, result.certificate.y_eq);
      return (st);
    }
    if (pd_allowed && !has_log_det && (!start || settings.method == Method::primal_dual)) {
      const Status o = primal_dual(main, pd_main, false);
      if (o == Status::infeasible) {
        copy_duals(main, pd_main, result.certificate.s, result.certificate.y_eq);
        return (Status::infeasible);
      }
      if (o == Status::unbounded) {
        result.ray = pd_main.x();
        return (Status::unbounded);
      }
      return (take_primal_dual(main, pd_main, o));
    }

    return std::nullopt;
  }

  /// Ranks what a run can end with, best first (fallback runs keep the
  /// better of two).
  static int standing(Status s) {
    switch (s) {
      case Status::optimal:
      case Status::infeasible:
      case Status::unbounded: return 0;
      case Status::optimal_inaccurate: return 1;
      default: return 2;
    }
  }

  /// The barrier method (section IV.D): Phase I from the start projected
  /// onto A y = b, or from its least-norm solution, then the main problem.
  Status run_barrier(const VecX* start) {
    if (!main.eliminated || !phase1.eliminated)
      throw std::logic_error("Solver: the barrier method run without its block elimination");
    Info& info = result.info;
    info.method = Method::barrier;
    info.linear_solver = LinearSolver::block_elimination;
    // The barrier method: from the start projected onto A y = b, or the
    // least-norm solution of A y = b.
    const MatX& Ar = main.form.A();
    const VecX& br = main.form.b();
    if (start) {
      y = *start;
      eq_tmp = br;
      eq_tmp.noalias() -= Ar * y;
      y.noalias() += Ar.transpose() * eq_tmp;
    } else {
      y.noalias() = Ar.transpose() * br;
    }
    double margin = main.newton.evaluate(y);
    double gap = kInf, primal = 0;

    if (!(margin > 0) || settings.margin_only) {
      y1.head(p) = y;
      const double m0 = std::isfinite(margin) ? margin : -1e300;
      y1[p] = -m0 + std::max(1.0, 1e-3 * std::abs(m0));
      const bool early = settings.phase1_stop_early && !settings.margin_only;
      const auto o = barrier(phase1, y1, true, early, !settings.margin_only, gap, primal);
      if (o.found_interior) {
        y = y1.head(p);
      } else switch (o.status) {
        case Status::infeasible:
          copy_duals(phase1, result.certificate.s, result.certificate.y_eq);
          result.y = y1.head(p);
          info.margin = -y1[p];
          return (Status::infeasible);
        case Status::optimal:
        case Status::optimal_inaccurate: {
          const double tstar = y1[p];
          info.margin = -tstar;
          result.y = y1.head(p);
          info.primal_objective = tstar;
          info.dual_objective = tstar - gap;
          info.gap = gap;
          copy_duals(phase1, result.s, result.y_eq);
          const bool certified = info.dual_objective > infeasibility_tolerance(tstar);
          if (certified) copy_duals(phase1, result.certificate.s, result.certificate.y_eq);
          if (settings.margin_only)
            return o.status;
          if (tstar >= 0) return (certified ? Status::infeasible : Status::no_interior);
          y = y1.head(p);
          break;
        }
        case Status::unbounded: {
          result.y = y1.head(p);
          result.ray = barrier_method.ray().head(p);
          info.margin_unbounded = true;
          info.margin = kInf;
          if (!certify_unbounded_margin(result.ray, result.y)) return (Status::numerical_error);
          return (Status::unbounded);
        }
        case Status::max_iterations:
          result.y = y1.head(p);
          info.margin = -y1[p];
          return (Status::max_iterations);
        default:
          result.y = y1.head(p);
          info.margin = -y1[p];
          return (Status::numerical_error);
      }
    }

    const Status o = barrier(main, y, false, false, false, gap, primal).status;
    result.y = y;
    info.primal_objective = primal;
    info.gap = gap;
    info.dual_objective = primal - gap;
    copy_duals(main, result.s, result.y_eq);
    switch (o) {
      case Status::optimal:
      case Status::optimal_inaccurate:
      case Status::max_iterations: return o;
      case Status::unbounded: result.ray = barrier_method.ray().head(p); return (Status::unbounded);
      default: return (Status::numerical_error);
    }
  }

  const Result& run(const VecX* start) {
    const auto t0 = Clock::now();
    Info& info = result.info;
    const double setup_time = info.setup_time_us;
    info = Info{};
    info.setup_time_us = setup_time;
    for (auto& sj : result.certificate.s) sj.setZero();
    result.certificate.y_eq.setZero();
    result.ray.setZero();
    // A verdict reached before any iterate (inconsistent A y = b) reports
    // zeros, never what an earlier solve left.
    result.y.setZero();
    for (auto& sj : result.s) sj.setZero();
    result.y_eq.setZero();
    auto finish = [&](Status st) -> const Result& {
      info.status = st;
      info.solve_time_us = micros_since(t0);
      return result;
    };

    // (The equilibrated solver decides consistency and determination itself.)
    if (equilibrated_first) return finish(run_equilibrated(start));
    if (!eq_consistent) {
      result.certificate.y_eq = eq_residual;
      return finish(Status::infeasible);
    }
    if (determined()) return finish(solve_determined());
    const Status st = run_methods(start);
    if (standing(st) == 0 || !settings.equilibrate) return finish(st);
    scaling.compute(problem, settings.margin_only);
    if (scaling.spread() <= kScaledFallback) return finish(st);  // (balanced already: no help)
    return finish(better_of(st, [&] { return run_equilibrated(start); }));
  }

  /// Whether A y = b leaves no freedom: y is A's one solution, and an
  /// interior-point method has nothing to move (its embedding, with no
  /// interior where y sits on a cone's boundary, breaks down).
  bool determined() { return p > 0 && !has_log_det && !problem.blocks.empty() && main.form.A().rows() == p; }

  /// The determined problem answered from its one point y0: optimal where
  /// y0 is in every cone (s = 0 and A' y_eq = c make the dual, with a gap
  /// of 0), else infeasible with the Farkas certificate of the block y0
  /// misses most. A margin is min_j lambda_min B_j(y0) itself.
  Status solve_determined() {
    Info& info = result.info;
    info.method = Method::automatic;  // (no method ran: the answer is the data's)
    const MatX& Ar = main.form.A();  // orthonormal rows: square, so orthogonal
    result.y.noalias() = Ar.transpose() * main.form.b();
    double margin = kInf, scale = 1;
    int worst = -1;
    for (size_t j = 0; j < problem.blocks.size(); ++j) {
      const Block& b = problem.blocks[j];
      VecX& w = result.s[j];  // (B_j(y0), kept here for a moment)
      w = b.offset;
      for (size_t a = 0; a < b.vars.size(); ++a) w += result.y[b.vars[a]] * b.coef.col(a);
      Cone cone(b.kind, b.size);
      const double m = cone.margin(w);
      scale = std::max(scale, w.cwiseAbs().maxCoeff());
      if (m < margin) margin = m, worst = static_cast<int>(j);
    }
    const bool in_cones = margin >= -settings.feastol * scale;
    if (!in_cones || settings.margin_only) {
      // The worst block's direction: a Farkas certificate's only block, and
      // (with <e, s> = 1) Phase I's dual, whose objective -s'B(y0) is t*.
      const Block& b = problem.blocks[worst];
      VecX& s_worst = result.certificate.s[worst];
      min_eigen_direction(b.kind, b.size, result.s[worst], s_worst);
      for (auto& sj : result.s) sj.setZero();
      VecX forces = VecX::Zero(p);  // sum_j coef_j' s_j
      for (size_t a = 0; a < b.vars.size(); ++a) forces[b.vars[a]] += b.coef.col(a).dot(s_worst);
      result.certificate.y_eq = eq_map * (Ar * (-forces));
      if (settings.margin_only) {
        result.s[worst] = s_worst;
        result.y_eq = result.certificate.y_eq;
        if (in_cones || -margin <= infeasibility_tolerance(-margin)) {
          result.certificate.s[worst].setZero();
          result.certificate.y_eq.setZero();
        }
        info.margin = margin;
        info.primal_objective = info.dual_objective = -margin;
        info.gap = 0;
        return Status::optimal;
      }
      return Status::infeasible;
    }
    for (auto& sj : result.s) sj.setZero();
    result.y_eq = eq_map * (Ar * problem.c);
    info.primal_objective = info.dual_objective = problem.c.dot(result.y);
    info.gap = 0;
    return Status::optimal;
  }

  /// A unit direction s in the cone with s'w = lambda_min(w) < 0 for a w
  /// outside it: a Farkas certificate's block.
  static void min_eigen_direction(ConeKind kind, int q, const VecX& w, VecX& s) {
    s.setZero();
    if (kind == ConeKind::nonnegative) {
      s[0] = 1;
    } else if (kind == ConeKind::arrow) {
      const double r = w.tail(q - 1).norm();
      s[0] = 1;
      if (r > 0) s.tail(q - 1) = -w.tail(q - 1) / r;
    } else {
      const Eigen::Map<const MatX> W(w.data(), q, q);
      const Eigen::SelfAdjointEigenSolver<MatX> eig(W);
      const VecX v = eig.eigenvectors().col(0);
      Eigen::Map<MatX>(s.data(), q, q) = v * v.transpose();
    }
  }

  /// The methods and their fallbacks on the data as given.
  Status run_methods(const VecX* start) {
    Info& info = result.info;
    const std::optional<Status> pd = run_primal_dual(start);
    if (pd && standing(*pd) == 0) return *pd;
    if (pd && settings.method == Method::automatic) {
      // The primal-dual method stopped short (degenerate problems without a
      // strict interior jam its embedding): the barrier method, whose Phase I
      // always has an interior, tries from scratch. Only this rare path
      // builds the block elimination after setup.
      return better_of(*pd, [&] {
        prepare_barrier();
        info.phase1_iterations = 0;
        return run_barrier(nullptr);
      });
    }
    if (pd) return *pd;
    const Status b = run_barrier(start);
    if (standing(b) == 0 || settings.method != Method::automatic || has_log_det) return b;
    // A warm-started barrier run that stopped short: the primal-dual method
    // from scratch (it needs no start).
    return better_of(b, [&] {
      const Status o = primal_dual(main, pd_main, false);
      if (o == Status::infeasible) {
        copy_duals(main, pd_main, result.certificate.s, result.certificate.y_eq);
        return Status::infeasible;
      }
      if (o == Status::unbounded) {
        result.ray = pd_main.x();
        return Status::unbounded;
      }
      return take_primal_dual(main, pd_main, o);
    });
  }

  /// The settings in equilibrated units: the absolute tolerance is the
  /// user's, in the scaled objective's units.
  Settings equilibrated_settings() const {
    Settings inner = settings;
    inner.equilibrate = false;
    inner.abstol *= scaling.objective_scale();
    return inner;
  }

  /// Sets up the solver of the equilibrated problem, from the problem as
  /// it stands (with its callback mapped to the user's units).
  void setup_equilibrated() {
    if (!scaled) scaled = std::make_unique<Solver>();
    scaled_problem = problem;
    scaling.apply(problem, scaled_problem);
    scaled->setup(scaled_problem, equilibrated_settings());
    ycb_user.resize(p);
    scaled->set_callback([this](const Iterate& it) {
      if (!callback) return;
      scaling.to_user(it.y, ycb_user);
      const double unit = scaling.objective_scale();  // (t, objective and gap in the user's units)
      callback(Iterate{it.iteration, it.phase1, ycb_user, it.t / unit, it.objective / unit, it.gap / unit, it.mu});
    });
  }

  /// The same methods on Ruiz-equilibrated data: the solve itself where
  /// setup found the data badly scaled, else the fallback of a solve that
  /// stopped short (which builds its solver on this rare path only).
  Status run_equilibrated(const VecX* start) {
    if (!equilibrated_first) setup_equilibrated();
    if (start) scaling.from_user(*start, ycb_user);
    const Result& r = start ? scaled->solve(ycb_user) : scaled->solve();
    scaling.to_user(r, result);
    return r.info.status;
  }
};

Solver::Solver() : impl_(new Impl) {}
Solver::~Solver() { delete impl_; }
Solver::Solver(Solver&& o) noexcept : impl_(o.impl_) { o.impl_ = new Impl; }
Solver& Solver::operator=(Solver&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}

void Solver::setup(const Problem& problem, const Settings& settings) {
  const auto t0 = Clock::now();
  settings.validate();
  Impl::validate_problem(problem);  // (a rejected problem leaves the solver as it was)
  ++impl_->setups;
  impl_->set_up = false;  // (until this setup is through)
  impl_->problem = problem;
  impl_->settings = settings;
  impl_->p = problem.num_variables;
  impl_->instances_built = false;  // (a solver set up before keeps nothing of that problem)
  impl_->equilibrated_first = false;
  if (settings.equilibrate) {
    impl_->scaling.compute(problem, settings.margin_only);
    impl_->equilibrated_first = impl_->scaling.spread() > kScaledFirst;
  }
  if (impl_->equilibrated_first) {
    impl_->setup_equilibrated();
  } else {
    impl_->reduce_equality();
  }
  impl_->allocate_result();
  impl_->result.info = Info{};
  impl_->result.info.setup_time_us = micros_since(t0);
  impl_->set_up = true;
}

void Solver::update(const Problem& problem) {
  Impl& I = *impl_;
  if (!I.set_up) throw std::logic_error("Solver::update: no problem set up (call setup first)");
  if (!I.same_structure(problem) || I.equilibrated_first) {
    setup(problem, I.settings);
    return;
  }
  Impl::validate_problem(problem);  // (before a byte is written: a rejected problem changes nothing)
  const auto t0 = Clock::now();
  I.take_data(problem);
  if (I.settings.equilibrate) {
    I.scaling.compute(I.problem, I.settings.margin_only);
    if (I.scaling.spread() > kScaledFirst) {  // (as setup would: solved in equilibrated units)
      setup(Problem(I.problem), I.settings);
      return;
    }
  }
  // Parts a fallback built after setup would not be there after a setup.
  const bool built_since = I.main.eliminated != I.main_eliminated_at_setup ||
                           I.phase1.eliminated != I.phase1_eliminated_at_setup;
  if (built_since) I.instances_built = false;
  const int builds = I.builds;
  I.reduce_equality();  // (builds the instances afresh where A's rank changed)
  if (I.builds == builds) {
    I.main.form.c() = I.problem.c;
    for (size_t j = 0; j < problem.blocks.size(); ++j) I.write_block(static_cast<int>(j));
    // The block elimination's groups follow the data (their rank checks).
    if (I.main.eliminated) I.main.prepare_elimination();
    if (I.phase1.eliminated) I.phase1.prepare_elimination();
    I.pd_main.data_changed();
    I.pd_phase1.data_changed();
  }
  I.result.info = Info{};
  I.result.info.setup_time_us = micros_since(t0);
}

void Solver::update_linear_cost(const Eigen::Ref<const VecX>& c) {
  if (c.size() != impl_->p) throw std::invalid_argument("update_linear_cost: wrong size");
  impl_->problem.c = c;
  if (impl_->equilibrated_first) {
    impl_->scaling.apply_cost(c, impl_->scaled_problem.c);
    impl_->scaled->update_linear_cost(impl_->scaled_problem.c);
    return;
  }
  impl_->main.form.c() = c;
  impl_->pd_main.data_changed();
}

void Solver::update_equality(const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b) {
  if (A.rows() != impl_->problem.A.rows() || A.cols() != impl_->p || b.size() != A.rows())
    throw std::invalid_argument("update_equality: shape differs from setup");
  impl_->problem.A = A;
  impl_->problem.b = b;
  if (impl_->equilibrated_first) {
    impl_->scaling.apply_equality(A, impl_->scaled_problem.A);
    impl_->scaled->update_equality(impl_->scaled_problem.A, b);
    return;
  }
  impl_->reduce_equality();
  impl_->pd_main.data_changed();
  impl_->pd_phase1.data_changed();
}

void Solver::update_block(int j, const Eigen::Ref<const MatX>& coef, const Eigen::Ref<const VecX>& offset) {
  Block& b = impl_->problem.blocks.at(j);
  if (coef.rows() != b.coef.rows() || coef.cols() != b.coef.cols() || offset.size() != b.offset.size())
    throw std::invalid_argument("update_block: shape differs from setup");
  b.coef = coef;
  b.offset = offset;
  if (impl_->equilibrated_first) {
    Block& scaled = impl_->scaled_problem.blocks[j];
    impl_->scaling.apply_block(j, b, scaled);
    impl_->scaled->update_block(j, scaled.coef, scaled.offset);
    return;
  }
  impl_->write_block(j);
  impl_->pd_main.data_changed();
  impl_->pd_phase1.data_changed();
}

void Solver::update_data(const Problem& problem) {
  Impl& I = *impl_;
  if (!I.same_structure(problem)) throw std::invalid_argument("update_data: structure differs from setup");
  I.take_data(problem);
  if (I.equilibrated_first) {
    I.scaling.apply(I.problem, I.scaled_problem);
    I.scaled_problem.b = I.problem.b;  // (the equality rows are not scaled)
    I.scaled->update_data(I.scaled_problem);
    return;
  }
  I.reduce_equality();
  I.main.form.c() = I.problem.c;
  for (size_t j = 0; j < problem.blocks.size(); ++j) I.write_block(static_cast<int>(j));
  I.pd_main.data_changed();
  I.pd_phase1.data_changed();
}

void Solver::update_settings(const Settings& settings) {
  settings.validate();
  const Settings& old = impl_->settings;
  if (settings.equilibrate != old.equilibrate || (impl_->equilibrated_first && settings.margin_only != old.margin_only)) {
    setup(Problem(impl_->problem), settings);  // (what to scale, and how, depends on these)
    return;
  }
  if (impl_->equilibrated_first) {
    impl_->settings = settings;
    impl_->scaled->update_settings(impl_->equilibrated_settings());
    return;
  }
  const bool rebuild = settings.linear_solver != old.linear_solver || settings.method != old.method ||
                       settings.margin_only != old.margin_only || settings.warm_start != old.warm_start;
  impl_->settings = settings;
  if (rebuild) {  // (sizes what the new settings run; the forms' data stand)
    const MatX Ar = impl_->main.form.A();
    const VecX br = impl_->main.form.b();
    const MatX* N = impl_->main.form.null_space();
    const std::optional<MatX> null_space = N ? std::optional<MatX>(*N) : std::nullopt;
    impl_->build_instances(Ar, br, null_space ? &*null_space : nullptr);
  }
}

const Result& Solver::solve() { return impl_->run(nullptr); }
const Result& Solver::solve(const Eigen::Ref<const VecX>& y_start) {
  if (y_start.size() != impl_->p) throw std::invalid_argument("solve: warm start has the wrong size");
  if (impl_->settings.method == Method::automatic && !impl_->settings.warm_start)
    throw std::invalid_argument("solve: a warm start after setup with Settings::warm_start = false");
  impl_->y_start = y_start;  // preallocated: no allocation
  return impl_->run(&impl_->y_start);
}
void Solver::set_callback(Callback cb) { impl_->callback = std::move(cb); }
const Result& Solver::result() const { return impl_->result; }
const Problem& Solver::problem() const { return impl_->problem; }
int Solver::setups() const { return impl_->setups; }

Result solve(const Problem& problem, const Settings& settings) {
  Settings cold = settings;
  cold.warm_start = false;  // (nothing here starts warm)
  Solver s;
  s.setup(problem, cold);
  return s.solve();
}

}  // namespace grasplmi::solver
