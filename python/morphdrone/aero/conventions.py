"""The aerodynamic convention of morphdrone: one place that says what alpha, beta and the six
coefficients mean. Everything in the package (database, fits, multibody model) uses it.

OUR convention
--------------
* Aero frame: FRD (x forward toward the nose / leading edge, y right, z down) at the body's
  aerodynamic reference point.
* ``v_rel = (u, v, w)``: velocity of the aero frame relative to the air, in the aero frame.
* ``alpha = atan2(w, u)``, ``beta = asin(v / |V|)``. Positive beta = the body slips to its right,
  i.e. the wind comes from the right (the same sign as AeroSandbox's beta).
* Wind axes: ``x_w = (cos a cos b, sin b, sin a cos b)`` in FRD (along v_rel),
  ``y_w = (-cos a sin b, cos b, -sin a sin b)``, ``z_w = (-sin a, 0, cos a)``.
* Force, in wind axes: ``F_w = q S (-C_D, C_Y, -C_L)`` with ``q = rho |V|^2 / 2``.
* Moment, in BODY (FRD) axes about the reference point: ``M = q S (b C_l, c C_m, b C_n)``.
  The moments are not rotated with the wind frame (the published code did, see
  `from_paper`). Positive C_l rolls right wing down, C_m pitches nose up, C_n yaws nose right.
* Reynolds number ``Re = rho |V| c / mu`` with c the body's reference chord.

THE PAPER's tables (flow5 fits in the paper's published data, published URDFs)
---------------------------------------------------------------------------------
Their aero frames are x backward, y right, z up (flow5's geometry axes; a rotation by pi about
y from ours) and their V is the wind minus the frame velocity, so in their frame
``V = (u, -v, w)``: their alpha is ours, their beta is minus ours. Their code applies
``(D, Y, L)`` along the axes of ``R_y(-alpha) R_z(beta)`` built in their frame: that wind frame
is ours rotated by pi about y_w, so D, Y, L (hence C_D, C_Y, C_L) mean the same physical forces
as ours. Their moment coefficients are moments about THEIR body axes (x back, z up): in FRD,
C_l and C_n change sign, C_m does not. (Their code also rotated the moments with the wind frame;
we take the tabulated moments as the body-axis moments flow5 computed and do not rotate them.)
Hence ``C_ours(alpha, beta) = s * C_paper(alpha, -beta)`` with s = -1 for C_l, C_n and +1 else.
Physics check (tests/python/test_aero_conventions.py): for the fuselage with tail this gives
C_n_beta > 0 (weathercock stable), C_Y_beta < 0, C_l_beta < 0 (vertical tail above the
reference point), C_L_alpha > 0.
"""

from __future__ import annotations

import numpy as np

COEFFICIENTS = ("CD", "CL", "CY", "Cl", "Cm", "Cn")
ODD_IN_BETA = ("CY", "Cl", "Cn")  # left-right symmetry of every body we model
EVEN_IN_BETA = ("CD", "CL", "Cm")
# Sign applied to a paper coefficient, together with beta -> -beta, to get ours.
PAPER_SIGN = {"CD": 1.0, "CL": 1.0, "CY": 1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}
# Air at sea level, as in the paper's scenarios.
RHO_SEA_LEVEL = 1.225
MU_SEA_LEVEL = 1.8375e-5
# How far (in chords) the published wing tables' moment reference lies AHEAD of the point where
# the published URDFs apply them (the centroid, 0.422 c behind the leading edge). Taken about the
# centroid, their C_m slopes would put the aerodynamic centre 0.27-0.32 c behind the leading
# edge, aft of the quarter chord, which thin-wing theory rules out; with the VLM's aerodynamic
# centre they imply a reference 0.33-0.36 c behind the leading edge, median 0.337 c: 0.085 c
# ahead of the centroid. Measured by `python -m morphdrone.aero.compare_reference`
# (docs/aerodynamics.md, "The moment reference").
PAPER_WING_MOMENT_OFFSET = 0.085


def angles(v_rel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(alpha [rad], beta [rad], airspeed [m/s]) of the frame velocity relative to the air,
    `v_rel` of shape (..., 3) in FRD."""
    v = np.asarray(v_rel, dtype=float)
    speed = np.linalg.norm(v, axis=-1)
    alpha = np.arctan2(v[..., 2], v[..., 0])
    beta = np.arcsin(np.clip(v[..., 1] / np.where(speed > 0, speed, 1.0), -1.0, 1.0))
    return alpha, beta, speed


def wind_axes(alpha, beta) -> np.ndarray:
    """Rotation R (..., 3, 3) whose columns are x_w, y_w, z_w in FRD (so v_frd = R @ v_wind)."""
    a = np.asarray(alpha, dtype=float)
    b = np.asarray(beta, dtype=float)
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    x = np.stack([ca * cb, sb, sa * cb], axis=-1)
    y = np.stack([-ca * sb, cb, -sa * sb], axis=-1)
    z = np.stack([-sa, 0.0 * a, ca], axis=-1)
    return np.stack([x, y, z], axis=-1)


def reynolds_number(speed, chord: float, rho: float = RHO_SEA_LEVEL, mu: float = MU_SEA_LEVEL):
    return rho * np.asarray(speed, dtype=float) * chord / mu


def _coefficient_array(coeffs) -> np.ndarray:
    if isinstance(coeffs, dict):
        return np.stack([np.asarray(coeffs[k], dtype=float) for k in COEFFICIENTS], axis=-1)
    c = np.asarray(coeffs, dtype=float)
    if c.shape[-1] != 6:
        raise ValueError(f"expected 6 coefficients {COEFFICIENTS}, got shape {c.shape}")
    return c


def wrench_from_coefficients(
    coeffs, v_rel, rho: float, area: float, chord: float, span: float
) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment (both FRD, moment about the reference point) from the six coefficients
    (a dict keyed by COEFFICIENTS or an array (..., 6) in that order) at velocity `v_rel`
    (..., 3) of the frame relative to the air."""
    c = _coefficient_array(coeffs)
    alpha, beta, speed = angles(v_rel)
    qs = 0.5 * rho * speed**2 * area
    cd, cl, cy, c_roll, c_pitch, c_yaw = np.moveaxis(c, -1, 0)
    f_wind = np.stack([-cd, cy, -cl], axis=-1) * qs[..., None]
    force = np.einsum("...ij,...j->...i", wind_axes(alpha, beta), f_wind)
    moment = np.stack([span * c_roll, chord * c_pitch, span * c_yaw], axis=-1) * qs[..., None]
    return force, moment


def transfer_moments(df, offset: float, aspect_ratio: float):
    """The moment coefficients of database `df` (our convention, degrees) about a point
    `offset` chords BEHIND the one they were taken about (x aft, on the chord line): with r the
    old point minus the new one, r = (offset c, 0, 0) in FRD, M_new = M_old + r x F. Exact point
    by point. C_m grows by offset * (normal-force coefficient), C_n by (offset / AR) * (body-axis
    side-force coefficient); C_l is unchanged (r has no y or z component). `aspect_ratio` = b / c
    of the body's reference lengths."""
    out = df.copy()
    a = np.radians(out["alpha"].to_numpy(dtype=float))
    b = np.radians(out["beta"].to_numpy(dtype=float))
    cd, cl, cy = (out[k].to_numpy(dtype=float) for k in ("CD", "CL", "CY"))
    # body-axis force coefficients F / (q S) = R_w (-C_D, C_Y, -C_L)
    fy = -cd * np.sin(b) + cy * np.cos(b)
    fz = -(cd * np.sin(a) * np.cos(b) + cy * np.sin(a) * np.sin(b) + cl * np.cos(a))
    out["Cm"] = out["Cm"].to_numpy(dtype=float) - offset * fz
    out["Cn"] = out["Cn"].to_numpy(dtype=float) + offset / aspect_ratio * fy
    return out


def from_paper(df, moment_offset: float = 0.0, aspect_ratio: float | None = None):
    """The paper's table (columns alpha_deg, beta_deg, reynolds, CD, CL, CY, Cl, Cm, Cn in its
    conventions) as a database in ours (columns alpha, beta, reynolds, CD, ..., Cn; degrees).

    `moment_offset` (chords, default 0: the moments as the published code applies them) moves
    the moment reference that far aft with `transfer_moments`. The published wing tables take
    their moments about a point PAPER_WING_MOMENT_OFFSET chords ahead of the aero frame where the
    published URDFs apply them (docs/aerodynamics.md); `moment_offset=PAPER_WING_MOMENT_OFFSET`
    with the wing's `aspect_ratio` gives the wing's moments about its aero frame."""
    import pandas as pd

    out = pd.DataFrame(
        {
            "alpha": df["alpha_deg"].to_numpy(dtype=float),
            "beta": -df["beta_deg"].to_numpy(dtype=float) + 0.0,  # +0.0: no -0.0 in the CSV
            "reynolds": df["reynolds"].to_numpy(dtype=float),
        }
    )
    for k in COEFFICIENTS:
        out[k] = PAPER_SIGN[k] * df[k].to_numpy(dtype=float)
    if moment_offset != 0.0:
        if aspect_ratio is None or not aspect_ratio > 0:
            raise ValueError(
                f"from_paper: a moment_offset needs the body's aspect ratio b/c > 0, "
                f"got {aspect_ratio!r}"
            )
        out = transfer_moments(out, moment_offset, aspect_ratio)
    return out.sort_values(["alpha", "beta", "reynolds"], ignore_index=True)
