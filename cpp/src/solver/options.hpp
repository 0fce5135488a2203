// Ipopt options from SolveOptions, and the checks of SolveOptions (options.cpp).
#pragma once

#include <IpIpoptApplication.hpp>
#include <string>

#include "morphdrone/problem.hpp"

namespace morphdrone {
namespace detail {

// Sets an Ipopt option given as text by its registered type, so that "3" is a number for a real
// option (perturb_inc_fact) and an integer for an integer one (max_soc). Returns what is wrong,
// empty when the option was set.
std::string set_ipopt_option(Ipopt::IpoptApplication& app, const std::string& name,
                             const std::string& value);

// Every field of SolveOptions but `ipopt` (checked when it is set); throws
// std::invalid_argument naming the field and what is allowed.
void check_solve_options(const SolveOptions& o);

// Whether a solve runs on our LDL^T ("ldl", or "auto" in a build that has it).
bool uses_ldl(const SolveOptions& o);

// Sets every Ipopt option of one attempt on `app`, whose options are cleared first. The
// precedence, each level overriding the ones before: our defaults (mu_strategy adaptive on the
// first attempt and monotone on the retry, user scaling, bound pushes, perturb_dec_fact), then
// the SolveOptions fields (tol, acceptable_tol, max_iter, max_cpu_time, linear_solver,
// print_level), then the warm-start tuning when `warm` (warm_start_init_point, mu_init and the
// warm_start_*_bound_push options), then SolveOptions::ipopt, the user's own Ipopt options. A
// derivative_test other than "none" then sets the checker's options and max_iter 0. Throws
// std::invalid_argument for an option of SolveOptions::ipopt that Ipopt refuses.
void set_attempt_options(Ipopt::IpoptApplication& app, const SolveOptions& options, int attempt,
                         bool warm);

}  // namespace detail
}  // namespace morphdrone
