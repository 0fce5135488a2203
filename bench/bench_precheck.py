"""How often the co-design's level-flight precheck (morphdrone.trim) agrees with the trajectory
optimiser. Two parts, each printing counts:

  random  random designs of the paper's space (seeds SEED..SEED+N-1 of random.Random over the
          chromosome): the precheck over 4-25 m/s, then a TO of the nominal slalom with the default
          solver options for every design it rejects (a rejected design that flies would be a
          misjudgement) and, with --fly-accepted, for the others too
  store   the designs of a co-design run folder that were flown through its first scenario: their
          trim envelope (4-25 m/s) against whether they flew it, and how many the mission-speed
          window (codesign.evaluate.mission_speeds) would have judged without a TO

    PYTHONPATH=python python bench/bench_precheck.py random --seed 100 --n 100
    PYTHONPATH=python python bench/bench_precheck.py store RUN_DIR

Options: --seed [100], --n [100] and --fly-accepted (part random), --workers [2].
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml
from morphdrone.codesign import load_preset
from morphdrone.codesign.evaluate import mission_speeds
from morphdrone.design import design_from_dict
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve
from morphdrone.trim import flight_envelope
from run_folder import open_run

NOMINAL = "slalom:v=10,pitch=0"


class HelpFormatter(argparse.RawTextHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The docstring as written, and every option's default."""


def random_design(seed: int):
    space = load_preset("paper").design_space
    rng = random.Random(seed)
    return space.decode(space.canonical([rng.randint(0, u) for u in space.upper]))


def fly(seed: int) -> tuple[int, bool, str, float]:
    t0 = time.perf_counter()
    tr = solve(random_design(seed), NOMINAL, SolveOptions())
    return seed, bool(tr.success), tr.status_text, time.perf_counter() - t0


def part_random(args: argparse.Namespace) -> None:
    verdict, check_time = {}, []
    for seed in range(args.seed, args.seed + args.n):
        t0 = time.perf_counter()
        verdict[seed] = flight_envelope(random_design(seed), stop_at_first=True).feasible
        check_time.append(time.perf_counter() - t0)
    rejected = [s for s, ok in verdict.items() if not ok]
    print(f"{args.n} random designs: {len(rejected)} trim nowhere in 4-25 m/s; precheck median "
          f"{statistics.median(check_time):.2f} s, max {max(check_time):.2f} s")  # fmt: skip
    todo = rejected + ([s for s, ok in verdict.items() if ok] if args.fly_accepted else [])
    flew = {True: 0, False: 0}
    with ProcessPoolExecutor(args.workers) as ex:
        for seed, ok, status, wall in ex.map(fly, todo):
            flew[verdict[seed]] += ok
            print(f"  seed {seed}: precheck {'flies' if verdict[seed] else 'cannot'}, TO "
                  f"{status} in {wall:.1f} s", flush=True)  # fmt: skip
    print(f"rejected by the precheck but flew the slalom (misjudged): {flew[False]} of "
          f"{len(rejected)}")  # fmt: skip
    if args.fly_accepted:
        print(f"accepted and flew: {flew[True]} of {args.n - len(rejected)}")


def envelope(item: tuple[str, str]) -> tuple[str, list[float]]:
    design_id, text = item
    return design_id, flight_envelope(design_from_dict(yaml.safe_load(text))).speeds


def part_store(args: argparse.Namespace) -> None:
    run = Path(args.run_dir)
    run_file, db = open_run(run)
    first = run_file["scenarios"][0]
    lo, hi = mission_speeds(load_scenario(first))
    (sid,) = db.execute("select scenario_id from scenarios where name = ?", (first,)).fetchone()
    outcome = {}
    for design_id, success, extra in db.execute(
        "select design_id, success, extra from results where scenario_id = ?", (sid,)
    ):
        if not json.loads(extra or "{}").get("prechecked"):
            outcome[design_id] = bool(success)
    designs = [(d, y) for d, y in db.execute("select design_id, yaml from designs") if d in outcome]
    rows = []
    with ProcessPoolExecutor(args.workers) as ex:
        for design_id, speeds in ex.map(envelope, designs):
            rows.append((outcome[design_id], speeds))
    flew = [s for ok, s in rows if ok]
    failed = [s for ok, s in rows if not ok]

    def in_window(speeds: list[float]) -> bool:
        return any(lo <= v <= hi for v in speeds)

    print(f"{run}: {len(rows)} designs flown through {first} ({len(flew)} flew); window "
          f"{lo:g}-{hi:g} m/s")  # fmt: skip
    slowest = [min(s) for s in flew if s]
    print(f"  flew: {sum(map(in_window, flew))} trim in the window, {sum(not s for s in flew)} "
          f"nowhere; slowest trim {min(slowest, default=0):g}-"
          f"{max(slowest, default=0):g} m/s")  # fmt: skip
    print(f"  failed: {sum(not s for s in failed)} trim nowhere, "
          f"{sum(bool(s) and not in_window(s) for s in failed)} only outside the window, "
          f"{sum(map(in_window, failed))} in it")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    ap.add_argument("part", choices=("random", "store"))
    ap.add_argument("run_dir", nargs="?", help="co-design run folder (part store)")
    ap.add_argument("--seed", type=int, default=100, help="first seed of the random designs")
    ap.add_argument("--n", type=int, default=100, help="how many random designs")
    ap.add_argument("--fly-accepted", action="store_true",
                    help="part random: fly the designs the precheck accepts too")  # fmt: skip
    ap.add_argument("--workers", type=int, default=2, help="processes")
    args = ap.parse_args()
    if args.part == "store" and not args.run_dir:
        sys.exit("bench_precheck store: give the run folder")
    part_random(args) if args.part == "random" else part_store(args)


if __name__ == "__main__":
    main()
