"""Benchmark: a co-design preset with and without refinement (the memetic search), in one run.

    PYTHONPATH=python python bench/bench_memetic.py --preset quick --refine 2 --refine-every 3

Runs the preset twice into fresh folders, first as it is and then with `refine` set (the same
seed, so both start from the same generation 0), and prints for each: the wall time, the final
front's hypervolume, the front's size and how many of its designs came from refinement (refined
themselves, or off the grid through a refined parent). Both hypervolumes are taken against one
reference point, 1.1 times the worst feasible value of either final front, so they compare. The
refinements (parent, objective before and after, steps, seconds) follow.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from morphdrone.codesign import load_preset, run_codesign
from morphdrone.codesign.front import _feasible, hypervolume


def one_run(config, out: Path, workers: int) -> tuple[dict, float]:
    t0 = time.perf_counter()
    result = run_codesign(config, out, workers=workers, progress=False)
    return result.extra, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--refine", type=int, default=2, help="designs per refinement (K)")
    ap.add_argument("--refine-every", type=int, default=3)
    ap.add_argument("--refine-steps", type=int, default=8)
    ap.add_argument("--generations", type=int, help="instead of the preset's")
    ap.add_argument("--seed", type=int, help="instead of the preset's")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, help="keep the two run folders here (default: temporary)")
    args = ap.parse_args(argv)
    if args.refine < 1:
        ap.error("--refine must be at least 1")

    plain = load_preset(args.preset)
    if args.generations is not None:
        plain = plain.replace(generations=args.generations)
    if args.seed is not None:
        plain = plain.replace(seed=args.seed)
    refine = {"designs": args.refine, "every": args.refine_every, "steps": args.refine_steps}
    memetic = type(plain).from_dict({**plain.to_dict(), "refine": refine}, where="bench")
    root = args.out or Path(tempfile.mkdtemp(prefix="bench_memetic_"))
    root.mkdir(parents=True, exist_ok=True)
    runs = {}
    for name, config in (("without refine", plain), ("with refine", memetic)):
        out = root / name.replace(" ", "-")
        if out.exists():
            sys.exit(f"error: {out} exists; give another --out")
        runs[name] = one_run(config, out, args.workers)
        print(f"{name}: {runs[name][1]:.1f} s", file=sys.stderr)

    def front(summary: dict) -> list[tuple[float, float]]:
        return [(f["energy"], f["mission_time"]) for f in summary["front"]
                if _feasible((f["energy"], f["mission_time"]), plain)]  # fmt: skip

    points = [p for s, _ in runs.values() for p in front(s)]
    ref = (max(p[0] for p in points) * 1.1, max(p[1] for p in points) * 1.1)
    load = os.getloadavg()[0]
    print(f"preset {args.preset}, {plain.generations} generations, seed {plain.seed}, "
          f"{args.workers} workers; refine {json.dumps(refine)}; "
          f"load average {load:.2f}")  # fmt: skip
    print(f"hypervolume reference: energy {ref[0]:.2f} J, time {ref[1]:.3f} s\n")
    print("| run | wall [s] | hypervolume [J s] | front | from refinement | off the grid |")
    print("|---|---|---|---|---|---|")
    base_hv, base_wall = None, None
    for name, (summary, wall) in runs.items():
        hv = hypervolume(front(summary), ref)
        base_hv, base_wall = (hv, wall) if base_hv is None else (base_hv, base_wall)
        print(f"| {name} | {wall:.1f} | {hv:.2f} ({hv / base_hv:.3f}) | "
              f"{len(summary['front'])} | {summary['front_refined']} | "
              f"{summary['front_off_grid']} |")  # fmt: skip
    summary, wall = runs["with refine"]
    print(f"\ntime ratio {wall / base_wall:.2f}; refinements took {summary['refine_time']:.1f} s")
    print("\n| parent | refined | objective before -> after | steps | stop | wall [s] |")
    print("|---|---|---|---|---|---|")
    for r in summary["refinements"]:
        if "error" in r:
            print(f"| {r['parent']} | not refined: {r['error']} | | | | |")
            continue
        a, b = r["objective"]
        print(f"| {r['parent']} | {r['refined']} | {a:.2f} -> {b:.2f} ({100 * (b / a - 1):+.2f} %)"
              f" | {r['steps']} | {r['stop_reason']} | {r['wall_time']:.1f} |")  # fmt: skip
    print(f"\nrun folders: {root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
