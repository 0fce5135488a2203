// Ipopt interface, initial guess and result extraction of one trajectory optimisation.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "transcription.hpp"

namespace morphdrone {
namespace {

using Ipopt::Index;
using Ipopt::Number;

std::string field_error(const std::string& field, const std::string& what) {
  return "scenario field '" + field + "': " + what;
}

void check_finite(const Eigen::MatrixXd& v, const std::string& field) {
  if (!v.allFinite()) throw std::invalid_argument(field_error(field, "has NaN or infinite values"));
}

// Ipopt TNLP over a Transcription.
class Nlp : public Ipopt::TNLP {
 public:
  Nlp(Transcription& t, std::vector<double> start) : t_(t), start_(std::move(start)) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = t_.n_variables();
    m = t_.n_constraints();
    nnz_jac = t_.jacobian_nnz();
    nnz_h = t_.hessian_nnz();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    std::copy(t_.x_lower().begin(), t_.x_lower().end(), xl);
    std::copy(t_.x_upper().begin(), t_.x_upper().end(), xu);
    std::copy(t_.g_lower().begin(), t_.g_lower().end(), gl);
    std::copy(t_.g_upper().begin(), t_.g_upper().end(), gu);
    (void)n;
    (void)m;
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool new_x, Number& f) override {
    if (new_x) t_.invalidate();
    f = t_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool new_x, Number* g) override {
    if (new_x) t_.invalidate();
    t_.objective_gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    if (new_x) t_.invalidate();
    t_.constraints(x, g);
    for (Index i = 0; i < m; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* row, Index* col,
                  Number* values) override {
    if (values == nullptr) {
      for (Index i = 0; i < nele; ++i) {
        row[i] = t_.jacobian_rows()[i];
        col[i] = t_.jacobian_cols()[i];
      }
      return true;
    }
    if (new_x) t_.invalidate();
    t_.jacobian(x, values);
    return true;
  }
  bool eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda,
              bool, Index nele, Index* row, Index* col, Number* values) override {
    if (values == nullptr) {
      for (Index i = 0; i < nele; ++i) {
        row[i] = t_.hessian_rows()[i];
        col[i] = t_.hessian_cols()[i];
      }
      return true;
    }
    if (new_x) t_.invalidate();
    t_.hessian(x, obj_factor, lambda, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_.assign(x, x + n);
    objective_ = obj;
  }

  std::vector<double> solution_;
  double objective_ = 0.0;

 private:
  Transcription& t_;
  std::vector<double> start_;
};

Eigen::Vector4d quat_multiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  Eigen::Vector4d r;
  r[0] = a[0] * b[0] - a.tail<3>().dot(b.tail<3>());
  r.tail<3>() = a[0] * b.tail<3>() + b[0] * a.tail<3>() + a.tail<3>().cross(b.tail<3>());
  return r;
}

Eigen::Vector4d quat_from_yaw_pitch(double yaw, double pitch) {
  Eigen::Vector4d qz(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  Eigen::Vector4d qy(std::cos(pitch / 2), 0, std::sin(pitch / 2), 0);
  return quat_multiply(qz, qy);
}

// Initial guess: steady flight at the initial speed along the polyline through the checkpoint
// positions, with the lifted aerodynamic variables consistent with each knot's state and the thrust
// and pitch trimmed at the first knot for straight flight.
std::vector<double> initial_guess(Transcription& t, const Model& model, const Scenario& sc,
                                  const Limits& limits) {
  const int N = sc.knots, nj = model.n_joints();
  layout::KnotVariables xv{nj};
  layout::KnotOutputs yo{nj};
  std::vector<double> x(t.n_variables(), 0.0);
  // waypoints at checkpoint knots
  std::vector<std::pair<int, Eigen::Vector3d>> way = {{0, sc.initial.position}};
  for (const auto& c : sc.checkpoints) {
    Eigen::Vector3d p = c.position ? c.position->value : way.back().second;
    if (!c.position) {
      // no position: continue straight at the initial speed
      double dt = 0.05;
      p = way.back().second + sc.initial.velocity * dt * (c.knot - way.back().first);
    }
    way.push_back({c.knot, p});
  }
  double speed = std::max(sc.initial.velocity.norm(), 3.0);
  for (int s = 0; s < t.n_segments(); ++s) {
    double len = (way[s + 1].second - way[s].second).norm();
    double dt = len / (speed * (way[s + 1].first - way[s].first));
    dt = std::min(std::max(dt, limits.time_step_min), limits.time_step_max);
    x[t.time_step_variable(s)] = dt;
  }
  double pitch_trim = 0.0, thrust = 0.3 * limits.thrust;
  for (int k = 0; k <= N; ++k) {
    int s = k == 0 ? 0 : t.segment_of(k);
    double frac = double(k - way[s].first) / double(way[s + 1].first - way[s].first);
    frac = std::min(std::max(frac, 0.0), 1.0);
    Eigen::Vector3d dir = way[s + 1].second - way[s].second;
    Eigen::Vector3d pos = way[s].second + frac * dir;
    if (dir.norm() < 1e-9) dir = Eigen::Vector3d::UnitX();
    dir.normalize();
    double* xk = x.data() + t.variable(k, 0);
    for (int i = 0; i < 3; ++i) {
      xk[xv.p() + i] = pos[i];
      xk[xv.v() + i] = speed * dir[i];
    }
    Eigen::Vector4d q = quat_from_yaw_pitch(std::atan2(dir.y(), dir.x()), pitch_trim);
    if (k == 0) q = sc.initial.quaternion;
    for (int i = 0; i < 4; ++i) xk[xv.q() + i] = q[i];
    xk[xv.u()] = thrust;
    if (k == 0)
      for (int i = 0; i < 3; ++i) {
        xk[xv.v() + i] = sc.initial.velocity[i];
        xk[xv.omega() + i] = sc.initial.angular_velocity[i];
      }
  }
  // lifted aerodynamic variables: y = lifted - value, so two passes make them consistent
  for (int pass = 0; pass < 2; ++pass) {
    t.invalidate();
    for (int k = 0; k <= N; ++k) {
      const Eigen::VectorXd& y = t.outputs(x.data(), k);
      double* xk = x.data() + t.variable(k, 0);
      if (pass == 0)
        for (int i = 0; i < 9; ++i) xk[xv.air_velocity() + i] -= y[yo.air_velocity() + i];
      else
        for (int i = 0; i < 18; ++i)
          xk[xv.aero_coefficients() + i] -= y[yo.aero_coefficients() + i];
    }
  }
  t.invalidate();
  return x;
}

void fill_result(Transcription& t, const Model& model, const Scenario& sc,
                 const std::vector<double>& x, Trajectory& r) {
  const int N = sc.knots, nj = model.n_joints(), nx = t.nx();
  layout::KnotVariables xv{nj};
  layout::KnotOutputs yo{nj};
  auto block = [&](int offset, int rows) {
    Eigen::MatrixXd m(rows, N + 1);
    for (int k = 0; k <= N; ++k)
      for (int i = 0; i < rows; ++i) m(i, k) = x[t.variable(k, offset + i)];
    return m;
  };
  r.variables = block(0, nx);
  r.joint_positions = block(xv.s(), nj);
  r.joint_velocities = block(xv.s_dot(), nj);
  r.joint_accelerations = block(xv.s_ddot(), nj);
  r.joint_torques = block(xv.tau(), nj);
  r.joint_torque_rates = block(xv.tau_dot(), nj);
  r.position = block(xv.p(), 3);
  r.velocity = block(xv.v(), 3);
  r.acceleration = block(xv.v_dot(), 3);
  r.quaternion = block(xv.q(), 4);
  r.angular_velocity = block(xv.omega(), 3);
  r.angular_acceleration = block(xv.omega_dot(), 3);
  r.thrust = block(xv.u(), 1).row(0).transpose();
  r.thrust_rate = block(xv.u_dot(), 1).row(0).transpose();
  r.air_velocity = block(xv.air_velocity(), 9);
  r.aero_coefficients = block(xv.aero_coefficients(), 18);
  r.time_steps = Eigen::VectorXd::Zero(N + 1);
  r.time = Eigen::VectorXd::Zero(N + 1);
  for (int k = 1; k <= N; ++k) {
    r.time_steps[k] = x[t.time_step_variable(t.segment_of(k))];
    r.time[k] = r.time[k - 1] + r.time_steps[k];
  }
  r.mission_time = r.time[N];
  // aerodynamic angles and the power split
  Model m = model;
  m.parameters.head<6>() << sc.environment.gravity, sc.environment.wind, sc.environment.air_density,
      sc.environment.air_viscosity;
  Data data(m);
  r.aero_angles.resize(6, N + 1);
  r.power.resize(1 + nj, N + 1);
  t.invalidate();
  for (int k = 0; k <= N; ++k) {
    const Eigen::VectorXd& y = t.outputs(x.data(), k);
    r.aero_angles.col(k) = y.segment(yo.aero_angles(), 6);
    Eigen::VectorXd qvel = Eigen::VectorXd::Zero(6 + nj);
    qvel.tail(nj) = r.joint_velocities.col(k);
    r.power.col(k) = power(m, data, qvel, r.joint_torques.col(k), r.thrust[k]);
  }
  r.joint_energy = Eigen::VectorXd::Zero(nj);
  r.propeller_energy = 0.0;
  for (int k = 1; k <= N; ++k) {
    r.propeller_energy += r.power(0, k) * r.time_steps[k];
    if (nj) r.joint_energy += r.power.col(k).tail(nj) * r.time_steps[k];
  }
  r.energy = r.propeller_energy + r.joint_energy.sum();
  // largest violation of constraints and bounds
  std::vector<double> g(t.n_constraints());
  t.constraints(x.data(), g.data());
  double viol = 0.0;
  for (int i = 0; i < t.n_constraints(); ++i)
    viol = std::max({viol, t.g_lower()[i] - g[i], g[i] - t.g_upper()[i]});
  for (int i = 0; i < t.n_variables(); ++i)
    viol = std::max({viol, t.x_lower()[i] - x[i], x[i] - t.x_upper()[i]});
  r.max_violation = viol;
}

}  // namespace

void validate(const Model& model, const Scenario& sc, const Limits& limits) {
  const int nj = model.n_joints();
  if (sc.knots < 2 || sc.knots > 100000)
    throw std::invalid_argument(field_error("knots", "must be between 2 and 100000, got " +
                                                         std::to_string(sc.knots)));
  if (sc.checkpoints.empty())
    throw std::invalid_argument(field_error("checkpoints", "a scenario needs at least one checkpoint"));
  int last = 0;
  for (size_t i = 0; i < sc.checkpoints.size(); ++i) {
    const auto& c = sc.checkpoints[i];
    std::string f = "checkpoints[" + std::to_string(i) + "]";
    if (c.knot <= last || c.knot > sc.knots)
      throw std::invalid_argument(field_error(
          f + ".knot", "must increase strictly within 1.." + std::to_string(sc.knots) + ", got " +
                           std::to_string(c.knot)));
    last = c.knot;
    for (const auto* t : {&c.position, &c.velocity, &c.orientation, &c.angular_velocity})
      if (*t) {
        check_finite((*t)->value, f);
        check_finite((*t)->tolerance, f);
        if ((*t)->hard && ((*t)->tolerance.array() < 0).any())
          throw std::invalid_argument(field_error(f, "tolerances must be >= 0"));
        if (!(*t)->hard && !((*t)->weight > 0) )
          throw std::invalid_argument(field_error(f, "a soft target needs a weight > 0"));
      }
  }
  if (last != sc.knots)
    throw std::invalid_argument(
        field_error("checkpoints", "the last checkpoint must be at knot N = " +
                                       std::to_string(sc.knots) + ", got " + std::to_string(last)));
  check_finite(sc.initial.position, "initial.position");
  check_finite(sc.initial.velocity, "initial.velocity");
  check_finite(sc.initial.angular_velocity, "initial.angular_velocity");
  check_finite(sc.initial.quaternion, "initial.quaternion");
  if (std::abs(sc.initial.quaternion.norm() - 1.0) > 1e-6)
    throw std::invalid_argument(field_error("initial.quaternion", "must have unit norm"));
  if (sc.initial.joint_positions.size() != 0 && sc.initial.joint_positions.size() != nj)
    throw std::invalid_argument(field_error("initial.joint_positions",
                                            "must have " + std::to_string(nj) + " entries"));
  const Environment& e = sc.environment;
  if (!(e.air_density > 0) || !(e.air_viscosity > 0) || !(e.gravity >= 0) || !e.wind.allFinite())
    throw std::invalid_argument(field_error(
        "environment", "air density and viscosity must be > 0, gravity >= 0, wind finite"));
  for (size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& o = sc.obstacles[i];
    std::string f = "obstacles[" + std::to_string(i) + "]";
    check_finite(o.center, f + ".center");
    check_finite(o.normal, f + ".normal");
    if (!std::isfinite(o.radius) || o.radius < 0)
      throw std::invalid_argument(field_error(f + ".radius", "must be finite and >= 0"));
    const Eigen::Vector3d& p = sc.initial.position;
    bool inside = false;
    switch (o.kind) {
      case Obstacle::Kind::Sphere: inside = (p - o.center).norm() < o.radius; break;
      case Obstacle::Kind::Cylinder: inside = (p - o.center).head<2>().norm() < o.radius; break;
      case Obstacle::Kind::HalfSpace:
        if (o.normal.norm() < 1e-12)
          throw std::invalid_argument(field_error(f + ".normal", "must be non-zero"));
        inside = o.normal.normalized().dot(p) < o.offset;
        break;
    }
    if (inside)
      throw std::invalid_argument(field_error(f, "contains the initial position"));
  }
  auto check_vec = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != nj)
      throw std::invalid_argument(std::string("limits.") + name + " must have " +
                                  std::to_string(nj) + " entries");
    check_finite(v, std::string("limits.") + name);
  };
  check_vec(limits.joint_position_lower, "joint_position_lower");
  check_vec(limits.joint_position_upper, "joint_position_upper");
  check_vec(limits.joint_velocity, "joint_velocity");
  check_vec(limits.joint_acceleration, "joint_acceleration");
  check_vec(limits.joint_torque, "joint_torque");
  check_vec(limits.joint_torque_rate, "joint_torque_rate");
  if (!(limits.thrust > 0) || !(limits.thrust_rate > 0))
    throw std::invalid_argument("limits.thrust and limits.thrust_rate must be > 0");
  if (!(limits.time_step_min > 0) || !(limits.time_step_max > limits.time_step_min))
    throw std::invalid_argument("limits: need 0 < time_step_min < time_step_max");
}

Trajectory solve(const Model& model, const Scenario& scenario, const Limits& limits,
                 const SolveOptions& options, const Trajectory* warm_start) {
  validate(model, scenario, limits);
  const auto t0 = std::chrono::steady_clock::now();
  Transcription t(model, scenario, limits, options);
  std::vector<double> start;
  if (warm_start && warm_start->variables.rows() == t.nx() &&
      warm_start->variables.cols() == scenario.knots + 1) {
    start.assign(t.n_variables(), 0.0);
    for (int k = 0; k <= scenario.knots; ++k)
      for (int i = 0; i < t.nx(); ++i) start[t.variable(k, i)] = warm_start->variables(i, k);
    for (int k = 1; k <= scenario.knots; ++k)
      start[t.time_step_variable(t.segment_of(k))] = warm_start->time_steps[k];
  } else {
    start = initial_guess(t, model, scenario, limits);
  }

  Trajectory result;
  const int attempts = options.retry ? 2 : 1;
  std::vector<double> best;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& o = *app->Options();
    o.SetNumericValue("tol", options.tolerance);
    o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetNumericValue("max_cpu_time", options.max_cpu_time);
    o.SetStringValue("linear_solver", options.linear_solver);
    o.SetIntegerValue("print_level", options.print_level);
    o.SetStringValue("sb", "yes");  // no banner
    o.SetStringValue("mu_strategy", attempt == 0 ? "adaptive" : "monotone");
    o.SetNumericValue("bound_push", 1e-6);
    o.SetNumericValue("bound_frac", 1e-6);
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      result.status_text = "Ipopt initialisation failed (bad option?)";
      break;
    }
    Ipopt::SmartPtr<Nlp> nlp = new Nlp(t, start);
    Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    result.attempts = attempt + 1;
    result.status = static_cast<int>(status);
    if (Ipopt::IsValid(app->Statistics())) result.iterations += app->Statistics()->IterationCount();
    result.success = status == Ipopt::Solve_Succeeded;
    if (!nlp->solution_.empty()) {
      best = nlp->solution_;
      result.objective = nlp->objective_;
    }
    switch (status) {
      case Ipopt::Solve_Succeeded: result.status_text = "Solve_Succeeded"; break;
      case Ipopt::Solved_To_Acceptable_Level: result.status_text = "Solved_To_Acceptable_Level"; break;
      case Ipopt::Infeasible_Problem_Detected: result.status_text = "Infeasible_Problem_Detected"; break;
      case Ipopt::Maximum_Iterations_Exceeded: result.status_text = "Maximum_Iterations_Exceeded"; break;
      case Ipopt::Maximum_CpuTime_Exceeded: result.status_text = "Maximum_CpuTime_Exceeded"; break;
      case Ipopt::Restoration_Failed: result.status_text = "Restoration_Failed"; break;
      case Ipopt::Error_In_Step_Computation: result.status_text = "Error_In_Step_Computation"; break;
      case Ipopt::Invalid_Number_Detected: result.status_text = "Invalid_Number_Detected"; break;
      default: result.status_text = "Ipopt status " + std::to_string(static_cast<int>(status));
    }
    if (result.success) break;
  }
  if (best.empty()) best = start;
  fill_result(t, model, scenario, best, result);
  result.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace morphdrone
