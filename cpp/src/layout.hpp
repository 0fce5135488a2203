// Private to the core (not installed). Layout of one knot of the trajectory optimisation, mirrored from python/morphdrone/model/knot.py
// (a test checks the sizes against the generated functions).
#pragma once

namespace morphdrone::layout {

// Offsets of the knot variables x_k for nj joints in total.
struct KnotVariables {
  int nj;
  int s() const { return 0; }
  int s_dot() const { return nj; }
  int s_ddot() const { return 2 * nj; }
  int tau() const { return 3 * nj; }
  int tau_dot() const { return 4 * nj; }
  int p() const { return 5 * nj; }
  int v() const { return 5 * nj + 3; }
  int v_dot() const { return 5 * nj + 6; }
  int q() const { return 5 * nj + 9; }
  int omega() const { return 5 * nj + 13; }
  int omega_dot() const { return 5 * nj + 16; }
  int u() const { return 5 * nj + 19; }
  int u_dot() const { return 5 * nj + 20; }
  int air_velocity() const { return 5 * nj + 21; }  // lifted, FRD, 3 per body
  int size() const { return 5 * nj + 30; }
};

// The integrated states of the previous knot, in the order of the knot function's x_prev input,
// as offsets into KnotVariables.
struct PreviousVariables {
  int nj;
  int size() const { return 3 * nj + 14; }
  // Index into x_k of entry i of x_prev.
  int source(int i) const {
    KnotVariables x{nj};
    if (i < nj) return x.s() + i;
    i -= nj;
    if (i < nj) return x.s_dot() + i;
    i -= nj;
    if (i < nj) return x.tau() + i;
    i -= nj;
    if (i < 1) return x.u();
    i -= 1;
    if (i < 3) return x.p() + i;
    i -= 3;
    if (i < 3) return x.v() + i;
    i -= 3;
    if (i < 4) return x.q() + i;
    i -= 4;
    return x.omega() + i;
  }
};

// Offsets of the knot function's outputs y_k.
struct KnotOutputs {
  int nj;
  int dynamics() const { return 0; }
  int air_velocity() const { return 6 + nj; }        // lifted minus kinematic value (constraint)
  int aero_coefficients() const { return 15 + nj; }  // values for the result, not constraints
  int integration() const { return 33 + nj; }  // s, s_dot, tau, u, p, v, omega, q
  int integration_size() const { return 3 * nj + 1 + 3 + 3 + 3 + 4; }
  int aero_angles() const { return integration() + integration_size(); }
  int norms() const { return aero_angles() + 6; }
  int collision_points() const { return norms() + 3; }
  int checkpoint_quantities() const { return collision_points() + 18; }  // p, v, v_body, rpy, omega
  int power() const { return checkpoint_quantities() + 15; }
  int energy() const { return power() + 1; }
  int size() const { return energy() + 1; }
};

}  // namespace morphdrone::layout
