// A Trajectory from the NLP's variables, and Ipopt's statuses by name (results.cpp).
#pragma once

#include <IpIpoptApplication.hpp>
#include <limits>
#include <string>
#include <vector>

#include "transcription.hpp"

namespace morphdrone {
namespace detail {

// Fills r's states, controls, time, energy, aerodynamic angles, power and max_violation from x.
void fill_result(Transcription& t, const Model& model, const Scenario& sc,
                 const std::vector<double>& x, Trajectory& r);

// The largest violation of a constraint or bound at x (unscaled).
double max_violation(Transcription& t, const std::vector<double>& x);

// The largest constraint violations at x, to stderr, for diagnosis (print_level >= 5).
void report_violations(Transcription& t, const std::vector<double>& x, const char* label);

// One Ipopt attempt's outcome, to pick the best of the attempts.
struct Attempt {
  int status = 0;
  std::string status_text, diagnosis;
  bool success = false;
  std::vector<double> x, z_lower, z_upper, lambda;  // empty when Ipopt returned no point
  double objective = 0.0, violation = std::numeric_limits<double>::infinity();
};

// Whether a is better than b: feasibility first (a success; else the lower constraint
// violation, two violations within `tolerance` counting as equally feasible), then the
// objective. An attempt without a point is worse than any with one.
bool better(const Attempt& a, const Attempt& b, double tolerance);

// Ipopt's name of a status ("Solve_Succeeded", ...).
std::string status_text(Ipopt::ApplicationReturnStatus status);

}  // namespace detail
}  // namespace morphdrone
