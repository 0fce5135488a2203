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

// The diagnostics and LDL^T tuning fields of SolveOptions; throws std::invalid_argument.
void check_diagnostics(const SolveOptions& o);

}  // namespace detail
}  // namespace morphdrone
