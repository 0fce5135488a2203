"""Benchmark: the slalom of bench_slalom.py, this source tree against another checkout (an older
commit, built), in one run: the trees take turns, one bench_slalom.py round each, so that a drift
of the machine's speed touches both alike.

    git worktree add ../base COMMIT     # then build it as this tree is built
    PYTHONPATH=python python bench/bench_trees.py ../base --rounds 5 --designs opt1 opt2 opt3 opt4

Each tree runs its own bench/bench_slalom.py with its own python/ first on the path (so with its
own compiled core). Prints per design the median wall time and iterations of each tree over the
rounds and the ratio of this tree's median to the other's (below 1: this tree is faster).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]


def one_round(tree: Path, designs: list[str], aero: str) -> dict[str, tuple[float, float, str]]:
    """design -> (wall [s], iterations, status) of one bench_slalom.py solve per design."""
    env = {**os.environ, "PYTHONPATH": str(tree / "python")}
    cmd = [sys.executable, str(tree / "bench" / "bench_slalom.py"), "--repeats", "1",
           "--aero", aero, "--designs", *designs]  # fmt: skip
    out = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"error: bench_slalom.py in {tree} failed:\n{out.stderr[-2000:]}")
    rows = {}
    for line in out.stdout.splitlines():
        cells = [c.strip() for c in line.split("|")]
        # design | joints/wing | aero | linear solver | success | status | iterations | wall ...
        if len(cells) >= 8 and cells[0] in designs and cells[2] == aero:
            rows[cells[0]] = (float(cells[7]), float(cells[6]), cells[5])
    missing = [d for d in designs if d not in rows]
    if missing:
        sys.exit(f"error: bench_slalom.py in {tree} printed no row for {', '.join(missing)}")
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout, built (python/ has its core)")
    ap.add_argument("--rounds", type=int, default=5, help="bench_slalom.py rounds per tree")
    ap.add_argument("--designs", nargs="+", default=["opt1", "opt2", "opt3", "opt4"])
    ap.add_argument("--aero", default="ours", choices=("ours", "paper"))
    args = ap.parse_args(argv)
    other = args.other.resolve()
    if not (other / "bench" / "bench_slalom.py").is_file():
        ap.error(f"{other} is not a morphdrone checkout (no bench/bench_slalom.py)")
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    trees = {"this": HERE, "other": other}
    runs: dict[str, list[dict]] = {"this": [], "other": []}
    for r in range(args.rounds):
        order = ["other", "this"] if r % 2 == 0 else ["this", "other"]
        for name in order:
            runs[name].append(one_round(trees[name], args.designs, args.aero))
        print(f"round {r + 1} of {args.rounds} done", file=sys.stderr)
    print(f"slalom, aero {args.aero}, {args.rounds} rounds in turns; this tree {HERE}, the "
          f"other {other}")  # fmt: skip
    print("design | this: wall [s], iterations | other: wall [s], iterations | this / other")
    print("---|---|---|---")
    for d in args.designs:
        med = {}
        for name in trees:
            walls = [run[d][0] for run in runs[name]]
            its = [run[d][1] for run in runs[name]]
            med[name] = (statistics.median(walls), statistics.median(its))
        statuses = {run[d][2] for name in trees for run in runs[name]}
        note = "" if statuses == {"Solve_Succeeded"} else f" ({', '.join(sorted(statuses))})"
        print(f"{d} | {med['this'][0]:.3f}, {med['this'][1]:g} | {med['other'][0]:.3f}, "
              f"{med['other'][1]:g} | {med['this'][0] / med['other'][0]:.3f}{note}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
