// The solve loop: validation, the start (guess or warm start), the Ipopt attempts and the result.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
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
  check_solve_options(options);
  check_ipopt_options(options.ipopt);
  const bool ldl = uses_ldl(options);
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
  Attempt best;
  LdlStatistics linear_statistics;  // summed over the attempts
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    const bool warm = attempt == 0 && warm_start &&
                      warm_start->constraint_multipliers.size() == t.n_constraints() &&
                      warm_start->bound_multipliers_lower.size() == t.n_variables() &&
                      !start_from_guess;
    set_attempt_options(*app, options, attempt, warm);
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      best.status_text = "Ipopt initialisation failed (bad option?)";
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
    if (warm) {
      nlp->z_lower_.assign(warm_start->bound_multipliers_lower.data(),
                           warm_start->bound_multipliers_lower.data() + t.n_variables());
      nlp->z_upper_.assign(warm_start->bound_multipliers_upper.data(),
                           warm_start->bound_multipliers_upper.data() + t.n_variables());
      nlp->lambda_.assign(warm_start->constraint_multipliers.data(),
                          warm_start->constraint_multipliers.data() + t.n_constraints());
    }
    Ipopt::ApplicationReturnStatus status =
        ldl ? optimize_with_ldl(*app, nlp, t.n_equalities(), t.n_constraints() - t.n_equalities(),
                                options, &linear_statistics)
            : app->OptimizeTNLP(nlp);
    result.attempts = attempt + 1;
    result.function_time += nlp->eval_seconds_;
    if (Ipopt::IsValid(app->Statistics())) result.iterations += app->Statistics()->IterationCount();
    Attempt a;
    // our own CPU check stops Ipopt through the callback (User_Requested_Stop): say what it was
    if (nlp->cpu_exceeded_) status = Ipopt::Maximum_CpuTime_Exceeded;
    a.status = static_cast<int>(status);
    a.status_text = status_text(status);
    a.success = status == Ipopt::Solve_Succeeded ||
                (options.acceptable_is_success && status == Ipopt::Solved_To_Acceptable_Level);
    if (nlp->restoration_stalled_)
      a.status_text = "Restoration_Stalled (more than " +
                      std::to_string(options.max_restoration_iterations) +
                      " iterations in a row restoring feasibility)";
    if (!nlp->solution_.empty()) {
      a.x = nlp->solution_;
      a.z_lower = nlp->z_lower_;
      a.z_upper = nlp->z_upper_;
      a.lambda = nlp->lambda_;
      a.objective = nlp->objective_;
      a.violation = max_violation(t, a.x);
    }
    if (!a.success && !a.x.empty()) {
      // A frequent cause of infeasible missions: the time steps at their upper bound, i.e. the
      // knots cannot span the mission at a speed the drone can fly down to. Say so.
      int at_bound = 0;
      for (int k = 1; k <= scenario.knots; ++k)
        at_bound += a.x[t.time_step_variable(k)] >= 0.99 * limits.time_step_max;
      if (at_bound * 3 >= scenario.knots) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "time steps at their upper bound (%.3g s) at %d of %d knots: the mission "
                      "may need more knots or a larger time_step_max",
                      limits.time_step_max, at_bound, scenario.knots);
        a.diagnosis = text;
      }
    }
    if (attempt == 0 || better(a, best, options.tolerance)) {
      best = std::move(a);
      result.attempt = attempt + 1;
    }
    if (best.success) break;
  }
  result.linear_solver_time = linear_statistics.seconds;
  result.factorizations = linear_statistics.factorizations;
  result.status = best.status;
  result.status_text = best.status_text;
  result.success = best.success;
  result.diagnosis = best.diagnosis;
  if (!best.x.empty()) {
    result.objective = best.objective;
    auto vec = [](const std::vector<double>& v) {
      return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    };
    result.bound_multipliers_lower = vec(best.z_lower);
    result.bound_multipliers_upper = vec(best.z_upper);
    result.constraint_multipliers = vec(best.lambda);
  }
  const std::vector<double>& x = best.x.empty() ? start : best.x;
  if (options.print_level >= 5) report_violations(t, x, "final");
  fill_result(t, model, scenario, x, result);
  result.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace morphdrone
