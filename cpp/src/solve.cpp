// The solve loop: validation, the start (guess or warm start), the Ipopt attempts and the result.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "ipopt_ldl.hpp"
#include "solver/initial_guess.hpp"
#include "solver/nlp_adapter.hpp"
#include "solver/options.hpp"
#include "solver/results.hpp"
#include "solver/validation.hpp"
#include "transcription.hpp"

namespace morphdrone {

using namespace detail;

Trajectory solve(const Model& model, const Scenario& scenario, const Limits& limits,
                 const SolveOptions& options, const Trajectory* warm_start) {
  validate(model, scenario, limits);
  if (options.linear_solver == "ldl" && !ldl_solver_available())
    throw std::invalid_argument(
        "SolveOptions.linear_solver = \"ldl\": this build has no LDL^T solver (Ipopt's plug-in "
        "headers were missing when it was built); use \"auto\" or \"mumps\"");
  if (!(std::isfinite(options.joint_acceleration_weight) && options.joint_acceleration_weight >= 0))
    throw std::invalid_argument("SolveOptions.joint_acceleration_weight must be a finite number "
                                ">= 0, got " + std::to_string(options.joint_acceleration_weight));
  check_diagnostics(options);
  // "auto" is ours when built, else MUMPS; any other name is one of Ipopt's linear solvers
  const bool ldl = options.linear_solver == "ldl" ||
                   (options.linear_solver == "auto" && ldl_solver_available());
  const std::string ipopt_linear_solver =
      options.linear_solver == "auto" ? "mumps" : options.linear_solver;
  const auto t0 = std::chrono::steady_clock::now();
  Transcription t(model, scenario, limits, options);
  // A start that no solver can hold: say why rather than let Ipopt search (2-10 s, then
  // "infeasible" without a reason).
  if (std::string why = initial_state_infeasibility(t, model, scenario, limits); !why.empty()) {
    Trajectory result;
    result.status = static_cast<int>(Ipopt::Infeasible_Problem_Detected);
    result.status_text = "Initial_State_Infeasible";
    result.diagnosis = why;
    fill_result(t, model, scenario, initial_guess(t, model, scenario, limits), result);
    result.solve_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  std::vector<double> start;
  bool start_from_guess = true;
  if (warm_start && warm_start->variables.rows() == t.nx() &&
      warm_start->variables.cols() == scenario.knots + 1) {
    start_from_guess = false;
    start.assign(t.n_variables(), 0.0);
    for (int k = 0; k <= scenario.knots; ++k)
      for (int i = 0; i < t.nx(); ++i) start[t.variable(k, i)] = warm_start->variables(i, k);
    for (int k = 1; k <= scenario.knots; ++k)
      start[t.time_step_variable(k)] = warm_start->time_steps[k];
  } else {
    start = initial_guess(t, model, scenario, limits);
  }

  if (options.print_level >= 5) report_violations(t, start, "start");
  Trajectory result;
  // a derivative test checks the start once: no second attempt
  const int attempts = options.retry && options.derivative_test == "none" ? 2 : 1;
  std::vector<double> best;
  LdlStatistics linear_statistics;  // summed over the attempts
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& o = *app->Options();
    o.SetNumericValue("tol", options.tolerance);
    o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetNumericValue("max_cpu_time", options.max_cpu_time);
    if (!ldl) o.SetStringValue("linear_solver", ipopt_linear_solver);
    o.SetIntegerValue("print_level", options.print_level);
    o.SetStringValue("sb", "yes");  // no banner
    o.SetStringValue("mu_strategy", attempt == 0 ? "adaptive" : "monotone");
    // our physical scaling (Transcription::scaling) rather than Ipopt's gradient-based one: on
    // the 56 solves of `bench/bench_replay.py mixed` it cut the 90th percentile of iterations
    // from 367 to 170
    o.SetStringValue("nlp_scaling_method", "user-scaling");
    o.SetNumericValue("bound_push", 1e-6);
    o.SetNumericValue("bound_frac", 1e-6);
    // Lower the Hessian perturbation by 0.6 rather than 1/3 from one iteration to the next: the
    // first perturbation tried then gives the right inertia more often. On 180 missions of a
    // paper-preset run (bench/bench_replay.py RUN_DIR) 261 s against 278 s and two more solved;
    // 0.95 solved 28 of 100 against 81 (docs/optimiser.md).
    o.SetNumericValue("perturb_dec_fact", 0.6);
    for (const auto& [name, value] : options.ipopt)
      if (const std::string error = set_ipopt_option(*app, name, value); !error.empty())
        throw std::invalid_argument("SolveOptions.ipopt: " + error);
    if (options.derivative_test != "none") {  // Ipopt's checker at the start, then stop
      o.SetStringValue("derivative_test", options.derivative_test);
      o.SetNumericValue("derivative_test_tol", 1e-5);
      o.SetNumericValue("derivative_test_perturbation", 1e-7);
      o.SetIntegerValue("max_iter", 0);
      o.SetIntegerValue("print_level", std::max(options.print_level, 4));  // its findings
    }
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      result.status_text = "Ipopt initialisation failed (bad option?)";
      break;
    }
    if (attempt > 0) {  // retry from our guess: after a warm start the usual one, else the one
                        // bent under the spheres the path runs through
      start = initial_guess(t, model, scenario, limits, /*over_spheres=*/!start_from_guess);
      start_from_guess = true;
    }
    Ipopt::SmartPtr<Nlp> nlp = new Nlp(t, start);
    nlp->max_restoration_ = options.max_restoration_iterations;
    nlp->log_blocking_bounds_ = options.log_blocking_bounds;
    nlp->max_cpu_seconds_ = options.max_cpu_time;
    const bool warm = attempt == 0 && warm_start &&
                      warm_start->constraint_multipliers.size() == t.n_constraints() &&
                      warm_start->bound_multipliers_lower.size() == t.n_variables() &&
                      !start_from_guess;
    if (warm) {  // a primal-dual warm start near a solution: keep close to it
      nlp->z_lower_.assign(warm_start->bound_multipliers_lower.data(),
                           warm_start->bound_multipliers_lower.data() + t.n_variables());
      nlp->z_upper_.assign(warm_start->bound_multipliers_upper.data(),
                           warm_start->bound_multipliers_upper.data() + t.n_variables());
      nlp->lambda_.assign(warm_start->constraint_multipliers.data(),
                          warm_start->constraint_multipliers.data() + t.n_constraints());
      o.SetStringValue("warm_start_init_point", "yes");
      o.SetNumericValue("mu_init", 1e-4);
      o.SetNumericValue("warm_start_bound_push", 1e-6);
      o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
      o.SetNumericValue("warm_start_slack_bound_push", 1e-6);
    }
    Ipopt::ApplicationReturnStatus status =
        ldl ? optimize_with_ldl(*app, nlp, t.n_equalities(), t.n_constraints() - t.n_equalities(),
                                options, &linear_statistics)
            : app->OptimizeTNLP(nlp);
    result.linear_solver_time = linear_statistics.seconds;
    result.factorizations = linear_statistics.factorizations;
    result.attempts = attempt + 1;
    result.function_time += nlp->eval_seconds_;
    result.status = static_cast<int>(status);
    if (Ipopt::IsValid(app->Statistics())) result.iterations += app->Statistics()->IterationCount();
    result.success = status == Ipopt::Solve_Succeeded ||
                     (options.acceptable_is_success && status == Ipopt::Solved_To_Acceptable_Level);
    if (!nlp->solution_.empty()) {
      best = nlp->solution_;
      result.objective = nlp->objective_;
      result.bound_multipliers_lower = Eigen::Map<Eigen::VectorXd>(nlp->z_lower_.data(), nlp->z_lower_.size());
      result.bound_multipliers_upper = Eigen::Map<Eigen::VectorXd>(nlp->z_upper_.data(), nlp->z_upper_.size());
      result.constraint_multipliers = Eigen::Map<Eigen::VectorXd>(nlp->lambda_.data(), nlp->lambda_.size());
    }
    result.status_text = status_text(status);
    if (!result.success && !nlp->solution_.empty()) {
      // A frequent cause of infeasible missions: the time steps at their upper bound, i.e. the
      // knots cannot span the mission at a speed the drone can fly down to. Say so.
      int at_bound = 0;
      for (int k = 1; k <= scenario.knots; ++k)
        at_bound += nlp->solution_[t.time_step_variable(k)] >= 0.99 * limits.time_step_max;
      if (at_bound * 3 >= scenario.knots) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "time steps at their upper bound (%.3g s) at %d of %d knots: the mission "
                      "may need more knots or a larger time_step_max",
                      limits.time_step_max, at_bound, scenario.knots);
        result.diagnosis = text;
      }
    }
    if (result.success) result.diagnosis.clear();
    if (nlp->cpu_exceeded_) result.status_text = "Maximum_CpuTime_Exceeded";
    if (nlp->restoration_stalled_)
      result.status_text = "Restoration_Stalled (more than " +
                           std::to_string(options.max_restoration_iterations) +
                           " iterations in a row restoring feasibility)";
    if (result.success) break;
  }
  if (best.empty()) best = start;
  if (options.print_level >= 5) report_violations(t, best, "final");
  fill_result(t, model, scenario, best, result);
  result.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace morphdrone
