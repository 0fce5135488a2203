// The transcription's bookkeeping, on a small mission (structure only: no solve), and the
// check that a start can be held (which ends a solve before Ipopt runs).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>
#include <string>

#include "md_parameter_layout.h"
#include "morphdrone/model.hpp"
#include "morphdrone/model_file.hpp"
#include "morphdrone/problem.hpp"
#include "transcription.hpp"

namespace morphdrone {
namespace {

Limits one_joint_limits() {
  Limits l;
  l.joint_position_lower = Eigen::VectorXd::Constant(1, -0.5);
  l.joint_position_upper = Eigen::VectorXd::Constant(1, 0.5);
  l.joint_velocity = l.joint_acceleration = Eigen::VectorXd::Constant(1, 5.0);
  l.joint_torque = l.joint_torque_rate = Eigen::VectorXd::Constant(1, 1.0);
  l.thrust = 5.0;
  l.thrust_rate = 10.0;
  return l;
}

Scenario two_segment_mission() {
  Scenario sc;
  sc.knots = 12;
  Checkpoint middle, end;
  middle.knot = 6;
  middle.position = Target{Eigen::Vector3d(10, 0, 0), Eigen::Vector3d::Constant(0.5)};
  end.knot = 12;
  end.position = Target{Eigen::Vector3d(20, 0, 0), Eigen::Vector3d::Constant(0.5)};
  sc.checkpoints = {middle, end};
  Obstacle sphere;
  sphere.center = Eigen::Vector3d(15, 3, 0);
  sphere.radius = 1.0;
  sc.obstacles = {sphere};
  return sc;
}

TEST(Transcription, TheScenarioOwnsTheEnvironment) {
  // the scenario's environment replaces the model's at the named offsets, in every variant
  namespace env = parameter_layout::environment;
  Scenario sc = two_segment_mission();
  sc.environment.gravity = 9.7;
  sc.environment.wind = Eigen::Vector3d(0.5, -0.25, 0.125);
  sc.environment.air_density = 1.1;
  sc.environment.air_viscosity = 1.7e-5;
  Limits fw = one_joint_limits();
  for (Eigen::VectorXd* v : {&fw.joint_position_lower, &fw.joint_position_upper,
                             &fw.joint_velocity, &fw.joint_acceleration, &fw.joint_torque,
                             &fw.joint_torque_rate})
    *v = Eigen::VectorXd::Constant(3, (*v)[0]);
  const Model models[] = {Model(1, Eigen::VectorXd::Zero(Model::parameter_count(1))),
                          Model::fixed_wing(Eigen::VectorXd::Zero(
                              Model::parameter_count(ModelKind::fixed_wing)))};
  for (const Model& model : models) {
    const Limits& lim = model.kind == ModelKind::fixed_wing ? fw : one_joint_limits();
    Transcription t(model, sc, lim, SolveOptions{});
    const Eigen::VectorXd& p = t.model().parameters;
    EXPECT_EQ(p[env::gravity.offset], 9.7);
    EXPECT_EQ(p.segment<3>(env::wind.offset), sc.environment.wind);
    EXPECT_EQ(p[env::air_density.offset], 1.1);
    EXPECT_EQ(p[env::air_viscosity.offset], 1.7e-5);
    // nothing else of the model changes (the environment leads the vector)
    const int end = env::air_viscosity.offset + env::air_viscosity.size;
    EXPECT_TRUE(p.tail(p.size() - end).isZero());
  }
}

TEST(Transcription, DescribesEveryConstraintRow) {
  // every row has a name (the solver's violation report names the worst rows of a failed
  // solve, and the equal-time-step rows after the obstacle rows once made it throw)
  const Model model(1, Eigen::VectorXd::Zero(Model::parameter_count(1)));
  Transcription t(model, two_segment_mission(), one_joint_limits(), SolveOptions{});
  ASSERT_GT(t.n_constraints(), 0);
  std::set<std::string> kinds;
  for (int i = 0; i < t.n_constraints(); ++i) {
    std::string what;
    ASSERT_NO_THROW(what = t.describe_constraint(i)) << "row " << i;
    ASSERT_FALSE(what.empty());
    for (const char* kind : {"output", "obstacle", "time step"})
      if (what.find(kind) != std::string::npos) kinds.insert(kind);
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"output", "obstacle", "time step"}));
  EXPECT_EQ(t.describe_constraint(t.n_constraints()),
            "no constraint row " + std::to_string(t.n_constraints()));
  EXPECT_EQ(t.describe_constraint(-1), "no constraint row -1");
}

TEST(Transcription, JointAccelerationWeightAddsItsCostAndItsDerivatives) {
  // weight * (s_ddot / limit)^2 per knot and joint, on top of the same NLP; on the twist
  // example's model (exported for the C++ example), in level flight so that everything is finite
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const int nj = file.model.n_joints();
  SolveOptions with;
  with.joint_acceleration_weight = 0.5;
  Transcription plain(file.model, two_segment_mission(), file.limits, SolveOptions{});
  Transcription weighted(file.model, two_segment_mission(), file.limits, with);
  ASSERT_EQ(plain.n_variables(), weighted.n_variables());
  const int n = plain.n_variables(), N = plain.knots(), nx = plain.nx();
  const layout::KnotVariables xv{nj};
  std::vector<double> x(n, 0.0);
  for (int k = 1; k <= N; ++k) x[plain.time_step_variable(k)] = 0.05;
  std::vector<double> slope(n, 0.0);  // d(added cost)/dx
  std::vector<bool> accel(n, false);
  double expected = 0.0;
  for (int k = 0; k <= N; ++k) {
    x[plain.variable(k, xv.v())] = 10.0;
    x[plain.variable(k, xv.q())] = 1.0;
    for (int body = 0; body < 3; ++body) x[plain.variable(k, xv.air_velocity() + 3 * body)] = 10.0;
    for (int j = 0; j < nj; ++j) {
      const int i = plain.variable(k, xv.s_ddot() + j);
      const double limit = file.limits.joint_acceleration[j];
      x[i] = (0.1 * k - 0.5 + 0.2 * j) * limit;
      expected += 0.5 * (x[i] / limit) * (x[i] / limit);
      slope[i] = 2 * 0.5 * x[i] / (limit * limit);
      accel[i] = true;
    }
  }
  const double f0 = plain.objective(x.data()), f1 = weighted.objective(x.data());
  ASSERT_TRUE(std::isfinite(f0));
  EXPECT_NEAR(f1 - f0, expected, 1e-9 * (1 + std::abs(f0)));
  std::vector<double> g0(n), g1(n);
  plain.objective_gradient(x.data(), g0.data());
  weighted.objective_gradient(x.data(), g1.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(g1[i] - g0[i], slope[i], 1e-9) << "variable " << i;
  // the Hessian: the same pattern plus the diagonal entries, 2 * obj_factor * weight / limit^2
  const std::vector<double> lambda(plain.n_constraints(), 0.1);
  std::vector<double> h0(plain.hessian_nnz()), h1(weighted.hessian_nnz());
  plain.hessian(x.data(), 2.0, lambda.data(), h0.data());
  weighted.hessian(x.data(), 2.0, lambda.data(), h1.data());
  std::map<std::pair<int, int>, double> difference;
  for (size_t p = 0; p < h1.size(); ++p)
    difference[{weighted.hessian_rows()[p], weighted.hessian_cols()[p]}] += h1[p];
  for (size_t p = 0; p < h0.size(); ++p)
    difference[{plain.hessian_rows()[p], plain.hessian_cols()[p]}] -= h0[p];
  int diagonal = 0;
  for (const auto& [entry, value] : difference) {
    const auto [i, j] = entry;
    const bool added = i == j && accel[i];
    diagonal += added;
    const double limit = added ? file.limits.joint_acceleration[(i % nx) - xv.s_ddot()] : 1.0;
    EXPECT_NEAR(value, added ? 2 * 2.0 * 0.5 / (limit * limit) : 0.0, 1e-9) << i << ", " << j;
  }
  EXPECT_EQ(diagonal, (N + 1) * nj);
}

TEST(InitialState, AServoShortOfTorqueEndsTheSolveAtOnceAndSaysWhy) {
  // the twist example in level flight at 10 m/s: its servos hold the wings; with servos of
  // 0.1 mN m they cannot, and no solver could start the mission (the knot-0 dynamics)
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const Scenario sc = two_segment_mission();
  EXPECT_EQ(initial_state_infeasibility(file.model, sc, file.limits), "");
  Limits weak = file.limits;
  weak.joint_torque.setConstant(1e-4);
  const std::string why = initial_state_infeasibility(file.model, sc, weak);
  EXPECT_NE(why.find("wing's joint 1 of 1 needs"), std::string::npos) << why;
  EXPECT_NE(why.find("beyond its servo's 0.0001 N m"), std::string::npos) << why;
  const Trajectory r = solve(file.model, sc, weak);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status_text, "Initial_State_Infeasible");
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.diagnosis, why);
  EXPECT_EQ(r.position.cols(), sc.knots + 1);  // the start is still returned, as for failures
  // bad input is refused as by solve()
  Scenario none = sc;
  none.knots = 0;
  EXPECT_THROW(initial_state_infeasibility(file.model, none, file.limits), std::invalid_argument);
}

}  // namespace
}  // namespace morphdrone
