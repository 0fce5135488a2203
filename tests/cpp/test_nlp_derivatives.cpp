// The assembled NLP's objective gradient, constraint Jacobian and Lagrangian Hessian against
// central differences, on the twist example's model (the one model a C++-only build has; every
// variant is checked from Python in tests/python/test_nlp_derivatives.py). The mission holds every
// constraint kind: three obstacle shapes, hard and soft targets of each checkpoint quantity, three
// time-step segments and the joint-acceleration cost. The point is the initial guess, perturbed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "morphdrone/model_file.hpp"
#include "morphdrone/problem.hpp"
#include "solver/initial_guess.hpp"
#include "transcription.hpp"

namespace morphdrone {
namespace {

// Of the differences, relative to |x_i|: near the cube root of the machine epsilon.
constexpr double kStep = 1e-5;
// The error bound of an entry: kAtol of the largest entry of its row, plus kRtol of itself (the
// differences' own errors reach 5e-8 of it, 3e-6 in the Hessian from differences of gradients).
constexpr double kAtol = 1e-6, kAtolHessian = 3e-5, kRtol = 1e-5;

Target hard(Eigen::Vector3d value, Eigen::Vector3d tolerance) {
  return Target{value, tolerance, 0.0, true};
}
Target soft(Eigen::Vector3d value, double weight) {
  return Target{value, Eigen::Vector3d::Zero(), weight, false};
}

Scenario every_constraint_kind() {
  Scenario sc;
  sc.name = "every-constraint-kind";
  sc.knots = 10;
  Checkpoint a, b, c;
  a.knot = 3;  // soft targets: cost terms
  a.position = soft({3.0, 0.2, 0.1}, 0.5);
  a.velocity = soft({10.0, 0.0, 0.0}, 0.2);
  a.velocity_in_body = true;
  a.orientation = soft({0.03, -0.02, 0.05}, 30.0);
  a.angular_velocity = soft({0.0, 0.0, 0.1}, 1.0);
  b.knot = 7;  // hard orientation and body-frame velocity: constraint rows
  b.position = hard({7.0, 0.0, 0.0}, Eigen::Vector3d::Constant(1.0));
  b.velocity = hard({10.0, 0.0, 0.0}, {3.0, 2.0, 2.0});
  b.velocity_in_body = true;
  b.orientation = hard(Eigen::Vector3d::Zero(), {0.5, 0.35, 0.5});
  c.knot = 10;
  c.position = hard({10.0, 0.0, 0.0}, Eigen::Vector3d::Constant(1.0));
  c.velocity = soft({10.0, 0.0, 0.0}, 0.1);
  c.angular_velocity = hard(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5));
  sc.checkpoints = {a, b, c};
  Obstacle sphere, cylinder, half_space;
  sphere.center = {5.0, 2.5, 0.3};
  sphere.radius = 1.0;
  cylinder.kind = Obstacle::Kind::Cylinder;
  cylinder.center = {8.0, -3.0, 0.0};
  cylinder.radius = 1.5;
  half_space.kind = Obstacle::Kind::HalfSpace;
  half_space.normal = Eigen::Vector3d(0.0, 0.2, 1.0).normalized();
  half_space.offset = -4.0;
  sc.obstacles = {sphere, cylinder, half_space};
  return sc;
}

// Columns d f / d x_i by central differences.
Eigen::MatrixXd differences(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x) {
  Eigen::MatrixXd out;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = kStep * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const Eigen::VectorXd column = (f(xp) - f(xm)) / (2 * h);
    if (i == 0) out.resize(column.size(), x.size());
    out.col(i) = column;
  }
  return out;
}

// Every entry within its bound (the worst one beyond it is reported).
void check(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& reference, double atol,
          const std::string& what) {
  int bad = 0;
  double worst = 0.0;
  std::string where;
  for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
    const double scale = std::max(
        {analytic.row(r).cwiseAbs().maxCoeff(), reference.row(r).cwiseAbs().maxCoeff(), 1e-12});
    for (Eigen::Index c = 0; c < analytic.cols(); ++c) {
      const double error = std::abs(analytic(r, c) - reference(r, c));
      const double bound = atol * scale + kRtol * std::abs(reference(r, c));
      if (error > bound) {
        ++bad;
        if (error / bound > worst) {
          worst = error / bound;
          where = "(" + std::to_string(r) + ", " + std::to_string(c) + "): " +
                  std::to_string(analytic(r, c)) + " against " + std::to_string(reference(r, c));
        }
      }
    }
  }
  EXPECT_EQ(bad, 0) << what << ": worst at " << where;
}

TEST(NlpDerivatives, MatchCentralDifferencesWithEveryConstraintKind) {
  const ModelFile file = load_model_file(MORPHDRONE_TEST_MODEL);
  const Scenario sc = every_constraint_kind();
  validate(file.model, sc, file.limits);
  SolveOptions options;
  options.controller_weight = file.controller_weight;
  options.joint_acceleration_weight = 0.3;
  Transcription t(file.model, sc, file.limits, options);
  const int n = t.n_variables(), m = t.n_constraints();
  int obstacle_rows = 0, link_rows = 0;
  for (int i = 0; i < m; ++i) {
    obstacle_rows += t.describe_constraint(i).find("obstacle") != std::string::npos;
    link_rows += t.describe_constraint(i).find("time step") != std::string::npos;
  }
  EXPECT_EQ(obstacle_rows, 3 * 6 * sc.knots);  // per shape, collision point and knot after 0
  EXPECT_EQ(link_rows, sc.knots - 3);          // three segments
  std::vector<double> guess = detail::initial_guess(t, file.model, sc, file.limits);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = guess[i] + normal(rng) * (0.01 * std::abs(guess[i]) + 0.005);

  auto objective = [&](const Eigen::VectorXd& p) {
    t.invalidate();
    return Eigen::VectorXd::Constant(1, t.objective(p.data()));
  };
  auto gradient = [&](const Eigen::VectorXd& p) {
    t.invalidate();
    Eigen::VectorXd g(n);
    t.objective_gradient(p.data(), g.data());
    return g;
  };
  auto constraints = [&](const Eigen::VectorXd& p) {
    t.invalidate();
    Eigen::VectorXd g(m);
    t.constraints(p.data(), g.data());
    return g;
  };
  auto jacobian = [&](const Eigen::VectorXd& p) {
    t.invalidate();
    std::vector<double> values(t.jacobian_nnz());
    t.jacobian(p.data(), values.data());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
    for (int k = 0; k < t.jacobian_nnz(); ++k)
      J(t.jacobian_rows()[k], t.jacobian_cols()[k]) += values[k];
    return J;
  };

  check(gradient(x).transpose(), differences(objective, x), kAtol, "objective gradient");
  const Eigen::MatrixXd J = jacobian(x), J_fd = differences(constraints, x);
  check(J, J_fd, kAtol, "constraint Jacobian");

  const double sigma = 0.7;
  Eigen::VectorXd lambda(m);
  for (int i = 0; i < m; ++i) lambda[i] = normal(rng);
  t.invalidate();
  std::vector<double> values(t.hessian_nnz());
  t.hessian(x.data(), sigma, lambda.data(), values.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < t.hessian_nnz(); ++k) {
    const int r = t.hessian_rows()[k], c = t.hessian_cols()[k];
    ASSERT_GE(r, c) << "the Hessian is its lower triangle";
    H(r, c) += values[k];
    if (r != c) H(c, r) += values[k];
  }
  auto lagrangian_gradient = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
    return sigma * gradient(p) + jacobian(p).transpose() * lambda;
  };
  Eigen::MatrixXd H_fd = differences(lagrangian_gradient, x);
  H_fd = 0.5 * (H_fd + H_fd.transpose()).eval();
  check(H, H_fd, kAtolHessian, "Lagrangian Hessian");
  // the structures hold every entry the differences find
  auto outside = [](const Eigen::MatrixXd& fd, const std::vector<int>& rows,
                    const std::vector<int>& cols, bool symmetric, double atol) {
    Eigen::MatrixXd covered = Eigen::MatrixXd::Zero(fd.rows(), fd.cols());
    for (size_t k = 0; k < rows.size(); ++k) {
      covered(rows[k], cols[k]) = 1.0;
      if (symmetric) covered(cols[k], rows[k]) = 1.0;
    }
    int count = 0;
    for (Eigen::Index r = 0; r < fd.rows(); ++r) {
      const double scale = fd.row(r).cwiseAbs().maxCoeff();
      for (Eigen::Index c = 0; c < fd.cols(); ++c)
        count += covered(r, c) == 0.0 && std::abs(fd(r, c)) > atol * scale;
    }
    return count;
  };
  EXPECT_EQ(outside(J_fd, t.jacobian_rows(), t.jacobian_cols(), false, kAtol), 0)
      << "Jacobian entries outside its structure";
  EXPECT_EQ(outside(H_fd, t.hessian_rows(), t.hessian_cols(), true, kAtolHessian), 0)
      << "Hessian entries outside its structure";
}

}  // namespace
}  // namespace morphdrone
