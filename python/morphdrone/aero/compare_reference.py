"""Our shipped models against the paper's (flow5 fits, refitted with our tool):

    PYTHONPATH=python python -m morphdrone.aero.compare_reference [REFERENCE_DIR]

prints a Markdown table (docs/aerodynamics.md) of the lift slope, the zero-lift drag and the
pitching-moment slope per body, and the thin-airfoil check of the moment reference: C_m about a
point x_ref has slope C_L_alpha (x_ref - x_ac) / c, so each model's slopes give its aerodynamic
centre x_ac for the reference point it claims (the wing's centroid, 0.422 c behind the leading
edge), and the point the paper's slopes imply when its aerodynamic centre is the VLM's. The
column "paper at frame" is the paper's wing table with its moments transferred to the centroid
(`conventions.from_paper(..., moment_offset=PAPER_WING_MOMENT_OFFSET)`)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from morphdrone.aero.build import FUSELAGE_COM, FUSELAGE_LENGTH, WING_ASPECT_RATIOS
from morphdrone.aero.conventions import PAPER_WING_MOMENT_OFFSET, from_paper
from morphdrone.aero.fit import fit_database
from morphdrone.aero.geometry import WING_SECTION_CENTROID
from morphdrone.aero.models import AeroModel, load_shipped

DEFAULT_REFERENCE = Path(__file__).resolve().parents[3].parent / "shared" / "reference"
REYNOLDS = {"wing": 2e5, "fuselage": 6e5}  # the paper's Fig. 3 uses Re 2e5 for wings


@dataclass
class Figures:
    lift_slope: float  # dC_L/dalpha at zero lift [1/rad]
    zero_lift_alpha: float  # [deg]
    zero_lift_drag: float
    moment_slope: float  # dC_m/dalpha [1/rad]

    @property
    def neutral_offset(self) -> float:
        """(x_ac - x_ref) / c, x positive aft: how far behind the reference the lift acts."""
        return -self.moment_slope / self.lift_slope


def figures(model: AeroModel, reynolds: float) -> Figures:
    def cl(a):
        return float(model.evaluate(a, 0.0, reynolds)["CL"])

    a0 = 0.0
    for _ in range(30):  # Newton on C_L(alpha) = 0
        slope = (cl(a0 + 0.5) - cl(a0 - 0.5)) / 1.0
        a0 -= cl(a0) / slope
    h = 1.0
    e = model.evaluate(np.array([a0 - h, a0, a0 + h]), 0.0, reynolds)
    rad = np.radians(2 * h)
    return Figures(
        lift_slope=float(e["CL"][2] - e["CL"][0]) / rad,
        zero_lift_alpha=a0,
        zero_lift_drag=float(e["CD"][1]),
        moment_slope=float(e["Cm"][2] - e["Cm"][0]) / rad,
    )


def paper_model(
    reference_dir: Path, body: str, aspect_ratio: float | None, moment_offset: float = 0.0
) -> AeroModel:
    name = (
        "fuselage_naca0014_tail0009.csv"
        if body == "fuselage"
        else f"wing_naca0009_ar{aspect_ratio:.1f}.csv"
    )
    table = pd.read_csv(Path(reference_dir) / "aero" / name)
    df = from_paper(table, moment_offset=moment_offset, aspect_ratio=aspect_ratio)
    return fit_database(df, body=body, aspect_ratio=aspect_ratio)


def compare(reference_dir: Path = DEFAULT_REFERENCE) -> pd.DataFrame:
    rows = []
    bodies = [("wing", float(a)) for a in WING_ASPECT_RATIOS] + [("fuselage", None)]
    for body, ar in bodies:
        re = REYNOLDS[body]
        ours = figures(load_shipped(body, ar), re)
        paper = figures(paper_model(reference_dir, body, ar), re)
        at_frame = (
            figures(paper_model(reference_dir, body, ar, PAPER_WING_MOMENT_OFFSET), re)
            if body == "wing"
            else paper
        )
        # Our reference point, in reference chords behind the leading edge / nose.
        if body == "wing":
            x_ref = 0.25 + WING_SECTION_CENTROID
        else:
            x_ref = FUSELAGE_COM / FUSELAGE_LENGTH
        x_ac = x_ref + ours.neutral_offset
        rows.append(
            {
                "body": "fuselage" if ar is None else f"wing AR {ar:.1f}",
                "Re": re,
                "CLa_paper": paper.lift_slope,
                "CLa_ours": ours.lift_slope,
                "CLa_diff_pct": 100 * (ours.lift_slope / paper.lift_slope - 1),
                "a0_paper": paper.zero_lift_alpha,
                "a0_ours": ours.zero_lift_alpha,
                "CD0_paper": paper.zero_lift_drag,
                "CD0_ours": ours.zero_lift_drag,
                "CD0_diff": ours.zero_lift_drag - paper.zero_lift_drag,
                "Cma_paper": paper.moment_slope,
                "Cma_ours": ours.moment_slope,
                "Cma_paper_at_frame": at_frame.moment_slope,
                "x_ac_ours": x_ac,
                "x_ac_paper": x_ref + paper.neutral_offset,
                "x_ac_paper_at_frame": x_ref + at_frame.neutral_offset,
                "x_ref_paper_implied": x_ac - paper.neutral_offset,
                "x_ref_ours": x_ref,
            }
        )
    return pd.DataFrame(rows)


def markdown(df: pd.DataFrame) -> str:
    head = (
        "| body | Re | C_La paper | C_La ours | diff | C_D0 paper | C_D0 ours | diff |"
        " C_ma paper | C_ma paper at frame | C_ma ours | x_ref | x_ac ours | x_ac paper |"
        " x_ac paper at frame | x_ref implied by paper |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = [
        f"| {r.body} | {r.Re:.0e} | {r.CLa_paper:.3f} | {r.CLa_ours:.3f} | {r.CLa_diff_pct:+.1f}% |"
        f" {r.CD0_paper:.4f} | {r.CD0_ours:.4f} | {r.CD0_diff:+.4f} | {r.Cma_paper:+.3f} |"
        f" {r.Cma_paper_at_frame:+.3f} | {r.Cma_ours:+.3f} | {r.x_ref_ours:.3f} |"
        f" {r.x_ac_ours:.3f} | {r.x_ac_paper:.3f} | {r.x_ac_paper_at_frame:.3f} |"
        f" {r.x_ref_paper_implied:.3f} |"
        for r in df.itertuples()
    ]
    note = (
        "\n\nSlopes per radian at the zero-lift angle, beta 0. x positions in reference chords"
        " behind the leading edge (wings, c) or the nose (fuselage, 0.75 m); x_ac = x_ref -"
        " C_ma / C_La. The fuselage's moments are not transferred (its reference is its centre"
        " of mass in both models)."
    )
    return head + "\n".join(lines) + note


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m morphdrone.aero.compare_reference")
    ap.add_argument("reference_dir", nargs="?", type=Path, default=DEFAULT_REFERENCE)
    args = ap.parse_args(argv)
    if not (args.reference_dir / "aero").is_dir():
        print(f"error: no aero/ directory in {args.reference_dir}", file=sys.stderr)
        return 2
    print(markdown(compare(args.reference_dir)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
