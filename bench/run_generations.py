"""Per generation of a co-design run (finished, killed or still going): wall time, solves,
failures, CPU seconds and Ipopt iterations of the TOs, new designs, and the projected time of
the whole run, then the TOs by the designs' number of joints per wing (what a generation costs
depends mostly on how many of its designs have three).

A generation's wall time runs from the previous checkpoint (`checkpoints/gen_NNNN.pkl`, written
when a generation ends) to its own; the first one's from the first stored result. Results are
assigned to generations by their `created_at` time. The projection is generation 0 plus the
remaining generations at the median of the last five; a second one adds the remaining
generations at that median to the time the run has taken so far.

A run that was stopped for a while (`kill -STOP`, to measure something else on the machine) is
told so with `--paused START/END` (ISO times, as many as needed): the pause is taken out of the
wall time of the generations and of the solves it overlapped.

    python bench/run_generations.py RUN_DIR --generations 100
    python bench/run_generations.py RUN_DIR --paused 2030-01-02T10:37:48/10:41:09
"""

from __future__ import annotations

import argparse
import datetime
import statistics

import yaml
from run_folder import add_run_argument, open_run


def parse_pause(text: str) -> tuple[float, float]:
    try:
        start, end = text.split("/")
        a = datetime.datetime.fromisoformat(start)
        if "T" in end or "-" in end:
            b = datetime.datetime.fromisoformat(end)
        else:  # the time only: the start's day
            b = datetime.datetime.combine(a.date(), datetime.time.fromisoformat(end))
    except ValueError as exc:
        raise SystemExit(f"--paused {text!r}: expected START/END in ISO form ({exc})") from None
    if b <= a:
        raise SystemExit(f"--paused {text!r}: the end is not after the start")
    return a.timestamp(), b.timestamp()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_argument(ap)
    ap.add_argument("--generations", type=int, help="project to this many (default: the run's)")
    ap.add_argument("--paused", nargs="*", default=[], metavar="START/END",
                    help="when the run was stopped (ISO; END may be a time only)")  # fmt: skip
    args = ap.parse_args()
    pauses = [parse_pause(text) for text in args.paused]

    def unpaused(a: float, b: float) -> float:
        """Length of [a, b] outside the pauses."""
        return (b - a) - sum(max(0.0, min(b, e) - max(a, s)) for s, e in pauses)

    run_file, db = open_run(args.run)
    ends = [p.stat().st_mtime for p in sorted((args.run / "checkpoints").glob("gen_*.pkl"))]
    if not ends:
        raise SystemExit(f"{args.run}: no generation has ended yet (no checkpoints/gen_*.pkl)")

    def stamp(text: str) -> float:
        return datetime.datetime.fromisoformat(text).timestamp()

    results = [(stamp(c), ok, st, t or 0.0, it or 0) for c, ok, st, t, it in db.execute(
        "select created_at, success, status, solve_time, iterations from results")]  # fmt: skip
    if pauses:  # a solve that a pause froze took that much longer on the clock
        results = [(c, ok, st, unpaused(c - t, c), it) for c, ok, st, t, it in results]
    first_seen = [stamp(c) for (c,) in db.execute(
        "select min(created_at) from results group by design_id")]  # fmt: skip
    start = min(r[0] for r in results) if results else ends[0]
    print("generation | wall [s] | solves | failed | CPU [s] | iterations | new designs")
    print("---|---|---|---|---|---|---")
    walls, begin = [], start - 1e-6
    for g, end in enumerate(ends):
        mine = [r for r in results if begin < r[0] <= end and not r[2].startswith("not flown")]
        wall = unpaused(start if g == 0 else begin, end)
        walls.append(wall)
        new = sum(begin < t <= end for t in first_seen)
        print(f"{g} | {wall:.0f} | {len(mine)} | {sum(not r[1] for r in mine)} | "
              f"{sum(r[3] for r in mine):.0f} | {sum(r[4] for r in mine)} | {new}")  # fmt: skip
        begin = end
    total = (args.generations or int(run_file.get("generations", len(ends) - 1))) + 1
    if len(walls) > 1:
        later = statistics.median(walls[1:][-5:])
        projected = walls[0] + (total - 1) * later
        print(f"\n{len(walls)} of {total} generations in {sum(walls):.0f} s; projected "
              f"{projected / 3600:.1f} h (generation 0 + {total - 1} x the median of the last "
              f"five, {later:.0f} s); {(sum(walls) + (total - len(walls)) * later) / 3600:.1f} h "
              f"counting the time taken so far")  # fmt: skip
    print_by_joints(db, unpaused if pauses else None)
    if isinstance(run_file.get("solver"), dict):
        print(
            "solver options:", yaml.safe_dump(run_file["solver"], default_flow_style=True).strip()
        )


def print_by_joints(db, unpaused=None) -> None:
    """Solves, successes, iterations per success and cost per iteration by joints per wing;
    `unpaused(start, end)` takes the run's stops out of a solve's time."""
    joints = {did: len(yaml.safe_load(text).get("joints") or [])
              for did, text in db.execute("select design_id, yaml from designs")}  # fmt: skip
    rows: dict[int, list[float]] = {}
    for did, ok, t, it, created in db.execute(
        "select design_id, success, solve_time, iterations, created_at from results "
        "where iterations > 0"
    ):
        if unpaused is not None:
            end = datetime.datetime.fromisoformat(created).timestamp()
            t = unpaused(end - t, end)
        r = rows.setdefault(joints.get(did, -1), [0, 0, 0, 0.0, 0])
        r[0] += 1
        if ok:
            r[1], r[2], r[3] = r[1] + 1, r[2] + it, r[3] + t
        else:
            r[4] += it
    print("\njoints per wing | solves | succeeded | iterations per success | ms per iteration "
          "(successes) | iterations of the failures")  # fmt: skip
    print("---|---|---|---|---|---")
    for n, (solves, ok, it, t, failed_it) in sorted(rows.items()):
        print(
            f"{n} | {solves} | {ok} | {it / max(ok, 1):.0f} | {1000 * t / max(it, 1):.1f} | "
            f"{failed_it}"
        )


if __name__ == "__main__":
    main()
