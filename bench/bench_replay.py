"""Solver options and start strategies judged on many missions at once.

The iterations of an interior-point solve of these non-convex problems vary a lot from one
design or mission to the next, so a choice is judged on many solves, not on one. The missions
come from SOURCE:

  RUN_DIR  the (design, scenario) pairs a finished `morphdrone codesign` or `morphdrone validate`
           run flew (results.sqlite), re-solved with the run's own solver options (run.yaml,
           or those a validate folder's store records); the folder is opened read-only;
           warm-start and stall need a co-design run
  mixed    a fixed set: opt1-opt4 of the paper's published data (when ../shared/reference is
           beside the repository) and the shipped examples twist, sweep_twist and
           dihedral_sweep_twist, each on the five co-design slaloms and three validation
           scenarios (7 x 8 = 56 solves; --pairs below 56 takes a seeded sample of them), with the
           default solver options

and --mode says what is measured:

  options          (default) every option set given (JSON objects: keys "solve.NAME" set the
                   SolveOptions field NAME, the others are Ipopt options, all on top of the
                   source's solver options) on --pairs missions: solved, iterations (median, p90,
                   total), solve time, and against the first set the outcomes that changed and
                   the relative differences of energy, mission time and objective
  warm-start       start strategies (--strategies) for co-design solves, as the co-design
                   makes them: "dual" (the parent's trajectory and multipliers, a quarter of the
                   iterations, then cold if it fails: `warm_start: true`), "primal" (the same
                   from the parent's trajectory only), "own" (the design's own trajectory of the
                   run's first scenario, primal-dual, one solve with the whole budget and no
                   cold solve after a failure: `warm_start: own`), "own_primal" (the same from
                   its primal only) and "cold"; sampled from the warm-started solves of a run
                   made with warm starts on (--sample triples) or from the later-scenario solves
                   of designs that flew the first scenario (--sample later: own, own_primal and
                   cold only, the default there)
  mesh-refinement  each mission solved first on coarse meshes (--coarse knot counts),
                   interpolated onto the full mesh as a primal start, against the cold full solve
  stall            stopping rules for failing solves (--rules): designs that flew and failed the
                   run's first scenario, re-solved with Ipopt's iteration log; how many failures
                   each rule stops early, the iterations that saves, and the successes it would
                   cut short (which must stay zero)
  initial-states   the initial-state check (morphdrone.solver.initial_state_infeasibility) on
                   every stored mission against the stored outcome: a flagged mission that
                   succeeded is a wrong claim (exit status 1); no solves

Each worker process solves one mission at a time, all the variants of a mission one after the
other, so that load from other jobs hits every variant alike. A progress counter goes to stderr,
the table to stdout.

    python bench/bench_replay.py mixed '{}' '{"mu_strategy": "monotone", "mu_init": 0.01}'
    python bench/bench_replay.py RUN_DIR --pairs 80 '{}' '{"tol": 1e-4}'
    python bench/bench_replay.py RUN_DIR --mode warm-start --triples 40
    python bench/bench_replay.py RUN_DIR --mode warm-start --sample later --triples 200
    python bench/bench_replay.py RUN_DIR --mode mesh-refinement --pairs 12 --coarse 30 45
    python bench/bench_replay.py RUN_DIR --mode stall --designs 40
    python bench/bench_replay.py RUN_DIR --mode initial-states
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import os
import random
import re
import sqlite3
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from run_folder import flown_missions, open_run, option_set, primal_only, run_jobs

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "designs"
EXAMPLES = ("twist", "sweep_twist", "dihedral_sweep_twist")
VALIDATION = (
    "validation:d=30,gamma=10,r=0,v=10,pitch=0",
    "validation:d=40,gamma=-20,r=2,v=8,pitch=5",
    "validation:d=50,gamma=30,r=4,v=12,pitch=-5",
)
STRATEGIES = ("dual", "primal", "own", "own_primal", "cold")
RULES = ["pr:50:1", "pr:80:1", "pr:100:0.1", "pr:100:1", "flat:60:10", "flat:80:10"]


def percentile(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))] if values else 0.0


def solve_options(solver: dict, fields: dict | None = None, ipopt: dict | None = None):
    """SolveOptions from a run file's solver section, with `fields` and Ipopt options on top."""
    from morphdrone.solver import SolveOptions

    base = dict(solver)
    merged = {**{k: str(v) for k, v in base.pop("ipopt", {}).items()}, **(ipopt or {})}
    return SolveOptions(**{**base, **(fields or {}), "ipopt": merged})


# ------------------------------------------------------------------ missions of a source


def mixed_missions() -> list[tuple[str, str]]:
    """The mixed set as (design YAML, scenario name) pairs."""
    from morphdrone.design import Design, load_example
    from morphdrone.scenarios import codesign_scenarios

    designs = []
    for name in ("opt1", "opt2", "opt3", "opt4"):
        urdf = SHARED / f"{name}.urdf"
        if urdf.exists():
            designs.append(Design.from_urdf(urdf, urdf.with_suffix(".toml")))
        else:
            print(f"skip {name}: {urdf} not found", file=sys.stderr)
    designs += [load_example(n) for n in EXAMPLES]
    scenarios = [s.name for s in codesign_scenarios()] + list(VALIDATION)
    return [(yaml.safe_dump(d.to_dict()), s) for d in designs for s in scenarios]


def missions_of(source: str, count: int, seed: int) -> tuple[dict, list[tuple[str, str]]]:
    """(solver options of the source, (design YAML, scenario name) pairs)."""
    if source == "mixed":
        missions = mixed_missions()
        if count < len(missions):  # a sample, in the set's order
            keep = sorted(random.Random(seed).sample(range(len(missions)), count))
            missions = [missions[k] for k in keep]
        return {}, missions
    solver, db = open_store(Path(source))
    return solver, flown_missions(db, count, seed)


def open_store(folder: Path) -> tuple[dict, sqlite3.Connection]:
    """The solver options and the read-only result store of a co-design run folder (its run.yaml)
    or of a `morphdrone validate` folder (the options its store records)."""
    if (folder / "run.yaml").is_file():
        run_file, db = open_run(folder)
        return run_file.get("solver", {}), db
    store = folder / "results.sqlite"
    if not store.is_file():
        raise SystemExit(f"{folder}: no results.sqlite there; expected a co-design or validate "
                         "output folder")  # fmt: skip
    db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    row = db.execute("select value from meta where key = 'validate'").fetchone()
    if row is None:
        raise SystemExit(f"{folder}: no run.yaml and no validate run recorded in its store; "
                         "expected a co-design or validate output folder")  # fmt: skip
    return json.loads(row[0])["options"].get("solve", {}), db


def need_run(args: argparse.Namespace) -> tuple[dict, sqlite3.Connection]:
    if args.source == "mixed":
        raise SystemExit(f"--mode {args.mode} needs a co-design run folder, not 'mixed'")
    return open_run(Path(args.source))


# ------------------------------------------------------------------ --mode options


def solve_option_sets(job: dict) -> list[dict]:
    from morphdrone.design import design_from_dict
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import solve

    design = design_from_dict(yaml.safe_load(job["design"]))
    scenario = load_scenario(job["scenario"])
    out = []
    for text in job["sets"]:
        fields, ipopt = option_set(text)
        t0 = time.perf_counter()
        t = solve(design, scenario, solve_options(job["solver"], fields, ipopt))
        out.append({"success": bool(t.success), "iterations": t.iterations,
                    "wall": time.perf_counter() - t0, "energy": t.energy,
                    "time": t.mission_time, "objective": t.objective,
                    "status": t.status_text, "joints": len(design.joints)})  # fmt: skip
    return out


def mode_options(args: argparse.Namespace) -> int:
    sets = args.option_sets or ["{}"]
    for text in sets:  # bad JSON stops here, not inside a worker
        option_set(text)
    solver, missions = missions_of(args.source, args.pairs, args.seed)
    jobs = [{"design": d, "scenario": s, "solver": solver, "sets": sets} for d, s in missions]
    print(f"{len(jobs)} missions of {args.source}, {args.workers} processes", file=sys.stderr)
    results = run_jobs(solve_option_sets, jobs, args.workers)
    print(f"{len(results)} missions of {args.source}, each solved with every option set")
    print("options | solved (at the acceptable level) | iterations median / p90 / total | "
          "solve time median / p90 / total [s] | outcomes changed | energy, mission time vs "
          "first: median / max relative difference | objective vs first: median / p90 / max | "
          "energy vs first: signed median | iterations by joints per wing")  # fmt: skip
    print("---|" * 9)
    for i, text in enumerate(sets):
        mine = [r[i] for r in results]
        base = [r[0] for r in results]
        both = [(m, b) for m, b in zip(mine, base, strict=True) if m["success"] and b["success"]]
        de = [abs(m["energy"] / b["energy"] - 1) for m, b in both] or [0.0]
        dt = [abs(m["time"] / b["time"] - 1) for m, b in both] or [0.0]
        do = sorted(abs(m["objective"] / b["objective"] - 1) for m, b in both) or [0.0]
        signed = [m["energy"] / b["energy"] - 1 for m, b in both] or [0.0]
        changed = sum(m["success"] != b["success"] for m, b in zip(mine, base, strict=True))
        acceptable = sum(m["success"] and m["status"] == "Solved_To_Acceptable_Level" for m in mine)
        by_joints: dict[int, int] = {}
        for m in mine:
            by_joints[m["joints"]] = by_joints.get(m["joints"], 0) + m["iterations"]
        its = [m["iterations"] for m in mine]
        walls = [m["wall"] for m in mine]
        print(f"{text} | {sum(m['success'] for m in mine)}/{len(mine)} ({acceptable}) | "
              f"{statistics.median(its):.0f} / {percentile(its, 0.9):.0f} / {sum(its)} | "
              f"{statistics.median(walls):.2f} / {percentile(walls, 0.9):.2f} / {sum(walls):.0f} | "
              f"{changed} | {statistics.median(de):.1e} / {max(de):.1e}, "
              f"{statistics.median(dt):.1e} / {max(dt):.1e} | {statistics.median(do):.1e} / "
              f"{percentile(do, 0.9):.1e} / {do[-1]:.1e} | {statistics.median(signed):+.1e} | "
              + ", ".join(f"{k}: {v}" for k, v in sorted(by_joints.items())),
              flush=True)  # fmt: skip
    return 0


# ------------------------------------------------------------------ --mode warm-start


def solve_strategies(job: dict) -> dict:
    from morphdrone.codesign.evaluate import trajectory_path
    from morphdrone.design import design_from_dict
    from morphdrone.scenarios import Scenario, load_scenario
    from morphdrone.solver import Trajectory, solve

    design = design_from_dict(yaml.safe_load(job["design"]))
    name, text = job["scenario"]
    scenario = Scenario.from_yaml(text) if text else load_scenario(name)
    opts = solve_options(job["solver"])
    # a warm attempt as the co-design makes it: a quarter of the iterations, no second attempt
    warm_opts = dataclasses.replace(
        opts, retry=False, max_iterations=max(30, opts.max_iterations // 4)
    )
    run = Path(job["run"]) / "trajectories"

    def load(design_id: str | None, scenario_id: str | None):
        if design_id is None or scenario_id is None:
            return None
        path = trajectory_path(run, design_id, scenario_id)
        return Trajectory.load(path) if path.is_file() else None

    parent = load(job["parent"], job["scenario_id"])
    own = load(job["design_id"], job["first_scenario_id"])
    starts = {"dual": parent, "primal": parent and primal_only(parent), "own": own,
              "own_primal": own and primal_only(own), "cold": None}  # fmt: skip
    out = {}
    for name in job["strategies"]:
        start = starts[name]
        if name != "cold" and start is None:
            continue  # no such trajectory stored for this solve
        t0 = time.perf_counter()
        warm_ok = False
        if start is not None and name.startswith("own"):  # warm_start: own, the one solve
            traj = solve(design, scenario, opts, warm_start=start)
            warm_ok = bool(traj.success)
        elif start is not None:
            traj = solve(design, scenario, warm_opts, warm_start=start)
            warm_ok = bool(traj.success)
        if start is None or (not traj.success and not name.startswith("own")):
            traj = solve(design, scenario, opts)
        out[name] = {"success": bool(traj.success), "warm_ok": warm_ok,
                     "iterations": traj.iterations, "wall": time.perf_counter() - t0,
                     "energy": float(traj.energy) if traj.success else None}  # fmt: skip
    return out


def mode_warm_start(args: argparse.Namespace) -> int:
    default = "own,own_primal,cold" if args.sample == "later" else "dual,primal,own,cold"
    strategies = (args.strategies or default).split(",")
    bad = set(strategies) - set(STRATEGIES)
    if bad:
        raise SystemExit(f"--strategies: unknown {sorted(bad)}; allowed: {', '.join(STRATEGIES)}")
    if args.sample == "later" and {"dual", "primal"} & set(strategies):
        raise SystemExit("--sample later has no parents: strategies own, own_primal, cold only")
    run_file, db = need_run(args)
    scenario_of = {sid: (name, text) for sid, name, text in
                   db.execute("select scenario_id, name, yaml from scenarios")}  # fmt: skip
    first = db.execute(
        "select scenario_id from scenarios where name = ?", (run_file["scenarios"][0],)
    ).fetchone()
    first_id = first[0] if first else None
    designs = dict(db.execute("select design_id, yaml from designs"))
    if args.sample == "triples":
        rows = db.execute(
            "select design_id, scenario_id, json_extract(extra, '$.warm_start_from') from results"
            " where json_extract(extra, '$.warm_started')"
        ).fetchall()  # fmt: skip
        if not rows:
            raise SystemExit(f"{args.source}: no warm-started solve stored (a run made with "
                             "warm_start off); try --sample later")  # fmt: skip
    else:
        if first_id is None:
            raise SystemExit(f"{args.source}: its first scenario is not in the store")
        rows = db.execute(
            "select design_id, scenario_id, null from results where scenario_id != ? and "
            "iterations > 0 and design_id in (select design_id from results where "
            "scenario_id = ? and success = 1)", (first_id, first_id),
        ).fetchall()  # fmt: skip
    random.Random(args.seed).shuffle(rows)
    jobs = [{"run": args.source, "design_id": did, "design": designs[did],
             "scenario_id": sid, "scenario": scenario_of[sid], "parent": parent,
             "first_scenario_id": first_id if sid != first_id else None,
             "solver": run_file.get("solver", {}), "strategies": strategies}
            for did, sid, parent in rows[: args.triples]]  # fmt: skip
    print(f"{len(jobs)} solves of {args.source} ({args.sample}, of {len(rows)}), "
          f"{args.workers} processes, load {os.getloadavg()[0]:.1f}", file=sys.stderr)  # fmt: skip
    results = run_jobs(solve_strategies, jobs, args.workers)
    print(f"{len(results)} solves of {args.source} ({args.sample}); a failed warm attempt from "
          "a parent is followed by a cold solve, and its time counts; an own start is one "
          "solve")  # fmt: skip
    print("start | solves | solved (by the warm attempt alone) | lost / gained against cold | "
          "iterations | wall median / total [s] | energy vs cold where both solved: median, "
          "more than 1 % lower / higher")  # fmt: skip
    print("---|" * 7)
    for s in strategies:
        pairs = [(r[s], r.get("cold")) for r in results if s in r]
        if not pairs:
            print(f"{s} | 0 | - | - | - | - | -")
            continue
        mine = [m for m, _ in pairs]
        cold = [(m, c) for m, c in pairs if c is not None]
        lost = sum(c["success"] and not m["success"] for m, c in cold)
        gained = sum(m["success"] and not c["success"] for m, c in cold)
        rel = [m["energy"] / c["energy"] - 1 for m, c in cold
               if s != "cold" and m["success"] and c["success"]]  # fmt: skip
        energy = (f"{100 * statistics.median(rel):+.2f} %, {sum(x < -0.01 for x in rel)} / "
                  f"{sum(x > 0.01 for x in rel)}" if rel else "-")  # fmt: skip
        walls = [m["wall"] for m in mine]
        print(f"{s} | {len(mine)} | {sum(m['success'] for m in mine)} "
              f"({sum(m['warm_ok'] for m in mine)}) | "
              f"{f'{lost} / {gained}' if cold and s != 'cold' else '-'} | "
              f"{sum(m['iterations'] for m in mine)} | {statistics.median(walls):.2f} / "
              f"{sum(walls):.0f} | {energy}")  # fmt: skip
    return 0


# ------------------------------------------------------------------ --mode mesh-refinement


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
    """Knot variables (nx x N+1) and time steps (N+1) of `coarse` carried onto `scenario`:
    linear in each segment between checkpoints, quaternions renormalised, time steps scaled by
    the knot ratio."""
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


def solve_meshes(job: dict) -> dict:
    from morphdrone.design import design_from_dict
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import solve

    design = design_from_dict(yaml.safe_load(job["design"]))
    scenario = load_scenario(job["scenario"])
    options = solve_options(job["solver"])
    fine = dataclasses.replace(options, ipopt={**options.ipopt, **job["fine_ipopt"]})

    def timed(*a, **kw):
        t0 = time.perf_counter()
        t = solve(*a, **kw)
        return t, time.perf_counter() - t0

    cold, wall = timed(design, scenario, options)
    out = {"cold": {"ok": bool(cold.success), "it": cold.iterations, "wall": wall,
                    "energy": cold.energy}}  # fmt: skip
    for knots in job["coarse"]:
        sc = coarse_scenario(scenario, knots)
        # the full mesh's time-step bound would make a 30-knot slalom infeasible
        step = options.time_step_max * scenario.knots / knots
        coarse, coarse_wall = timed(design, sc, dataclasses.replace(options, time_step_max=step))
        r = {"ok": False, "it": coarse.iterations, "wall": coarse_wall, "energy": 0.0}
        if coarse.success:  # the full solve gets the primal only: no multipliers knot by knot
            v, dt = interpolate(coarse, scenario, sc)
            start = primal_only(dataclasses.replace(coarse, variables=v, time_steps=dt))
            full, full_wall = timed(design, scenario, fine, warm_start=start)
            r = {"ok": bool(full.success), "it": coarse.iterations + full.iterations,
                 "wall": coarse_wall + full_wall, "energy": full.energy}  # fmt: skip
        out[str(knots)] = r
    return out


def mode_mesh_refinement(args: argparse.Namespace) -> int:
    fields, fine_ipopt = option_set(args.fine_ipopt)
    if fields:
        raise SystemExit(f"--fine-ipopt {args.fine_ipopt!r}: Ipopt options only, got "
                         f"{sorted(fields)}")  # fmt: skip
    solver, missions = missions_of(args.source, args.pairs, args.seed)
    jobs = [{"design": d, "scenario": s, "solver": solver, "coarse": args.coarse,
             "fine_ipopt": fine_ipopt} for d, s in missions]  # fmt: skip
    print(f"{len(jobs)} missions of {args.source}, {args.workers} processes", file=sys.stderr)
    results = run_jobs(solve_meshes, jobs, args.workers)
    print(f"{len(results)} missions of {args.source}")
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
    return 0


# ------------------------------------------------------------------ --mode stall

LINE = re.compile(r"^\s*(\d+)(r?)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)")
RESULT = re.compile(r"RESULT ([01]) (\d+) (.*)$")
CHILD = """
import sys, yaml
from morphdrone.design import design_from_dict
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve
job = yaml.safe_load(sys.stdin.read())
opts = SolveOptions(**{**job["solver"], "print_level": 5})
t = solve(design_from_dict(yaml.safe_load(job["design"])), load_scenario(job["scenario"]), opts)
print("RESULT", int(t.success), t.iterations, t.status_text, flush=True)
"""


def trace(job: dict) -> dict:
    """One solve in a subprocess (so Ipopt's log can be read): per iteration (restoration,
    inf_pr, inf_du, lg_mu), and (success, iterations, status)."""
    out = subprocess.run(
        [sys.executable, "-c", CHILD], input=yaml.safe_dump(job), capture_output=True, text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"}, check=False,
    )  # fmt: skip
    log, result = [], None
    for line in out.stdout.splitlines():
        found = RESULT.search(line)  # Ipopt's C buffer may end the line before ours
        if found:
            result = (found.group(1) == "1", int(found.group(2)), found.group(3))
            continue
        m = LINE.match(line)
        if m:
            try:
                log.append((m.group(2) == "r", float(m.group(4)), float(m.group(5)),
                            float(m.group(6))))  # fmt: skip
            except ValueError:
                continue
    return {"design_id": job["design_id"], "result": result, "log": log}


def rule_stop(log: list, rule: str) -> int | None:
    """The iteration at which `rule` would stop this solve, or None."""
    kind, a, b = rule.split(":")
    a, b = int(a), float(b)
    for k, (_, inf_pr, _, _) in enumerate(log):
        if kind == "pr" and k == a and inf_pr > b:  # still this infeasible at iteration a
            return k
        if kind == "flat" and k >= a:  # infeasibility not down by factor b over a iterations
            past = min(x[1] for x in log[k - a : k - a // 2 + 1])
            if inf_pr > 1e-3 and min(x[1] for x in log[k - a // 2 : k + 1]) > past / b:
                return k
    return None


def mode_stall(args: argparse.Namespace) -> int:
    for rule in args.rules:
        if not re.fullmatch(r"(pr|flat):\d+:[0-9.eE+-]+", rule):
            raise SystemExit(f"--rules {rule!r}: expected pr:K:X or flat:W:F")
    if args.load:
        traces = json.loads(args.load.read_text())
    else:
        run_file, db = need_run(args)
        first = run_file["scenarios"][0]
        (sid,) = db.execute("select scenario_id from scenarios where name = ?", (first,)).fetchone()
        designs = dict(db.execute("select design_id, yaml from designs"))
        rows = db.execute(
            "select design_id, success from results where scenario_id = ? and not "
            "coalesce(json_extract(extra, '$.prechecked'), 0)", (sid,)
        ).fetchall()  # fmt: skip
        random.Random(args.seed).shuffle(rows)
        picked = [r for r in rows if r[1]][: args.designs]
        picked += [r for r in rows if not r[1]][: args.designs]
        jobs = [{"design_id": d, "design": designs[d], "scenario": first,
                 "solver": run_file.get("solver", {})} for d, _ in picked]  # fmt: skip
        print(f"{len(jobs)} designs on {first}, {args.workers} processes", file=sys.stderr)
        traces = run_jobs(trace, jobs, args.workers)
        if args.save:
            args.save.write_text(json.dumps(traces))
    traces = [t for t in traces if t["result"] and t["log"]]
    ok = [t for t in traces if t["result"][0]]
    bad = [t for t in traces if not t["result"][0]]
    total_bad = sum(len(t["log"]) for t in bad)
    print(f"{len(ok)} succeeded (iterations max {max((len(t['log']) for t in ok), default=0)}), "
          f"{len(bad)} failed ({total_bad} iterations in all)")  # fmt: skip
    print("rule | failures stopped | iterations saved | successes cut short")
    print("---|---|---|---")
    for rule in args.rules:
        cut_ok = sum(rule_stop(t["log"], rule) is not None for t in ok)
        stops = [(rule_stop(t["log"], rule), len(t["log"])) for t in bad]
        saved = sum(n - k for k, n in stops if k is not None)
        print(f"{rule} | {sum(k is not None for k, _ in stops)}/{len(bad)} | {saved} of "
              f"{total_bad} ({100 * saved / max(1, total_bad):.0f} %) | {cut_ok}")  # fmt: skip
    return 0


# ------------------------------------------------------------------ --mode initial-states


def mode_initial_states(args: argparse.Namespace) -> int:
    from morphdrone.design import design_from_dict
    from morphdrone.scenarios import Scenario, load_scenario
    from morphdrone.solver import initial_state_infeasibility

    if args.source == "mixed":
        raise SystemExit("--mode initial-states reads a run folder's stored outcomes, not 'mixed'")
    store = Path(args.source) / "results.sqlite"
    if not store.is_file():
        raise SystemExit(f"{args.source}: no result store (results.sqlite) there")
    db = sqlite3.connect(f"file:{store}?mode=ro", uri=True)  # a validate run has no run.yaml
    designs = dict(db.execute("select design_id, yaml from designs"))
    scenarios = {sid: (name, text) for sid, name, text in
                 db.execute("select scenario_id, name, yaml from scenarios")}  # fmt: skip
    rows = db.execute(
        "select design_id, scenario_id, success, solve_time, iterations from results where status "
        "not like 'not flown%' and not coalesce(json_extract(extra, '$.prechecked'), 0)"
    ).fetchall()  # fmt: skip
    loaded: dict[str, Any] = {}
    counts: collections.Counter = collections.Counter()
    spent, wrong = [0.0, 0], []
    for design_id, scenario_id, success, solve_time, iterations in rows:
        if design_id not in loaded:
            loaded[design_id] = design_from_dict(yaml.safe_load(designs[design_id]))
        if scenario_id not in loaded:
            name, text = scenarios[scenario_id]
            loaded[scenario_id] = Scenario.from_yaml(text) if text else load_scenario(name)
        why = initial_state_infeasibility(loaded[design_id], loaded[scenario_id])
        name = getattr(loaded[design_id], "name", design_id)
        counts[(name, bool(why), bool(success))] += 1
        if why and success:
            wrong.append((name, scenarios[scenario_id][0]))
        elif why:
            spent[0] += solve_time or 0.0
            spent[1] += iterations or 0
    print("design | missions | flagged, failed | flagged, succeeded (wrong) | not flagged, failed")
    print("---|---|---|---|---")
    names = list(dict.fromkeys(k[0] for k in counts))
    kinds = ((True, False), (True, True), (False, False))
    for name in names if len(names) <= 20 else []:  # a co-design run: the totals only
        row = [counts[(name, f, s)] for f, s in kinds]
        print(f"{name} | {sum(v for k, v in counts.items() if k[0] == name)} | "
              f"{row[0]} | {row[1]} | {row[2]}")  # fmt: skip
    total = [sum(v for k, v in counts.items() if k[1:] == fs) for fs in kinds]
    print(f"all {len(names)} designs | {len(rows)} | {total[0]} | {total[1]} | {total[2]}")
    print(f"\nthe stored solves of the flagged failures: {spent[0]:.0f} s, {spent[1]} iterations "
          f"(of {sum(r[3] or 0.0 for r in rows):.0f} s in all)")  # fmt: skip
    for name, scenario in wrong:
        print(f"wrong claim: {name} on {scenario}", file=sys.stderr)
    return 1 if wrong else 0


MODES = {
    "options": mode_options,
    "warm-start": mode_warm_start,
    "mesh-refinement": mode_mesh_refinement,
    "stall": mode_stall,
    "initial-states": mode_initial_states,
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("source", help="a co-design or validate run folder, or 'mixed'")
    ap.add_argument(
        "option_sets",
        nargs="*",
        help="--mode options: JSON objects, the first is the baseline (default: '{}')",
    )
    ap.add_argument("--mode", choices=tuple(MODES), default="options",
                    help="what is measured (default: options)")  # fmt: skip
    ap.add_argument("--pairs", type=int, default=80,
                    help="options and mesh-refinement: missions sampled from the source "
                         "(default: 80; 'mixed' has 56: all unless fewer are asked)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=0, help="sampling seed (default: 0)")
    ap.add_argument("--workers", type=int, default=2, help="processes (default: 2)")
    ap.add_argument("--triples", type=int, default=40,
                    help="warm-start: solves sampled (default: 40)")  # fmt: skip
    ap.add_argument("--sample", choices=("triples", "later"), default="triples",
                    help="warm-start: the run's warm-started solves, or the later-scenario solves "
                         "of designs that flew the first (default: triples)")  # fmt: skip
    ap.add_argument("--strategies",
                    help="warm-start: comma-separated, of " + ", ".join(STRATEGIES)
                         + " (default: dual,primal,own,cold; --sample later: "
                         "own,own_primal,cold)")  # fmt: skip
    ap.add_argument("--coarse", type=int, nargs="+", default=[30, 45],
                    help="mesh-refinement: coarse knot counts (default: 30 45)")  # fmt: skip
    ap.add_argument("--fine-ipopt", default="{}",
                    help="mesh-refinement: JSON, Ipopt options of the full solve after a coarse "
                         "one (default: {})")  # fmt: skip
    ap.add_argument(
        "--designs",
        type=int,
        default=40,
        help="stall: designs of each outcome on the first scenario (default: 40)",
    )
    ap.add_argument("--rules", nargs="+", default=RULES,
                    help="stall: pr:K:X stops at iteration K when inf_pr > X; flat:W:F stops "
                         "when inf_pr has not fallen by a factor F over the last W iterations "
                         f"(default: {' '.join(RULES)})")  # fmt: skip
    ap.add_argument("--save", type=Path, help="stall: write the iteration logs to this JSON file")
    ap.add_argument("--load", type=Path, help="stall: read logs saved by --save, no solves")
    # intermixed: option sets may follow options (SOURCE --pairs 80 '{}' '{...}')
    args = ap.parse_intermixed_args(argv)
    if args.option_sets and args.mode != "options":
        ap.error(f"option sets are for --mode options, not --mode {args.mode}")
    if args.pairs < 1 or args.triples < 1 or args.designs < 1 or args.workers < 1:
        ap.error("--pairs, --triples, --designs and --workers must be at least 1")
    return MODES[args.mode](args)


if __name__ == "__main__":
    sys.exit(main())
