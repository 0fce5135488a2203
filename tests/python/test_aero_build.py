"""The database build: the VLM quadratic forms are exact, the geometry's conventions hold,
a small build writes a valid CSV."""

from __future__ import annotations

import aerosandbox as asb
import numpy as np
import pandas as pd
import pytest
from morphdrone.aero import build
from morphdrone.aero.database import COLUMNS, read_database


@pytest.fixture(scope="module")
def wing():
    geo = build.wing_geometry(2.0)
    return geo, build.vlm_quadratic_forms(geo)


def test_quadratic_forms_reproduce_a_direct_vlm_solve(wing):
    geo, Q = wing
    # our (alpha, beta) = AeroSandbox's (alpha, beta): same signs (conventions.py)
    op = asb.OperatingPoint(velocity=1.0, alpha=7.0, beta=-13.0)
    vlm = build._configure(
        asb.VortexLatticeMethod(build._asb_airplane(geo), op, xyz_ref=list(geo.xyz_ref)), geo
    )
    r = vlm.run()
    d = build._directions(np.array([7.0]), np.array([-13.0]))[0]
    assert d == pytest.approx(vlm.steady_freestream_direction, abs=1e-12)
    rho = float(op.atmosphere.density())
    f = np.einsum("kij,i,j->k", Q[:3], d, d) * rho
    m = np.einsum("kij,i,j->k", Q[3:], d, d) * rho
    assert f == pytest.approx(np.asarray(r["F_g"], float), rel=1e-6, abs=1e-12)
    assert m == pytest.approx(np.asarray(r["M_g"], float), rel=1e-6, abs=1e-12)


def test_wing_coefficients_are_physical(wing):
    geo, Q = wing
    df = build.coefficients(geo, Q, [-2.0, 0.0, 2.0, 4.0, 4.0], [0, 0, 0, 0, 20.0], [2e5] * 5)
    assert df.CL[2] > 0 and df.CL[0] < 0 and abs(df.CL[1]) < 1e-9
    assert df.CD.min() > 0
    # the reference point is the centroid, 0.422 c behind the leading edge: lift acts near the
    # quarter chord, ahead of it, so it pitches the wing nose up
    assert df.Cm[3] > 0
    assert df.CL[4] < df.CL[3]  # sideslip unloads the wing
    # dCm/dCL = x_ref - x_ac with the aerodynamic centre near the quarter chord
    assert (df.Cm[2] - df.Cm[0]) / (df.CL[2] - df.CL[0]) == pytest.approx(0.422 - 0.25, abs=0.05)


def test_fuselage_is_stable_in_our_convention():
    geo = build.fuselage_geometry()
    Q = build.vlm_quadratic_forms(geo)
    df = build.coefficients(geo, Q, [0.0, 4.0, 0.0], [0.0, 0.0, 10.0], [6e5] * 3)
    assert df.CL[1] > df.CL[0]
    assert df.Cm[1] < df.Cm[0]  # pitch stable
    assert df.Cn[2] > 0 and df.CY[2] < 0 and df.Cl[2] < 0  # weathercock, side force, dihedral


def test_small_build_writes_database(tmp_path):
    grid = build.Grid.steps((-4, 4, 4), (-20, 20, 10), (1e5, 2e5, 1e5))
    paths = build.build_all(
        tmp_path, bodies="wing", aspect_ratios=(3.0,), wing_grid=grid, progress=False
    )
    df = read_database(paths["wing_ar3.0.csv"])
    assert list(pd.read_csv(paths["wing_ar3.0.csv"]).columns) == list(COLUMNS)
    assert len(df) == grid.size == 3 * 5 * 2
