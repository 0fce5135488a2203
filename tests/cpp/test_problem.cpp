// The transcription's bookkeeping, on a small mission (structure only: no solve).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "morphdrone/model.hpp"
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

}  // namespace
}  // namespace morphdrone
