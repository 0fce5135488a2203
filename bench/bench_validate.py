"""Benchmark: validation solves per minute through the real sweep path (run_validation: worker
processes, the result store, trajectory files), over a random sample of the 972 scenarios.

    PYTHONPATH=python python bench/bench_validate.py --n 24 --workers 2
    PYTHONPATH=python python bench/bench_validate.py --design sweep_twist --n 6 --json
    PYTHONPATH=python python bench/bench_validate.py --n 120 --seed 1 --task-timeout 0 \
        --solver both --rounds 2

`--solver both` runs the same sample with a persistent solver per worker (ValidateOptions.
persistent_solver) and with one built per solve, in turns (rebuild, persistent, then persistent,
rebuild, ...), each turn from an empty store, and reports both arms' solves per minute (median over
the rounds) and their ratio. The persistent solver lives in the worker processes, so it needs
`--task-timeout 0` (a task timeout runs each solve in its own child process).

The default design is opt1 of the published work (../shared/reference/designs/opt1.urdf + .toml).
Every run starts from an empty store (a temporary folder unless --out), so every task is solved.
Figures go to stdout; the progress bar to stderr. `--deadline S` (or Ctrl-C, or SIGTERM) stops the
sweep and reports what finished, naming the tasks still running: one hung solve must not hide the
figures of all the others.
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OPT1 = REPO.parent / "shared" / "reference" / "designs" / "opt1.urdf"


def _design(text: str | None):
    from morphdrone.cli import _load_design

    if text is None:
        if not OPT1.is_file():
            sys.exit(f"error: {OPT1} not found; pass --design (a YAML, URDF or shipped example)")
        text = str(OPT1)
    return _load_design(text)


def _median(v: list[float]) -> float:
    return statistics.median(v) if v else float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", help="design (default: the reference opt1 URDF)")
    ap.add_argument("--n", type=int, default=24, help="scenarios sampled from the 972")
    ap.add_argument("--seed", type=int, default=0, help="sampling seed")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", help="Dask scheduler address instead of local processes")
    ap.add_argument("--max-cpu-time", type=float, default=60.0, help="seconds per attempt")
    ap.add_argument("--out", help="run folder (default: a temporary one, deleted)")
    ap.add_argument(
        "--task-timeout",
        type=float,
        default=300.0,
        help="wall seconds before a solve is killed (stored as failed), 0: none",
    )
    ap.add_argument("--deadline", type=float, help="stop after this many seconds, report partial")
    ap.add_argument("--time-step-max", type=float, default=0.1,
                    help="upper bound of the time steps [s] (default: the paper's)")  # fmt: skip
    ap.add_argument("--linear-solver", default="auto",
                    help="auto (ours when built), ldl or mumps")  # fmt: skip
    ap.add_argument("--solver", choices=("rebuild", "persistent", "both"), default="rebuild",
                    help="a solver built per solve, one kept per worker and structure, or both "
                    "arms in turns (default: rebuild)")  # fmt: skip
    ap.add_argument("--rounds", type=int, default=1, help="with --solver both: turns per arm")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    if args.solver == "both" and (args.out or args.deadline):
        ap.error("--solver both runs each arm from its own empty temporary store: no --out or "
                 "--deadline")  # fmt: skip

    from morphdrone.scenarios import load_scenario, validation_sweep

    design = _design(args.design)
    names = random.Random(args.seed).sample(validation_sweep("paper"), args.n)
    scenarios = [load_scenario(n) for n in names]

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # run_sweep stops at once, kills its workers, keeps the store

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGALRM, stop)
    if args.deadline:
        signal.setitimer(signal.ITIMER_REAL, args.deadline)
    solve = {"max_cpu_time": args.max_cpu_time, "time_step_max": args.time_step_max,
             "linear_solver": args.linear_solver}  # fmt: skip
    if args.solver != "both":
        figures = _run(args, design, names, scenarios, solve, args.solver == "persistent")
        return _print(args, figures)
    if args.task_timeout:
        sys.exit(
            "error: --solver both needs --task-timeout 0: with a task timeout each solve "
            "runs in its own child process, which starts without a persistent solver"
        )
    arms: dict[str, list[dict]] = {"rebuild": [], "persistent": []}
    for r in range(args.rounds):
        order = ["rebuild", "persistent"] if r % 2 == 0 else ["persistent", "rebuild"]
        for arm in order:
            figures = _run(args, design, names, scenarios, solve, arm == "persistent")
            rate = figures["success_rate"] or 0.0
            print(f"round {r + 1} {arm}: {figures['solves_per_minute']} solves/min, solved "
                  f"{rate:.1%} of {figures['solved']}", file=sys.stderr)  # fmt: skip
            arms[arm].append(figures)
    summary: dict = {"design": design.name, "scenarios": args.n, "seed": args.seed,
                     "workers": args.workers, "rounds": args.rounds,
                     "time_step_max": args.time_step_max}  # fmt: skip
    for arm, runs in arms.items():
        summary[arm] = {
            "solves_per_minute_median": _median([f["solves_per_minute"] or 0.0 for f in runs]),
            "solves_per_minute": [f["solves_per_minute"] for f in runs],
            "success_rate": [f["success_rate"] for f in runs],
            "mumps_fallback_solves": [f["mumps_fallback_solves"] for f in runs],
            "solved": [f["solved"] for f in runs],
            "median_iterations": [f["median_iterations"] for f in runs],
            "median_solve_time_s": [f["median_solve_time_s"] for f in runs],
            "unfinished": sum(len(f["unfinished"]) for f in runs),
        }
    base = summary["rebuild"]["solves_per_minute_median"]
    summary["persistent_over_rebuild"] = (
        summary["persistent"]["solves_per_minute_median"] / base if base else None
    )
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"design {design.name}, {args.n} validation scenarios (seed {args.seed}, "
          f"time steps <= {args.time_step_max} s), local processes x{args.workers}, "
          f"{args.rounds} rounds")  # fmt: skip
    for arm in arms:
        a = summary[arm]
        rates = ", ".join(f"{x:.1%}" for x in a["success_rate"] if x is not None)
        pairs = zip(a["mumps_fallback_solves"], a["solved"], strict=True)
        fallbacks = ", ".join(f"{m}/{n}" for m, n in pairs)
        print(f"  {arm:10s} {a['solves_per_minute_median']:7.2f} solves/min (median of "
              f"{a['solves_per_minute']}), solved {rates}, MUMPS fallback in {fallbacks} "
              "solves")  # fmt: skip
    print(f"  persistent / rebuild  {summary['persistent_over_rebuild']:.3f}")
    return 0


def _run(args: argparse.Namespace, design, names: list[str], scenarios: list, solve: dict,
         persistent: bool) -> dict:  # fmt: skip
    """One sweep of the sample from an empty store: its figures."""
    from morphdrone import validate as v

    unfinished: list[str] = []
    with tempfile.TemporaryDirectory(prefix="bench-validate-") as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        if (out / v.STORE_NAME).exists():
            print(f"warning: {out} already has results: those are counted but not timed",
                  file=sys.stderr)  # fmt: skip
        t0 = time.perf_counter()
        try:
            _, store, options = v.run_validation(
                [design], scenarios, out, workers=args.workers, scheduler=args.scheduler,
                solve=solve, task_timeout=args.task_timeout or None,
                persistent_solver=persistent,
            )  # fmt: skip
        except KeyboardInterrupt:
            from morphdrone.store import ResultStore

            store = ResultStore(out / v.STORE_NAME)
            options = v.ValidateOptions(solve=solve,
                                        task_timeout=args.task_timeout or None)  # fmt: skip
        signal.setitimer(signal.ITIMER_REAL, 0)
        wall = time.perf_counter() - t0
        ohash = v.options_hash(options)
        rows = [r for r in store.results() if r["options_hash"] == ohash]
        done = {r["scenario_name"] for r in rows}
        unfinished = [n for n in names if n not in done]
        (ds,) = v.summarize(store, ohash) or [v.DesignSummary("", design.name, 0, 0, [], [], [])]
    ok = [r for r in rows if r["success"]]
    figures = {
        "design": design.name,
        "scenarios": args.n,
        "seed": args.seed,
        "backend": args.scheduler or f"local processes x{args.workers}",
        "solver": "persistent" if persistent else "rebuild",
        "solved": len(rows),
        "unfinished": unfinished,
        "wall_time_s": round(wall, 2),
        "solves_per_minute": round(60 * len(rows) / wall, 2) if rows else None,
        "success_rate": len(ok) / len(rows) if rows else None,
        "median_solve_time_s": _median([r["solve_time"] for r in rows if r["solve_time"]]),
        "median_solve_time_success_s": _median([r["solve_time"] for r in ok]),
        "median_iterations": _median([r["iterations"] for r in rows if r["iterations"]]),
        "median_energy_per_d_J_per_m": _median(ds.energy_per_d),
        "median_time_per_d_s_per_m": _median(ds.time_per_d),
        # solves where at least one attempt was rerun with MUMPS after our LDL^T failed on it
        "mumps_fallback_solves": sum(bool(r["extra"].get("mumps_fallbacks")) for r in rows),
        "statuses": dict(Counter(str(r["status"]) for r in rows).most_common()),
        "failed_with_time_steps_at_bound": sum(
            "time steps at their upper bound" in str(r["extra"].get("diagnosis", ""))
            for r in rows
            if not r["success"]
        ),
    }
    return figures


def _print(args: argparse.Namespace, figures: dict) -> int:
    n, wall, unfinished = figures["solved"], figures["wall_time_s"], figures["unfinished"]
    if args.json:  # NaN is not JSON: null
        clean = {k: (None if isinstance(x, float) and x != x else x) for k, x in figures.items()}
        print(json.dumps(clean, indent=2))
        return 0
    print(f"design {figures['design']}, {args.n} validation scenarios (seed {args.seed}, "
          f"time steps <= {args.time_step_max} s), "
          f"{figures['backend']}, solver {figures['solver']}")  # fmt: skip
    print(f"  wall time            {wall:8.1f} s for {n} solves")
    if unfinished:
        print(f"  UNFINISHED           {len(unfinished)} (stopped): {', '.join(unfinished)}")
    print(f"  solves per minute    {figures['solves_per_minute']}")
    rate = figures["success_rate"] if n else float("nan")
    ok = round(rate * n) if n else 0
    print(f"  success rate         {ok}/{n} = {rate:.1%} (of the finished)")
    print(f"  median solve time    {figures['median_solve_time_s']:8.2f} s (all), "
          f"{figures['median_solve_time_success_s']:.2f} s (successes)")  # fmt: skip
    print(f"  median iterations    {figures['median_iterations']:8.0f}")
    print(f"  median energy / d    {figures['median_energy_per_d_J_per_m']:8.3f} J/m (successes)")
    print(f"  median time / d      {figures['median_time_per_d_s_per_m']:8.4f} s/m (successes)")
    print(f"  MUMPS fallback       {figures['mumps_fallback_solves']} of {n} solves")
    print(
        "  statuses             " + ", ".join(f"{k}: {n}" for k, n in figures["statuses"].items())
    )
    print(f"  failed, time steps at their bound ({args.time_step_max} s): "
          f"{figures['failed_with_time_steps_at_bound']}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
