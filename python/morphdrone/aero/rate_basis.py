"""Rate-damping terms of a one-body airframe: the coefficients' dependence on the body rates.

With the nondimensional rates p^ = p b / 2V, q^ = q c / 2V, r^ = r b / 2V (p, q, r the angular
velocity in the body's FRD frame, V the airspeed), each coefficient gains

    dC = sum_t e_t chi_t(alpha, p^, q^, r^),   chi = (p^, q^, r^, p^ sin a, q^ sin a, r^ sin a)

(stability derivatives C_l_p, C_m_q, C_n_r, C_Y_r, C_l_r, C_n_p, C_L_q..., the sin a terms their
growth with the angle of attack, e.g. C_l_r ~ C_L / 4). Mirror symmetry (y -> -y) flips p^ and
r^ and keeps q^: C_D, C_L, C_m take the q^ terms, C_Y, C_l, C_n the p^ and r^ terms. The same
code serves numpy arrays and CasADi symbols.
"""

from __future__ import annotations

from .control_basis import combine

TERMS = ("p", "q", "r", "p*sin(a)", "q*sin(a)", "r*sin(a)")
N_RATE = len(TERMS)
EVEN_TERMS = (1, 4)  # q terms: C_D, C_L, C_m
ODD_TERMS = (0, 2, 3, 5)  # p and r terms: C_Y, C_l, C_n


def terms(sin_a, p_hat, q_hat, r_hat) -> list:
    return [p_hat, q_hat, r_hat, p_hat * sin_a, q_hat * sin_a, r_hat * sin_a]


def evaluate(rows, sin_a, p_hat, q_hat, r_hat) -> list:
    """sum_t rows[k][t] chi_t for each row k (rows: sequences of N_RATE numbers or symbols)."""
    return combine(rows, terms(sin_a, p_hat, q_hat, r_hat))
