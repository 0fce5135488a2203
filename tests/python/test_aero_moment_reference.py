"""The pitching-moment reference of the wing models.

* `transfer_moments` is the rigid-body transfer M_b = M_a + (p_a - p_b) x F, checked against
  `wrench_from_coefficients` at random flow angles.
* Thin-airfoil check: C_m about a point x_ref has slope C_L_alpha (x_ref - x_ac) / c. A
  rectangular thin wing has its aerodynamic centre at or ahead of the quarter chord (ahead at
  low aspect ratio); the NACA0009's thickness moves it aft by less than 0.01 c (2D inviscid
  panel method: 0.2575 c). So the x_ac a model's C_m slope implies for the reference point it
  claims (the centroid, 0.422 c behind the leading edge) must lie within 0.15..0.26 c and not
  move forward as the aspect ratio grows. The shipped models pass; the paper's tables pass only
  with their moments transferred to the centroid from 0.085 c ahead of it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from morphdrone.aero.build import WING_ASPECT_RATIOS
from morphdrone.aero.compare_reference import figures, paper_model
from morphdrone.aero.conventions import (
    PAPER_WING_MOMENT_OFFSET,
    from_paper,
    transfer_moments,
    wrench_from_coefficients,
)
from morphdrone.aero.models import load_shipped
from morphdrone.design.mass import WingSection

X_REF = 0.25 + WingSection().centroid  # the wing's reference point, chords behind the LE
X_AC_RANGE = (0.15, 0.26)  # thin rectangular wing, AR 1-5, plus the thickness shift


def _random_database(rng, n=50):
    df = pd.DataFrame(
        {
            "alpha": rng.uniform(-12, 12, n),
            "beta": rng.uniform(-60, 60, n),
            "reynolds": np.full(n, 2e5),
        }
    )
    for k in ("CD", "CL", "CY", "Cl", "Cm", "Cn"):
        df[k] = rng.normal(0.0, 0.3, n)
    return df


def test_transfer_is_the_rigid_body_moment_transfer():
    rng = np.random.default_rng(3)
    df = _random_database(rng)
    chord, ar, offset = 0.2, 3.5, 0.13
    span, area, rho = ar * chord, ar * chord**2, 1.2
    moved = transfer_moments(df, offset, ar)
    a, b = np.radians(df.alpha.to_numpy()), np.radians(df.beta.to_numpy())
    speed = 9.0
    v = speed * np.stack([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)], axis=-1)
    cols = ["CD", "CL", "CY", "Cl", "Cm", "Cn"]
    f_a, m_a = wrench_from_coefficients(df[cols].to_numpy(), v, rho, area, chord, span)
    f_b, m_b = wrench_from_coefficients(moved[cols].to_numpy(), v, rho, area, chord, span)
    r = np.array([offset * chord, 0.0, 0.0])  # old point minus new point (FRD, x forward)
    np.testing.assert_allclose(f_b, f_a, atol=1e-12)
    np.testing.assert_allclose(m_b, m_a + np.cross(r, f_a), rtol=1e-12, atol=1e-12)
    # and back
    back = transfer_moments(moved, -offset, ar)
    np.testing.assert_allclose(back[cols].to_numpy(), df[cols].to_numpy(), atol=1e-12)


def test_from_paper_offset_needs_the_aspect_ratio():
    table = pd.DataFrame(
        {"alpha_deg": [0.0], "beta_deg": [0.0], "reynolds": [2e5], "CD": [0.01], "CL": [0.0],
         "CY": [0.0], "Cl": [0.0], "Cm": [0.0], "Cn": [0.0]}
    )  # fmt: skip
    with pytest.raises(ValueError, match="aspect ratio"):
        from_paper(table, moment_offset=0.1)


def _implied_x_ac(model, reynolds=2e5):
    f = figures(model, reynolds)
    return X_REF - f.moment_slope / f.lift_slope


def test_shipped_wing_moment_slope_is_consistent_with_its_reference():
    x_ac = [_implied_x_ac(load_shipped("wing", float(ar))) for ar in WING_ASPECT_RATIOS]
    assert all(X_AC_RANGE[0] <= x <= X_AC_RANGE[1] for x in x_ac), x_ac
    assert np.all(np.diff(x_ac) > -0.005), x_ac  # does not move forward with aspect ratio


def test_paper_wing_moments_are_about_a_point_ahead_of_their_frame(reference_dir):
    for ar in (1.0, 2.5, 4.5, 5.0):
        published = _implied_x_ac(paper_model(reference_dir, "wing", ar))
        at_frame = _implied_x_ac(
            paper_model(reference_dir, "wing", ar, moment_offset=PAPER_WING_MOMENT_OFFSET)
        )
        ours = _implied_x_ac(load_shipped("wing", ar))
        # taken as moments about the centroid, the paper's slopes put x_ac aft of the quarter
        # chord; transferred from 0.085 c ahead they agree with the VLM within 0.015 c
        assert published > X_AC_RANGE[1], (ar, published)
        assert X_AC_RANGE[0] <= at_frame <= X_AC_RANGE[1], (ar, at_frame)
        assert abs(at_frame - ours) < 0.015, (ar, at_frame, ours)
