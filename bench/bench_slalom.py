"""Benchmark: one trajectory optimisation of the paper's slalom (d = 20 m, r = 4 m, 90 knots,
10 m/s, pitch 0) per design, one solve at a time on one core.

For the published designs opt1-opt4 (read from ../shared/reference/designs beside the repository
when present) and the shipped example designs with 1, 2 and 3 joints per wing; with our shipped
aerodynamic models and, when ../shared/reference/aero is present, with the paper's tables fitted
by our tool. Prints the median wall time over the repeats, the time in our function evaluations
and in our LDL^T, the median iterations, status, mission time and energy, and the published
code's figures measured on a 2-core machine like the one these benchmarks ran on. The designs
take turns, one solve each per round, so that a drift of the machine's speed touches every
design alike; a rough gauge (the three-joint knot Hessian of bench_knot.py, timed before and
after the solves) tells a fast spell from a slow one.

Options (defaults in brackets):
  --repeats N          solves per design [5]
  --aero ours paper    aerodynamic models [both]
  --designs NAME ...   published designs and shipped examples [opt1-opt4, twist, sweep_twist,
                       dihedral_sweep_twist]
  --scenario NAME      [slalom:v=10,pitch=0]
  --linear-solvers     ldl (ours) and/or mumps (Ipopt's) [ldl]
  --options JSON       "solve.NAME" keys set SolveOptions fields, the others are Ipopt options
                       [{}]; e.g. '{"solve.ldl_factorization": "simplicial"}', or
                       '{"solve.ldl_dump_kkt": "PREFIX"}' for bench/cpp/bench_ldl's matrix
  --jitter             solve k from the initial speed times (1 + k 1e-9) instead of the very same
                       problem again, and print every solve's iterations: on three-joint designs
                       with the paper's cost such a change alone moves the iterations by tens
  --start MODE         cold [cold]; two-phase[:W]: first with joint_acceleration_weight W
                       [0.01], then the asked options warm-started (primal-dual) from that
                       solution, time and iterations of both phases; neighbour:SCENARIO or
                       neighbour-primal:SCENARIO: warm-started from the same design's converged
                       trajectory of SCENARIO (solved first, not timed), primal-dual or primal only

    python bench/bench_slalom.py --repeats 5 --aero ours
    python bench/bench_slalom.py --repeats 3 --designs opt1 opt4 --start two-phase:0.01
    python bench/bench_slalom.py --repeats 1 --designs opt2 --start neighbour:slalom:v=10,pitch=5 \\
        --options '{"solve.joint_acceleration_weight": 0.01}'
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
from run_folder import option_set, primal_only

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "reference"
# the published code on a machine like ours: wall time [s], mission time [s], energy [J]
PUBLISHED = {
    "opt1": (20.3, 6.36, 67.4),
    "opt2": (15.3, 5.97, 86.8),
    "opt3": (22.4, 5.49, 121.3),
    "opt4": (21.2, 5.09, 151.9),
}
EXAMPLES = {"twist": 1, "sweep_twist": 2, "dihedral_sweep_twist": 3}


class HelpFormatter(argparse.RawTextHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The docstring as written, and every option's default."""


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


def parse_start(text: str) -> tuple[str, object]:
    """--start as (kind, parameter): ("cold", None), ("two-phase", weight), ("neighbour" or
    "neighbour-primal", scenario name)."""
    kind, _, rest = text.partition(":")
    if kind == "cold" and not rest:
        return kind, None
    if kind == "two-phase":
        try:
            weight = float(rest) if rest else 0.01
        except ValueError:
            weight = -1.0
        if not (np.isfinite(weight) and weight > 0):
            raise SystemExit(f"--start {text!r}: two-phase:W needs a weight W > 0")
        return kind, weight
    if kind in ("neighbour", "neighbour-primal") and rest:
        return kind, rest
    raise SystemExit(f"--start {text!r}: allowed are cold, two-phase[:W], neighbour:SCENARIO, "
                     "neighbour-primal:SCENARIO")  # fmt: skip


def solve_from(start, design, scenario, options, source):
    """One solve under --start: the result, with solve_time and iterations of both phases for
    two-phase. `source` is the neighbour's trajectory."""
    from morphdrone.solver import solve

    kind, parameter = start
    if kind == "cold":
        return solve(design, scenario, options)
    if kind.startswith("neighbour"):
        if source is None or not source.success:
            return None
        return solve(design, scenario, options, warm_start=source)
    first = solve(design, scenario,
                  dataclasses.replace(options, joint_acceleration_weight=parameter))  # fmt: skip
    second = solve(design, scenario, options, warm_start=first)
    second.solve_time += first.solve_time
    second.function_time += first.function_time
    second.linear_solver_time += first.linear_solver_time
    second.iterations += first.iterations
    second.factorizations += first.factorizations
    return second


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

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="solves per design")
    parser.add_argument("--aero", nargs="*", default=["ours", "paper"], help="model sets")
    parser.add_argument("--designs", nargs="*", default=[*PUBLISHED, *EXAMPLES],
                        help="published designs and shipped examples")  # fmt: skip
    parser.add_argument("--scenario", default="slalom:v=10,pitch=0", help="the mission")
    parser.add_argument("--linear-solvers", nargs="*", default=["ldl"],
                        help="linear solvers to compare (ldl: ours, mumps: Ipopt's)")  # fmt: skip
    parser.add_argument("--options", default="{}",
                        help='JSON: "solve.NAME" keys set SolveOptions '
                             "fields, the others are Ipopt options")  # fmt: skip
    parser.add_argument("--jitter", action="store_true",
                        help="solve k from the initial speed times (1 + k 1e-9), and print "
                             "every solve's iterations")  # fmt: skip
    parser.add_argument("--start", default="cold",
                        help="cold, two-phase[:W], neighbour:SCENARIO or "
                             "neighbour-primal:SCENARIO")  # fmt: skip
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    start = parse_start(args.start)
    fields, ipopt = option_set(args.options)
    base = load_scenario(args.scenario)
    scenarios = [jittered(base, k if args.jitter else 0) for k in range(args.repeats)]
    tmp = tempfile.TemporaryDirectory()
    fitted = paper_models(Path(tmp.name)) if "paper" in args.aero and SHARED.exists() else {}
    print(f"scenario {args.scenario}, start {args.start}, {args.repeats} solves each, medians; "
          "the designs take turns, so that a drift of the machine's speed touches them "
          "alike")  # fmt: skip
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
    sources = [None] * len(cases)  # the neighbour's trajectory per case
    if start[0].startswith("neighbour"):
        for i, (_, _, _, design, options) in enumerate(cases):
            sources[i] = solve(design, start[1], options)
            if start[0] == "neighbour-primal":
                sources[i] = primal_only(sources[i])
    gauge_before = hessian_gauge()
    runs = [[] for _ in cases]
    for scenario in scenarios:
        for case, source, case_runs in zip(cases, sources, runs, strict=True):
            case_runs.append(solve_from(start, case[3], scenario, case[4], source))
    for (name, aero, linear_solver, design, _), source, case_runs in zip(
        cases, sources, runs, strict=True
    ):
        if case_runs[0] is None:  # no converged neighbour to start from
            print(
                f"{name} | {len(design.joints)} | {aero} | {linear_solver} | - | "
                f"{start[1]} failed ({source.status_text}): no start | " + "- | " * 7 + "-"
            )
            continue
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
