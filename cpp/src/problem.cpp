#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "md_parameter_layout.h"
#include "transcription.hpp"

namespace morphdrone {
namespace {

constexpr double kInf = 2e19;  // Ipopt's default "infinity"

}  // namespace

Transcription::Transcription(const Model& model, const Scenario& scenario, const Limits& limits,
                             const SolveOptions& options)
    : model_(model),
      scenario_(scenario),
      limits_(limits),
      options_(options),
      N_(scenario.knots),
      nj_(model.n_joints()),
      xv_{model.n_joints()},
      yo_{model.n_joints()},
      f_(*variant_functions(model).knot),
      f_jac_(*variant_functions(model).knot_jac),
      f_hess_(*variant_functions(model).knot_hess) {
  nx_ = xv_.size();
  nxp_ = layout::PreviousVariables{nj_}.size();
  nz_ = nx_ + nxp_ + 1;
  ny_ = yo_.size();
  if (f_.sparsity_in(0).nnz() != nx_ || f_.sparsity_in(1).nnz() != nxp_ ||
      f_.sparsity_out(0).nnz() != ny_)
    throw std::logic_error("generated knot function does not match layout.hpp");
  write_environment();

  // segments: one time step per stretch between consecutive checkpoints
  knot_segment_.assign(N_ + 1, 0);
  for (const auto& c : scenario.checkpoints) segment_knots_.push_back(c.knot);
  for (int k = 1; k <= N_; ++k) {
    int s = 0;
    while (segment_knots_[s] < k) ++s;
    knot_segment_[k] = s;
  }
  n_var_ = (N_ + 1) * nx_ + N_;

  // z -> NLP variable, per knot
  layout::PreviousVariables pv{nj_};
  zmap_.assign(N_ + 1, std::vector<int>(nz_, -1));
  for (int k = 0; k <= N_; ++k) {
    for (int i = 0; i < nx_; ++i) zmap_[k][i] = variable(k, i);
    if (k > 0) {
      for (int i = 0; i < nxp_; ++i) zmap_[k][nx_ + i] = variable(k - 1, pv.source(i));
      zmap_[k][nx_ + nxp_] = time_step_variable(k);
    }
  }

  // Jacobian of the knot function, by output row
  jac_sp_ = f_jac_.sparsity_out(0);
  hess_sp_ = f_hess_.sparsity_out(0);
  jac_rows_of_output_.assign(ny_, {});
  for (int c = 0; c < jac_sp_.cols; ++c)
    for (int p = jac_sp_.colind[c]; p < jac_sp_.colind[c + 1]; ++p)
      jac_rows_of_output_[jac_sp_.row[p]].push_back({p, c});

  assemble(/*build=*/true);

  // equal time steps within a segment (rows after the composites)
  for (int k = 2; k <= N_; ++k)
    if (knot_segment_[k] == knot_segment_[k - 1]) {
      time_step_links_.push_back(k);
      g_lower_.push_back(0.0);
      g_upper_.push_back(0.0);
    }

  // Jacobian structure: direct rows, constraint composites, time-step links (their order in g)
  for (size_t i = 0; i < direct_.size(); ++i) {
    const auto& d = direct_[i];
    direct_jac_slot_.push_back(static_cast<int>(jac_row_.size()));
    for (auto [p, zc] : jac_rows_of_output_[d.output]) {
      (void)p;
      if (zmap_[d.knot][zc] < 0) throw std::logic_error("knot 0 row depends on a previous knot");
      jac_row_.push_back(static_cast<int>(i));
      jac_col_.push_back(zmap_[d.knot][zc]);
    }
  }
  for (size_t i = 0; i < constraint_composites_.size(); ++i) {
    auto& c = constraint_composites_[i];
    c.jac_slot = {static_cast<int>(jac_row_.size())};
    for (int col : c.columns) {
      jac_row_.push_back(static_cast<int>(direct_.size() + i));
      jac_col_.push_back(col);
    }
  }

  const int link0 = static_cast<int>(direct_.size() + constraint_composites_.size());
  for (size_t i = 0; i < time_step_links_.size(); ++i) {
    jac_row_.push_back(link0 + static_cast<int>(i));
    jac_col_.push_back(time_step_variable(time_step_links_[i]));
    jac_row_.push_back(link0 + static_cast<int>(i));
    jac_col_.push_back(time_step_variable(time_step_links_[i] - 1));
  }

  // Hessian structure: knot Hessians (mapped, deduplicated) and composite Gauss-Newton blocks
  std::map<long long, int> index;
  auto slot = [&](int i, int j) {
    if (i < j) std::swap(i, j);
    long long key = static_cast<long long>(i) * n_var_ + j;
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    int s = static_cast<int>(hess_row_.size());
    index.emplace(key, s);
    hess_row_.push_back(i);
    hess_col_.push_back(j);
    return s;
  };
  knot_hess_slot_.assign(N_ + 1, std::vector<int>(hess_sp_.nnz(), -1));
  for (int k = 0; k <= N_; ++k)
    for (int c = 0; c < hess_sp_.cols; ++c)
      for (int p = hess_sp_.colind[c]; p < hess_sp_.colind[c + 1]; ++p) {
        int a = zmap_[k][hess_sp_.row[p]], b = zmap_[k][c];
        if (a >= 0 && b >= 0) knot_hess_slot_[k][p] = slot(a, b);
      }
  for (auto* list : {&constraint_composites_, &cost_composites_})
    for (auto& c : *list) {
      const int n = static_cast<int>(c.columns.size());
      for (int a = 0; a < n; ++a)
        for (int b = 0; b <= a; ++b) c.hess_slot.push_back(slot(c.columns[a], c.columns[b]));
    }
  if (options_.joint_acceleration_weight > 0)
    for (int k = 0; k <= N_; ++k)
      for (int j = 0; j < nj_; ++j) {
        const int v = variable(k, xv_.s_ddot() + j);
        const double limit = limits_.joint_acceleration[j];
        accel_var_.push_back(v);
        accel_slot_.push_back(slot(v, v));
        accel_weight_.push_back(options_.joint_acceleration_weight /
                                (limit > 0 && std::isfinite(limit) ? limit * limit : 1.0));
      }

  y_.assign(N_ + 1, Eigen::VectorXd::Zero(ny_));
  jac_values_.assign(N_ + 1, std::vector<double>(jac_sp_.nnz()));
  xk_.resize(nx_);
  xprev_.resize(nxp_);
  lam_y_.resize(ny_);
  hess_values_.resize(hess_sp_.nnz());
}

void Transcription::write_environment() {
  // The scenario owns the environment: its values overwrite the model's environment block here,
  // and every later evaluation (the result's power and angles too) reads it from model().
  namespace env = parameter_layout::environment;
  static_assert(env::wind.size == 3);
  model_.parameters[env::gravity.offset] = scenario_.environment.gravity;
  model_.parameters.segment<3>(env::wind.offset) = scenario_.environment.wind;
  model_.parameters[env::air_density.offset] = scenario_.environment.air_density;
  model_.parameters[env::air_viscosity.offset] = scenario_.environment.air_viscosity;
}

void Transcription::update(const Model& model, const Scenario& scenario, const Limits& limits) {
  model_.parameters = model.parameters;
  scenario_ = scenario;
  limits_ = limits;
  write_environment();
  assemble(/*build=*/false);
  for (size_t i = 0; i < accel_weight_.size(); ++i) {  // knot-major, as built
    const double limit = limits_.joint_acceleration[static_cast<int>(i) % nj_];
    accel_weight_[i] = options_.joint_acceleration_weight /
                       (limit > 0 && std::isfinite(limit) ? limit * limit : 1.0);
  }
  invalidate();
}

// The bounds and the constraint rows of the scenario. `build`: append the rows and composites;
// else write the numbers of the current scenario into the ones built before, in the same order
// (the structure is unchanged: Solver::set_scenario checks it).
void Transcription::assemble(bool build) {
  // variable bounds
  x_lower_.assign(n_var_, -kInf);
  x_upper_.assign(n_var_, kInf);
  auto bound = [&](int k, int local, double lo, double hi) {
    x_lower_[variable(k, local)] = std::max(x_lower_[variable(k, local)], lo);
    x_upper_[variable(k, local)] = std::min(x_upper_[variable(k, local)], hi);
  };
  for (int k = 0; k <= N_; ++k) {
    for (int j = 0; j < nj_; ++j) {
      bound(k, xv_.s() + j, limits_.joint_position_lower[j], limits_.joint_position_upper[j]);
      bound(k, xv_.s_dot() + j, -limits_.joint_velocity[j], limits_.joint_velocity[j]);
      bound(k, xv_.s_ddot() + j, -limits_.joint_acceleration[j], limits_.joint_acceleration[j]);
      bound(k, xv_.tau() + j, -limits_.joint_torque[j], limits_.joint_torque[j]);
      bound(k, xv_.tau_dot() + j, -limits_.joint_torque_rate[j], limits_.joint_torque_rate[j]);
    }
    bound(k, xv_.u(), 0.0, limits_.thrust);
    bound(k, xv_.u_dot(), -limits_.thrust_rate, limits_.thrust_rate);
    for (int i = 0; i < 4; ++i) bound(k, xv_.q() + i, -1.0, 1.0);
  }
  // initial state
  const InitialState& init = scenario_.initial;
  for (int j = 0; j < nj_; ++j) {
    double s0 = init.joint_positions.size() ? init.joint_positions[j] : 0.0;
    bound(0, xv_.s() + j, s0, s0);
    bound(0, xv_.s_dot() + j, 0.0, 0.0);
    bound(0, xv_.s_ddot() + j, 0.0, 0.0);
  }
  // rates at knot 0 enter no constraint (backward Euler uses the rates at the later knot): fix
  // them, or the KKT matrix is singular
  for (int j = 0; j < nj_; ++j) bound(0, xv_.tau_dot() + j, 0.0, 0.0);
  bound(0, xv_.u_dot(), 0.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    bound(0, xv_.p() + i, init.position[i], init.position[i]);
    bound(0, xv_.v() + i, init.velocity[i], init.velocity[i]);
    bound(0, xv_.omega() + i, init.angular_velocity[i], init.angular_velocity[i]);
  }
  for (int i = 0; i < 4; ++i) bound(0, xv_.q() + i, init.quaternion[i], init.quaternion[i]);
  for (int k = 1; k <= N_; ++k) {
    x_lower_[time_step_variable(k)] = limits_.time_step_min;
    x_upper_[time_step_variable(k)] = limits_.time_step_max;
  }

  // constraint rows
  size_t n_direct = 0, n_constraint_composites = 0, n_cost_composites = 0;
  auto direct = [&](int k, int output, double lo, double hi) {
    if (build) {
      direct_.push_back({k, output});
      g_lower_.push_back(lo);
      g_upper_.push_back(hi);
    } else {
      g_lower_[n_direct] = lo;
      g_upper_[n_direct] = hi;
    }
    ++n_direct;
  };
  // a composite: added when building, else its numbers written into the one built here before
  auto composite = [&](const Composite& c, bool is_constraint, double lower, double upper) {
    if (build) {
      add_composite(c, is_constraint, lower, upper);
      return;
    }
    Composite& old = is_constraint ? constraint_composites_[n_constraint_composites++]
                                   : cost_composites_[n_cost_composites++];
    old.center = c.center;
    old.weights = c.weights;
    old.linear = c.linear;
    old.constant = c.constant;
    old.distance = c.distance;
  };
  const double a2 = limits_.speed * limits_.speed, w2 = limits_.angular_rate * limits_.angular_rate,
               dw2 = limits_.angular_acceleration * limits_.angular_acceleration;
  for (int k = 0; k <= N_; ++k) {
    for (int i = 0; i < 6 + nj_; ++i) direct(k, yo_.dynamics() + i, 0.0, 0.0);
    for (int i = 0; i < 9; ++i) direct(k, yo_.air_velocity() + i, 0.0, 0.0);
    if (k == 0) continue;
    for (int i = 0; i < yo_.integration_size(); ++i) direct(k, yo_.integration() + i, 0.0, 0.0);
    for (int b = 0; b < 3; ++b) {
      direct(k, yo_.aero_angles() + 2 * b, limits_.alpha(b, 0), limits_.alpha(b, 1));
      direct(k, yo_.aero_angles() + 2 * b + 1, limits_.beta(b, 0), limits_.beta(b, 1));
    }
    direct(k, yo_.norms() + 0, -kInf, a2);
    direct(k, yo_.norms() + 1, -kInf, w2);
    direct(k, yo_.norms() + 2, -kInf, dw2);
    if (build) energy_knots_.push_back(k);
  }
  // checkpoints
  const int cq = yo_.checkpoint_quantities();
  for (const auto& c : scenario_.checkpoints) {
    auto apply = [&](const std::optional<Target>& t, int output, int local) {
      if (!t) return;
      if (t->hard) {
        for (int i = 0; i < 3; ++i) {
          double lo = t->value[i] - t->tolerance[i], hi = t->value[i] + t->tolerance[i];
          if (local >= 0)
            bound(c.knot, local + i, lo, hi);
          else
            direct(c.knot, output + i, lo, hi);
        }
      } else {
        Composite s;
        s.knot = c.knot;
        s.outputs = {output, output + 1, output + 2};
        s.center = t->value;
        s.weights = Eigen::Vector3d::Constant(t->weight);
        s.linear.setZero();
        s.constant = 0.0;
        composite(s, false, 0, 0);
      }
    };
    apply(c.position, cq + 0, xv_.p());
    if (c.velocity_in_body)
      apply(c.velocity, cq + 6, -1);
    else
      apply(c.velocity, cq + 3, xv_.v());
    apply(c.orientation, cq + 9, -1);
    apply(c.angular_velocity, cq + 12, xv_.omega());
  }
  // obstacles, for every collision point at every knot after the start
  for (int k = 1; k <= N_; ++k) {
    for (int pt = 0; pt < 6; ++pt) {
      const int o = yo_.collision_points() + 3 * pt;
      for (const auto& ob : scenario_.obstacles) {
        Composite c;
        c.knot = k;
        c.outputs = {o, o + 1, o + 2};
        c.linear.setZero();
        c.center.setZero();
        c.weights.setZero();
        switch (ob.kind) {
          case Obstacle::Kind::Sphere:
            c.center = ob.center;
            c.weights.setOnes();
            c.constant = -ob.radius;
            c.distance = true;
            break;
          case Obstacle::Kind::Cylinder:
            c.center = ob.center;
            c.weights = Eigen::Vector3d(1, 1, 0);
            c.constant = -ob.radius;
            c.distance = true;
            break;
          case Obstacle::Kind::HalfSpace:
            c.linear = ob.normal;
            c.constant = -ob.offset;
            break;
        }
        composite(c, true, 0.0, kInf);
      }
    }
  }

}

void Transcription::scaling(std::vector<double>& x_scale, std::vector<double>& g_scale) const {
  auto inv = [](double typical) { return typical > 0 && std::isfinite(typical) ? 1.0 / typical : 1.0; };
  const double force = std::max(limits_.thrust, 1.0), moment = 0.1 * force;
  // typical size of each knot variable
  std::vector<double> xs(nx_, 1.0);
  for (int j = 0; j < nj_; ++j) {
    xs[xv_.s_dot() + j] = inv(limits_.joint_velocity[j]);
    xs[xv_.s_ddot() + j] = inv(limits_.joint_acceleration[j]);
    xs[xv_.tau() + j] = inv(limits_.joint_torque[j]);
    xs[xv_.tau_dot() + j] = inv(limits_.joint_torque_rate[j]);
  }
  for (int i = 0; i < 3; ++i) {
    xs[xv_.p() + i] = 0.1;
    xs[xv_.v() + i] = 0.1;
    xs[xv_.v_dot() + i] = 0.1;
    xs[xv_.omega_dot() + i] = inv(limits_.angular_acceleration);
  }
  xs[xv_.u()] = inv(limits_.thrust);
  xs[xv_.u_dot()] = inv(limits_.thrust_rate);
  for (int i = 0; i < 9; ++i) xs[xv_.air_velocity() + i] = 0.1;
  x_scale.assign(n_var_, 1.0);
  for (int k = 0; k <= N_; ++k)
    for (int i = 0; i < nx_; ++i) x_scale[variable(k, i)] = xs[i];
  for (int k = 1; k <= N_; ++k) x_scale[time_step_variable(k)] = inv(limits_.time_step_max);
  // typical size of each knot output used as a constraint row
  std::vector<double> ys(ny_, 1.0);
  for (int i = 0; i < 3; ++i) {
    ys[yo_.dynamics() + i] = inv(force);
    ys[yo_.dynamics() + 3 + i] = inv(moment);
  }
  for (int j = 0; j < nj_; ++j) ys[yo_.dynamics() + 6 + j] = inv(limits_.joint_torque[j]);
  for (int i = 0; i < 9; ++i) ys[yo_.air_velocity() + i] = 0.1;
  {  // integration rows carry the units of their integrated state: s, s_dot, tau, u, p, v, omega, q
    int r = yo_.integration();
    for (int block : {xv_.s(), xv_.s_dot(), xv_.tau()})
      for (int j = 0; j < nj_; ++j) ys[r++] = xs[block + j];
    ys[r++] = xs[xv_.u()];
    for (int block : {xv_.p(), xv_.v(), xv_.omega()})
      for (int i = 0; i < 3; ++i) ys[r++] = xs[block + i];
    for (int i = 0; i < 4; ++i) ys[r++] = xs[xv_.q() + i];
  }
  ys[yo_.norms() + 0] = inv(limits_.speed * limits_.speed);
  ys[yo_.norms() + 1] = inv(limits_.angular_rate * limits_.angular_rate);
  ys[yo_.norms() + 2] = inv(limits_.angular_acceleration * limits_.angular_acceleration);
  g_scale.assign(n_constraints(), 1.0);
  for (size_t i = 0; i < direct_.size(); ++i) g_scale[i] = ys[direct_[i].output];
  // obstacle rows are distances in metres, time-step links in seconds
  const size_t link0 = direct_.size() + constraint_composites_.size();
  for (size_t i = link0; i < g_scale.size(); ++i) g_scale[i] = inv(limits_.time_step_max);
}

std::string Transcription::describe_constraint(int i) const {
  if (i < 0 || i >= n_constraints()) return "no constraint row " + std::to_string(i);
  if (i < static_cast<int>(direct_.size()))
    return "knot " + std::to_string(direct_[i].knot) + " output " + std::to_string(direct_[i].output);
  const size_t composite = i - direct_.size();
  if (composite < constraint_composites_.size()) {
    const auto& c = constraint_composites_[composite];
    return "knot " + std::to_string(c.knot) + " obstacle on outputs " + std::to_string(c.outputs[0]);
  }
  // the rows after the composites: dt_k = dt_(k-1) within a segment
  const int k = time_step_links_[composite - constraint_composites_.size()];
  return "knot " + std::to_string(k) + " time step equal to the previous knot's";
}

void Transcription::add_composite(Composite c, bool is_constraint, double lower, double upper) {
  std::vector<int> cols;
  for (int m = 0; m < 3; ++m)
    for (auto [p, zc] : jac_rows_of_output_[c.outputs[m]]) {
      (void)p;
      if (zmap_[c.knot][zc] >= 0) cols.push_back(zmap_[c.knot][zc]);
    }
  std::sort(cols.begin(), cols.end());
  cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
  c.columns = cols;
  for (int m = 0; m < 3; ++m)
    for (auto [p, zc] : jac_rows_of_output_[c.outputs[m]]) {
      (void)p;
      int v = zmap_[c.knot][zc];
      c.row_slot[m].push_back(
          v < 0 ? -1 : static_cast<int>(std::lower_bound(cols.begin(), cols.end(), v) - cols.begin()));
    }
  if (is_constraint) {
    constraint_composites_.push_back(std::move(c));
    g_lower_.push_back(lower);
    g_upper_.push_back(upper);
  } else {
    cost_composites_.push_back(std::move(c));
  }
}

void Transcription::gather(const double* x, int k, double* xk, double* xprev, double* dt) const {
  std::copy(x + variable(k, 0), x + variable(k, 0) + nx_, xk);
  layout::PreviousVariables pv{nj_};
  const int kp = k > 0 ? k - 1 : 0;
  for (int i = 0; i < nxp_; ++i) xprev[i] = x[variable(kp, pv.source(i))];
  *dt = k > 0 ? x[time_step_variable(k)] : 0.0;
}

void Transcription::evaluate_outputs(const double* x) {
  if (y_valid_) return;
  double dt;
  for (int k = 0; k <= N_; ++k) {
    gather(x, k, xk_.data(), xprev_.data(), &dt);
    f_({xk_.data(), xprev_.data(), &dt, model_.parameters.data()}, {y_[k].data()});
  }
  y_valid_ = true;
}

void Transcription::evaluate_jacobians(const double* x) {
  if (jac_valid_) return;
  double dt;
  for (int k = 0; k <= N_; ++k) {
    gather(x, k, xk_.data(), xprev_.data(), &dt);
    f_jac_({xk_.data(), xprev_.data(), &dt, model_.parameters.data()}, {jac_values_[k].data()});
  }
  jac_valid_ = true;
}

Eigen::VectorXd Transcription::knot_outputs(const double* x, int knot) {
  double dt;
  gather(x, knot, xk_.data(), xprev_.data(), &dt);
  Eigen::VectorXd y(ny_);
  f_({xk_.data(), xprev_.data(), &dt, model_.parameters.data()}, {y.data()});
  return y;
}

const Eigen::VectorXd& Transcription::outputs(const double* x, int knot) {
  evaluate_outputs(x);
  return y_.at(knot);
}

double Transcription::composite_value(const Composite& c, const Eigen::VectorXd& y) const {
  double q = 0.0, lin = 0.0;
  for (int m = 0; m < 3; ++m) {
    double d = y[c.outputs[m]] - c.center[m];
    q += c.weights[m] * d * d;
    lin += c.linear[m] * y[c.outputs[m]];
  }
  return c.constant + lin + (c.distance ? std::sqrt(q) : q);
}

Eigen::Vector3d Transcription::composite_gradient(const Composite& c,
                                                  const Eigen::VectorXd& y) const {
  Eigen::Vector3d wd;
  for (int m = 0; m < 3; ++m) wd[m] = c.weights[m] * (y[c.outputs[m]] - c.center[m]);
  if (c.distance) {
    const double rho = std::sqrt(std::max(wd.dot(wd), 1e-12));
    return wd / rho + c.linear;
  }
  return 2.0 * wd + c.linear;
}

Eigen::Matrix3d Transcription::composite_hessian(const Composite& c,
                                                 const Eigen::VectorXd& y) const {
  const Eigen::Matrix3d W = c.weights.asDiagonal();
  if (!c.distance) return 2.0 * W;
  Eigen::Vector3d wd;
  for (int m = 0; m < 3; ++m) wd[m] = c.weights[m] * (y[c.outputs[m]] - c.center[m]);
  const double rho = std::sqrt(std::max(wd.dot(wd), 1e-12));
  return (W - wd * wd.transpose() / (rho * rho)) / rho;
}

double Transcription::objective(const double* x) {
  evaluate_outputs(x);
  double f = 0.0;
  for (int k = 1; k <= N_; ++k) f += options_.controller_weight * x[time_step_variable(k)];
  for (int k : energy_knots_) f += y_[k][yo_.energy()];
  for (const auto& c : cost_composites_) f += composite_value(c, y_[c.knot]);
  for (size_t i = 0; i < accel_var_.size(); ++i)
    f += accel_weight_[i] * x[accel_var_[i]] * x[accel_var_[i]];
  return f;
}

void Transcription::objective_gradient(const double* x, double* grad) {
  evaluate_outputs(x);
  evaluate_jacobians(x);
  std::fill(grad, grad + n_var_, 0.0);
  for (int k = 1; k <= N_; ++k) grad[time_step_variable(k)] += options_.controller_weight;
  for (int k : energy_knots_)
    for (auto [p, zc] : jac_rows_of_output_[yo_.energy()]) grad[zmap_[k][zc]] += jac_values_[k][p];
  for (const auto& c : cost_composites_) {
    Eigen::Vector3d dphi = composite_gradient(c, y_[c.knot]);
    for (int m = 0; m < 3; ++m)
      for (auto [p, zc] : jac_rows_of_output_[c.outputs[m]])
        if (zmap_[c.knot][zc] >= 0) grad[zmap_[c.knot][zc]] += dphi[m] * jac_values_[c.knot][p];
  }
  for (size_t i = 0; i < accel_var_.size(); ++i)
    grad[accel_var_[i]] += 2 * accel_weight_[i] * x[accel_var_[i]];
}

void Transcription::constraints(const double* x, double* g) {
  evaluate_outputs(x);
  for (size_t i = 0; i < direct_.size(); ++i) g[i] = y_[direct_[i].knot][direct_[i].output];
  for (size_t i = 0; i < constraint_composites_.size(); ++i) {
    const auto& c = constraint_composites_[i];
    g[direct_.size() + i] = composite_value(c, y_[c.knot]);
  }
  const size_t link0 = direct_.size() + constraint_composites_.size();
  for (size_t i = 0; i < time_step_links_.size(); ++i)
    g[link0 + i] = x[time_step_variable(time_step_links_[i])] -
                   x[time_step_variable(time_step_links_[i] - 1)];
}

void Transcription::jacobian(const double* x, double* values) {
  evaluate_outputs(x);
  evaluate_jacobians(x);
  for (size_t i = 0; i < direct_.size(); ++i) {
    const auto& d = direct_[i];
    int s = direct_jac_slot_[i];
    for (auto [p, zc] : jac_rows_of_output_[d.output]) {
      (void)zc;
      values[s++] = jac_values_[d.knot][p];
    }
  }
  for (const auto& c : constraint_composites_) {
    const int s0 = c.jac_slot[0];
    std::fill(values + s0, values + s0 + c.columns.size(), 0.0);
    Eigen::Vector3d dphi = composite_gradient(c, y_[c.knot]);
    for (int m = 0; m < 3; ++m) {
      const auto& rows = jac_rows_of_output_[c.outputs[m]];
      for (size_t r = 0; r < rows.size(); ++r)
        if (c.row_slot[m][r] >= 0) values[s0 + c.row_slot[m][r]] += dphi[m] * jac_values_[c.knot][rows[r].first];
    }
  }
  // the time-step links are the last entries
  double* link = values + jac_row_.size() - 2 * time_step_links_.size();
  for (size_t i = 0; i < time_step_links_.size(); ++i) {
    link[2 * i] = 1.0;
    link[2 * i + 1] = -1.0;
  }
}

void Transcription::hessian(const double* x, double obj_factor, const double* lambda,
                            double* values) {
  evaluate_outputs(x);
  evaluate_jacobians(x);
  std::fill(values, values + hess_row_.size(), 0.0);
  // multipliers of each knot's outputs
  std::vector<Eigen::VectorXd> lam(N_ + 1, Eigen::VectorXd::Zero(ny_));
  for (size_t i = 0; i < direct_.size(); ++i) lam[direct_[i].knot][direct_[i].output] += lambda[i];
  for (int k : energy_knots_) lam[k][yo_.energy()] += obj_factor;
  auto composite = [&](const Composite& c, double weight) {
    Eigen::Vector3d dphi = composite_gradient(c, y_[c.knot]);
    for (int m = 0; m < 3; ++m) lam[c.knot][c.outputs[m]] += weight * dphi[m];
    // weight * J^T (Hessian of phi) J over the composite's columns
    const Eigen::Matrix3d D = composite_hessian(c, y_[c.knot]);
    const int n = static_cast<int>(c.columns.size());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, n);
    for (int m = 0; m < 3; ++m) {
      const auto& rows = jac_rows_of_output_[c.outputs[m]];
      for (size_t r = 0; r < rows.size(); ++r)
        if (c.row_slot[m][r] >= 0) J(m, c.row_slot[m][r]) += jac_values_[c.knot][rows[r].first];
    }
    int s = 0;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b <= a; ++b, ++s) {
        double h = 0.0;
        for (int m = 0; m < 3; ++m)
          for (int l = 0; l < 3; ++l) h += D(m, l) * J(m, a) * J(l, b);
        values[c.hess_slot[s]] += weight * h;
      }
  };
  for (size_t i = 0; i < constraint_composites_.size(); ++i)
    composite(constraint_composites_[i], lambda[direct_.size() + i]);
  for (const auto& c : cost_composites_) composite(c, obj_factor);
  double dt;
  for (int k = 0; k <= N_; ++k) {
    gather(x, k, xk_.data(), xprev_.data(), &dt);
    f_hess_({xk_.data(), xprev_.data(), &dt, model_.parameters.data(), lam[k].data()},
            {hess_values_.data()});
    const auto& slots = knot_hess_slot_[k];
    for (size_t p = 0; p < slots.size(); ++p)
      if (slots[p] >= 0) values[slots[p]] += hess_values_[p];
  }
  for (size_t i = 0; i < accel_slot_.size(); ++i)
    values[accel_slot_[i]] += 2 * obj_factor * accel_weight_[i];
}

}  // namespace morphdrone
