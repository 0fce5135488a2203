"""Our shipped models against the paper's tables (refitted with our tool).

Tolerances (docs/aerodynamics.md): lift slope within 5% per aspect ratio and for the
fuselage; zero-lift drag within 0.003; pitching-moment slopes differ by the moment reference
point: the paper's wing C_m slope puts its reference about 0.34 c behind the leading edge, not
at the wing centroid (0.172 c behind the quarter chord, 0.422 c behind the leading edge) where
the published code and ours apply the wing's wrench.
"""

from __future__ import annotations

import numpy as np
from morphdrone.aero.compare_reference import compare, paper_model
from morphdrone.aero.conventions import wrench_from_coefficients
from morphdrone.aero.models import load_shipped


def test_lift_slope_drag_and_moment_reference(reference_dir):
    df = compare(reference_dir)
    assert len(df) == 10
    assert np.all(np.abs(df.CLa_diff_pct) < 5.0), df[["body", "CLa_diff_pct"]]
    assert np.all(np.abs(df.CD0_diff) < 0.003), df[["body", "CD0_diff"]]
    wings = df[df.body.str.startswith("wing")]
    # Both C_m slopes are nose-up with lift: the reference points (ours the centroid, 0.422 c
    # behind the leading edge) lie behind the aerodynamic centre. The paper's slope implies a
    # reference about 0.34 c behind the leading edge; moving it explains the whole difference.
    assert np.all(wings.Cma_ours > 0) and np.all(wings.Cma_paper > 0)
    assert np.all(np.abs(wings.x_ref_paper_implied - 0.34) < 0.03)
    assert np.all((wings.x_ac_ours > 0.17) & (wings.x_ac_ours < 0.25))


def test_level_flight_wing_lift_and_drag(reference_dir):
    rho, mu, c, ar, speed, alpha = 1.225, 1.8375e-5, 0.2, 4.5, 10.0, 4.0
    b = ar * c
    re = rho * speed * c / mu
    a = np.radians(alpha)
    v = speed * np.array([np.cos(a), 0.0, np.sin(a)])
    out = {}
    for name, model in (
        ("paper", paper_model(reference_dir, "wing", ar)),
        ("ours", load_shipped("wing", ar)),
    ):
        coeffs = {k: float(x) for k, x in model.evaluate(alpha, 0.0, re).items()}
        f, _ = wrench_from_coefficients(coeffs, v, rho, c * b, c, b)
        lift = -f @ np.array([-np.sin(a), 0.0, np.cos(a)])
        drag = -f @ (v / speed)
        out[name] = (lift, drag)
    (lp, dp), (lo, do) = out["paper"], out["ours"]
    assert lp > 0 and lo > 0
    assert abs(lo / lp - 1) < 0.10, out
    assert abs(do / dp - 1) < 0.10, out
