// The trajectory optimisation of paper section V: scenario, limits, options and result.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "morphdrone/model.hpp"

namespace morphdrone {

// A checkpoint quantity: hard within +-tolerance per axis, or soft with a weight in the cost.
struct Target {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d tolerance = Eigen::Vector3d::Zero();
  double weight = 0.0;
  bool hard = true;
};

struct Checkpoint {
  int knot = 0;
  std::optional<Target> position;          // world [m]
  std::optional<Target> velocity;          // [m/s], world or body axes
  bool velocity_in_body = false;
  std::optional<Target> orientation;       // roll, pitch, yaw (ZYX, base frame FLU) [rad]
  std::optional<Target> angular_velocity;  // world [rad/s]
};

struct Obstacle {
  enum class Kind { Sphere, Cylinder, HalfSpace };
  Kind kind = Kind::Sphere;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // sphere centre; cylinder axis point (x, y)
  double radius = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // half-space: normal . x >= offset
  double offset = 0.0;
};

struct InitialState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Vector4 quaternion = Vector4(1, 0, 0, 0);                    // w x y z, base to world
  Eigen::Vector3d velocity = Eigen::Vector3d(10, 0, 0);      // world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world
  Eigen::VectorXd joint_positions;                             // empty means zero
};

struct Environment {
  double gravity = 9.81;
  Eigen::Vector3d wind = Eigen::Vector3d(-1, 0, 0);
  double air_density = 1.225;
  double air_viscosity = 1.8375e-5;
};

struct Scenario {
  std::string name;
  int knots = 0;  // N: knots are numbered 0..N
  InitialState initial;
  std::vector<Checkpoint> checkpoints;  // strictly increasing knots, the last at N
  std::vector<Obstacle> obstacles;
  Environment environment;
};

// Limits of the design (from its servomotors, propulsion unit and the method's defaults).
struct Limits {
  Eigen::VectorXd joint_position_lower, joint_position_upper;  // [rad]
  Eigen::VectorXd joint_velocity, joint_acceleration;          // |s_dot|, |s_ddot|
  Eigen::VectorXd joint_torque, joint_torque_rate;             // |tau|, |tau_dot|
  double thrust = 0.0, thrust_rate = 0.0;                      // 0 <= u <= thrust, |u_dot|
  Matrix<3, 2> alpha = Matrix<3, 2>::Zero();  // [rad] per body: lower, upper
  Matrix<3, 2> beta = Matrix<3, 2>::Zero();
  double speed = 25.0, angular_rate = 1.0, angular_acceleration = 10.0;
  double time_step_min = 1e-3, time_step_max = 0.1;
};

struct SolveOptions {
  double controller_weight = 20.0;  // psi: cost = psi * time + energy
  double tolerance = 1e-6;
  double acceptable_tolerance = 1e-4;
  int max_iterations = 500;
  double max_cpu_time = 60.0;  // [s] per attempt
  // "auto": our LDL^T ("ldl", cpp/src/ldl_solver.hpp) when the build has it, else "mumps";
  // or any linear solver of Ipopt's ("mumps", HSL's "ma27", "ma57", ... where installed)
  std::string linear_solver = "auto";
  int print_level = 0;
  bool retry = true;  // a second attempt with another barrier strategy after a failure
  // Stop an attempt after this many consecutive iterations in Ipopt's restoration phase (0: no
  // limit). A design that cannot fly a mission typically spends its whole budget there.
  int max_restoration_iterations = 0;
  // Count Ipopt's Solved_To_Acceptable_Level as a success (its criteria: acceptable_tolerance
  // and Ipopt's acceptable_* options). For searches that rank many designs; the status text
  // still says which level was reached.
  bool acceptable_is_success = false;
  // Adds weight * (s_ddot / s_ddot_max)^2 per knot and joint to the cost (0: the paper's cost).
  // The joint accelerations enter the dynamics linearly and cost nearly nothing, so without it
  // they ride their bounds bang-bang and the solver walks the switching knots one per iteration
  // (docs/optimiser.md, "Joint accelerations").
  double joint_acceleration_weight = 0.0;

  // Diagnostics and linear-solver tuning, for developers. The defaults change nothing; each
  // other value prints diagnostics or changes only how the KKT systems are factored.
  // "none", or Ipopt's derivative checker at the start point: "first-order", "second-order" or
  // "only-second-order" (relative tolerance 1e-5, perturbation 1e-7; Ipopt prints its findings,
  // with print_level raised to at least 4, to stdout; the solve stops after the check: one
  // attempt, 0 iterations).
  std::string derivative_test = "none";
  // At each new iterate, print to stderr the bounds and constraints that the last step came
  // within 5 % of (the four closest): the ones that cut it short through Ipopt's
  // fraction-to-the-boundary rule.
  bool log_blocking_bounds = false;
  // Our LDL^T: "supernodal" (ours, supernodal_ldl.hpp) or "simplicial" (Eigen's SimplicialLDLT
  // with the same ordering and pivots, slower), for comparisons.
  std::string ldl_factorization = "supernodal";
  // The supernodal relaxed amalgamation: empty for the built-in bounds (1 4 0.5 16 0.1 0.05), or
  // six numbers in the order of SupernodalLdl::Relaxation: always-merge columns, small columns,
  // small zero fraction, medium columns, medium zero fraction, large zero fraction.
  std::vector<double> ldl_relaxation;
  // A path prefix: write the first KKT matrix our LDL^T factors in this solve (regularised,
  // lower triangle, Matrix Market) to PREFIX.mtx, for bench/cpp/bench_ldl; "" writes nothing.
  std::string ldl_dump_kkt;

  // Any other Ipopt option, by name, as text; each is set by the type Ipopt registered for it.
  std::map<std::string, std::string> ipopt;
};

// Every state and control per knot (columns are knots 0..N).
struct Trajectory {
  bool success = false;
  // Ipopt's ApplicationReturnStatus of the returned attempt, and its name, which agree (for
  // example -4 and "Maximum_CpuTime_Exceeded" whenever the CPU limit stopped it); two texts
  // are ours: "Initial_State_Infeasible" (status 2, no attempt ran) and "Restoration_Stalled
  // (...)" (status 5, SolveOptions::max_restoration_iterations)
  int status = 0;
  std::string status_text;
  std::string diagnosis;  // why a failed solve probably failed, when the solver can tell
  int iterations = 0;  // over all attempts
  int attempts = 0;    // Ipopt runs: 1, or 2 with SolveOptions::retry after a failure
  // which attempt (1-based) the result is: the best one, feasibility first (a success, else the
  // lowest constraint violation), then the objective; 0 when no attempt ran
  int attempt = 0;
  double solve_time = 0.0;     // wall time [s], all attempts
  double function_time = 0.0;  // of which in function evaluations and their assembly [s]
  // of which in our LDL^T: analysis, factorisations and solves [s] (0 with Ipopt's own solvers)
  double linear_solver_time = 0.0;
  int factorizations = 0;  // of the KKT matrix by our LDL^T, inertia corrections included
  // pivots our LDL^T's dynamic regularisation replaced, summed over its factorisations
  int perturbed_pivots = 0;
  // attempts rerun with MUMPS after our LDL^T failed on them (numerical trouble, see
  // docs/optimiser.md); 0 with Ipopt's own linear solvers
  int mumps_fallbacks = 0;
  double objective = 0.0;
  double mission_time = 0.0;
  double energy = 0.0;  // propeller + joints [J]
  double propeller_energy = 0.0;
  Eigen::VectorXd joint_energy;
  double max_violation = 0.0;  // largest constraint or bound violation at the returned point
  Eigen::VectorXd time;        // time of each knot [s]
  Eigen::VectorXd time_steps;  // dt of each knot (dt_0 = 0)
  Eigen::MatrixXd joint_positions, joint_velocities, joint_accelerations, joint_torques,
      joint_torque_rates;
  Eigen::MatrixXd position, velocity, acceleration, quaternion, angular_velocity,
      angular_acceleration;
  Eigen::VectorXd thrust, thrust_rate;
  Eigen::MatrixXd aero_angles;  // 6 x (N+1): alpha, beta of fuselage, right wing, left wing [rad]
  Eigen::MatrixXd air_velocity, aero_coefficients;
  Eigen::MatrixXd power;  // (1 + nj) x (N+1): propeller, joints [W]
  Eigen::MatrixXd variables;  // raw knot variables, nx x (N+1), for warm starts
  // Ipopt's multipliers at the returned point, for primal-dual warm starts of the same problem
  // structure (same joint count, knots, checkpoints and obstacles)
  Eigen::VectorXd constraint_multipliers, bound_multipliers_lower, bound_multipliers_upper;
};

// Throws std::invalid_argument, naming the field, for a scenario or limits that cannot be solved
// (NaN, knots out of range, a start inside an obstacle, ...).
void validate(const Model& model, const Scenario& scenario, const Limits& limits);

// Throws std::invalid_argument for an Ipopt option of SolveOptions::ipopt that Ipopt does not
// know or whose value it refuses (each is set by the type Ipopt registered for it).
void check_ipopt_options(const std::map<std::string, std::string>& options);

// Whether this build has the LDL^T linear solver (SolveOptions::linear_solver = "ldl"; it needs
// Ipopt's plug-in headers at build time, cmake/IpoptPluginHeaders.cmake).
bool ldl_solver_available();

// Why the scenario's initial state cannot be held, or "" when it can: with the joint
// accelerations zero at the start (the initial conditions), knot 0's dynamics need joint torques
// within the servos' limits for some thrust in [0, limits.thrust]. When they cannot, the problem
// is infeasible whatever the solver does; solve() then returns at once with the status text
// "Initial_State_Infeasible" and this as the diagnosis. Throws like validate().
std::string initial_state_infeasibility(const Model& model, const Scenario& scenario,
                                        const Limits& limits);

// One trajectory optimisation. Never throws for a solver failure: the result says so.
Trajectory solve(const Model& model, const Scenario& scenario, const Limits& limits,
                 const SolveOptions& options = {}, const Trajectory* warm_start = nullptr);

}  // namespace morphdrone
