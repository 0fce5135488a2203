// The solver's checks of its input, its statuses, the choice among attempts, the precedence of
// the Ipopt options and the persistent Solver, on the twist example's model.
#include <gtest/gtest.h>

#include <IpIpoptApplication.hpp>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "morphdrone/model_file.hpp"
#include "md_parameter_layout.h"
#include "morphdrone/problem.hpp"
#include "morphdrone/solver.hpp"
#include "solver/options.hpp"
#include "solver/results.hpp"

namespace morphdrone {
namespace {

// 40 m straight ahead at 10 m/s over 20 knots, above the ground.
Scenario straight(int knots = 20) {
  Scenario sc;
  sc.name = "straight";
  sc.knots = knots;
  Checkpoint end;
  end.knot = knots;
  end.position = Target{Eigen::Vector3d(2.0 * knots, 0, 0), Eigen::Vector3d::Constant(0.1)};
  sc.checkpoints = {end};
  Obstacle ground;
  ground.kind = Obstacle::Kind::HalfSpace;
  ground.offset = -2.0;
  sc.obstacles = {ground};
  return sc;
}

// The message of the std::invalid_argument that `f` throws, or "" when it throws none.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Validate, EveryLowerBoundMustBeBelowItsUpperBoundAndEveryLimitPositive) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const Scenario sc = straight();
  EXPECT_EQ(error_of([&] { validate(file.model, sc, file.limits); }), "");
  struct Case {
    std::function<void(Limits&)> change;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](Limits& l) { l.joint_position_lower[0] = l.joint_position_upper[0]; },
       "limits.joint_position_lower[0] = 0.523599: must be below joint_position_upper[0] = "
       "0.523599"},
      {[](Limits& l) { l.joint_velocity[1] = 0.0; }, "limits.joint_velocity[1] = 0: must be > 0"},
      {[](Limits& l) { l.joint_acceleration[0] = -1.0; },
       "limits.joint_acceleration[0] = -1: must be > 0"},
      {[](Limits& l) { l.joint_torque[0] = std::nan(""); },
       "limits.joint_torque[0] = nan: must be finite"},
      {[](Limits& l) { l.joint_torque_rate.resize(1); },
       "limits.joint_torque_rate must have 2 entries (one per joint), got 1"},
      {[](Limits& l) { l.thrust = 0.0; }, "limits.thrust = 0: must be a finite number > 0 [N]"},
      {[](Limits& l) { l.thrust_rate = -2.0; }, "limits.thrust_rate = -2: must be a finite"},
      {[](Limits& l) { l.speed = 0.0; }, "limits.speed = 0: must be a finite number > 0 [m/s]"},
      {[](Limits& l) { l.angular_rate = -1.0; }, "limits.angular_rate = -1: must be"},
      {[](Limits& l) { l.angular_acceleration = 0.0; }, "limits.angular_acceleration = 0: must"},
      {[](Limits& l) { l.time_step_min = 0.0; }, "limits.time_step_min = 0: must be a finite"},
      {[](Limits& l) { l.time_step_min = 0.2; },
       "limits.time_step_min = 0.2: must be below time_step_max = 0.1"},
      {[](Limits& l) { l.alpha(1, 0) = l.alpha(1, 1) + 0.1; },
       "limits.alpha(1, 0) = 0.30944 (right wing's lower bound [rad]): must be below its upper "
       "bound alpha(1, 1)"},
      {[](Limits& l) { l.beta(0, 1) = l.beta(0, 0); },
       "(fuselage's lower bound [rad]): must be below its upper bound beta(0, 1)"},
  };
  for (const Case& c : cases) {
    Limits bad = file.limits;
    c.change(bad);
    const std::string error = error_of([&] { validate(file.model, sc, bad); });
    EXPECT_NE(error.find(c.says), std::string::npos) << "got: " << error;
    // solve() refuses it the same way rather than running Ipopt on it
    EXPECT_EQ(error_of([&] { solve(file.model, sc, bad); }), error);
  }
  Scenario outside = sc;
  outside.initial.joint_positions = Eigen::VectorXd::Constant(2, 2.0);
  EXPECT_NE(error_of([&] { validate(file.model, outside, file.limits); })
                .find("initial.joint_positions[0]': 2 is outside the joint's limits [-0.523599, "
                      "0.523599]"),
            std::string::npos);
  Scenario soft = sc;
  soft.checkpoints[0].position->hard = false;  // a soft target without a weight
  EXPECT_NE(error_of([&] { validate(file.model, soft, file.limits); })
                .find("checkpoints[0].position.weight"),
            std::string::npos);
}

TEST(Validate, SolveOptionsOutOfRangeAreRefusedByName) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const std::vector<std::pair<std::function<void(SolveOptions&)>, std::string>> cases = {
      {[](SolveOptions& o) { o.tolerance = 0; }, "SolveOptions.tolerance = 0: must be"},
      {[](SolveOptions& o) { o.max_iterations = 0; }, "SolveOptions.max_iterations = 0"},
      {[](SolveOptions& o) { o.max_cpu_time = -1; }, "SolveOptions.max_cpu_time = -1"},
      {[](SolveOptions& o) { o.max_restoration_iterations = -1; }, "max_restoration_iterations"},
      {[](SolveOptions& o) { o.controller_weight = -1; }, "SolveOptions.controller_weight = -1"},
      {[](SolveOptions& o) { o.print_level = 13; }, "SolveOptions.print_level = 13"},
      {[](SolveOptions& o) { o.ipopt["mu_init"] = "fast"; }, "'mu_init' takes a number"},
  };
  for (const auto& [change, says] : cases) {
    SolveOptions o;
    change(o);
    const std::string error = error_of([&] { solve(file.model, straight(), file.limits, o); });
    EXPECT_NE(error.find(says), std::string::npos) << "got: " << error;
  }
}

TEST(Status, TheCpuLimitGivesItsStatusAndItsNameTogether) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  SolveOptions o;
  o.controller_weight = file.controller_weight;
  o.max_cpu_time = 1e-3;  // less than one iteration
  o.retry = false;
  const Trajectory t = solve(file.model, straight(), file.limits, o);
  EXPECT_FALSE(t.success);
  EXPECT_EQ(t.status, static_cast<int>(Ipopt::Maximum_CpuTime_Exceeded));
  EXPECT_EQ(t.status_text, "Maximum_CpuTime_Exceeded");
  EXPECT_EQ(t.attempt, 1);
}

TEST(Attempts, TheBestIsFeasibleFirstThenCheapest) {
  using detail::Attempt;
  auto attempt = [](bool success, double violation, double objective) {
    Attempt a;
    a.success = success;
    a.violation = violation;
    a.objective = objective;
    a.x = {0.0};
    return a;
  };
  const double tol = 1e-6;
  EXPECT_TRUE(detail::better(attempt(true, 0, 200), attempt(false, 0, 100), tol));
  EXPECT_FALSE(detail::better(attempt(false, 0, 100), attempt(true, 0, 200), tol));
  EXPECT_TRUE(detail::better(attempt(false, 1e-3, 300), attempt(false, 1e-1, 100), tol));
  EXPECT_TRUE(detail::better(attempt(false, 1e-8, 100), attempt(false, 1e-7, 300), tol));
  EXPECT_TRUE(detail::better(attempt(true, 0, 100), attempt(true, 0, 101), tol));
  EXPECT_TRUE(detail::better(attempt(false, 1.0, 100), Attempt{}, tol));  // no point at all
  EXPECT_FALSE(detail::better(Attempt{}, attempt(false, 1.0, 100), tol));
}

TEST(Attempts, ARetryNeverReturnsAWorsePointThanTheFirstAttempt) {
  // Two iterations solve nothing; the retry (monotone barrier, from the guess) ends elsewhere.
  // The first attempt alone is what retry = false returns, and the retry may only improve on it.
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  SolveOptions o;
  o.controller_weight = file.controller_weight;
  o.max_iterations = 2;
  o.retry = false;
  const Trajectory first = solve(file.model, straight(), file.limits, o);
  o.retry = true;
  const Trajectory best = solve(file.model, straight(), file.limits, o);
  ASSERT_FALSE(first.success);
  ASSERT_FALSE(best.success);
  EXPECT_EQ(first.attempt, 1);
  EXPECT_EQ(best.attempts, 2);
  EXPECT_LE(best.max_violation, first.max_violation);
  if (best.attempt == 1) EXPECT_EQ(best.max_violation, first.max_violation);
  EXPECT_EQ(best.iterations, 4);  // both attempts count
}

TEST(IpoptOptions, TheUsersOptionsWinOverTheWarmStartTuningAndOurDefaults) {
  auto numeric = [](Ipopt::IpoptApplication& app, const char* name) {
    double v = 0.0;
    EXPECT_TRUE(app.Options()->GetNumericValue(name, v, "")) << name;
    return v;
  };
  auto text = [](Ipopt::IpoptApplication& app, const char* name) {
    std::string v;
    EXPECT_TRUE(app.Options()->GetStringValue(name, v, "")) << name;
    return v;
  };
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  SolveOptions o;
  detail::set_attempt_options(*app, o, 0, /*warm=*/true);
  EXPECT_EQ(numeric(*app, "mu_init"), 1e-4);  // the warm-start tuning over Ipopt's 0.1
  EXPECT_EQ(numeric(*app, "warm_start_bound_push"), 1e-6);
  EXPECT_EQ(text(*app, "mu_strategy"), "adaptive");
  detail::set_attempt_options(*app, o, 1, /*warm=*/false);  // nothing of the last attempt stays
  double mu_init = 0.0;
  EXPECT_FALSE(app->Options()->GetNumericValue("mu_init", mu_init, ""));  // not set: Ipopt's
  EXPECT_EQ(mu_init, 0.1);
  std::string warm;
  EXPECT_FALSE(app->Options()->GetStringValue("warm_start_init_point", warm, ""));
  EXPECT_EQ(warm, "no");
  EXPECT_EQ(text(*app, "mu_strategy"), "monotone");
  o.tolerance = 1e-7;
  o.ipopt = {{"mu_init", "0.01"}, {"warm_start_bound_push", "1e-3"}, {"mu_strategy", "monotone"},
             {"bound_push", "0.01"}, {"tol", "1e-5"}};
  detail::set_attempt_options(*app, o, 0, /*warm=*/true);
  EXPECT_EQ(numeric(*app, "mu_init"), 0.01);
  EXPECT_EQ(numeric(*app, "warm_start_bound_push"), 1e-3);
  EXPECT_EQ(text(*app, "mu_strategy"), "monotone");
  EXPECT_EQ(numeric(*app, "bound_push"), 0.01);
  EXPECT_EQ(numeric(*app, "tol"), 1e-5);  // over SolveOptions::tolerance too
  EXPECT_EQ(text(*app, "warm_start_init_point"), "yes");
}

// The same successful solve: the same iterations, objective and point.
void expect_same(const Trajectory& a, const Trajectory& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(b.success) << b.status_text;  // a solved problem, so the comparison means something
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.status_text, b.status_text);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_NEAR(a.objective, b.objective, 1e-9 * std::abs(b.objective));
  ASSERT_EQ(a.variables.rows(), b.variables.rows());
  ASSERT_EQ(a.variables.cols(), b.variables.cols());
  EXPECT_LT((a.variables - b.variables).cwiseAbs().maxCoeff(), 1e-8);
}

// 18 m straight ahead at 10 m/s over 20 knots: within reach of the time steps (<= 0.1 s).
Scenario reachable() {
  Scenario sc = straight();
  sc.checkpoints[0].position->value = Eigen::Vector3d(18, 0, 0);
  return sc;
}

TEST(PersistentSolver, AReSolveWithNewNumbersEqualsAFreshSolve) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  ASSERT_EQ(file.model.joints_per_wing, 1);  // the n1 layout below
  Scenario sc = reachable();
  Solver solver(file.model, sc, file.limits);
  const Trajectory built = solver.solve(Solver::Start::guess);
  EXPECT_TRUE(built.success) << built.status_text;
  expect_same(built, solve(file.model, sc, file.limits), "built");

  sc.initial.velocity = Eigen::Vector3d(11, 0, 0.5);
  solver.set_initial_state(sc.initial);
  expect_same(solver.solve(Solver::Start::guess), solve(file.model, sc, file.limits),
              "new initial state");

  Model heavier = file.model;  // 5 % more of everything the base's inertia holds
  namespace n1 = parameter_layout::n1;
  heavier.parameters.segment(n1::base_inertia.offset, n1::base_inertia.size) *= 1.05;
  solver.set_parameters(heavier.parameters);
  expect_same(solver.solve(Solver::Start::guess), solve(heavier, sc, file.limits),
              "new parameters");

  sc.checkpoints[0].position->value = Eigen::Vector3d(19, 1, 0.5);
  sc.checkpoints[0].position->tolerance = Eigen::Vector3d::Constant(0.2);
  sc.obstacles[0].offset = -3.0;
  sc.environment.wind = Eigen::Vector3d(-2, 0.5, 0);
  solver.set_scenario(sc);
  expect_same(solver.solve(Solver::Start::guess), solve(heavier, sc, file.limits),
              "new scenario numbers");
  EXPECT_EQ(solver.scenario().obstacles[0].offset, -3.0);
}

TEST(PersistentSolver, SetParametersNamesTheExpectedAndTheGivenSize) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  Solver solver(file.model, straight(), file.limits);
  const std::string error =
      error_of([&] { solver.set_parameters(Eigen::VectorXd::Zero(10)); });
  EXPECT_NE(error.find("expected " + std::to_string(file.model.parameters.size()) +
                       " parameters"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("got 10"), std::string::npos) << error;
  Eigen::VectorXd bad = file.model.parameters;
  bad[7] = std::nan("");
  EXPECT_NE(error_of([&] { solver.set_parameters(bad); }).find("parameters[7] is not finite"),
            std::string::npos);
}

TEST(PersistentSolver, SetScenarioRefusesAnotherStructureNamingTheDifference) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const Scenario built = straight();
  Solver solver(file.model, built, file.limits);
  struct Case {
    std::function<void(Scenario&)> change;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](Scenario& s) { s = straight(21); }, "knots: built for 20, given 21"},
      {[](Scenario& s) { s.obstacles.push_back(s.obstacles[0]); },
       "obstacle count: built for 1, given 2"},
      {[](Scenario& s) {
         s.obstacles[0].kind = Obstacle::Kind::Sphere;
         s.obstacles[0].center = Eigen::Vector3d(20, 0, 10);
         s.obstacles[0].radius = 1.0;
       },
       "obstacles[0] shape: built for half-space, given sphere"},
      {[](Scenario& s) {
         s.checkpoints[0].position->hard = false;
         s.checkpoints[0].position->weight = 1.0;
       },
       "checkpoints[0].position: built for hard, given soft"},
      {[](Scenario& s) { s.checkpoints[0].velocity = Target{Eigen::Vector3d(10, 0, 0)}; },
       "checkpoints[0].velocity: built for none, given hard"},
  };
  for (const Case& c : cases) {
    Scenario other = built;
    c.change(other);
    const std::string error = error_of([&] { solver.set_scenario(other); });
    EXPECT_NE(error.find("Solver::set_scenario: the scenario's structure differs (" + c.says),
              std::string::npos)
        << "expected '" << c.says << "', got '" << error << "'";
  }
  // a refused scenario leaves the solver as it was
  EXPECT_EQ(solver.scenario().knots, 20);
  // numbers that no solve could take are refused like the constructor refuses them
  Scenario inside = built;
  inside.obstacles[0].offset = 1.0;  // the ground above the start
  EXPECT_NE(error_of([&] { solver.set_scenario(inside); }).find("contains the initial position"),
            std::string::npos);
}

TEST(PersistentSolver, AWarmStartFromThePreviousSolutionNeedsFewerIterationsThanCold) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  Scenario sc = reachable();
  Solver solver(file.model, sc, file.limits);
  EXPECT_FALSE(solver.has_last());
  EXPECT_THROW(solver.last(), std::logic_error);
  const Trajectory cold = solver.solve();  // no previous solution yet: the guess
  ASSERT_TRUE(cold.success) << cold.status_text;
  EXPECT_TRUE(solver.has_last());
  EXPECT_EQ(solver.last().iterations, cold.iterations);
  // the same problem again from its own solution
  const Trajectory again = solver.solve(Solver::Start::previous);
  ASSERT_TRUE(again.success) << again.status_text;
  EXPECT_LT(again.iterations, cold.iterations);
  EXPECT_NEAR(again.objective, cold.objective, 1e-4 * std::abs(cold.objective));
  // a nearby initial state, as a receding horizon sees it: warm against cold on the same problem
  sc.initial.velocity = Eigen::Vector3d(10.5, 0, 0);
  solver.set_initial_state(sc.initial);
  const Trajectory warm = solver.solve(Solver::Start::previous);
  const Trajectory fresh = solver.solve(Solver::Start::guess);
  ASSERT_TRUE(warm.success) << warm.status_text;
  ASSERT_TRUE(fresh.success) << fresh.status_text;
  EXPECT_LT(warm.iterations, fresh.iterations);
  EXPECT_NEAR(warm.objective, fresh.objective, 1e-3 * std::abs(fresh.objective));
  // a given trajectory is a warm start too; one of another shape is refused by name
  const Trajectory given = solver.solve(warm);
  EXPECT_TRUE(given.success) << given.status_text;
  Trajectory wrong = warm;
  wrong.variables.conservativeResize(Eigen::NoChange, 5);
  EXPECT_NE(error_of([&] { solver.solve(wrong); }).find("the warm start's variables are"),
            std::string::npos);
  solver.reset();
  EXPECT_FALSE(solver.has_last());
  expect_same(solver.solve(), fresh, "after reset: from the guess");
}

}  // namespace
}  // namespace morphdrone
