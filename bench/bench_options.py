"""Benchmark: Ipopt option sets side by side on a mixed set of missions, one solve at a time.

The iteration count of an interior-point solve on these non-convex problems varies a lot from one
design or mission to the next, so option choices are judged on many solves, not on one: the five
co-design scenarios (METHOD.md section 5) and a few validation scenarios, for the published
designs opt1-opt4 (when ../shared/reference/designs is present) and the shipped examples. Prints,
per option set, solved / total, median and 90th percentile of iterations and wall time, and the
total wall time.

    python bench/bench_options.py                       # default options vs a few alternatives
    python bench/bench_options.py '{}' '{"mu_strategy": "monotone", "mu_init": 0.01}'
    python bench/bench_options.py '{}' '{"solve.max_restoration_iterations": 40}'

Keys starting with "solve." set a `SolveOptions` field; the others are Ipopt options.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from run_folder import option_set

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "designs"
DEFAULT_SETS = ["{}", '{"mu_strategy": "monotone", "mu_init": 0.01}']
VALIDATION = [
    "validation:d=30,gamma=10,r=0,v=10,pitch=0",
    "validation:d=40,gamma=-20,r=2,v=8,pitch=5",
    "validation:d=50,gamma=30,r=4,v=12,pitch=-5",
]


def designs():
    from morphdrone.design import Design, load_example

    out = []
    for name in ("opt1", "opt2", "opt3", "opt4"):
        urdf = SHARED / f"{name}.urdf"
        if urdf.exists():
            out.append((name, Design.from_urdf(urdf, urdf.with_suffix(".toml"))))
        else:
            print(f"skip {name}: {urdf} not found", file=sys.stderr)
    out += [(n, load_example(n)) for n in ("twist", "sweep_twist", "dihedral_sweep_twist")]
    return out


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def main() -> None:
    from morphdrone.scenarios import codesign_scenarios, load_scenario
    from morphdrone.solver import SolveOptions, solve

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "option_sets",
        nargs="*",
        default=DEFAULT_SETS,
        help="JSON objects of Ipopt options (added to the defaults)",
    )
    parser.add_argument("--designs", nargs="*", help="restrict to these design names")
    args = parser.parse_args()
    missions = [(f"codesign{i}", s) for i, s in enumerate(codesign_scenarios())]
    missions += [(name, load_scenario(name)) for name in VALIDATION]
    cases = [(n, d) for n, d in designs() if not args.designs or n in args.designs]
    print(f"{len(cases)} designs x {len(missions)} missions, one solve each")
    print("options | solved | iterations median / p90 | wall median / p90 [s] | total [s]")
    print("---|---|---|---|---")
    for text in args.option_sets:
        fields, extra = option_set(text)
        iterations, walls, solved = [], [], 0
        for dname, design in cases:
            for mname, scenario in missions:
                t0 = time.perf_counter()
                tr = solve(design, scenario, SolveOptions(ipopt=extra, **fields))
                walls.append(time.perf_counter() - t0)
                iterations.append(tr.iterations)
                solved += bool(tr.success)
                print(f"  {text} {dname} {mname}: {tr.status_text} {tr.iterations} it "
                      f"{walls[-1]:.2f} s", file=sys.stderr)  # fmt: skip
        print(f"{text} | {solved}/{len(walls)} | {statistics.median(iterations):.0f} / "
              f"{percentile(iterations, 0.9):.0f} | {statistics.median(walls):.2f} / "
              f"{percentile(walls, 0.9):.2f} | {sum(walls):.0f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
