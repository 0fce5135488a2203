// Checks of a scenario and limits, and of whether a start can be held (validation.cpp).
#pragma once

#include <string>

#include "transcription.hpp"

namespace morphdrone {
namespace detail {

// Why the initial state cannot be held at knot 0, or "" when it can (problem.hpp's
// initial_state_infeasibility), on a built transcription.
std::string initial_state_infeasibility(Transcription& t, const Model& model, const Scenario& sc,
                                        const Limits& limits);

}  // namespace detail
}  // namespace morphdrone
