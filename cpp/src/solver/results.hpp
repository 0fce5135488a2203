// A Trajectory from the NLP's variables, and Ipopt's statuses by name (results.cpp).
#pragma once

#include <IpIpoptApplication.hpp>
#include <string>
#include <vector>

#include "transcription.hpp"

namespace morphdrone {
namespace detail {

// Fills r's states, controls, time, energy, aerodynamic angles, power and max_violation from x.
void fill_result(Transcription& t, const Model& model, const Scenario& sc,
                 const std::vector<double>& x, Trajectory& r);

// The largest constraint violations at x, to stderr, for diagnosis (print_level >= 5).
void report_violations(Transcription& t, const std::vector<double>& x, const char* label);

// Ipopt's name of a status ("Solve_Succeeded", ...).
std::string status_text(Ipopt::ApplicationReturnStatus status);

}  // namespace detail
}  // namespace morphdrone
