"""The wings' pitching-moment reference: opt1 at level flight, ours against the paper's tables.

    PYTHONPATH=python python bench/bench_moment_reference.py [--speed 10] [--design URDF]
        [--reference DIR] [--models-out DIR]

Three aerodynamic model sets for the same design:

* ``ours``: the shipped models (AeroSandbox VLM + NeuralFoil, moments about the wing's centroid);
* ``paper``: the paper's tables refitted with our tool, moments applied at the wing's aero
  frame as the published code applies them;
* ``paper@frame``: the same tables with the wings' moments transferred to the aero frame from
  the point they were taken about (`conventions.PAPER_WING_MOMENT_OFFSET` chords ahead).

For each set it trims the design at `--speed` (`morphdrone.trim.steady_flight`, the optimiser's
knot function) and prints, per trim state and per model set, the pitching moment about the
drone's centre of mass of every aerodynamic body and of the thrust, their total, and the pitch
stiffness dM/dalpha about the centre of mass (the velocity rotated by +-0.5 deg in the body's
symmetry plane, attitude and wings held). The total of a model at its own trim is zero; at
another model's trim it is the moment that model would have to cancel. `--models-out` keeps
the fitted YAMLs (for `morphdrone fly --wing-aero ...`).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
DEFAULT_REFERENCE = ROOT.parent / "shared" / "reference"


def fit_paper_models(reference: Path, out: Path, aspect_ratio: float) -> dict[str, dict]:
    """YAMLs of the paper's tables: fuselage, and the wing as published and at its frame."""
    from morphdrone.aero.conventions import PAPER_WING_MOMENT_OFFSET, from_paper
    from morphdrone.aero.fit import fit_database

    out.mkdir(parents=True, exist_ok=True)
    fus = out / "paper_fuselage.yaml"
    table = pd.read_csv(reference / "aero" / "fuselage_naca0014_tail0009.csv")
    fit_database(from_paper(table), body="fuselage").to_yaml(fus)
    wing_csv = pd.read_csv(reference / "aero" / f"wing_naca0009_ar{aspect_ratio:.1f}.csv")
    wing = out / f"paper_wing_ar{aspect_ratio:.1f}.yaml"
    fit_database(from_paper(wing_csv), body="wing", aspect_ratio=aspect_ratio).to_yaml(wing)
    wing_f = out / f"paper_wing_ar{aspect_ratio:.1f}_at_frame.yaml"
    db = from_paper(wing_csv, moment_offset=PAPER_WING_MOMENT_OFFSET, aspect_ratio=aspect_ratio)
    fit_database(db, body="wing", aspect_ratio=aspect_ratio).to_yaml(wing_f)
    return {
        "ours": {},
        "paper": {"fuselage": str(fus), "wing": str(wing)},
        "paper@frame": {"fuselage": str(fus), "wing": str(wing_f)},
    }


def with_models(design, files: dict):
    import dataclasses

    from morphdrone.design import AeroModels

    if not files:
        return design
    return dataclasses.replace(design, aero_models=AeroModels(**files))


class MomentBreakdown:
    """Per-body pitching moments about the centre of mass, from the symbolic model evaluated
    with a model's parameters (the same expressions the generated code is made of)."""

    def __init__(self, model):
        from morphdrone.model.symbolic import SymbolicModel, quat_to_rotation

        self.model = model
        jpw = model.description.joints_per_wing
        sm = SymbolicModel(jpw)
        q, s, u = ca.SX.sym("q", 4), ca.SX.sym("s", 2 * jpw), ca.SX.sym("u")
        v_w, w_b = ca.SX.sym("v", 3), ca.SX.sym("w", 3)
        R = quat_to_rotation(q)
        v_b = R.T @ v_w
        Rs, ps = sm.forward_kinematics(ca.SX.eye(3), ca.SX.zeros(3), s)  # base coordinates
        vs, ws, _ = sm.link_velocities(s, v_b, w_b, ca.SX.zeros(2 * jpw))
        # the wind parameter is in world axes: rotate the links into the world for it
        Rw = [R @ Ri for Ri in Rs]
        com = sum((link.inertia[0] * (ps[i] + Rs[i] @ link.inertia[1])
                   for i, link in enumerate(sm.links)), ca.SX.zeros(3))  # fmt: skip
        com = com / sum(link.inertia[0] for link in sm.links)
        moments, angles = [], []
        for b, va in enumerate(sm.aero_relative_velocities(Rw, vs, ws)):
            f, m = sm.aero_wrench(b, va, sm.aero_coefficients(b, va, s))
            li = sm.aero_links[b]
            fb, mb = Rs[li] @ f, Rs[li] @ m + ca.cross(ps[li], Rs[li] @ f)
            moments.append((mb - ca.cross(com, fb))[1])
            angles.append(sm.aero_angles(va)[0])
        fp, n_p = sm.propeller_wrench(u)
        moments.append((n_p - ca.cross(com, fp))[1])
        self.fn = ca.Function(
            "pitch_moments", [q, s, u, v_w, w_b, sm.params], [ca.vertcat(*moments), *angles]
        )

    def __call__(self, speed, pitch, thrust, s, rate=(0.0, 0.0, 0.0), dalpha=0.0):
        """Pitching moments (base y axis: the FLU base's +y is left, so nose-DOWN positive in
        FLU; we return nose-up positive) of fuselage, right wing, left wing, thrust [N m]."""
        q = [math.cos(pitch / 2), 0.0, -math.sin(pitch / 2), 0.0]
        # an extra angle of attack dalpha at the same attitude: the drone sinks at dalpha
        v = [speed * math.cos(dalpha), 0.0, -speed * math.sin(dalpha)]  # world, z up
        out = self.fn(q, np.concatenate([s, s]), thrust, v, list(rate), self.model.parameters)
        moments = -np.asarray(out[0]).ravel()  # FLU y is left: nose-up is -M_y
        return moments, np.degrees([float(a) for a in out[1:]])


def main(argv=None) -> int:
    from morphdrone.design import Design
    from morphdrone.model import Model
    from morphdrone.trim import steady_flight

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--design", type=Path, default=DEFAULT_REFERENCE / "designs" / "opt1.urdf")
    ap.add_argument("--reference", type=Path, default=DEFAULT_REFERENCE)
    ap.add_argument("--speed", type=float, default=10.0)
    ap.add_argument("--models-out", type=Path, default=None)
    args = ap.parse_args(argv)
    if not (args.reference / "aero").is_dir():
        print(f"error: no aero/ directory in {args.reference}", file=sys.stderr)
        return 2
    toml = args.design.with_suffix(".toml")
    design = Design.from_urdf(args.design, toml if toml.exists() else None)
    ar = round(design.wing.aspect_ratio * 2) / 2
    tmp = None
    if args.models_out is None:
        tmp = tempfile.TemporaryDirectory()
        args.models_out = Path(tmp.name)
    sets = fit_paper_models(args.reference, args.models_out, ar)
    models = {k: Model(with_models(design, f)) for k, f in sets.items()}
    breakdown = {k: MomentBreakdown(m) for k, m in models.items()}
    trims = {k: steady_flight(m, args.speed) for k, m in models.items()}
    print(f"{design.name}, level flight at {args.speed:g} m/s (AR {ar:g}); moments about the "
          "centre of mass, nose-up positive, N m\n")  # fmt: skip
    print("| trim of | model | pitch deg | twist deg | wing alpha deg | fuselage | wings |"
          " thrust | total | dM/dalpha N m/rad |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for tk, tr in trims.items():
        pitch, thrust, s = math.radians(tr.pitch), tr.thrust, tr.joint_positions
        for mk, bd in breakdown.items():
            m, alpha = bd(args.speed, pitch, thrust, s)
            h = math.radians(0.5)
            mp, _ = bd(args.speed, pitch, thrust, s, dalpha=h)
            mm, _ = bd(args.speed, pitch, thrust, s, dalpha=-h)
            stiff = (mp[:3].sum() - mm[:3].sum()) / (2 * h)
            flag = "" if tr.feasible else " (no trim)"
            print(f"| {tk}{flag} | {mk} | {tr.pitch:.2f} | "
                  f"{math.degrees(float(np.mean(s))) if len(s) else 0.0:.2f} | {alpha[1]:.2f} |"
                  f" {m[0]:+.4f} | {m[1] + m[2]:+.4f} | {m[3]:+.4f} | {m.sum():+.4f} |"
                  f" {stiff:+.3f} |")  # fmt: skip
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
