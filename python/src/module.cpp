// The Python extension `grasplmi._core`: a thin layer over the C++ library.
// Results cross as the very JSON the command line prints (so `to_dict()`
// equals it by construction) plus NumPy views built in Python; the GIL is
// released around every solve.
#include <limits>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "grasplmi/analysis.hpp"
#include "grasplmi/batch.hpp"
#include "grasplmi/hand_model.hpp"
#include "grasplmi/problem.hpp"
#include "grasplmi/report.hpp"
#include "grasplmi/trajectory.hpp"

namespace py = pybind11;
using namespace grasplmi;

namespace {

using PyTrace = std::function<void(int, bool, const VecX&, double, double)>;

/// A Python trace callback, called with the GIL held (the solve runs
/// without it).
AnalysisOptions options_with_trace(const std::optional<PyTrace>& trace, bool gradient) {
  AnalysisOptions o;
  o.gradient = gradient;
  if (trace) {
    o.trace = [trace](const TraceRow& row) {
      py::gil_scoped_acquire gil;
      (*trace)(row.iteration, row.phase1, row.x, row.objective, row.gap);
    };
  }
  return o;
}

/// The force's sensitivity a call asks for (AnalysisOptions' fields).
struct Sensitivity {
  bool force_jacobian = false;
  std::optional<VecX> force_cotangent, tau_cotangent;
};

std::string solve(const GraspProblem& p, Analysis analysis, const std::optional<Objective>& objective,
                  const std::optional<PyTrace>& trace, bool gradient, const Sensitivity& sensitivity = {}) {
  AnalysisOptions options = options_with_trace(trace, gradient);
  options.force_jacobian = sensitivity.force_jacobian;
  options.force_cotangent = sensitivity.force_cotangent;
  options.tau_cotangent = sensitivity.tau_cotangent;
  GraspResult r;
  {
    py::gil_scoped_release nogil;
    switch (analysis) {
      case Analysis::closure: r = force_closure(p, options); break;
      case Analysis::feasibility: r = force_feasibility(p, options); break;
      case Analysis::optimize: r = force_optimization(p, objective, options); break;
    }
  }
  return result_json(r);
}

std::vector<int> contact_sizes(const GraspProblem& p) {
  std::vector<int> out;
  for (const auto& c : p.contacts) out.push_back(c.size());
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "grasplmi's C++ core; use the grasplmi package, not this module.";

  // ProblemError crosses as (message, field); the package raises its own
  // ValueError subclass from it.
  static py::exception<ProblemError> problem_error(m, "_ProblemError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ProblemError& e) {
      PyErr_SetObject(problem_error.ptr(), py::make_tuple(e.what(), e.field()).ptr());
    }
  });

  // A URDF hand's kinematics (HandModel), for code that moves a hand: forward
  // kinematics and point Jacobians in the URDF root's frame.
  py::class_<HandModel>(m, "HandModel")
      .def_static("from_urdf_file", &HandModel::from_urdf_file)
      .def_property_readonly("joint_names", &HandModel::joint_names)
      .def_property_readonly("lower_limits", &HandModel::lower_limits)
      .def_property_readonly("upper_limits", &HandModel::upper_limits)
      .def("link_pose",
           [](const HandModel& h, const std::string& link, const VecX& q) {
             const Pose pose = h.link_pose(link, q);
             return py::make_tuple(Vec3(pose.position), Mat3(pose.rotation));
           })
      .def("point_jacobian", &HandModel::point_jacobian);

  py::class_<GraspProblem>(m, "GraspProblem")
      .def_readonly("name", &GraspProblem::name)
      .def_property_readonly("num_contacts", [](const GraspProblem& p) { return p.contacts.size(); })
      .def_property_readonly("m", &GraspProblem::wrench_size)
      .def_property_readonly("contact_sizes", &contact_sizes)
      .def_property_readonly("contact_models",
                             [](const GraspProblem& p) {
                               std::vector<std::string> out;
                               for (const auto& c : p.contacts) out.emplace_back(to_string(c.model));
                               return out;
                             })
      .def_property_readonly("positions",
                             [](const GraspProblem& p) {
                               MatX P(p.contacts.size(), 3);
                               for (size_t i = 0; i < p.contacts.size(); ++i) P.row(i) = p.contacts[i].position.transpose();
                               return P;
                             })
      .def_property_readonly("frames",
                             [](const GraspProblem& p) {
                               std::vector<Mat3> out;  // R_i = [t1 t2 n] per contact
                               for (const auto& c : p.contacts) out.push_back(c.frame.rotation());
                               return out;
                             })
      .def_property_readonly("mu",
                             [](const GraspProblem& p) {
                               std::vector<double> out;
                               for (const auto& c : p.contacts) out.push_back(c.mu);
                               return out;
                             })
      .def_property_readonly("sphere_radius",
                             [](const GraspProblem& p) -> std::optional<double> {
                               if (p.contacts.empty() || !p.contacts[0].sphere) return std::nullopt;
                               return p.contacts[0].sphere->x();
                             })
      .def_property_readonly("wrench", [](const GraspProblem& p) -> VecX { return p.wrench; })
      .def_property_readonly("grasp_map", [](const GraspProblem& p) { return grasp_map(p.contacts); })
      .def_property_readonly("has_hand", [](const GraspProblem& p) { return p.hand.has_value(); })
      .def_property_readonly("hand_jacobian", [](const GraspProblem& p) -> std::optional<MatX> {
        return p.hand ? std::optional<MatX>(p.hand->jacobian) : std::nullopt;
      })
      .def_property_readonly("tau_min", [](const GraspProblem& p) -> std::optional<VecX> {
        return p.hand ? std::optional<VecX>(p.hand->tau_min) : std::nullopt;
      })
      .def_property_readonly("tau_max", [](const GraspProblem& p) -> std::optional<VecX> {
        return p.hand ? std::optional<VecX>(p.hand->tau_max) : std::nullopt;
      })
      .def_property_readonly("tau_ext", [](const GraspProblem& p) -> std::optional<VecX> {
        return p.hand ? std::optional<VecX>(p.hand->tau_ext) : std::nullopt;
      })
      .def_property_readonly("joint_names", [](const GraspProblem& p) {
        return p.hand ? p.hand->joint_names : std::vector<std::string>();
      });

  m.def(
      "parse",
      [](const std::string& text, const std::string& base_dir) {
        std::vector<std::string> warnings;
        GraspProblem p = parse_problem(text, &warnings, base_dir);
        return py::make_tuple(std::move(p), warnings);
      },
      py::arg("text"), py::arg("base_dir") = "");
  m.def(
      "contact_forces",
      [](const GraspProblem& p, const VecX& x) {
        if (x.size() != p.wrench_size())
          throw ProblemError("x", "must have " + std::to_string(p.wrench_size()) + " entries, got " + std::to_string(x.size()));
        const auto forces = contact_forces(p.contacts, x);
        const Eigen::Index k = static_cast<Eigen::Index>(forces.size());
        VecX normal(k), tangential(k), torsion(k), weighted(k), margin(k);
        for (Eigen::Index i = 0; i < k; ++i) {
          normal[i] = forces[i].normal;
          tangential[i] = forces[i].tangential;
          torsion[i] = forces[i].torsion;
          weighted[i] = forces[i].weighted_tangential;
          margin[i] = forces[i].cone_margin;
        }
        return py::make_tuple(normal, tangential, torsion, weighted, margin);
      },
      py::arg("problem"), py::arg("x"));
  m.def("linearized", [](const GraspProblem& p, int facets) {
    if (facets != 0 && facets < 3) throw ProblemError("linearize", "must be 3 or more facets (0: exact cones), got " + std::to_string(facets));
    GraspProblem q = p;
    q.linearize = facets;
    return q;
  });
  m.def("with_method", [](const GraspProblem& p, const std::string& name) {
    const auto method = method_from_string(name);
    if (!method) throw ProblemError("method", "must be automatic, primal_dual or barrier, got " + name);
    GraspProblem q = p;
    q.solver.method = *method;
    return q;
  });
  m.def("to_json", [](const GraspProblem& p) { return problem_to_json(p); });
  m.def("inspect", [](const GraspProblem& p) { return inspect_json(p); });

  // (jacobian, force_cotangent, tau_cotangent: the force's sensitivity)
  m.def("closure", [](const GraspProblem& p, std::optional<PyTrace> trace, bool gradient, bool jacobian,
                      std::optional<VecX> force_cotangent, std::optional<VecX> tau_cotangent) {
    return solve(p, Analysis::closure, std::nullopt, trace, gradient, {jacobian, force_cotangent, tau_cotangent});
  });
  m.def("feasibility", [](const GraspProblem& p, std::optional<PyTrace> trace, bool gradient, bool jacobian,
                          std::optional<VecX> force_cotangent, std::optional<VecX> tau_cotangent) {
    return solve(p, Analysis::feasibility, std::nullopt, trace, gradient, {jacobian, force_cotangent, tau_cotangent});
  });
  m.def("optimize", [](const GraspProblem& p, const std::string& objective, const std::vector<double>& weights,
                       std::optional<PyTrace> trace, bool gradient, bool jacobian, std::optional<VecX> force_cotangent,
                       std::optional<VecX> tau_cotangent) {
    return solve(p, Analysis::optimize, choose_objective(p, objective, weights, "objective", "weights"), trace,
                 gradient, {jacobian, force_cotangent, tau_cotangent});
  });

  m.def(
      "batch",
      [](const std::vector<const GraspProblem*>& problems, const std::string& analysis, int threads) {
        const auto a = analysis_from_string(analysis);
        if (!a) throw ProblemError("analysis", "expected closure, feasibility or optimize, got \"" + analysis + "\"");
        if (threads < 0) throw ProblemError("threads", "must be >= 0 (0: one per core)");
        std::vector<std::string> out(problems.size());
        {
          py::gil_scoped_release nogil;
          std::vector<GraspProblem> copies;
          copies.reserve(problems.size());
          for (const auto* p : problems) copies.push_back(*p);
          const std::vector<GraspResult> results = analyze_all(copies, *a, threads);
          for (size_t i = 0; i < results.size(); ++i) out[i] = result_json(results[i], -1);
        }
        return out;
      },
      py::arg("problems"), py::arg("analysis"), py::arg("threads") = 0);

  m.def(
      "trajectory",
      [](const GraspProblem& p, const std::string& objective, const std::vector<double>& weights, int steps,
         double step_deg, std::optional<std::vector<double>> increments, bool wrench_fixed_in_world) {
        TrajectorySetup setup;
        if (steps < 1) throw ProblemError("steps", "must be >= 1, got " + std::to_string(steps));
        setup.steps = steps;
        setup.step_deg = step_deg;
        if (increments) setup.increments = *increments;
        setup.wrench_fixed_in_world = wrench_fixed_in_world;
        const Objective obj = choose_objective(p, objective, weights, "objective", "weights");
        TrajectoryReport rep;
        {
          py::gil_scoped_release nogil;
          rep = run_trajectory(p, obj, setup);
        }
        const Eigen::Index n = static_cast<Eigen::Index>(rep.steps.size()), k = static_cast<Eigen::Index>(p.contacts.size());
        VecX angle(n), objective_value(n), iterations(n);
        MatX x(n, p.wrench_size()), normal(n, k), tangential(n, k), torsion(n, k);
        std::vector<std::string> status;
        for (Eigen::Index s = 0; s < n; ++s) {
          const auto& st = rep.steps[s];
          angle[s] = st.angle_deg;
          // (NaN marks what a failed step did not compute)
          const double nan = std::numeric_limits<double>::quiet_NaN();
          objective_value[s] = st.result.objective.value_or(nan);
          iterations[s] = st.result.iterations;
          status.emplace_back(solver::to_string(st.result.status));
          if (st.result.x) {
            x.row(s) = st.result.x->transpose();
          } else {
            x.row(s).setConstant(nan);
          }
          for (Eigen::Index i = 0; i < k; ++i) {
            const bool have = i < static_cast<Eigen::Index>(st.result.contacts.size());
            normal(s, i) = have ? st.result.contacts[i].normal : nan;
            tangential(s, i) = have ? st.result.contacts[i].tangential : nan;
            torsion(s, i) = have ? st.result.contacts[i].torsion : nan;
          }
        }
        py::dict steps_out;
        steps_out["angle_deg"] = angle;
        steps_out["status"] = status;
        steps_out["x"] = x;
        steps_out["normal"] = normal;
        steps_out["tangential"] = tangential;
        steps_out["torsion"] = torsion;
        steps_out["objective"] = objective_value;
        steps_out["iterations"] = iterations;
        return py::make_tuple(trajectory_json(rep), steps_out);
      },
      py::arg("problem"), py::arg("objective"), py::arg("weights"), py::arg("steps"), py::arg("step_deg"),
      py::arg("increments"), py::arg("wrench_fixed_in_world"));
}
