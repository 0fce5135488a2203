// Ipopt options from SolveOptions (options.hpp).
#include "solver/options.hpp"

#include <IpRegOptions.hpp>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace morphdrone {
namespace detail {

// Sets an Ipopt option given as text by its registered type, so that "3" is a number for a real
// option (perturb_inc_fact) and an integer for an integer one (max_soc). Returns what is wrong,
// empty when the option was set.
std::string set_ipopt_option(Ipopt::IpoptApplication& app, const std::string& name,
                             const std::string& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option =
      app.RegOptions()->GetOption(name);
  if (!Ipopt::IsValid(option))
    return "unknown Ipopt option '" + name + "' (see Ipopt's options reference)";
  auto& o = *app.Options();
  char* end = nullptr;
  bool set = false;
  switch (option->Type()) {
    case Ipopt::OT_Integer: {
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0')
        return "Ipopt option '" + name + "' takes an integer, not '" + value + "'";
      set = o.SetIntegerValue(name, static_cast<Ipopt::Index>(v));
      break;
    }
    case Ipopt::OT_Number: {
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0')
        return "Ipopt option '" + name + "' takes a number, not '" + value + "'";
      set = o.SetNumericValue(name, v);
      break;
    }
    default:
      set = o.SetStringValue(name, value);
  }
  if (!set)
    return "Ipopt refused " + name + " = '" + value +
           "' (out of its range or not one of its values)";
  return {};
}

namespace {

// The diagnostics and LDL^T tuning fields of SolveOptions (problem.hpp).
void check_diagnostics(const SolveOptions& o) {
  const std::string& d = o.derivative_test;
  if (d != "none" && d != "first-order" && d != "second-order" && d != "only-second-order")
    throw std::invalid_argument("SolveOptions.derivative_test = \"" + d + "\": allowed are none, "
                                "first-order, second-order, only-second-order");
  if (o.ldl_factorization != "supernodal" && o.ldl_factorization != "simplicial")
    throw std::invalid_argument("SolveOptions.ldl_factorization = \"" + o.ldl_factorization +
                                "\": allowed are supernodal, simplicial");
  const std::vector<double>& r = o.ldl_relaxation;
  if (r.empty()) return;
  bool ok = r.size() == 6;
  for (size_t i = 0; ok && i < r.size(); ++i) {
    const bool count = i == 0 || i == 1 || i == 3;  // column counts; the others are fractions
    ok = std::isfinite(r[i]) && r[i] >= 0 &&
         (count ? r[i] == std::floor(r[i]) && r[i] <= 1e6 : r[i] <= 1.0);
  }
  if (!ok)
    throw std::invalid_argument(
        "SolveOptions.ldl_relaxation: expected empty or six numbers (always-merge columns, small "
        "columns, small zero fraction, medium columns, medium zero fraction, large zero "
        "fraction): column counts whole numbers >= 0, fractions in [0, 1]");
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

bool uses_ldl(const SolveOptions& o) {
  return o.linear_solver == "ldl" || (o.linear_solver == "auto" && ldl_solver_available());
}

void check_solve_options(const SolveOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(std::string("SolveOptions.") + name + " = " + number(v) +
                                  ": must be a finite number > 0");
  };
  positive(o.tolerance, "tolerance");
  positive(o.acceptable_tolerance, "acceptable_tolerance");
  positive(o.max_cpu_time, "max_cpu_time");
  if (!(std::isfinite(o.controller_weight) && o.controller_weight >= 0))
    throw std::invalid_argument("SolveOptions.controller_weight = " + number(o.controller_weight) +
                                ": must be a finite number >= 0 [J/s]");
  if (o.max_iterations < 1)
    throw std::invalid_argument("SolveOptions.max_iterations = " +
                                std::to_string(o.max_iterations) + ": must be at least 1");
  if (o.max_restoration_iterations < 0)
    throw std::invalid_argument("SolveOptions.max_restoration_iterations = " +
                                std::to_string(o.max_restoration_iterations) +
                                ": must be >= 0 (0: no limit)");
  if (o.print_level < 0 || o.print_level > 12)
    throw std::invalid_argument("SolveOptions.print_level = " + std::to_string(o.print_level) +
                                ": must be within 0..12 (Ipopt's print_level)");
  if (o.linear_solver == "ldl" && !ldl_solver_available())
    throw std::invalid_argument(
        "SolveOptions.linear_solver = \"ldl\": this build has no LDL^T solver (Ipopt's plug-in "
        "headers were missing when it was built); use \"auto\" or \"mumps\"");
  if (!(std::isfinite(o.joint_acceleration_weight) && o.joint_acceleration_weight >= 0))
    throw std::invalid_argument("SolveOptions.joint_acceleration_weight must be a finite number "
                                ">= 0, got " + std::to_string(o.joint_acceleration_weight));
  check_diagnostics(o);
}

void set_attempt_options(Ipopt::IpoptApplication& app, const SolveOptions& options, int attempt,
                         bool warm) {
  auto& o = *app.Options();
  o.clear();  // an application solves many times: nothing of a previous attempt stays
  // our defaults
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
  // the SolveOptions fields
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("max_cpu_time", options.max_cpu_time);
  if (!uses_ldl(options))  // with ours, optimize_with_ldl sets "custom"
    o.SetStringValue("linear_solver",
                     options.linear_solver == "auto" ? "mumps" : options.linear_solver);
  o.SetIntegerValue("print_level", options.print_level);
  if (warm) {  // a primal-dual warm start near a solution: keep close to it
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("mu_init", 1e-4);
    o.SetNumericValue("warm_start_bound_push", 1e-6);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
    o.SetNumericValue("warm_start_slack_bound_push", 1e-6);
  }
  // the user's Ipopt options win over all of the above
  for (const auto& [name, value] : options.ipopt)
    if (const std::string error = set_ipopt_option(app, name, value); !error.empty())
      throw std::invalid_argument("SolveOptions.ipopt: " + error);
  if (options.derivative_test != "none") {  // Ipopt's checker at the start, then stop
    o.SetStringValue("derivative_test", options.derivative_test);
    o.SetNumericValue("derivative_test_tol", 1e-5);
    o.SetNumericValue("derivative_test_perturbation", 1e-7);
    o.SetIntegerValue("max_iter", 0);
    o.SetIntegerValue("print_level", std::max(options.print_level, 4));  // its findings
  }
}

}  // namespace detail

void check_ipopt_options(const std::map<std::string, std::string>& options) {
  // without a console journal: Ipopt would print its own message for every refused value
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  for (const auto& [name, value] : options)
    if (const std::string error = detail::set_ipopt_option(*app, name, value); !error.empty())
      throw std::invalid_argument("SolveOptions.ipopt: " + error);
}

}  // namespace morphdrone
