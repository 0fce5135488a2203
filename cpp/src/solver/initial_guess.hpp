// The initial guess of a solve: a trimmed, banked flight along a smooth curve through the
// checkpoints, bent around the obstacles it crosses (initial_guess.cpp).
#pragma once

#include <vector>

#include "transcription.hpp"

namespace morphdrone {
namespace detail {

// Makes the lifted air velocities of knots first..last consistent with their states: the outputs
// are lifted minus kinematic value, and the kinematic value does not depend on the lifted
// variables.
void make_lifted_consistent(Transcription& t, std::vector<double>& x, int nj, int first,
                            int last);

// Initial guess: flight at the initial speed along a smooth (Hermite) curve through the checkpoint
// positions, trimmed in pitch and thrust for straight flight, banked for each turn as in a
// coordinated turn, with every integration constraint met exactly (velocities, angular rates and
// accelerations by differences) and the joint torques that hold the wings. What is left for Ipopt
// is the dynamics of the manoeuvre itself. `over_spheres`: a path through a sphere's centre is
// bent over it (else under it).
std::vector<double> initial_guess(Transcription& t, const Model& model, const Scenario& sc,
                                  const Limits& limits, bool over_spheres = true);

}  // namespace detail
}  // namespace morphdrone
