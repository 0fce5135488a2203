"""Later scenarios of a design started from its own trajectory of the first, against cold.

With screening, a co-design flies a design's later scenarios only after its first one, so their
solves can start from that trajectory (`warm_start: own` in a run file). This benchmark samples
the later-scenario solves of a co-design run whose design flew the first scenario and solves
each three ways with the run's solver options: cold (our initial guess), from the design's
first-scenario trajectory with its multipliers (what `warm_start: own` does), and from its
primal only. It prints, per start, missions solved, iterations, wall time, and how the energy
compares with the cold solve's where both succeeded (another local optimum may be found).

    PYTHONPATH=python python bench/bench_own_start.py /work/runs/paper_s7 --missions 200 --seed 7
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

import yaml
from run_folder import add_run_argument, open_run, primal_only, run_jobs

STARTS = ("cold", "own", "own_primal")


def solve_three_ways(job: dict) -> dict:
    from morphdrone.design import Design
    from morphdrone.scenarios.model import Scenario
    from morphdrone.solver import SolveOptions, Trajectory, solve

    design = Design.from_dict(yaml.safe_load(job["design"]))
    scenario = Scenario.from_dict(yaml.safe_load(job["scenario"]))
    options = SolveOptions(**job["solver"])
    own = Trajectory.load(job["first_trajectory"])
    primal = primal_only(own)
    out = {}
    for name, start in zip(STARTS, (None, own, primal), strict=True):
        t0 = time.perf_counter()
        t = solve(design, scenario, options, warm_start=start)
        out[name] = {"success": bool(t.success), "iterations": t.iterations,
                     "wall": time.perf_counter() - t0, "energy": float(t.energy)}  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("--missions", type=int, default=60, help="how many later-scenario solves")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    run_file, db = open_run(args.run)
    first = db.execute(
        "SELECT scenario_id FROM scenarios WHERE name = ?", (run_file["scenarios"][0],)
    ).fetchone()
    if first is None:
        raise SystemExit(f"{args.run}: its first scenario {run_file['scenarios'][0]!r} is not in "
                         "the store")  # fmt: skip
    first_id = first[0]
    rows = db.execute(
        "SELECT r.design_id, d.yaml, s.yaml FROM results r JOIN designs d USING (design_id) "
        "JOIN scenarios s USING (scenario_id) WHERE r.scenario_id != ? AND r.iterations > 0 "
        "AND r.design_id IN (SELECT design_id FROM results WHERE scenario_id = ? AND success = 1)",
        (first_id, first_id),
    ).fetchall()
    random.Random(args.seed).shuffle(rows)
    trajectories = args.run / "trajectories" / first_id
    jobs = [{"design": d, "scenario": s, "solver": run_file.get("solver", {}),
             "first_trajectory": str(trajectories / f"{did}.npz")}
            for did, d, s in rows if (trajectories / f"{did}.npz").is_file()]  # fmt: skip
    jobs = jobs[: args.missions]
    if not jobs:
        raise SystemExit(f"{args.run}: no later-scenario solve of a design that flew the first")
    results = run_jobs(solve_three_ways, jobs, args.workers)
    print(f"{len(results)} missions of {args.run}")
    print("start | solved | lost / gained against cold | iterations | wall [s] | "
          "energy vs cold: lower / higher / median |diff|")  # fmt: skip
    print("---|---|---|---|---|---")
    for name in STARTS:
        mine = [r[name] for r in results]
        both = [r[name]["energy"] / r["cold"]["energy"] - 1 for r in results
                if r[name]["success"] and r["cold"]["success"]]  # fmt: skip
        lost = sum(r["cold"]["success"] and not r[name]["success"] for r in results)
        gained = sum(r[name]["success"] and not r["cold"]["success"] for r in results)
        print(
            f"{name} | {sum(m['success'] for m in mine)}/{len(mine)} | {lost} / {gained} | "
            f"{sum(m['iterations'] for m in mine)} | {sum(m['wall'] for m in mine):.0f} | "
            f"{sum(d < -1e-4 for d in both)} / {sum(d > 1e-4 for d in both)} / "
            f"{statistics.median(abs(d) for d in both) if both else 0:.1e}"
        )


if __name__ == "__main__":
    main()
