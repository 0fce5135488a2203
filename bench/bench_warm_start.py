"""Warm-start strategies replayed on the (child, parent, scenario) triples a co-design run met.

A co-design store (morphdrone codesign --out DIR) records, for every warm-started solve, which
parent's trajectory it started from and whether that warm attempt failed and a cold solve had to
follow. This benchmark samples those triples and solves each child again under several
strategies, with the run's own solver options, so the strategies are compared on the designs the
search really proposes rather than on hand-made pairs:

  dual      the parent's trajectory and multipliers (primal-dual, mu 1e-4), a quarter of the
            iterations, then a cold solve if it fails: what `codesign/evaluate.py` does
  primal    the parent's trajectory only (Ipopt's usual barrier start), then cold if it fails
  own       the child's own trajectory of the first (screening) scenario, primal-dual, then cold;
            only for triples of the other scenarios whose child flew the first one
  cold      our initial guess, no warm start

It prints, per strategy, successes, the median and total wall time per triple (warm attempt plus
any cold solve), how often the warm attempt alone succeeded, and the energy against the cold
solve's (a warm start may find another local optimum). Add --save FILE to keep every result.

    PYTHONPATH=python python bench/bench_warm_start.py /work/runs/paper_preset10 --triples 40
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing
import os
import random
import statistics
import time
from pathlib import Path

import yaml
from run_folder import add_run_argument, open_run, primal_only

STRATEGIES = ("dual", "primal", "own", "cold")


def _solve_triple(job: dict) -> dict:
    from morphdrone.codesign.evaluate import trajectory_path
    from morphdrone.design import Design
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import SolveOptions, Trajectory, solve

    design = Design.from_dict(yaml.safe_load(job["design_yaml"]))
    scenario = load_scenario(job["scenario"])
    opts = SolveOptions(**job["solver"])
    warm_opts = dataclasses.replace(
        opts, retry=False, max_iterations=max(30, opts.max_iterations // 4)
    )
    run = Path(job["run"]) / "trajectories"
    parent = Trajectory.load(trajectory_path(run, job["parent"], job["scenario_id"]))
    primal = primal_only(parent)
    own = None
    if job["own_scenario_id"]:
        p = trajectory_path(run, job["design_id"], job["own_scenario_id"])
        if p.is_file():
            own = Trajectory.load(p)
    out = {"design_id": job["design_id"], "scenario": job["scenario"]}
    for name in job["strategies"]:
        start = {"dual": parent, "primal": primal, "own": own, "cold": None}[name]
        if name == "own" and own is None:
            continue
        t0 = time.perf_counter()
        warm_ok = False
        if start is not None:
            traj = solve(design, scenario, warm_opts, warm_start=start)
            warm_ok = traj.success
        if start is None or not traj.success:
            traj = solve(design, scenario, opts)
        out[name] = {
            "success": bool(traj.success),
            "warm_ok": warm_ok,
            "time": time.perf_counter() - t0,
            "energy": float(traj.energy) if traj.success else None,
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("--triples", type=int, default=40, help="how many warm-started solves")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--save", type=Path, help="write every result to this JSON file")
    args = ap.parse_args()
    strategies = args.strategies.split(",")
    bad = set(strategies) - set(STRATEGIES)
    if bad:
        ap.error(f"unknown strategies {sorted(bad)}; allowed: {', '.join(STRATEGIES)}")
    run_file, db = open_run(args.run)
    scen = dict(db.execute("select scenario_id, name from scenarios"))
    names = run_file["scenarios"]
    first_id = next(s for s, n in scen.items() if n == names[0])
    designs = dict(db.execute("select design_id, yaml from designs"))
    rows = db.execute(
        "select design_id, scenario_id, extra from results "
        "where json_extract(extra, '$.warm_started')"
    ).fetchall()
    rng = random.Random(args.seed)
    rng.shuffle(rows)
    jobs = []
    for did, sid, extra in rows[: args.triples]:
        ex = json.loads(extra)
        jobs.append({
            "run": str(args.run), "design_id": did, "design_yaml": designs[did],
            "scenario": scen[sid], "scenario_id": sid, "parent": ex["warm_start_from"],
            "own_scenario_id": first_id if sid != first_id else None,
            "solver": run_file.get("solver", {}), "strategies": strategies,
        })  # fmt: skip
    print(f"{len(jobs)} warm-started solves of {args.run} (of {len(rows)}), "
          f"{args.workers} processes, load {os.getloadavg()[0]:.1f}", flush=True)  # fmt: skip
    results = []
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        for i, r in enumerate(pool.imap_unordered(_solve_triple, jobs), 1):
            results.append(r)
            line = "  ".join(
                f"{s} {r[s]['time']:5.2f}s {'ok' if r[s]['success'] else '--'}"
                f"{'w' if r[s]['warm_ok'] else ' '}"
                for s in strategies if s in r
            )  # fmt: skip
            print(f"  {i:3d} {r['scenario']:24s} {line}", flush=True)
    if args.save:
        args.save.write_text(json.dumps(results, indent=1))
    print(f"\nper strategy (w: the warm attempt alone succeeded), load {os.getloadavg()[0]:.1f}")
    for s in strategies:
        rs = [r[s] for r in results if s in r]
        if not rs:
            continue
        times = [x["time"] for x in rs]
        print(f"  {s:7s} {len(rs):3d} solves: {sum(x['success'] for x in rs):3d} succeeded "
              f"({sum(x['warm_ok'] for x in rs)} warm), median {statistics.median(times):.2f} s, "
              f"total {sum(times):.0f} s")  # fmt: skip
    if "cold" in strategies:  # where the start changes the local optimum the search sees
        for s in strategies:
            pairs = [
                (r[s]["energy"], r["cold"]["energy"])
                for r in results
                if s != "cold" and s in r and r[s]["success"] and r["cold"]["success"]
            ]
            if pairs:
                rel = [e / c - 1.0 for e, c in pairs]
                print(
                    f"  {s:7s} energy against cold on {len(pairs)} solved by both: median "
                    f"{100 * statistics.median(rel):+.2f} %, {sum(x < -0.01 for x in rel)} more "
                    f"than 1 % lower, {sum(x > 0.01 for x in rel)} more than 1 % higher"
                )
    if "own" in strategies:  # on the same triples, for a fair comparison
        both = [r for r in results if "own" in r]
        for s in strategies:
            if s != "own" and both:
                print(f"  on the {len(both)} triples with 'own': {s} total "
                      f"{sum(r[s]['time'] for r in both):.0f} s, "
                      f"{sum(r[s]['success'] for r in both)} succeeded")  # fmt: skip


if __name__ == "__main__":
    main()
