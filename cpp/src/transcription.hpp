// Direct multiple shooting transcription of a scenario into a sparse NLP, assembled from the
// generated per-knot function, its Jacobian and its Lagrangian Hessian.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "generated.hpp"
#include "layout.hpp"
#include "morphdrone/problem.hpp"

namespace morphdrone {

class Transcription {
 public:
  Transcription(const Model& model, const Scenario& scenario, const Limits& limits,
                const SolveOptions& options);

  // New numbers for the same structure: the model's parameters, the scenario's initial state,
  // checkpoint targets, obstacle positions and sizes and environment, and the limits. Bounds,
  // constraint bounds, composite numbers and scales are rewritten in place; the sparsity, the
  // row order and the variable maps stay. The caller checks that the scenario's structure
  // (knots, checkpoint knots and kinds, obstacle count and shapes) and the parameter count are
  // those it was built with.
  void update(const Model& model, const Scenario& scenario, const Limits& limits);

  int n_variables() const { return n_var_; }
  int n_constraints() const { return static_cast<int>(g_lower_.size()); }
  // constraints with equal bounds, which Ipopt treats as equalities
  int n_equalities() const {
    int n = 0;
    for (size_t i = 0; i < g_lower_.size(); ++i) n += g_lower_[i] == g_upper_[i];
    return n;
  }
  int knots() const { return N_; }
  // The model with the scenario's environment written into its parameters.
  const Model& model() const { return model_; }
  int nx() const { return nx_; }
  int n_segments() const { return static_cast<int>(segment_knots_.size()); }
  int variable(int knot, int local) const { return knot * nx_ + local; }
  // One time-step variable per knot k >= 1, chained equal within a segment: a single variable per
  // segment would couple a whole segment's knots and ruin the banded KKT structure.
  int time_step_variable(int knot) const { return (N_ + 1) * nx_ + knot - 1; }
  int segment_of(int knot) const { return knot_segment_[knot]; }

  const std::vector<double>& x_lower() const { return x_lower_; }
  const std::vector<double>& x_upper() const { return x_upper_; }
  const std::vector<double>& g_lower() const { return g_lower_; }
  const std::vector<double>& g_upper() const { return g_upper_; }
  int jacobian_nnz() const { return static_cast<int>(jac_row_.size()); }
  int hessian_nnz() const { return static_cast<int>(hess_row_.size()); }
  const std::vector<int>& jacobian_rows() const { return jac_row_; }
  const std::vector<int>& jacobian_cols() const { return jac_col_; }
  const std::vector<int>& hessian_rows() const { return hess_row_; }
  const std::vector<int>& hessian_cols() const { return hess_col_; }

  double objective(const double* x);
  void objective_gradient(const double* x, double* grad);
  void constraints(const double* x, double* g);
  void jacobian(const double* x, double* values);
  void hessian(const double* x, double obj_factor, const double* lambda, double* values);

  // Scaling factors of the variables and constraint rows (Ipopt's user scaling: the solver works
  // on scale * value), from the limits: so that every scaled quantity is of order one.
  void scaling(std::vector<double>& x_scale, std::vector<double>& g_scale) const;

  // Knot outputs y_k at x (after any of the calls above with the same x).
  const Eigen::VectorXd& outputs(const double* x, int knot);
  std::string describe_constraint(int i) const;
  void invalidate() { y_valid_ = jac_valid_ = false; }
  // The outputs of one knot at x, evaluated alone and not cached (checks of a single knot).
  Eigen::VectorXd knot_outputs(const double* x, int knot);

 private:
  struct DirectRow {
    int knot, output;
  };
  // g = phi(y_k[outputs]) of three outputs: quadratic (soft target w |y - t|^2, half-space n.c - d)
  // or a distance (sphere |c - o| - r, cylinder: horizontal distance - r). The distance form keeps
  // the obstacle rows' gradients of unit size and their curvature small, which the squared
  // distance does not (it made the slalom fail to converge).
  struct Composite {
    int knot = 0;
    std::array<int, 3> outputs{};
    // phi = sum_m weights_m (y_m - center_m)^2 + linear . y + constant
    Eigen::Vector3d center = Eigen::Vector3d::Zero(), weights = Eigen::Vector3d::Zero();
    Eigen::Vector3d linear = Eigen::Vector3d::Zero();
    double constant = 0.0;
    bool distance = false;  // phi = sqrt(sum weights_m (y_m - center_m)^2) + constant
    std::vector<int> columns;                  // NLP variables touched (union of the rows)
    std::array<std::vector<int>, 3> row_slot;  // per output row: index into columns of each nz
    std::vector<int> jac_slot;                 // constraint composites: first Jacobian entry
    std::vector<int> hess_slot;                // lower triangle of columns x columns
  };

  void write_environment();
  void assemble(bool build);
  void gather(const double* x, int knot, double* xk, double* xprev, double* dt) const;
  void evaluate_outputs(const double* x);
  void evaluate_jacobians(const double* x);
  double composite_value(const Composite& c, const Eigen::VectorXd& y) const;
  Eigen::Vector3d composite_gradient(const Composite& c, const Eigen::VectorXd& y) const;
  Eigen::Matrix3d composite_hessian(const Composite& c, const Eigen::VectorXd& y) const;
  void add_composite(Composite c, bool is_constraint, double lower, double upper);
  int hessian_slot(int i, int j);

  Model model_;
  Scenario scenario_;
  Limits limits_;
  SolveOptions options_;
  int N_, nj_, nx_, nxp_, nz_, ny_, n_var_;
  layout::KnotVariables xv_;
  layout::KnotOutputs yo_;
  std::vector<int> segment_knots_, knot_segment_;
  std::vector<double> x_lower_, x_upper_, g_lower_, g_upper_;

  Evaluator f_, f_jac_, f_hess_;
  Sparsity jac_sp_, hess_sp_;
  std::vector<std::vector<std::pair<int, int>>> jac_rows_of_output_;  // output -> (nz, z col)
  std::vector<std::vector<int>> zmap_;                                // knot -> z col -> variable

  std::vector<DirectRow> direct_;  // constraint rows 0..direct_.size()-1
  std::vector<int> direct_jac_slot_;
  std::vector<Composite> constraint_composites_, cost_composites_;
  std::vector<int> energy_knots_;
  std::vector<int> time_step_links_;  // knots k whose dt_k - dt_{k-1} = 0 is a constraint row

  std::vector<int> jac_row_, jac_col_;
  std::vector<int> hess_row_, hess_col_;
  std::vector<std::vector<int>> knot_hess_slot_;  // knot -> hessian nz -> slot (-1 unused)
  std::vector<std::pair<long long, int>> hess_index_;  // sorted (key, slot) during setup
  // the joint accelerations of every knot, their Hessian diagonal slots and (1/limit)^2, for the
  // cost term SolveOptions::joint_acceleration_weight
  std::vector<int> accel_var_, accel_slot_;
  std::vector<double> accel_weight_;

  std::vector<Eigen::VectorXd> y_;
  std::vector<std::vector<double>> jac_values_;
  bool y_valid_ = false, jac_valid_ = false;
  std::vector<double> xk_, xprev_, lam_y_, hess_values_;
};

}  // namespace morphdrone
