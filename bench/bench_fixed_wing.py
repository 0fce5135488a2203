"""bix3 on the paper's slalom (d = 20 m, r = 4 m, 10 m/s, pitch 0) against the published code's
7.05 s and 308.2 J (measured on a 2-core machine like ours), with the variations that explain the
difference:

* ``ours``: the shipped bix3 (our airframe, mass breakdown and aerodynamic model with its drag
  build-up, calibration and rate damping; thrust along the body x axis; u_max 6.142 N, the
  catalog unit's measured maximum, as the published run);
* ``ours, published thrust line``: the same with ``thrust_pitch_deg: 25`` (the published
  model's thrust line, 25 deg below the body x axis);
* ``ours, u_max 7 N``: the paper's quoted thrust;
* ``published aero`` (and with the published thrust line): the same drone with the published
  aerodynamic table instead of ours (read from ../shared/reference/aero/fixed_wing_bix3.csv at
  run time, converted to our convention, identified by our fit, with its reference area
  0.276 m^2, chord 0.185 m and its reference point; no rate damping, as published) and the
  published model's centre of mass; skipped when that file is absent.

Prints one table row per case, the wall time the median of --repeats solves [1], then our energy
over the published table's with the same thrust line; --reference DIR says where the published
data lives [../shared/reference beside the repository].

    PYTHONPATH=python python bench/bench_fixed_wing.py [--repeats 1]
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd
from morphdrone.aero.compare_fixed_wing import DEFAULT_REFERENCE, REFERENCE_FILE, SIGN
from morphdrone.aero.conventions import COEFFICIENTS
from morphdrone.design.fixed_wing import FixedWingDesign, load_fixed_wing_example
from morphdrone.model.fixed_wing import ControlAeroModelCoefficients
from morphdrone.solver import SolveOptions, solve

SCENARIO = "slalom:v=10,pitch=0"
PUBLISHED = "7.05 s, 308.2 J"
# The published bix3's aerodynamic references (reference/designs/bix3.toml, aero frame in
# bix3.urdf at (-0.32, 0, -0.02) in its FRD fuselage frame = (-0.32, 0, 0.02) in our FLU base).
PUBLISHED_AREA, PUBLISHED_CHORD = 0.276, 0.185
PUBLISHED_POINT = (-0.32, 0.0, 0.02)
# The published model's centre of mass (the sum over its links in bix3.urdf, FLU): the published
# table's pitching moment is about PUBLISHED_POINT, so its trim needs this CG, not ours.
PUBLISHED_CG = [-0.354, 0.0, 0.022]
# The published propeller frame (rpy (pi, -2.007, 0) in the FRD fuselage frame, thrust along its
# +z) puts the thrust line 2.007 - pi/2 rad = 25.0 deg below the body x axis.
PUBLISHED_THRUST_PITCH_DEG = 25.0


def published_description(design: FixedWingDesign, reference_dir: Path):
    """`design`'s description with the published aerodynamic table, fitted by our tool."""
    from morphdrone.aero.fixed_wing import fit

    df = pd.read_csv(reference_dir / REFERENCE_FILE)
    ours = pd.DataFrame({
        "alpha": df["alpha_deg"].astype(float),
        "beta": -df["beta_deg"].astype(float) + 0.0,
        "reynolds": 1.225 * df["airspeed"] * PUBLISHED_CHORD / 1.8375e-5,
        "aileron": -df["aileron_deg"].astype(float) + 0.0,
        "elevator": df["elevator_deg"].astype(float),
        "rudder": df["rudder_deg"].astype(float),
    })  # fmt: skip
    for k in COEFFICIENTS:
        ours[k] = SIGN[k] * df[k]
    model = fit(ours, name="published bix3")
    d = design.to_dict()
    d["mass"]["cg"] = PUBLISHED_CG  # the battery balances it; our model's reference is unused
    desc = FixedWingDesign.from_dict(d).to_description(aero="zeros")  # no rate terms, as published
    body = copy.deepcopy(desc.aero_bodies[0])
    body.model = ControlAeroModelCoefficients(model.clean.coefficient_matrix(), "published",
                                              model.control_matrix(), None)  # fmt: skip
    body.area, body.chord = PUBLISHED_AREA, PUBLISHED_CHORD
    body.frame.translation = np.array(PUBLISHED_POINT)
    desc.aero_bodies[0] = body
    return desc, model


def run(label: str, drone, repeats: int) -> dict:
    times, traj = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        traj = solve(drone, SCENARIO, SolveOptions())
        times.append(time.perf_counter() - t0)
    return {"case": label, "success": traj.success, "status": traj.status_text,
            "iterations": traj.iterations, "wall": statistics.median(times),
            "mission_time": traj.mission_time, "energy": traj.energy,
            "propeller_energy": traj.propeller_energy}  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="solves per case (default: 1)")
    parser.add_argument("--reference", type=Path, default=DEFAULT_REFERENCE,
                        help="folder of the paper's published data (default: "
                             "../shared/reference beside the repository)")  # fmt: skip
    args = parser.parse_args(argv)
    bix3 = load_fixed_wing_example("bix3")
    d = bix3.to_dict()
    d["thrust_pitch_deg"] = PUBLISHED_THRUST_PITCH_DEG
    bix3_tilted = FixedWingDesign.from_dict(d)
    d7 = bix3.to_dict()
    d7["thrust_limit"] = 7.0
    rows = [run("ours", bix3, args.repeats),
            run("ours, published thrust line", bix3_tilted, args.repeats),
            run("ours, u_max 7 N", FixedWingDesign.from_dict(d7), args.repeats)]  # fmt: skip
    if (args.reference / REFERENCE_FILE).is_file():
        desc, model = published_description(bix3, args.reference)
        r2 = {k: round(v["r2"], 6) for k, v in model.fit_metrics.items()}
        print(f"published table fitted by our tool: R^2 {r2}")
        rows.append(run("published aero", desc, args.repeats))
        desc, _ = published_description(bix3_tilted, args.reference)
        rows.append(run("published aero, published thrust line", desc, args.repeats))
    else:
        print(f"no published table at {args.reference}: 'published aero' skipped")
    print("| case | success | status | iterations | wall [s] | mission time [s] | energy [J] "
          "| propeller energy [J] | published code |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['case']} | {r['success']} | {r['status']} | {r['iterations']} | "
              f"{r['wall']:.2f} | {r['mission_time']:.3f} | {r['energy']:.1f} | "
              f"{r['propeller_energy']:.1f} | {PUBLISHED} |")  # fmt: skip
    by = {r["case"]: r for r in rows}
    for ours, theirs in (
        ("ours", "published aero"),
        ("ours, published thrust line", "published aero, published thrust line"),
    ):
        if theirs in by:
            e, t = by[ours]["energy"] / by[theirs]["energy"], by[ours]["mission_time"] / by[
                theirs]["mission_time"]  # fmt: skip
            print(
                f"{ours} / {theirs}: energy {e:.3f} ({100 * (e - 1):+.1f} %), "
                f"time {t:.3f} ({100 * (t - 1):+.1f} %)"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
