"""The product basis of the aerodynamic coefficient functions (paper III.C, docs/methodology.md).

Each coefficient C(alpha, beta, Re) = sum_t c_t * phi_t(alpha, beta, Re), with phi_t the products
of one alpha term, one beta term and one Reynolds term. The term index is
``t = (i_alpha * N_BETA + i_beta) * N_RE + i_re``. The same code serves numpy arrays and CasADi
symbols: it uses only arithmetic on the sines and cosines, which the generated model computes
algebraically from the air velocity (no trigonometric calls).
"""

from __future__ import annotations

from collections.abc import Sequence

# The published basis (paper III.C) plus cos(2a): with only {1, cos a} even in alpha, the
# drag of the paper's AR 4.5 and 5.0 wings (fitted there with an extra cos(a^2) term) is out of
# reach (R^2 0.983 / 0.974); cos(2a) brings it to 0.99999997 and is algebraic in (cos a, sin a).
ALPHA_TERMS = ("1", "cos(a)", "sin(a)", "sin(2a)", "cos(2a)")
BETA_TERMS = ("1", "cos(b)", "sin(b)", "sin(b)^2", "sin(2b)", "sin(2b)^2", "cos(2b)^3")
RE_TERMS = ("1", "(Re-2.5e4)^-0.279")
N_ALPHA, N_BETA, N_RE = len(ALPHA_TERMS), len(BETA_TERMS), len(RE_TERMS)
N_BASIS = N_ALPHA * N_BETA * N_RE
REYNOLDS_OFFSET = 2.5e4
REYNOLDS_EXPONENT = -0.279
# Terms odd in beta (sin b, sin 2b): C_Y, C_l, C_n are odd in beta, the others even.
ODD_BETA_TERMS = (2, 4)


def term_names() -> list[str]:
    return [f"{a}*{b}*{r}" for a in ALPHA_TERMS for b in BETA_TERMS for r in RE_TERMS]


def term_index(i_alpha: int, i_beta: int, i_re: int) -> int:
    return (i_alpha * N_BETA + i_beta) * N_RE + i_re


def alpha_terms(ca, sa) -> list:
    return [1.0 + 0.0 * ca, ca, sa, 2.0 * sa * ca, ca * ca - sa * sa]


def beta_terms(cb, sb) -> list:
    s2b = 2.0 * sb * cb
    c2b = 1.0 - 2.0 * sb * sb
    return [1.0 + 0.0 * cb, cb, sb, sb * sb, s2b, s2b * s2b, c2b * c2b * c2b]


def reynolds_terms(reynolds) -> list:
    return [1.0 + 0.0 * reynolds, (reynolds - REYNOLDS_OFFSET) ** REYNOLDS_EXPONENT]


def design_matrix(alpha_rad, beta_rad, reynolds):
    """Basis values at numpy arrays of points: shape (n_points, N_BASIS)."""
    import numpy as np

    a = np.asarray(alpha_rad, dtype=float)
    b = np.asarray(beta_rad, dtype=float)
    re = np.asarray(reynolds, dtype=float)
    at = alpha_terms(np.cos(a), np.sin(a))
    bt = beta_terms(np.cos(b), np.sin(b))
    rt = reynolds_terms(re)
    return np.stack([x * y * z for x in at for y in bt for z in rt], axis=-1)


def evaluate(coefficients: Sequence, ca, sa, cb, sb, re_term) -> list:
    """Evaluate coefficient functions given their coefficient rows (each of length N_BASIS),
    contracting the Reynolds, then beta, then alpha terms so that symbolic expressions stay short.
    `re_term` is the value of (Re - 2.5e4)^-0.279."""
    at = alpha_terms(ca, sa)
    bt = beta_terms(cb, sb)
    out = []
    for row in coefficients:
        total = 0.0
        for ia in range(N_ALPHA):
            inner = 0.0
            for ib in range(N_BETA):
                t = term_index(ia, ib, 0)
                inner = inner + bt[ib] * (row[t] + row[t + 1] * re_term)
            total = total + at[ia] * inner
        out.append(total)
    return out
