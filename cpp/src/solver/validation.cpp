// Checks of a scenario and limits (validation.hpp).
#include "solver/validation.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "solver/initial_guess.hpp"

namespace morphdrone {
namespace {

std::string field_error(const std::string& field, const std::string& what) {
  return "scenario field '" + field + "': " + what;
}

void check_finite(const Eigen::MatrixXd& v, const std::string& field) {
  if (!v.allFinite()) throw std::invalid_argument(field_error(field, "has NaN or infinite values"));
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

[[noreturn]] void limits_error(const std::string& field, const std::string& what) {
  throw std::invalid_argument("limits." + field + " " + what);
}

// Every entry finite and > 0 (a magnitude limit), or a pair of bounds with lower < upper.
void validate_limits(const Limits& l, int nj) {
  auto sized = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != nj)
      limits_error(name, "must have " + std::to_string(nj) + " entries (one per joint), got " +
                             std::to_string(v.size()));
    for (int j = 0; j < nj; ++j)
      if (!std::isfinite(v[j]))
        limits_error(std::string(name) + "[" + std::to_string(j) + "]",
                     "= " + number(v[j]) + ": must be finite");
  };
  auto positive = [&](const Eigen::VectorXd& v, const char* name) {
    sized(v, name);
    for (int j = 0; j < nj; ++j)
      if (!(v[j] > 0))
        limits_error(std::string(name) + "[" + std::to_string(j) + "]",
                     "= " + number(v[j]) + ": must be > 0 (a magnitude: the bound is +-value)");
  };
  sized(l.joint_position_lower, "joint_position_lower");
  sized(l.joint_position_upper, "joint_position_upper");
  for (int j = 0; j < nj; ++j)
    if (!(l.joint_position_lower[j] < l.joint_position_upper[j]))
      limits_error("joint_position_lower[" + std::to_string(j) + "]",
                   "= " + number(l.joint_position_lower[j]) +
                       ": must be below joint_position_upper[" + std::to_string(j) + "] = " +
                       number(l.joint_position_upper[j]));
  positive(l.joint_velocity, "joint_velocity");
  positive(l.joint_acceleration, "joint_acceleration");
  positive(l.joint_torque, "joint_torque");
  positive(l.joint_torque_rate, "joint_torque_rate");
  auto scalar = [&](double v, const char* name, const char* unit) {
    if (!(std::isfinite(v) && v > 0))
      limits_error(name, "= " + number(v) + ": must be a finite number > 0 [" + unit + "]");
  };
  scalar(l.thrust, "thrust", "N");
  scalar(l.thrust_rate, "thrust_rate", "N/s");
  scalar(l.speed, "speed", "m/s");
  scalar(l.angular_rate, "angular_rate", "rad/s");
  scalar(l.angular_acceleration, "angular_acceleration", "rad/s^2");
  scalar(l.time_step_min, "time_step_min", "s");
  scalar(l.time_step_max, "time_step_max", "s");
  if (!(l.time_step_min < l.time_step_max))
    limits_error("time_step_min", "= " + number(l.time_step_min) +
                                      ": must be below time_step_max = " + number(l.time_step_max));
  static const char* bodies[] = {"fuselage", "right wing", "left wing"};
  for (const auto& [m, name] : {std::pair{&l.alpha, "alpha"}, {&l.beta, "beta"}})
    for (int b = 0; b < 3; ++b) {
      const double lo = (*m)(b, 0), hi = (*m)(b, 1);
      const std::string f = std::string(name) + "(" + std::to_string(b) + ", 0)";
      if (!std::isfinite(lo) || !std::isfinite(hi))
        limits_error(f, "(" + std::string(bodies[b]) + "): the bounds must be finite");
      if (!(lo < hi))
        limits_error(f, "= " + number(lo) + " (" + bodies[b] + "'s lower bound [rad]): must be "
                        "below its upper bound " + std::string(name) + "(" + std::to_string(b) +
                        ", 1) = " + number(hi));
    }
}

}  // namespace

namespace detail {

// Why the initial state cannot be held at knot 0, or "" when it can. The initial conditions fix
// the state and the joint accelerations (zero) at knot 0, and knot 0's dynamics must still hold:
// they are affine in what is left free there (base accelerations, joint torques, thrust). So the
// base rows give the base accelerations and the joint rows the torques, each affine in the
// thrust, and the torques must fit their limits for some thrust in [0, u_max]. When no thrust
// does, no solver can meet the dynamics at knot 0: a servo cannot hold its wing (or surface)
// against the air at the start.
std::string initial_state_infeasibility(Transcription& t, const Model& model, const Scenario& sc,
                                        const Limits& limits) {
  const int nj = model.n_joints(), nd = 6 + nj;
  const layout::KnotVariables xv{nj};
  const layout::KnotOutputs yo{nj};
  std::vector<double> x(t.n_variables(), 0.0);
  double* x0 = x.data() + t.variable(0, 0);
  for (int i = 0; i < 3; ++i) {
    x0[xv.p() + i] = sc.initial.position[i];
    x0[xv.v() + i] = sc.initial.velocity[i];
    x0[xv.omega() + i] = sc.initial.angular_velocity[i];
  }
  for (int i = 0; i < 4; ++i) x0[xv.q() + i] = sc.initial.quaternion[i];
  for (int j = 0; j < nj; ++j)
    x0[xv.s() + j] = sc.initial.joint_positions.size() ? sc.initial.joint_positions[j] : 0.0;
  make_lifted_consistent(t, x, nj, 0, 0);
  auto dynamics = [&]() -> Eigen::VectorXd {  // knot 0 alone: the check stays cheap
    return t.knot_outputs(x.data(), 0).segment(yo.dynamics(), nd);
  };
  // the free quantities: base accelerations (6), joint torques (nj), then the thrust
  std::vector<int> free;
  for (int i = 0; i < 3; ++i) free.push_back(xv.v_dot() + i);
  for (int i = 0; i < 3; ++i) free.push_back(xv.omega_dot() + i);
  for (int j = 0; j < nj; ++j) free.push_back(xv.tau() + j);
  free.push_back(xv.u());
  const Eigen::VectorXd r0 = dynamics();
  Eigen::MatrixXd A(nd, nd + 1);
  bool affine = r0.allFinite();
  for (int c = 0; c <= nd && affine; ++c) {  // unit steps give the columns exactly (affine)
    x0[free[c]] = 1.0;
    A.col(c) = dynamics() - r0;
    x0[free[c]] = 2.0;
    affine = (dynamics() - r0 - 2.0 * A.col(c)).norm() <= 1e-8 * (1.0 + A.col(c).norm());
    x0[free[c]] = 0.0;
  }
  if (!affine) return "";  // not the structure this check relies on: make no claim
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A.leftCols(nd));
  if (!lu.isInvertible()) return "";
  // z(u) = c + d u solves A [z; u] = -r0
  const Eigen::VectorXd c = lu.solve(-r0), d = lu.solve(-A.col(nd));
  double lo = 0.0, hi = limits.thrust;
  for (int j = 0; j < nj; ++j) {
    const double cj = c[6 + j], dj = d[6 + j], lim = limits.joint_torque[j];
    if (std::abs(dj) < 1e-12) {
      if (std::abs(cj) > lim) hi = -1.0;  // no thrust helps
      continue;
    }
    const double a = (-lim - cj) / dj, b = (lim - cj) / dj;
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  if (lo <= hi) return "";
  // say which joint falls short, at the thrust where the worst shortfall is smallest
  int worst = 0;
  double best_excess = std::numeric_limits<double>::infinity(), best_need = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double u = limits.thrust * i / 200.0;
    int jw = 0;
    double excess = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < nj; ++j) {
      const double e = std::abs(c[6 + j] + d[6 + j] * u) / limits.joint_torque[j];
      if (e > excess) excess = e, jw = j;
    }
    if (excess < best_excess) {
      best_excess = excess;
      worst = jw;
      best_need = std::abs(c[6 + jw] + d[6 + jw] * u);
    }
  }
  std::string joint;
  if (model.kind == ModelKind::fixed_wing) {
    joint = "control-surface joint " + std::to_string(worst + 1) + " of " + std::to_string(nj);
  } else {
    const int per_wing = model.joints_per_wing;
    joint = std::string(worst < per_wing ? "right" : "left") + " wing's joint " +
            std::to_string(worst % per_wing + 1) + " of " + std::to_string(per_wing);
  }
  char text[400];
  std::snprintf(text, sizeof text,
                "the initial state cannot be held: with the joint accelerations zero at the start "
                "(the initial conditions), the %s needs %.3g N m against the air at best, beyond "
                "its servo's %.3g N m; no trajectory can start from it",
                joint.c_str(), best_need, limits.joint_torque[worst]);
  return text;
}

}  // namespace detail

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
    for (const auto& [t, name] : {std::pair{&c.position, "position"}, {&c.velocity, "velocity"},
                                  {&c.orientation, "orientation"},
                                  {&c.angular_velocity, "angular_velocity"}})
      if (*t) {
        const std::string q = f + "." + name;
        check_finite((*t)->value, q + ".value");
        check_finite((*t)->tolerance, q + ".tolerance");
        if ((*t)->hard && ((*t)->tolerance.array() < 0).any())
          throw std::invalid_argument(field_error(q + ".tolerance", "tolerances must be >= 0"));
        if (!(*t)->hard && !(std::isfinite((*t)->weight) && (*t)->weight > 0))
          throw std::invalid_argument(
              field_error(q + ".weight", "a soft target needs a finite weight > 0"));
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
  validate_limits(limits, nj);
  // a start outside the joints' range would be fixed outside its own bounds
  for (int j = 0; j < sc.initial.joint_positions.size(); ++j) {
    const double s0 = sc.initial.joint_positions[j];
    if (!(s0 >= limits.joint_position_lower[j] && s0 <= limits.joint_position_upper[j]))
      throw std::invalid_argument(field_error(
          "initial.joint_positions[" + std::to_string(j) + "]",
          number(s0) + " is outside the joint's limits [" +
              number(limits.joint_position_lower[j]) + ", " +
              number(limits.joint_position_upper[j]) + "]"));
  }
}

std::string initial_state_infeasibility(const Model& model, const Scenario& scenario,
                                        const Limits& limits) {
  validate(model, scenario, limits);
  Transcription t(model, scenario, limits, SolveOptions{});
  return detail::initial_state_infeasibility(t, model, scenario, limits);
}

}  // namespace morphdrone
