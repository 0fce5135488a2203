"""Mesh refinement replayed on the missions a co-design run flew: solve each mission on a coarse
mesh first, interpolate that trajectory onto the scenario's knots, and start the full solve from
it, against the full solve from our initial guess.

The coarse scenario has `--coarse` knots, its checkpoints at the same fractions of the mission;
its time-step bound is raised in proportion (the full one, 0.1 s, would make a 30-knot slalom
infeasible). The interpolation is linear in each segment between checkpoints, quaternions
renormalised, time steps scaled by the knot ratio. The full solve gets the primal trajectory
only: the multipliers of a coarse mesh have no counterpart knot by knot. Extra Ipopt options for
the full solve after a coarse one: --fine-ipopt JSON.

Prints, per coarse mesh: missions solved, solve time (coarse plus full) and iterations against
the cold full solve, outcomes changed, and the energy difference where both solved.

    PYTHONPATH=python python bench/bench_mesh_refinement.py /work/runs/paper_s6b --pairs 12 \
        --coarse 30 45 --fine-ipopt '{"mu_init": 1e-3}'
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time

import numpy as np
import yaml
from run_folder import add_run_argument, flown_missions, open_run, option_set, run_jobs


def coarse_scenario(scenario, knots: int):
    """The scenario on `knots` knots, each checkpoint at the same fraction of the mission."""
    ratio = knots / scenario.knots
    checkpoints, previous = [], 0
    for c in scenario.checkpoints:
        knot = max(previous + 1, round(c.knot * ratio))
        checkpoints.append(dataclasses.replace(c, knot=knot))
        previous = knot
    return dataclasses.replace(scenario, knots=knots, checkpoints=checkpoints)


def interpolate(coarse, scenario, coarse_sc) -> tuple[np.ndarray, np.ndarray]:
    """Knot variables (nx x N+1) and time steps (N+1) of `coarse` carried onto `scenario`."""
    from morphdrone.model.knot import knot_variable_sizes

    vc, dtc = np.asarray(coarse.variables), np.asarray(coarse.time_steps)
    v = np.zeros((vc.shape[0], scenario.knots + 1))
    dt = np.zeros(scenario.knots + 1)
    v[:, 0] = vc[:, 0]
    for (a, b), (ac, bc) in zip(scenario.segments(), coarse_sc.segments(), strict=True):
        for k in range(a + 1, b + 1):
            x = ac + (k - a) * (bc - ac) / (b - a)
            i = min(int(np.floor(x)), bc - 1)
            w = x - i
            v[:, k] = (1 - w) * vc[:, i] + w * vc[:, i + 1]
            dt[k] = dtc[bc] * (bc - ac) / (b - a)  # one time step per segment
    offset = 0
    for name, size in knot_variable_sizes(2 * coarse.meta["joints_per_wing"]):  # both wings
        if name == "q":
            v[offset : offset + 4] /= np.linalg.norm(v[offset : offset + 4], axis=0)
        offset += size
    return v, dt


def solve_mission(job: dict) -> dict:
    from morphdrone.design import Design
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import SolveOptions, solve

    design = Design.from_dict(yaml.safe_load(job["design"]))
    scenario = load_scenario(job["scenario"])
    base = dict(job["solver"])
    ipopt = {k: str(v) for k, v in base.pop("ipopt", {}).items()}
    options = SolveOptions(**base, ipopt=ipopt)
    fine = dataclasses.replace(options, ipopt={**ipopt, **job["fine_ipopt"]})

    def timed(*args, **kw):
        t0 = time.perf_counter()
        t = solve(*args, **kw)
        return t, time.perf_counter() - t0

    cold, wall = timed(design, scenario, options)
    out = {"cold": {"ok": bool(cold.success), "it": cold.iterations, "wall": wall,
                    "energy": cold.energy}}  # fmt: skip
    for knots in job["coarse"]:
        sc = coarse_scenario(scenario, knots)
        step = options.time_step_max * scenario.knots / knots
        coarse, coarse_wall = timed(design, sc, dataclasses.replace(options, time_step_max=step))
        r = {"ok": False, "it": coarse.iterations, "wall": coarse_wall, "energy": 0.0}
        if coarse.success:
            v, dt = interpolate(coarse, scenario, sc)
            empty = np.zeros(0)
            start = dataclasses.replace(coarse, variables=v, time_steps=dt,
                                        constraint_multipliers=empty,
                                        bound_multipliers_lower=empty,
                                        bound_multipliers_upper=empty)  # fmt: skip
            full, full_wall = timed(design, scenario, fine, warm_start=start)
            r = {"ok": bool(full.success), "it": coarse.iterations + full.iterations,
                 "wall": coarse_wall + full_wall, "energy": full.energy}  # fmt: skip
        out[str(knots)] = r
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("--pairs", type=int, default=12, help="how many (design, scenario) pairs")
    ap.add_argument("--coarse", type=int, nargs="+", default=[30, 45], help="coarse knot counts")
    ap.add_argument("--fine-ipopt", default="{}", help="JSON: Ipopt options of the full solve")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    fields, fine_ipopt = option_set(args.fine_ipopt)
    if fields:
        raise SystemExit(
            f"--fine-ipopt {args.fine_ipopt!r}: Ipopt options only, got {sorted(fields)}"
        )
    run_file, db = open_run(args.run)
    jobs = [{"design": d, "scenario": s, "solver": run_file.get("solver", {}),
             "coarse": args.coarse, "fine_ipopt": fine_ipopt}
            for d, s in flown_missions(db, args.pairs, args.seed)]  # fmt: skip
    print(f"{len(jobs)} missions of {args.run}, {args.workers} processes", file=sys.stderr)
    results = run_jobs(solve_mission, jobs, args.workers)
    print("start | solved | iterations | solve time [s] | outcomes changed | energy vs cold: "
          "median / max relative difference")  # fmt: skip
    print("---|---|---|---|---|---")
    for key in ["cold", *map(str, args.coarse)]:
        mine = [r[key] for r in results]
        cold = [r["cold"] for r in results]
        both = [(m, c) for m, c in zip(mine, cold, strict=True) if m["ok"] and c["ok"]]
        de = [abs(m["energy"] / c["energy"] - 1) for m, c in both] or [0.0]
        changed = sum(m["ok"] != c["ok"] for m, c in zip(mine, cold, strict=True))
        label = "cold (our guess)" if key == "cold" else f"{key} knots, then the full mesh"
        print(f"{label} | {sum(m['ok'] for m in mine)}/{len(mine)} | "
              f"{sum(m['it'] for m in mine)} | {sum(m['wall'] for m in mine):.0f} | {changed} | "
              f"{statistics.median(de):.1e} / {max(de):.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
