"""Control-surface terms added to the product basis for a fixed-wing airframe.

A fixed-wing body's coefficients are

    C(alpha, beta, Re, delta) = sum_t A_t phi_t(alpha, beta, Re)
                              + sum_k D_k psi_k(alpha, beta, delta)

with phi the 70-term basis of `morphdrone.aero.basis` (the clean airframe, delta = 0) and psi the
terms below, all zero at delta = 0 so that the two parts are identified separately. Deflections
delta = (aileron, elevator, rudder) in radians, aeronautical signs (docs/fixed_wing.md): positive
elevator and aileron put the trailing edge down (of the right aileron; the left one goes up),
positive rudder puts it to the left. Like `basis`, the code is plain arithmetic on the sines and
cosines, so the same function serves numpy arrays and CasADi symbols.

Mirror symmetry (beta -> -beta, aileron and rudder change sign, elevator does not): C_D, C_L, C_m
use the EVEN terms only, C_Y, C_l, C_n the ODD ones.
"""

from __future__ import annotations

from collections.abc import Sequence

SURFACES = ("aileron", "elevator", "rudder")
# (name, parity) in order; parity "even" or "odd" under the mirror.
TERMS = (
    ("elevator", "even"),
    ("elevator*sin(a)", "even"),
    ("elevator^2", "even"),
    ("aileron^2", "even"),
    ("rudder^2", "even"),
    ("aileron*sin(b)", "even"),
    ("rudder*sin(b)", "even"),
    ("aileron", "odd"),
    ("aileron*sin(a)", "odd"),
    ("rudder", "odd"),
    ("rudder*sin(a)", "odd"),
    ("elevator*sin(b)", "odd"),
    # effectiveness falling with sideslip, and the sine-like response to large deflections
    ("elevator*sin(b)^2", "even"),
    ("aileron*sin(b)^2", "odd"),
    ("rudder*sin(b)^2", "odd"),
    ("elevator^3", "even"),
    ("aileron^3", "odd"),
    ("rudder^3", "odd"),
)
N_CONTROL = len(TERMS)
EVEN_TERMS = tuple(i for i, (_, p) in enumerate(TERMS) if p == "even")
ODD_TERMS = tuple(i for i, (_, p) in enumerate(TERMS) if p == "odd")


def term_names() -> list[str]:
    return [n for n, _ in TERMS]


def terms(sa, sb, aileron, elevator, rudder) -> list:
    """Values of the terms, in TERMS order (numpy arrays or CasADi expressions)."""
    return [
        elevator,
        elevator * sa,
        elevator * elevator,
        aileron * aileron,
        rudder * rudder,
        aileron * sb,
        rudder * sb,
        aileron,
        aileron * sa,
        rudder,
        rudder * sa,
        elevator * sb,
        elevator * sb * sb,
        aileron * sb * sb,
        rudder * sb * sb,
        elevator * elevator * elevator,
        aileron * aileron * aileron,
        rudder * rudder * rudder,
    ]


def design_matrix(alpha_rad, beta_rad, aileron, elevator, rudder):
    """(n_points, N_CONTROL) at numpy arrays of points (angles and deflections in radians)."""
    import numpy as np

    a, b, da, de, dr = np.broadcast_arrays(
        *[np.asarray(x, dtype=float) for x in (alpha_rad, beta_rad, aileron, elevator, rudder)]
    )
    return np.stack(terms(np.sin(a), np.sin(b), da, de, dr), axis=-1)


def evaluate(coefficients: Sequence, sa, sb, aileron, elevator, rudder) -> list:
    """sum_k row_k psi_k for each coefficient row (length N_CONTROL)."""
    return combine(coefficients, terms(sa, sb, aileron, elevator, rudder))


def combine(rows: Sequence, terms: Sequence) -> list:
    """sum_k row[k] terms[k] for each row, summed left to right from 0.0 (numbers or CasADi
    symbols alike; the rate terms of rate_basis use it too)."""
    out = []
    for row in rows:
        total = 0.0
        for k in range(len(terms)):
            total = total + row[k] * terms[k]
        out.append(total)
    return out
