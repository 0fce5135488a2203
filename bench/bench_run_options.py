"""Solver option sets judged on the missions a co-design run actually flew.

Samples (design, scenario) pairs that a finished run solved (successes and failures in the
proportion the run had them; precheck rejections and screened-out pairs left out), solves each
again with every option set (JSON objects as in bench_options.py: keys starting with "solve."
set a `SolveOptions` field, the others are Ipopt options, all on top of the run's own solver
options), and prints per set: solved, iterations, total solve time, and against the first set the
outcomes that changed and the relative differences of energy and mission time where both
solved. Each worker process solves one mission at a time, the option sets of a pair one after
the other, so load hits every set alike.

    PYTHONPATH=python python bench/bench_run_options.py /work/runs/paper_all --pairs 80 \
        '{}' '{"tol": 1e-4}'
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import yaml
from run_folder import add_run_argument, flown_missions, open_run, option_set, run_jobs


def solve_pair(job: dict) -> list[dict]:
    from morphdrone.design import Design
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import SolveOptions, solve

    design = Design.from_dict(yaml.safe_load(job["design"]))
    scenario = load_scenario(job["scenario"])
    out = []
    for text in job["sets"]:
        fields, extra = option_set(text)
        base = dict(job["solver"])
        ipopt = {**{k: str(v) for k, v in base.pop("ipopt", {}).items()}, **extra}
        t0 = time.perf_counter()
        t = solve(design, scenario, SolveOptions(**{**base, **fields, "ipopt": ipopt}))
        out.append({"success": bool(t.success), "iterations": t.iterations,
                    "wall": time.perf_counter() - t0, "energy": t.energy,
                    "time": t.mission_time, "objective": t.objective,
                    "status": t.status_text, "joints": len(design.joints)})  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("option_sets", nargs="+", help="JSON objects; the first is the baseline")
    ap.add_argument("--pairs", type=int, default=80, help="how many (design, scenario) pairs")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    for text in args.option_sets:  # bad JSON stops here, not inside a worker
        option_set(text)
    run_file, db = open_run(args.run)
    missions = flown_missions(db, args.pairs, args.seed)
    jobs = [{"design": d, "scenario": s, "solver": run_file.get("solver", {}),
             "sets": args.option_sets} for d, s in missions]  # fmt: skip
    print(f"{len(jobs)} missions of {args.run}, {args.workers} processes", file=sys.stderr)
    results = run_jobs(solve_pair, jobs, args.workers)
    print("options | solved (at the acceptable level) | iterations median / total | solve time [s] "
          "| outcomes changed | energy, mission time vs first: median / max relative difference "
          "| objective vs first: median / p90 / max | energy vs first: signed median "
          "| iterations by joints per wing")  # fmt: skip
    print("---|---|---|---|---|---|---|---|---")
    for i, text in enumerate(args.option_sets):
        mine = [r[i] for r in results]
        base = [r[0] for r in results]
        both = [(m, b) for m, b in zip(mine, base, strict=True) if m["success"] and b["success"]]
        de = [abs(m["energy"] / b["energy"] - 1) for m, b in both] or [0.0]
        dt = [abs(m["time"] / b["time"] - 1) for m, b in both] or [0.0]
        do = sorted(abs(m["objective"] / b["objective"] - 1) for m, b in both) or [0.0]
        changed = sum(m["success"] != b["success"] for m, b in zip(mine, base, strict=True))
        acceptable = sum(m["success"] and m["status"] == "Solved_To_Acceptable_Level" for m in mine)
        signed = [m["energy"] / b["energy"] - 1 for m, b in both] or [0.0]
        by_joints = {}
        for m in mine:
            by_joints[m["joints"]] = by_joints.get(m["joints"], 0) + m["iterations"]
        split = ", ".join(f"{k}: {v}" for k, v in sorted(by_joints.items()))
        print(f"{text} | {sum(m['success'] for m in mine)}/{len(mine)} ({acceptable}) | "
              f"{statistics.median(m['iterations'] for m in mine):.0f} / "
              f"{sum(m['iterations'] for m in mine)} | {sum(m['wall'] for m in mine):.0f} | "
              f"{changed} | {statistics.median(de):.1e} / {max(de):.1e}, "
              f"{statistics.median(dt):.1e} / {max(dt):.1e} | {statistics.median(do):.1e} / "
              f"{do[int(0.9 * (len(do) - 1))]:.1e} / {do[-1]:.1e} | "
              f"{statistics.median(signed):+.1e} | {split}")  # fmt: skip


if __name__ == "__main__":
    main()
