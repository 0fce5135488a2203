"""How early a failing trajectory optimisation can be told from one that will succeed.

Samples designs a co-design run flew through its first (screening) scenario, half that succeeded
and half that failed there (the level-flight precheck's rejections left out), solves each again
cold with the run's solver options and Ipopt's iteration log (print_level 5, in a subprocess so
its output can be read), and prints, for a few candidate stopping rules, how many failures each
would have stopped early, the iterations that saves, and how many successes it would have cut
short (those must stay at zero).

    PYTHONPATH=python python bench/bench_stall.py /work/runs/paper_preset10 --designs 40
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import yaml
from run_folder import add_run_argument, open_run

LINE = re.compile(r"^\s*(\d+)(r?)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)")
RESULT = re.compile(r"RESULT ([01]) (\d+) (.*)$")

CHILD = """
import sys, yaml
from morphdrone.design import Design
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve
job = yaml.safe_load(sys.stdin.read())
opts = SolveOptions(**{**job["solver"], "print_level": 5})
t = solve(Design.from_dict(yaml.safe_load(job["design"])), load_scenario(job["scenario"]), opts)
print("RESULT", int(t.success), t.iterations, t.status_text, flush=True)
"""


def trace(job: dict) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", CHILD], input=yaml.safe_dump(job), capture_output=True, text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"}, check=False,
    )  # fmt: skip
    log = []  # per iteration: (restoration, inf_pr, inf_du, lg_mu)
    result = None
    for line in out.stdout.splitlines():
        found = RESULT.search(line)  # Ipopt's C buffer may end the line before ours
        if found:
            result = (found.group(1) == "1", int(found.group(2)), found.group(3))
            continue
        m = LINE.match(line)
        if m and m.group(1).isdigit():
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("--designs", type=int, default=40, help="how many of each: flew, failed")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--save", type=Path, help="write the traces to this JSON file")
    ap.add_argument("--load", type=Path, help="read traces saved by --save instead of solving")
    ap.add_argument(
        "--rules", nargs="*",
        default=["pr:50:1", "pr:80:1", "pr:100:0.1", "pr:100:1", "flat:60:10", "flat:80:10"],
        help="pr:K:X stops at iteration K when inf_pr > X; flat:W:F stops when inf_pr has not "
        "fallen by a factor F over the last W iterations",
    )  # fmt: skip
    args = ap.parse_args()
    if args.load:
        traces = json.loads(args.load.read_text())
    else:
        run_file, db = open_run(args.run)
        first = run_file["scenarios"][0]
        (sid,) = db.execute("select scenario_id from scenarios where name = ?", (first,)).fetchone()
        designs = dict(db.execute("select design_id, yaml from designs"))
        rows = db.execute(
            "select design_id, success from results where scenario_id = ? and not "
            "coalesce(json_extract(extra, '$.prechecked'), 0)", (sid,)
        ).fetchall()  # fmt: skip
        rng = random.Random(args.seed)
        rng.shuffle(rows)
        picked = [r for r in rows if r[1]][: args.designs] + [r for r in rows if not r[1]][
            : args.designs
        ]
        jobs = [{"design_id": d, "design": designs[d], "scenario": first,
                 "solver": run_file.get("solver", {})} for d, _ in picked]  # fmt: skip
        print(f"{len(jobs)} designs on {first}, {args.workers} processes", file=sys.stderr)
        with multiprocessing.Pool(args.workers) as pool:
            traces = pool.map(trace, jobs)
        if args.save:
            args.save.write_text(json.dumps(traces))
    traces = [t for t in traces if t["result"] and t["log"]]
    ok = [t for t in traces if t["result"][0]]
    bad = [t for t in traces if not t["result"][0]]
    total_bad = sum(len(t["log"]) for t in bad)
    print(f"{len(ok)} succeeded (iterations max {max((len(t['log']) for t in ok), default=0)}), "
          f"{len(bad)} failed ({total_bad} iterations in all)")  # fmt: skip
    for rule in args.rules:
        cut_ok = [t for t in ok if rule_stop(t["log"], rule) is not None]
        stops = [(rule_stop(t["log"], rule), len(t["log"])) for t in bad]
        saved = sum(n - k for k, n in stops if k is not None)
        share = 100 * saved / max(1, total_bad)
        print(f"  {rule:12s} stops {sum(k is not None for k, _ in stops):3d}/{len(bad)} failures, "
              f"saves {saved} of their {total_bad} iterations ({share:.0f} %); cuts "
              f"{len(cut_ok)} successes short")  # fmt: skip
    if ok:
        worst = max(ok, key=lambda t: max(x[1] for x in t["log"][min(50, len(t["log"]) - 1) :]))
        late = [f"{worst['log'][k][1]:.1e}" for k in (50, 80, 100) if k < len(worst["log"])]
        print("  slowest success to feasibility: inf_pr at iterations 50/80/100:", late)


if __name__ == "__main__":
    main()
