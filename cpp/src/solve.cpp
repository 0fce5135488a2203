// The persistent Solver (morphdrone/solver.hpp) and its solve loop: the start (previous solution,
// guess or warm start), the Ipopt attempts and the result; the free solve() over a temporary one.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

#include "ipopt_ldl.hpp"
#include "morphdrone/solver.hpp"
#include "solver/initial_guess.hpp"
#include "solver/nlp_adapter.hpp"
#include "solver/options.hpp"
#include "solver/results.hpp"
#include "solver/validation.hpp"
#include "transcription.hpp"

namespace morphdrone {

using namespace detail;


namespace {

const char* kind_name(Obstacle::Kind kind) {
  switch (kind) {
    case Obstacle::Kind::Sphere: return "sphere";
    case Obstacle::Kind::Cylinder: return "cylinder";
    case Obstacle::Kind::HalfSpace: return "half-space";
  }
  return "?";
}

// What a target contributes to the structure: absent, hard (bounds or rows) or soft (a cost).
const char* target_kind(const std::optional<Target>& t) {
  return !t ? "none" : t->hard ? "hard" : "soft";
}

// The first structural difference between the scenario a Solver was built for and a new one, or
// "" when they have the same structure (Transcription::update can take the new numbers).
std::string structure_difference(const Scenario& built, const Scenario& given) {
  if (built.knots != given.knots)
    return "knots: built for " + std::to_string(built.knots) + ", given " +
           std::to_string(given.knots);
  if (built.checkpoints.size() != given.checkpoints.size())
    return "checkpoint count: built for " + std::to_string(built.checkpoints.size()) +
           ", given " + std::to_string(given.checkpoints.size());
  for (size_t i = 0; i < built.checkpoints.size(); ++i) {
    const Checkpoint &a = built.checkpoints[i], &b = given.checkpoints[i];
    const std::string f = "checkpoints[" + std::to_string(i) + "]";
    if (a.knot != b.knot)
      return f + ".knot: built for " + std::to_string(a.knot) + ", given " +
             std::to_string(b.knot);
    for (const auto& [x, y, name] :
         {std::tuple{&a.position, &b.position, "position"},
          {&a.velocity, &b.velocity, "velocity"},
          {&a.orientation, &b.orientation, "orientation"},
          {&a.angular_velocity, &b.angular_velocity, "angular_velocity"}})
      if (std::string(target_kind(*x)) != target_kind(*y))
        return f + "." + name + ": built for " + target_kind(*x) + ", given " + target_kind(*y);
    if (a.velocity && a.velocity_in_body != b.velocity_in_body)
      return f + ".velocity_in_body: built for " + (a.velocity_in_body ? "true" : "false") +
             ", given " + (b.velocity_in_body ? "true" : "false");
  }
  if (built.obstacles.size() != given.obstacles.size())
    return "obstacle count: built for " + std::to_string(built.obstacles.size()) + ", given " +
           std::to_string(given.obstacles.size());
  for (size_t i = 0; i < built.obstacles.size(); ++i)
    if (built.obstacles[i].kind != given.obstacles[i].kind)
      return "obstacles[" + std::to_string(i) + "] shape: built for " +
             kind_name(built.obstacles[i].kind) + ", given " + kind_name(given.obstacles[i].kind);
  return "";
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct Solver::Impl {
  Model model;  // with the caller's parameters (the transcription's copy holds the environment)
  Scenario scenario;
  Limits limits;
  SolveOptions options;
  bool ldl;
  Transcription t;
  // One application for every solve and attempt. Its options are set afresh (and the
  // application initialised again, which re-reads an ipopt.opt file) only when the attempt's
  // options differ from the last ones set: the first attempt, the retry and the warm start each
  // have their own (set_attempt_options).
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  int options_key = -1;  // 2 * attempt + warm of the options set on `app`, -1: none yet
  std::optional<Trajectory> last;

  Impl(const Model& m, const Scenario& s, const Limits& l, const SolveOptions& o)
      : model(m), scenario(s), limits(l), options(o), ldl(uses_ldl(o)), t(m, s, l, o) {}

  // Sets the attempt's options unless they are set already; false when Ipopt refuses them.
  bool prepare(int attempt, bool warm) {
    const int key = 2 * attempt + (warm ? 1 : 0);
    if (key == options_key) return true;
    options_key = -1;
    set_attempt_options(*app, options, attempt, warm);
    if (app->Initialize() != Ipopt::Solve_Succeeded) return false;
    options_key = key;
    return true;
  }

  Trajectory run(const Trajectory* warm_start);
};

static void check_structure(const Scenario& built, const Scenario& given) {
  if (std::string why = structure_difference(built, given); !why.empty())
    throw std::invalid_argument("Solver::set_scenario: the scenario's structure differs (" + why +
                                "); build a new Solver for it");
}

Solver::Solver(const Model& model, const Scenario& scenario, const Limits& limits,
               const SolveOptions& options) {
  validate(model, scenario, limits);
  check_solve_options(options);
  check_ipopt_options(options.ipopt);
  impl_ = std::make_unique<Impl>(model, scenario, limits, options);
}

Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::set_initial_state(const InitialState& initial) {
  Scenario scenario = impl_->scenario;
  scenario.initial = initial;
  validate(impl_->model, scenario, impl_->limits);
  impl_->scenario = std::move(scenario);
  impl_->t.update(impl_->model, impl_->scenario, impl_->limits);
}

void Solver::set_parameters(const Eigen::VectorXd& parameters) {
  const Model& m = impl_->model;
  if (parameters.size() != m.parameters.size())
    throw std::invalid_argument(
        "Solver::set_parameters: expected " + std::to_string(m.parameters.size()) +
        " parameters (the layout of the " +
        (m.kind == ModelKind::fixed_wing
             ? std::string("fixed-wing")
             : std::to_string(m.joints_per_wing) + "-joints-per-wing morphing") +
        " variant this Solver was built for), got " + std::to_string(parameters.size()));
  for (Eigen::Index i = 0; i < parameters.size(); ++i)
    if (!std::isfinite(parameters[i]))
      throw std::invalid_argument("Solver::set_parameters: parameters[" + std::to_string(i) +
                                  "] is not finite");
  impl_->model.parameters = parameters;
  impl_->t.update(impl_->model, impl_->scenario, impl_->limits);
}

void Solver::set_limits(const Limits& limits) {
  validate(impl_->model, impl_->scenario, limits);
  impl_->limits = limits;
  impl_->t.update(impl_->model, impl_->scenario, impl_->limits);
}

void Solver::set_scenario(const Scenario& scenario) {
  check_structure(impl_->scenario, scenario);
  validate(impl_->model, scenario, impl_->limits);
  impl_->scenario = scenario;
  impl_->t.update(impl_->model, impl_->scenario, impl_->limits);
}

Trajectory Solver::solve(Start start) {
  const bool previous = start == Start::previous && impl_->last;
  // a copy: run() replaces `last`
  const Trajectory warm = previous ? *impl_->last : Trajectory{};
  return impl_->run(previous ? &warm : nullptr);
}

Trajectory Solver::solve(const Trajectory& warm_start) {
  const int nx = impl_->t.nx(), cols = impl_->scenario.knots + 1;
  if (warm_start.variables.rows() != nx || warm_start.variables.cols() != cols ||
      warm_start.time_steps.size() != cols)
    throw std::invalid_argument(
        "Solver::solve: the warm start's variables are " +
        std::to_string(warm_start.variables.rows()) + " x " +
        std::to_string(warm_start.variables.cols()) + " with " +
        std::to_string(warm_start.time_steps.size()) + " time steps; this problem has " +
        std::to_string(nx) + " x " + std::to_string(cols) + " (nx x knots + 1) and " +
        std::to_string(cols) + " time steps");
  return impl_->run(&warm_start);
}

void Solver::reset() { impl_->last.reset(); }
bool Solver::has_last() const { return impl_->last.has_value(); }
const Trajectory& Solver::last() const {
  if (!impl_->last) throw std::logic_error("Solver::last: no solve since construction or reset()");
  return *impl_->last;
}
const Model& Solver::model() const { return impl_->model; }
const Scenario& Solver::scenario() const { return impl_->scenario; }
const Limits& Solver::limits() const { return impl_->limits; }
const SolveOptions& Solver::options() const { return impl_->options; }

Trajectory Solver::Impl::run(const Trajectory* warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  // A start that no solver can hold: say why rather than let Ipopt search (2-10 s, then
  // "infeasible" without a reason).
  if (std::string why = initial_state_infeasibility(t, model, scenario, limits); !why.empty()) {
    Trajectory result;
    result.status = static_cast<int>(Ipopt::Infeasible_Problem_Detected);
    result.status_text = "Initial_State_Infeasible";
    result.diagnosis = why;
    fill_result(t, model, scenario, initial_guess(t, model, scenario, limits), result);
    result.solve_time = seconds_since(t0);
    last = result;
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
    const bool warm = attempt == 0 && warm_start &&
                      warm_start->constraint_multipliers.size() == t.n_constraints() &&
                      warm_start->bound_multipliers_lower.size() == t.n_variables() &&
                      !start_from_guess;
    if (!prepare(attempt, warm)) {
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
            : optimize_with_ipopt_solver(*app, nlp);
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
  result.perturbed_pivots = linear_statistics.perturbed_pivots;
  result.mumps_fallbacks = linear_statistics.mumps_fallbacks;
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
  result.solve_time = seconds_since(t0);
  last = result;
  return result;
}


Trajectory solve(const Model& model, const Scenario& scenario, const Limits& limits,
                 const SolveOptions& options, const Trajectory* warm_start) {
  const auto t0 = std::chrono::steady_clock::now();
  Solver solver(model, scenario, limits, options);
  const double setup = seconds_since(t0);
  // run() directly: a warm start of another shape starts from the guess, as it always has here
  Trajectory result = solver.impl_->run(warm_start);
  result.solve_time += setup;  // as before: the set-up counts
  return result;
}

}  // namespace morphdrone
