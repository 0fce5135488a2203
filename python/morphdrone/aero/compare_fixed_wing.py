"""Our fixed-wing (bix3) aerodynamic model against the published one.

The published model is sampled in the paper's published data, fixed_wing_bix3.csv (columns
alpha_deg, beta_deg, airspeed, aileron_deg, rudder_deg, elevator_deg, CD, CL, CY, Cl, Cm, Cn), in
the published code's convention. As for the paper's tables (docs/aerodynamics.md), their beta is
minus ours and their C_l, C_n change sign in FRD; their elevator and rudder have our signs
(elevator trailing edge down, rudder trailing edge left: C_m falls, C_n falls in our axes) and
their aileron is minus ours (their positive aileron rolls right). So

    C_ours(alpha, beta, da, de, dr) = s C_paper(alpha, -beta, -da, de, dr), s = -1 for C_l, C_n.

Their model is linear in every input and independent of the airspeed, so linear interpolation
on their grid is exact. Run: ``PYTHONPATH=python python -m morphdrone.aero.compare_fixed_wing``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from morphdrone.aero.conventions import COEFFICIENTS

DEFAULT_REFERENCE = Path(__file__).resolve().parents[3] / ".." / "shared" / "reference" / "aero"
REFERENCE_FILE = "fixed_wing_bix3.csv"
SIGN = {"CD": 1.0, "CL": 1.0, "CY": 1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}
REYNOLDS_10_MS = 1.225 * 10.0 * 0.18129032258064517 / 1.8375e-5  # ours at 10 m/s
# The published model's moment reference (its aero frame, bix3.urdf: 0.32 m aft of the nose),
# reference chord (bix3.toml) and centre of mass (the sum over its links: 0.354 m aft), the paper's
# published data. Each model's C_m slope is about its own reference point, so the two are
# compared through the neutral point, which does not depend on it.
PUBLISHED_POINT_AFT, PUBLISHED_CHORD, PUBLISHED_CG_AFT = 0.32, 0.185, 0.354


class PublishedModel:
    """The published bix3 table in our convention, `evaluate` like FixedWingAeroModel."""

    def __init__(self, path: str | Path):
        from scipy.interpolate import RegularGridInterpolator

        df = pd.read_csv(path)
        df = df[df["airspeed"] == 10.0]  # the table does not depend on it
        axes = ["alpha_deg", "beta_deg", "aileron_deg", "elevator_deg", "rudder_deg"]
        grids = [np.sort(df[a].unique()) for a in axes]
        df = df.sort_values(axes)
        shape = tuple(len(g) for g in grids)
        if len(df) != int(np.prod(shape)):
            raise ValueError(f"{path}: not a full grid over {axes}")
        self._interp = {
            k: RegularGridInterpolator(grids, df[k].to_numpy().reshape(shape)) for k in COEFFICIENTS
        }

    def evaluate(self, alpha_deg, beta_deg, reynolds=None, aileron_deg=0.0, elevator_deg=0.0,
                 rudder_deg=0.0) -> dict[str, np.ndarray]:  # fmt: skip
        a, b, da, de, dr = np.broadcast_arrays(
            *[
                np.asarray(x, float)
                for x in (alpha_deg, beta_deg, aileron_deg, elevator_deg, rudder_deg)
            ]  # fmt: skip
        )
        pts = np.stack([a, -b, -da, de, dr], axis=-1)
        return {k: SIGN[k] * self._interp[k](pts) for k in COEFFICIENTS}


FIGURES = (
    ("CL_alpha", "lift slope [1/rad]"),
    ("alpha_zero_lift_deg", "zero-lift angle [deg]"),
    ("CD_zero_lift", "C_D at zero lift"),
    ("Cm_alpha", "C_m slope about the model's reference point [1/rad]"),
    ("neutral_point_aft", "neutral point aft of the nose [m]"),
    ("static_margin", "static margin at the model's centre of mass"),
    ("CY_beta", "C_Y_beta [1/rad]"),
    ("Cn_beta", "C_n_beta [1/rad]"),
    ("Cl_beta", "C_l_beta [1/rad]"),
    ("CL_elevator", "C_L_de [1/rad]"),
    ("Cm_elevator", "C_m_de [1/rad]"),
    ("Cl_aileron", "C_l_da [1/rad]"),
    ("Cn_aileron", "C_n_da [1/rad]"),
    ("CY_rudder", "C_Y_dr [1/rad]"),
    ("Cn_rudder", "C_n_dr [1/rad]"),
)


# The level-flight lift coefficient of bix3 at 10 m/s: 2 m g / (rho V^2 S), m = 1.012 kg,
# S = 0.281 m^2 (ours; the published S = 0.276 m^2 gives 0.587, the L/D there differs by 0.3 %).
LEVEL_AIRSPEED = 10.0


def lift_to_drag(model, lift_coefficient: float, reynolds: float) -> dict[str, float]:
    """alpha [deg], C_D and L/D of `model` where C_L = lift_coefficient (beta 0, deflections 0),
    by Newton steps on alpha."""

    def ev(a):
        out = model.evaluate(a, 0.0, reynolds)
        return {k: float(np.ravel(v)[0]) for k, v in out.items()}

    a = 0.0
    for _ in range(40):
        slope = (ev(a + 0.5)["CL"] - ev(a - 0.5)["CL"]) / 1.0
        step = (ev(a)["CL"] - lift_coefficient) / slope
        a = float(np.clip(a - step, -10.0, 10.0))
        if abs(step) < 1e-10:
            break
    c = ev(a)
    return {"alpha_deg": a, "CD": c["CD"], "L/D": c["CL"] / c["CD"]}


def drag_comparison(reference_dir: str | Path = DEFAULT_REFERENCE, ours=None, design=None):
    """Zero-lift drag and the lift-to-drag ratio at the level-flight lift coefficient at 10 m/s,
    ours against the published table: rows (figure, published, ours, ratio)."""
    from morphdrone.aero.fixed_wing import derivatives, level_lift_coefficient
    from morphdrone.design.fixed_wing import load_fixed_wing_example

    design = design or load_fixed_wing_example("bix3")
    theirs = PublishedModel(Path(reference_dir) / REFERENCE_FILE)
    if ours is None:
        ours = design.load_aero_model()
    cl = level_lift_coefficient(design.total_mass, design.airframe.wing_area, LEVEL_AIRSPEED)
    d_t, d_o = derivatives(theirs, REYNOLDS_10_MS), derivatives(ours, REYNOLDS_10_MS)
    l_t, l_o = lift_to_drag(theirs, cl, REYNOLDS_10_MS), lift_to_drag(ours, cl, REYNOLDS_10_MS)
    rows = [
        ("C_D at zero lift", "CD_zero_lift", d_t["CD_zero_lift"], d_o["CD_zero_lift"]),
        (f"alpha at C_L {cl:.3f} [deg]", "alpha_level", l_t["alpha_deg"], l_o["alpha_deg"]),
        (f"C_D at C_L {cl:.3f}", "CD_level", l_t["CD"], l_o["CD"]),
        (f"L/D at C_L {cl:.3f}", "LD_level", l_t["L/D"], l_o["L/D"]),
    ]
    return pd.DataFrame([{"figure": f, "key": k, "published": p, "ours": o, "ratio": o / p}
                         for f, k, p, o in rows])  # fmt: skip


def breakdown_markdown(model) -> str:
    """The zero-lift drag breakdown the model carries: estimates and calibration."""
    drag = getattr(model, "drag", None) or {}
    zl = drag.get("zero_lift")
    if not zl:
        return "(the model carries no drag breakdown)"
    lines = ["| part | C_D at zero lift | kind |", "|---|---|---|"]
    lines.append(
        f"| VLM + NeuralFoil database | {zl['vlm_neuralfoil (estimate)']:.4f} | estimate |"
    )
    for k, v in (zl.get("buildup (estimates)") or {}).items():
        lines.append(f"| {k} | {v:.4f} | estimate (build-up) |")
    if "calibration" in zl:
        src = drag.get("calibration", {}).get("source", "?")
        lines.append(f"| calibration | {zl['calibration']:.4f} | calibration: {src} |")
    lines.append(f"| total | {zl['total']:.4f} | |")
    return "\n".join(lines)


def comparison(reference_dir: str | Path = DEFAULT_REFERENCE, ours=None) -> pd.DataFrame:
    """One row per figure: published, ours, ratio (ours / published)."""
    from morphdrone.aero.fixed_wing import derivatives
    from morphdrone.design.fixed_wing import load_fixed_wing_example

    theirs = PublishedModel(Path(reference_dir) / REFERENCE_FILE)
    if ours is None:
        ours = load_fixed_wing_example("bix3").load_aero_model()
    d_theirs = derivatives(theirs, REYNOLDS_10_MS)
    d_ours = derivatives(ours, REYNOLDS_10_MS)
    ref = ours.reference
    x_ref, chord, x_cg = -float(ref["point"][0]), float(ref["chord"]), -float(ref["point"][0])
    for d, x, c, cg in ((d_theirs, PUBLISHED_POINT_AFT, PUBLISHED_CHORD, PUBLISHED_CG_AFT),
                        (d_ours, x_ref, chord, x_cg)):  # fmt: skip
        d["neutral_point_aft"] = x - d["Cm_alpha"] / d["CL_alpha"] * c
        d["static_margin"] = (d["neutral_point_aft"] - cg) / c
    rows = []
    for key, label in FIGURES:
        p, o = d_theirs[key], d_ours[key]
        rows.append({"figure": label, "key": key, "published": p, "ours": o,
                     "ratio": o / p if abs(p) > 1e-12 else float("nan")})  # fmt: skip
    return pd.DataFrame(rows)


def markdown(table: pd.DataFrame) -> str:
    lines = ["| figure | published | ours | ours / published |", "|---|---|---|---|"]
    for r in table.itertuples():
        ratio = "-" if not np.isfinite(r.ratio) else f"{r.ratio:.2f}"
        lines.append(f"| {r.figure} | {r.published:+.4f} | {r.ours:+.4f} | {ratio} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", default=str(DEFAULT_REFERENCE),
                        help="folder holding fixed_wing_bix3.csv")  # fmt: skip
    args = parser.parse_args(argv)
    path = Path(args.reference) / REFERENCE_FILE
    if not path.is_file():
        print(f"no published table at {path}", file=sys.stderr)
        return 2
    from morphdrone.design.fixed_wing import load_fixed_wing_example

    ours = load_fixed_wing_example("bix3").load_aero_model()
    print(f"At 10 m/s (Re {REYNOLDS_10_MS:.3g}), beta 0, deflections 0; slopes at alpha 0.")
    print(markdown(comparison(args.reference, ours)))
    print()
    print("Drag (targets: zero-lift drag and L/D within 15 % of the published):")
    print(markdown(drag_comparison(args.reference, ours)))
    print()
    print("Where our zero-lift drag comes from (at 10 m/s):")
    print(breakdown_markdown(ours))
    return 0


if __name__ == "__main__":
    sys.exit(main())
