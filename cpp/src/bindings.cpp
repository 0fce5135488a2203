// Python bindings of the C++ core: the same names as in C++ (morphdrone::X -> morphdrone._core.X).
#include <pybind11/eigen.h>
#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "generated.hpp"
#include "solver/initial_guess.hpp"
#include "transcription.hpp"
#include "morphdrone_build_info.hpp"  // written by CMake from cmake/build_info.hpp.in
#include "morphdrone/model.hpp"
#include "morphdrone/problem.hpp"
#include "morphdrone/solver.hpp"

namespace py = pybind11;
using namespace morphdrone;

namespace {

// The assembled NLP of one solve (cpp/src/transcription.hpp) with the scenario and limits its
// initial guess needs. Every evaluation starts afresh at the x it is given (the transcription
// caches the knot outputs of the last x).
struct NlpEvaluation {
  NlpEvaluation(const Model& m, const Scenario& s, const Limits& l, const SolveOptions& o)
      : model(checked(m, s, l)), scenario(s), limits(l), t(m, s, l, o) {}
  static const Model& checked(const Model& m, const Scenario& s, const Limits& l) {
    validate(m, s, l);
    return m;
  }
  const double* point(const Eigen::VectorXd& x) {
    if (x.size() != t.n_variables())
      throw std::invalid_argument("x must have n_variables = " +
                                  std::to_string(t.n_variables()) + " entries, got " +
                                  std::to_string(x.size()));
    t.invalidate();
    return x.data();
  }
  Model model;
  Scenario scenario;
  Limits limits;
  Transcription t;
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
Eigen::VectorXi to_vector(const std::vector<int>& v) {
  return Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "morphdrone C++ core: generated multibody model and trajectory optimiser";

  py::enum_<ModelKind>(m, "ModelKind")
      .value("morphing", ModelKind::morphing)
      .value("fixed_wing", ModelKind::fixed_wing);
  py::class_<Model>(m, "Model")
      .def(py::init<int, Eigen::VectorXd>(), py::arg("joints_per_wing"), py::arg("parameters"))
      .def(py::init<ModelKind, Eigen::VectorXd, int>(), py::arg("kind"), py::arg("parameters"),
           py::arg("joints_per_wing") = 0)
      .def_static("fixed_wing", &Model::fixed_wing, py::arg("parameters"))
      .def_readonly("joints_per_wing", &Model::joints_per_wing)
      .def_readonly("kind", &Model::kind)
      .def_readwrite("parameters", &Model::parameters)
      .def_property_readonly("n_joints", &Model::n_joints)
      .def_property_readonly("nq", &Model::nq)
      .def_property_readonly("nv", &Model::nv)
      // the kind overload first: pybind11 would otherwise convert the enum to the int one
      .def_static("parameter_count",
                  py::overload_cast<ModelKind, int>(&Model::parameter_count), py::arg("kind"),
                  py::arg("joints_per_wing") = 0)
      .def_static("parameter_count", py::overload_cast<int>(&Model::parameter_count));
  py::class_<Data>(m, "Data").def(py::init<const Model&>());

  py::class_<Kinematics>(m, "Kinematics")
      .def_readonly("frame_positions", &Kinematics::frame_positions)
      .def_readonly("frame_rotations", &Kinematics::frame_rotations)
      .def_readonly("collision_points", &Kinematics::collision_points);
  py::class_<AeroState>(m, "AeroState")
      .def_readonly("generalized_force", &AeroState::generalized_force)
      .def_readonly("angles", &AeroState::angles);

  m.def("rnea", &rnea, py::arg("model"), py::arg("data"), py::arg("qpos"), py::arg("qvel"),
        py::arg("qacc"));
  m.def("mass_matrix", &mass_matrix, py::arg("model"), py::arg("data"), py::arg("qpos"));
  m.def("bias", &bias, py::arg("model"), py::arg("data"), py::arg("qpos"), py::arg("qvel"));
  m.def("kinematics", &kinematics, py::arg("model"), py::arg("data"), py::arg("qpos"));
  m.def("frame_jacobians", &frame_jacobians, py::arg("model"), py::arg("data"), py::arg("qpos"));
  m.def("aero", &aero, py::arg("model"), py::arg("data"), py::arg("qpos"), py::arg("qvel"));
  m.def("propulsion_wrench", &propulsion_wrench, py::arg("model"), py::arg("data"),
        py::arg("thrust"));
  m.def("power", &power, py::arg("model"), py::arg("data"), py::arg("qvel"), py::arg("tau"),
        py::arg("thrust"));

  py::class_<Target>(m, "Target")
      .def(py::init<>())
      .def_readwrite("value", &Target::value)
      .def_readwrite("tolerance", &Target::tolerance)
      .def_readwrite("weight", &Target::weight)
      .def_readwrite("hard", &Target::hard);
  py::class_<Checkpoint>(m, "Checkpoint")
      .def(py::init<>())
      .def_readwrite("knot", &Checkpoint::knot)
      .def_readwrite("position", &Checkpoint::position)
      .def_readwrite("velocity", &Checkpoint::velocity)
      .def_readwrite("velocity_in_body", &Checkpoint::velocity_in_body)
      .def_readwrite("orientation", &Checkpoint::orientation)
      .def_readwrite("angular_velocity", &Checkpoint::angular_velocity);
  py::class_<Obstacle> obstacle(m, "Obstacle");
  py::enum_<Obstacle::Kind>(obstacle, "Kind")
      .value("Sphere", Obstacle::Kind::Sphere)
      .value("Cylinder", Obstacle::Kind::Cylinder)
      .value("HalfSpace", Obstacle::Kind::HalfSpace);
  obstacle.def(py::init<>())
      .def_readwrite("kind", &Obstacle::kind)
      .def_readwrite("center", &Obstacle::center)
      .def_readwrite("radius", &Obstacle::radius)
      .def_readwrite("normal", &Obstacle::normal)
      .def_readwrite("offset", &Obstacle::offset);
  py::class_<InitialState>(m, "InitialState")
      .def(py::init<>())
      .def_readwrite("position", &InitialState::position)
      .def_readwrite("quaternion", &InitialState::quaternion)
      .def_readwrite("velocity", &InitialState::velocity)
      .def_readwrite("angular_velocity", &InitialState::angular_velocity)
      .def_readwrite("joint_positions", &InitialState::joint_positions);
  py::class_<Environment>(m, "Environment")
      .def(py::init<>())
      .def_readwrite("gravity", &Environment::gravity)
      .def_readwrite("wind", &Environment::wind)
      .def_readwrite("air_density", &Environment::air_density)
      .def_readwrite("air_viscosity", &Environment::air_viscosity);
  py::class_<Scenario>(m, "Scenario")
      .def(py::init<>())
      .def_readwrite("name", &Scenario::name)
      .def_readwrite("knots", &Scenario::knots)
      .def_readwrite("initial", &Scenario::initial)
      .def_readwrite("checkpoints", &Scenario::checkpoints)
      .def_readwrite("obstacles", &Scenario::obstacles)
      .def_readwrite("environment", &Scenario::environment);
  py::class_<Limits>(m, "Limits")
      .def(py::init<>())
      .def_readwrite("joint_position_lower", &Limits::joint_position_lower)
      .def_readwrite("joint_position_upper", &Limits::joint_position_upper)
      .def_readwrite("joint_velocity", &Limits::joint_velocity)
      .def_readwrite("joint_acceleration", &Limits::joint_acceleration)
      .def_readwrite("joint_torque", &Limits::joint_torque)
      .def_readwrite("joint_torque_rate", &Limits::joint_torque_rate)
      .def_readwrite("thrust", &Limits::thrust)
      .def_readwrite("thrust_rate", &Limits::thrust_rate)
      .def_readwrite("alpha", &Limits::alpha)
      .def_readwrite("beta", &Limits::beta)
      .def_readwrite("speed", &Limits::speed)
      .def_readwrite("angular_rate", &Limits::angular_rate)
      .def_readwrite("angular_acceleration", &Limits::angular_acceleration)
      .def_readwrite("time_step_min", &Limits::time_step_min)
      .def_readwrite("time_step_max", &Limits::time_step_max);
  py::class_<SolveOptions>(m, "SolveOptions")
      .def(py::init<>())
      .def_readwrite("controller_weight", &SolveOptions::controller_weight)
      .def_readwrite("tolerance", &SolveOptions::tolerance)
      .def_readwrite("acceptable_tolerance", &SolveOptions::acceptable_tolerance)
      .def_readwrite("max_iterations", &SolveOptions::max_iterations)
      .def_readwrite("max_cpu_time", &SolveOptions::max_cpu_time)
      .def_readwrite("linear_solver", &SolveOptions::linear_solver)
      .def_readwrite("print_level", &SolveOptions::print_level)
      .def_readwrite("retry", &SolveOptions::retry)
      .def_readwrite("max_restoration_iterations", &SolveOptions::max_restoration_iterations)
      .def_readwrite("acceptable_is_success", &SolveOptions::acceptable_is_success)
      .def_readwrite("joint_acceleration_weight", &SolveOptions::joint_acceleration_weight)
      .def_readwrite("derivative_test", &SolveOptions::derivative_test)
      .def_readwrite("log_blocking_bounds", &SolveOptions::log_blocking_bounds)
      .def_readwrite("ldl_factorization", &SolveOptions::ldl_factorization)
      .def_readwrite("ldl_relaxation", &SolveOptions::ldl_relaxation)
      .def_readwrite("ldl_dump_kkt", &SolveOptions::ldl_dump_kkt)
      .def_readwrite("ipopt", &SolveOptions::ipopt);

  py::class_<Trajectory> traj(m, "Trajectory");
  traj.def(py::init<>());
#define MD_FIELD(name) traj.def_readwrite(#name, &Trajectory::name)
  MD_FIELD(success);
  MD_FIELD(status);
  MD_FIELD(status_text);
  MD_FIELD(diagnosis);
  MD_FIELD(iterations);
  MD_FIELD(attempts);
  MD_FIELD(attempt);
  MD_FIELD(solve_time);
  MD_FIELD(function_time);
  MD_FIELD(linear_solver_time);
  MD_FIELD(factorizations);
  MD_FIELD(perturbed_pivots);
  MD_FIELD(mumps_fallbacks);
  MD_FIELD(objective);
  MD_FIELD(mission_time);
  MD_FIELD(energy);
  MD_FIELD(propeller_energy);
  MD_FIELD(joint_energy);
  MD_FIELD(max_violation);
  MD_FIELD(time);
  MD_FIELD(time_steps);
  MD_FIELD(joint_positions);
  MD_FIELD(joint_velocities);
  MD_FIELD(joint_accelerations);
  MD_FIELD(joint_torques);
  MD_FIELD(joint_torque_rates);
  MD_FIELD(position);
  MD_FIELD(velocity);
  MD_FIELD(acceleration);
  MD_FIELD(quaternion);
  MD_FIELD(angular_velocity);
  MD_FIELD(angular_acceleration);
  MD_FIELD(thrust);
  MD_FIELD(thrust_rate);
  MD_FIELD(aero_angles);
  MD_FIELD(air_velocity);
  MD_FIELD(aero_coefficients);
  MD_FIELD(power);
  MD_FIELD(variables);
  MD_FIELD(constraint_multipliers);
  MD_FIELD(bound_multipliers_lower);
  MD_FIELD(bound_multipliers_upper);
#undef MD_FIELD

  // The per-knot function of the optimiser and its derivatives, dense, for tests and tools.
  // Variant: joints per wing (int) or "fw" for the fixed wing.
  auto functions_of = [](const py::object& variant) -> const VariantFunctions& {
    if (py::isinstance<py::str>(variant)) {
      if (variant.cast<std::string>() == "fw") return fixed_wing_functions();
      throw std::invalid_argument("variant must be joints per wing 0..3 or 'fw', got '" +
                                  variant.cast<std::string>() + "'");
    }
    return variant_functions(variant.cast<int>());
  };
  auto knot_call = [=](const py::object& variant, int which, const Eigen::VectorXd& x,
                      const Eigen::VectorXd& x_prev, double dt, const Eigen::VectorXd& params,
                      const Eigen::VectorXd& lambda) {
    const auto& v = functions_of(variant);
    const GeneratedFunction* f = which == 0 ? v.knot : which == 1 ? v.knot_jac : v.knot_hess;
    Evaluator e(*f);
    auto check = [&](const Eigen::VectorXd& a, int i, const char* what) {
      if (a.size() != e.sparsity_in(i).nnz())
        throw std::invalid_argument(std::string(what) + " must have " +
                                    std::to_string(e.sparsity_in(i).nnz()) + " entries");
    };
    check(x, 0, "x");
    check(x_prev, 1, "x_prev");
    check(params, 3, "params");
    std::vector<const double*> in = {x.data(), x_prev.data(), &dt, params.data()};
    if (which == 2) {
      check(lambda, 4, "lambda");
      in.push_back(lambda.data());
    }
    const Sparsity& sp = e.sparsity_out(0);
    std::vector<double> nz(sp.nnz());
    e(in, {nz.data()});
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(sp.rows, sp.cols);
    for (int c = 0; c < sp.cols; ++c)
      for (int k = sp.colind[c]; k < sp.colind[c + 1]; ++k) out(sp.row[k], c) = nz[k];
    return out;
  };
  m.def("knot", [=](const py::object& n, const Eigen::VectorXd& x, const Eigen::VectorXd& xp, double dt,
                    const Eigen::VectorXd& p) { return knot_call(n, 0, x, xp, dt, p, {}); });
  m.def("knot_jacobian", [=](const py::object& n, const Eigen::VectorXd& x, const Eigen::VectorXd& xp, double dt,
                             const Eigen::VectorXd& p) { return knot_call(n, 1, x, xp, dt, p, {}); });
  m.def("knot_hessian", [=](const py::object& n, const Eigen::VectorXd& x, const Eigen::VectorXd& xp, double dt,
                            const Eigen::VectorXd& p, const Eigen::VectorXd& lam) {
    return knot_call(n, 2, x, xp, dt, p, lam);
  }, "Lower triangle of the Hessian of lambda . y with respect to z = [x, x_prev, dt].");

  m.def(
      "benchmark_knot",
      [=](const py::object& n, const Eigen::VectorXd& x, const Eigen::VectorXd& xp, double dt,
         const Eigen::VectorXd& p, const Eigen::VectorXd& lam, int repeats) {
        // median wall time of one evaluation of the knot function, its Jacobian and Hessian, with
        // the buffers the optimiser uses (no Python in the timed loop)
        const auto& v = functions_of(n);
        py::dict out;
        for (auto [name, f] : {std::pair{"value", v.knot}, {"jacobian", v.knot_jac},
                               {"hessian", v.knot_hess}}) {
          Evaluator e(*f);
          std::vector<double> res(e.sparsity_out(0).nnz());
          std::vector<const double*> in = {x.data(), xp.data(), &dt, p.data()};
          if (f == v.knot_hess) in.push_back(lam.data());
          std::vector<double> times;
          for (int r = 0; r < repeats; ++r) {
            auto t0 = std::chrono::steady_clock::now();
            for (int i = 0; i < 100; ++i) e(in, {res.data()});
            times.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 100);
          }
          std::sort(times.begin(), times.end());
          out[name] = times[times.size() / 2];
        }
        return out;
      },
      py::arg("joints_per_wing"), py::arg("x"), py::arg("x_prev"), py::arg("dt"), py::arg("params"),
      py::arg("lam"), py::arg("repeats") = 21);


  // The NLP that solve() hands to Ipopt, evaluated at any point: for the tests of its derivatives
  // (tests/python/test_nlp_derivatives.py) and for tools that inspect a mission's problem.
  py::class_<NlpEvaluation>(m, "Transcription",
                            "The assembled NLP of a solve: variables are the knot variables of "
                            "knots 0..N, then one time step per knot 1..N. Sparse matrices are "
                            "(rows, cols) structures with values in the same order; duplicates "
                            "add up; the Hessian is the lower triangle (row >= col).")
      .def(py::init<const Model&, const Scenario&, const Limits&, const SolveOptions&>(),
           py::arg("model"), py::arg("scenario"), py::arg("limits"),
           py::arg("options") = SolveOptions(),
           "Raises ValueError for a scenario or limits that validate() refuses. The options' "
           "controller_weight and joint_acceleration_weight enter the cost.")
      .def_property_readonly("n_variables", [](NlpEvaluation& e) { return e.t.n_variables(); })
      .def_property_readonly("n_constraints",
                             [](NlpEvaluation& e) { return e.t.n_constraints(); })
      .def_property_readonly("knots", [](NlpEvaluation& e) { return e.t.knots(); })
      .def_property_readonly("nx", [](NlpEvaluation& e) { return e.t.nx(); },
                             "Knot variables per knot.")
      .def("variable",
           [](NlpEvaluation& e, int knot, int local) { return e.t.variable(knot, local); },
           py::arg("knot"), py::arg("local"), "Index of knot variable `local` of `knot`.")
      .def("time_step_variable",
           [](NlpEvaluation& e, int knot) { return e.t.time_step_variable(knot); }, py::arg("knot"),
           "Index of the time step dt_knot (knots 1..N).")
      .def_property_readonly("x_lower", [](NlpEvaluation& e) { return to_vector(e.t.x_lower()); })
      .def_property_readonly("x_upper", [](NlpEvaluation& e) { return to_vector(e.t.x_upper()); })
      .def_property_readonly("g_lower", [](NlpEvaluation& e) { return to_vector(e.t.g_lower()); })
      .def_property_readonly("g_upper", [](NlpEvaluation& e) { return to_vector(e.t.g_upper()); })
      .def("initial_guess",
           [](NlpEvaluation& e) {
             e.t.invalidate();
             return to_vector(detail::initial_guess(e.t, e.model, e.scenario, e.limits));
           },
           "The start point of solve()'s first attempt.")
      .def("objective", [](NlpEvaluation& e, const Eigen::VectorXd& x) {
             return e.t.objective(e.point(x));
           }, py::arg("x"))
      .def("objective_gradient",
           [](NlpEvaluation& e, const Eigen::VectorXd& x) {
             Eigen::VectorXd g(e.t.n_variables());
             e.t.objective_gradient(e.point(x), g.data());
             return g;
           },
           py::arg("x"))
      .def("constraints",
           [](NlpEvaluation& e, const Eigen::VectorXd& x) {
             Eigen::VectorXd g(e.t.n_constraints());
             e.t.constraints(e.point(x), g.data());
             return g;
           },
           py::arg("x"))
      .def("jacobian_structure",
           [](NlpEvaluation& e) {
             return py::make_tuple(to_vector(e.t.jacobian_rows()), to_vector(e.t.jacobian_cols()));
           })
      .def("jacobian",
           [](NlpEvaluation& e, const Eigen::VectorXd& x) {
             Eigen::VectorXd v(e.t.jacobian_nnz());
             e.t.jacobian(e.point(x), v.data());
             return v;
           },
           py::arg("x"), "Values of the constraint Jacobian, in jacobian_structure()'s order.")
      .def("hessian_structure",
           [](NlpEvaluation& e) {
             return py::make_tuple(to_vector(e.t.hessian_rows()), to_vector(e.t.hessian_cols()));
           })
      .def("hessian",
           [](NlpEvaluation& e, const Eigen::VectorXd& x, double obj_factor,
              const Eigen::VectorXd& lambda) {
             if (lambda.size() != e.t.n_constraints())
               throw std::invalid_argument("lambda must have n_constraints = " +
                                           std::to_string(e.t.n_constraints()) + " entries, got " +
                                           std::to_string(lambda.size()));
             Eigen::VectorXd v(e.t.hessian_nnz());
             e.t.hessian(e.point(x), obj_factor, lambda.data(), v.data());
             return v;
           },
           py::arg("x"), py::arg("obj_factor"), py::arg("lambda"),
           "Values of the Hessian of obj_factor * f + lambda . g, in hessian_structure()'s order.")
      .def("describe_constraint",
           [](NlpEvaluation& e, int i) { return e.t.describe_constraint(i); }, py::arg("row"));

  m.def("check_ipopt_options", &check_ipopt_options, py::arg("options"),
        "Raises ValueError for an Ipopt option Ipopt does not know or a value it refuses.");
  m.def("ldl_solver_available", &ldl_solver_available,
        "Whether this build has the LDL^T linear solver (SolveOptions.linear_solver = 'ldl').");
  m.def(
      "build_info",
      [] {
        // the vector instructions this translation unit (compiled like the core) may use
        py::list isa;
#ifdef __SSE4_2__
        isa.append("sse4.2");
#endif
#ifdef __AVX__
        isa.append("avx");
#endif
#ifdef __AVX2__
        isa.append("avx2");
#endif
#ifdef __FMA__
        isa.append("fma");
#endif
#ifdef __AVX512F__
        isa.append("avx512f");
#endif
        py::dict d;
        d["version"] = MORPHDRONE_BUILD_VERSION;
        d["ldl"] = ldl_solver_available();
        d["ldl_state"] = MORPHDRONE_BUILD_LDL_STATE;
        d["native"] = static_cast<bool>(MORPHDRONE_BUILD_NATIVE);
        d["arch_flags"] = MORPHDRONE_BUILD_ARCH_FLAGS;
        d["instruction_sets"] = isa;
        d["eigen_max_align_bytes"] = EIGEN_MAX_ALIGN_BYTES;
        d["eigen_version"] = std::to_string(EIGEN_WORLD_VERSION) + "." +
                             std::to_string(EIGEN_MAJOR_VERSION) + "." +
                             std::to_string(EIGEN_MINOR_VERSION);
        d["generated_code_optimisation"] = MORPHDRONE_BUILD_GENERATED_OPT;
        d["build_type"] = MORPHDRONE_BUILD_TYPE;
        d["compiler"] = MORPHDRONE_BUILD_COMPILER;
        d["ipopt_version"] = MORPHDRONE_BUILD_IPOPT_VERSION;
        d["ipopt_libraries"] = MORPHDRONE_BUILD_IPOPT_LIBRARIES;
        d["lapack_libraries"] = MORPHDRONE_BUILD_LAPACK_LIBRARIES;
        return d;
      },
      "Facts of this build: LDL^T solver, native-code flags, Ipopt, LAPACK/BLAS, compiler.");
  m.def("validate", &validate, py::arg("model"), py::arg("scenario"), py::arg("limits"));
  m.def("initial_state_infeasibility", &initial_state_infeasibility, py::arg("model"),
        py::arg("scenario"), py::arg("limits"),
        "Why the scenario's initial state cannot be held (a servo short of torque at knot 0), "
        "or '' when it can.");
  m.def(
      "solve",
      [](const Model& model, const Scenario& scenario, const Limits& limits,
         const SolveOptions& options, const Trajectory* warm_start) {
        py::gil_scoped_release release;  // solves on several Python threads run in parallel
        return solve(model, scenario, limits, options, warm_start);
      },
      py::arg("model"), py::arg("scenario"), py::arg("limits"), py::arg("options") = SolveOptions(),
      py::arg("warm_start") = nullptr);

  // morphdrone::Solver (solver.hpp): one per thread; solve() releases the GIL, so Solver objects
  // on different Python threads solve in parallel.
  py::class_<Solver> solver(m, "Solver");
  py::enum_<Solver::Start>(solver, "Start")
      .value("previous", Solver::Start::previous)
      .value("guess", Solver::Start::guess);
  solver
      .def(py::init<const Model&, const Scenario&, const Limits&, const SolveOptions&>(),
           py::arg("model"), py::arg("scenario"), py::arg("limits"),
           py::arg("options") = SolveOptions())
      .def("set_initial_state", &Solver::set_initial_state, py::arg("initial"))
      .def("set_parameters", &Solver::set_parameters, py::arg("parameters"))
      .def("set_limits", &Solver::set_limits, py::arg("limits"))
      .def("set_scenario", &Solver::set_scenario, py::arg("scenario"))
      .def(
          "solve",
          [](Solver& s, Solver::Start start) {
            py::gil_scoped_release release;
            return s.solve(start);
          },
          py::arg("start") = Solver::Start::previous)
      .def(
          "solve",
          [](Solver& s, const Trajectory& warm_start) {
            py::gil_scoped_release release;
            return s.solve(warm_start);
          },
          py::arg("warm_start"))
      .def("reset", &Solver::reset)
      .def_property_readonly("has_last", &Solver::has_last)
      .def("last", &Solver::last)
      .def_property_readonly("model", &Solver::model)
      .def_property_readonly("scenario", &Solver::scenario)
      .def_property_readonly("limits", &Solver::limits)
      .def_property_readonly("options", &Solver::options);
}
