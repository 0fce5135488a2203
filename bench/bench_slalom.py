"""Benchmark: one trajectory optimisation of the paper's slalom (METHOD.md §5: d = 20 m, r = 4 m,
90 knots, 10 m/s, pitch 0) per design, one solve at a time on one core.

For the published designs opt1-opt4 (read from ../shared/reference/designs when present) and the
shipped example designs with 1, 2 and 3 joints per wing; with our shipped aerodynamic models and,
when ../shared/reference/aero is present, with the paper's tables fitted by our tool. Prints the
median wall time over the repeats, the time in our function evaluations, the median iterations,
status, mission time and energy, and the published code's figures measured on a machine like this
one (METHOD.md §7). The designs take turns, one solve each per round: this machine's speed drifts by
up to 2x from one hour to the next, and a drift then touches every design alike. A rough gauge (the
three-joint knot Hessian of bench_knot.py, timed before and after the solves) tells a fast hour
from a slow one; it does not follow the drift exactly.

With --jitter, solve k of a design flies the slalom from an initial speed scaled by (1 + k 1e-9)
instead of the very same problem again, and the iterations of every solve are printed: on the
three-joint designs with the paper's cost such a change alone moves the iterations by tens
(opt3: 97-140), so one problem solved five times shows one draw of a wide spread.

    python bench/bench_slalom.py [--repeats 5] [--aero ours paper] [--designs opt1 twist ...]
        [--linear-solvers ldl mumps] [--options '{"perturb_dec_fact": 0.5}'] [--jitter]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_knot import hessian_gauge
from run_folder import option_set

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "reference"
PUBLISHED = {  # METHOD.md §7: wall time [s], mission time [s], energy [J]
    "opt1": (20.3, 6.36, 67.4),
    "opt2": (15.3, 5.97, 86.8),
    "opt3": (22.4, 5.49, 121.3),
    "opt4": (21.2, 5.09, 151.9),
}
EXAMPLES = {"twist": 1, "sweep_twist": 2, "dihedral_sweep_twist": 3}


def paper_models(folder: Path) -> dict:
    """The paper's tables (../shared/reference/aero) fitted by our identification."""
    import pandas as pd
    from morphdrone.aero import fit_database
    from morphdrone.aero.conventions import from_paper

    out = {}
    for csv in sorted((SHARED / "aero").glob("*.csv")):
        if csv.name.startswith("fixed_wing"):
            continue
        body = "fuselage" if csv.name.startswith("fuselage") else "wing"
        ar = None if body == "fuselage" else float(csv.stem.split("_ar")[1])
        model = fit_database(from_paper(pd.read_csv(csv)), body=body, aspect_ratio=ar)
        path = folder / f"{csv.stem}.yaml"
        model.to_yaml(path)
        out[(body, ar)] = path
    return out


def jittered(scenario, k: int):
    """The scenario with its initial speed scaled by (1 + k 1e-9): the same mission to any
    engineer's eye, another draw of the solver's rounding."""
    if k == 0:
        return scenario
    initial = dataclasses.replace(
        scenario.initial, velocity=np.asarray(scenario.initial.velocity) * (1 + k * 1e-9)
    )
    return dataclasses.replace(scenario, initial=initial)


def designs(names: list[str]):
    from morphdrone.design import Design, load_example

    for name in names:
        if name in PUBLISHED:
            urdf = SHARED / "designs" / f"{name}.urdf"
            if not urdf.exists():
                print(f"skip {name}: {urdf} not found", file=sys.stderr)
                continue
            yield name, Design.from_urdf(urdf, urdf.with_suffix(".toml"))
        else:
            yield name, load_example(name)


def main() -> None:
    from morphdrone.design import AeroModels
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import SolveOptions, solve

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--aero", nargs="*", default=["ours", "paper"])
    parser.add_argument("--designs", nargs="*", default=[*PUBLISHED, *EXAMPLES])
    parser.add_argument("--scenario", default="slalom:v=10,pitch=0")
    parser.add_argument("--linear-solvers", nargs="*", default=["ldl"],
                        help="linear solvers to compare (ldl: ours, mumps: Ipopt's)")  # fmt: skip
    parser.add_argument("--options", default="{}",
                        help='JSON, as in bench_options.py: "solve.NAME" keys set SolveOptions '
                             "fields, the others are Ipopt options")  # fmt: skip
    parser.add_argument("--jitter", action="store_true",
                        help="solve k from the initial speed times (1 + k 1e-9), and print "
                             "every solve's iterations")  # fmt: skip
    args = parser.parse_args()
    fields, ipopt = option_set(args.options)
    base = load_scenario(args.scenario)
    scenarios = [jittered(base, k if args.jitter else 0) for k in range(args.repeats)]
    tmp = tempfile.TemporaryDirectory()
    fitted = paper_models(Path(tmp.name)) if "paper" in args.aero and SHARED.exists() else {}
    print(f"scenario {args.scenario}, {args.repeats} solves each, medians; the designs take "
          "turns, so that a drift of the machine's speed touches them alike")  # fmt: skip
    print("design | joints/wing | aero | linear solver | success | status | iterations | "
          "wall [s] | in functions [s] | in our LDL^T [s] (factorisations) | mission time [s] | "
          "energy [J] | "
          "published: wall, time, energy")  # fmt: skip
    print("---|" * 14)
    cases = []  # (name, aero, linear solver, design, options)
    for name, design in designs(args.designs):
        for aero in args.aero:
            if aero == "paper":
                if not fitted:
                    continue
                wing = fitted.get(("wing", float(design.wing.aspect_ratio)))
                if wing is None:
                    continue
                design = dataclasses.replace(
                    design, aero_models=AeroModels(fuselage=str(fitted[("fuselage", None)]),
                                                   wing=str(wing)))  # fmt: skip
            for linear_solver in args.linear_solvers:
                options = SolveOptions(linear_solver=linear_solver, **fields, ipopt=ipopt)
                cases.append((name, aero, linear_solver, design, options))
    gauge_before = hessian_gauge()
    runs = [[] for _ in cases]
    for scenario in scenarios:
        for case, case_runs in zip(cases, runs, strict=True):
            case_runs.append(solve(case[3], scenario, case[4]))
    for (name, aero, linear_solver, design, _), case_runs in zip(cases, runs, strict=True):
        last = case_runs[-1]
        wall = statistics.median(r.solve_time for r in case_runs)
        fun = statistics.median(r.function_time for r in case_runs)
        lin = statistics.median(r.linear_solver_time for r in case_runs)
        iterations = statistics.median(r.iterations for r in case_runs)
        pub = PUBLISHED.get(name)
        pub_text = f"{pub[0]:.1f} s, {pub[1]:.2f} s, {pub[2]:.1f} J" if pub else "-"
        print(f"{name} | {len(design.joints)} | {aero} | {linear_solver} | "
              f"{sum(r.success for r in case_runs)}/{len(case_runs)} | {last.status_text} | "
              f"{iterations:g} | {wall:.3f} | {fun:.3f} | "
              f"{lin:.3f} ({last.factorizations}) | {last.mission_time:.3f} | "
              f"{last.energy:.1f} | {pub_text}", flush=True)  # fmt: skip
        if args.jitter:
            each = " ".join(str(r.iterations) + ("" if r.success else "!") for r in case_runs)
            print(f"  iterations of the {len(case_runs)} jittered solves ('!': failed): "
                  f"{each}; energy {min(r.energy for r in case_runs):.2f}-"
                  f"{max(r.energy for r in case_runs):.2f} J", flush=True)  # fmt: skip
    print(f"machine gauge (bench_knot.py's three-joint knot Hessian): {gauge_before:.1f} us "
          f"before the solves, {hessian_gauge():.1f} us after")  # fmt: skip


if __name__ == "__main__":
    main()
