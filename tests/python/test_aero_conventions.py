"""The convention layer: angles, wind axes, wrench directions, and the paper's tables mapped
into our convention checked against physics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from morphdrone.aero.conventions import angles, from_paper, wind_axes, wrench_from_coefficients


def _v(speed, alpha_deg, beta_deg):
    a, b = np.radians(alpha_deg), np.radians(beta_deg)
    return speed * np.array([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)])


def test_angles_roundtrip_and_signs():
    a, b, s = angles(_v(10.0, 4.0, -7.0))
    assert np.degrees(a) == pytest.approx(4.0)
    assert np.degrees(b) == pytest.approx(-7.0)
    assert s == pytest.approx(10.0)
    # Sinking (w > 0 in FRD, z down) is a positive angle of attack; slipping right positive beta.
    assert angles([10.0, 0.0, 1.0])[0] > 0
    assert angles([10.0, 1.0, 0.0])[1] > 0


def test_wind_axes_orthonormal_and_x_along_velocity():
    R = wind_axes(np.radians(5.0), np.radians(20.0))
    assert R @ R.T == pytest.approx(np.eye(3))
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert R[:, 0] == pytest.approx(_v(1.0, 5.0, 20.0))


def test_wing_wrench_directions():
    """A wing at alpha 4 deg, beta 10 deg with positive lift, drag, rolling, pitching and yawing
    coefficients and a negative side force: each shows up where FRD says it should."""
    coeffs = {"CD": 0.02, "CL": 0.4, "CY": -0.05, "Cl": 0.01, "Cm": 0.03, "Cn": 0.005}
    v = _v(10.0, 4.0, 10.0)
    rho, S, c, b = 1.225, 0.18, 0.2, 0.9
    f, m = wrench_from_coefficients(coeffs, v, rho, S, c, b)
    qs = 0.5 * rho * 100.0 * S
    assert f[2] < 0  # lift is up: -z in FRD
    assert f @ v / 10.0 == pytest.approx(-qs * 0.02)  # drag opposes the motion through the air
    lift_dir = -wind_axes(np.radians(4.0), np.radians(10.0))[:, 2]
    assert f @ lift_dir == pytest.approx(qs * 0.4)
    assert f[1] < 0  # negative C_Y pushes left
    assert m == pytest.approx(qs * np.array([b * 0.01, c * 0.03, b * 0.005]))  # body axes
    # Batch evaluation agrees with single points.
    fb, mb = wrench_from_coefficients(
        np.tile([0.02, 0.4, -0.05, 0.01, 0.03, 0.005], (3, 1)), np.tile(v, (3, 1)), rho, S, c, b
    )
    assert fb[1] == pytest.approx(f) and mb[2] == pytest.approx(m)


def test_zero_angles_force_is_drag_and_lift_only():
    f, _ = wrench_from_coefficients([0.1, 0.5, 0.0, 0, 0, 0], [10.0, 0, 0], 1.0, 1.0, 1.0, 1.0)
    assert f == pytest.approx([-5.0, 0.0, -25.0])


def _slope(df, col, along, fixed, at):
    sel = df
    for k, v in fixed.items():
        sel = sel[np.isclose(sel[k], v)]
    sel = sel.sort_values(along)
    x, y = np.radians(sel[along].to_numpy()), sel[col].to_numpy()
    i = np.argmin(np.abs(x - np.radians(at)))
    return (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1])


def test_paper_fuselage_in_our_convention_is_physical(reference_dir):
    df = from_paper(pd.read_csv(reference_dir / "aero" / "fuselage_naca0014_tail0009.csv"))
    fixed_beta = {"beta": 0.0, "reynolds": 6e5}
    fixed_alpha = {"alpha": 0.0, "reynolds": 6e5}
    assert _slope(df, "CL", "alpha", fixed_beta, 0.0) > 0
    assert _slope(df, "Cm", "alpha", fixed_beta, 0.0) < 0  # statically stable in pitch
    assert _slope(df, "Cn", "beta", fixed_alpha, 0.0) > 0  # weathercock stable
    assert _slope(df, "CY", "beta", fixed_alpha, 0.0) < 0
    assert _slope(df, "Cl", "beta", fixed_alpha, 0.0) < 0  # vertical tail above the COM


def test_paper_wing_in_our_convention_is_physical(reference_dir):
    df = from_paper(pd.read_csv(reference_dir / "aero" / "wing_naca0009_ar4.5.csv"))
    assert _slope(df, "CL", "alpha", {"beta": 0.0, "reynolds": 2e5}, 0.0) > 0
    # The upwind tip of a yawed wing lifts more: slipping right (beta > 0) rolls it left.
    assert _slope(df, "Cl", "beta", {"alpha": 4.0, "reynolds": 2e5}, 0.0) < 0
    assert df["beta"].min() == -130.0 and (df["beta"] == 0.0).any()
