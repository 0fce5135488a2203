// A Trajectory from the NLP's variables (results.hpp).
#include "solver/results.hpp"

#include <algorithm>
#include <cstdio>

namespace morphdrone {
namespace detail {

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
  r.time_steps = Eigen::VectorXd::Zero(N + 1);
  r.time = Eigen::VectorXd::Zero(N + 1);
  for (int k = 1; k <= N; ++k) {
    r.time_steps[k] = x[t.time_step_variable(k)];
    r.time[k] = r.time[k - 1] + r.time_steps[k];
  }
  r.mission_time = r.time[N];
  // aerodynamic angles and the power split
  const Model& m = t.model();  // the scenario's environment, as the transcription wrote it
  Data data(m);
  r.aero_angles.resize(6, N + 1);
  r.aero_coefficients.resize(18, N + 1);
  r.power.resize(1 + nj, N + 1);
  t.invalidate();
  for (int k = 0; k <= N; ++k) {
    const Eigen::VectorXd& y = t.outputs(x.data(), k);
    r.aero_angles.col(k) = y.segment(yo.aero_angles(), 6);
    r.aero_coefficients.col(k) = y.segment(yo.aero_coefficients(), 18);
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
  r.max_violation = max_violation(t, x);
}

double max_violation(Transcription& t, const std::vector<double>& x) {
  t.invalidate();  // the cache may hold another point Ipopt tried last
  std::vector<double> g(t.n_constraints());
  t.constraints(x.data(), g.data());
  double viol = 0.0;
  for (int i = 0; i < t.n_constraints(); ++i)
    viol = std::max({viol, t.g_lower()[i] - g[i], g[i] - t.g_upper()[i]});
  for (int i = 0; i < t.n_variables(); ++i)
    viol = std::max({viol, t.x_lower()[i] - x[i], x[i] - t.x_upper()[i]});
  return viol;
}

// The largest constraint violations at x, for diagnosis (print_level >= 5).
void report_violations(Transcription& t, const std::vector<double>& x, const char* label) {
  std::vector<double> g(t.n_constraints());
  t.invalidate();
  t.constraints(x.data(), g.data());
  std::vector<std::pair<double, int>> worst;
  for (int i = 0; i < t.n_constraints(); ++i)
    worst.push_back({std::max(t.g_lower()[i] - g[i], g[i] - t.g_upper()[i]), i});
  std::sort(worst.rbegin(), worst.rend());
  int shown = 0, obstacles = 0;
  for (const auto& [v, i] : worst) {
    if (v <= 1e-6) break;
    const std::string what = t.describe_constraint(i);
    const bool is_obstacle = what.find("obstacle") != std::string::npos;
    if (is_obstacle) ++obstacles;
    if (shown < 8 || (is_obstacle && obstacles <= 4)) {
      std::fprintf(stderr, "%s violation %.3e: %s\n", label, v, what.c_str());
      ++shown;
    }
  }
  std::fprintf(stderr, "%s: %d obstacle constraints violated\n", label, obstacles);
  t.invalidate();
}

bool better(const Attempt& a, const Attempt& b, double tolerance) {
  if (a.x.empty() || b.x.empty()) return !a.x.empty();
  if (a.success != b.success) return a.success;
  const bool feasible = a.violation <= tolerance && b.violation <= tolerance;
  if (!a.success && !feasible) return a.violation < b.violation;
  return a.objective < b.objective;
}

// Ipopt's name of a status.
std::string status_text(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt status " + std::to_string(static_cast<int>(status));
  }
}

}  // namespace detail
}  // namespace morphdrone
