"""Benchmark of the co-design search. Five parts, each printing medians:

  throughput  a short real search (2 local workers): trajectory optimisations (TOs) and design
              evaluations per hour, median TO wall time, and at that rate the projected time of
              a 100 x 100 search over 5 scenarios (the paper evaluated ~6400 designs = 32000 TOs)
  warm        warm start from a parent's trajectory vs a cold start, on (parent, mutated child)
              pairs with the same joint count: median solve time, iterations, success
  dask        parallel efficiency of 2 Dask LocalCluster workers vs 1 on the same batch of TOs
  overhead    the search machinery alone (closed-form surrogate evaluator): seconds per generation
  preset      a preset itself (paper-fast by default; docs/presets.md) for a few generations,
              and the projected time of the whole run (not in "all": an hour or more)

    PYTHONPATH=python python bench/bench_codesign.py                       # all, a few minutes
    PYTHONPATH=python python bench/bench_codesign.py --part warm --pairs 6
    PYTHONPATH=python python bench/bench_codesign.py --part throughput \\
        --scenario slalom:v=10,pitch=0
    PYTHONPATH=python python bench/bench_codesign.py --part preset --preset-generations 3 \\
        --set screening=first

The default scenario is one of the five co-design slaloms and the solver options bound a TO as
the quick and paper-fast presets do (200 iterations, 60 s CPU time per attempt; one attempt with
--no-retry), so the projection is for such a search; a design that cannot fly the slalom costs
up to those limits (or two attempts). Pass --scenario validation:... for a short mission. The
machine is shared: the load average is printed with the figures.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import os
import random
import statistics
import tempfile
import time
from pathlib import Path

from morphdrone.codesign import (
    Candidate,
    CodesignError,
    DesignSpace,
    RunConfig,
    evaluate,
    load_preset,
    run_codesign,
)
from morphdrone.design import load_example
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve
from morphdrone.store import ResultStore
from morphdrone.sweep import Task, run_sweep

PAPER_TOS = 32000  # paper VI.A: ~6400 designs x 5 scenarios per run
SPACE: dict = {}  # the paper's design space (random designs, as early in a search)


class HelpFormatter(argparse.RawTextHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The docstring as written, and every option's default."""


def med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def config(args: argparse.Namespace, **over) -> RunConfig:
    data = {
        "name": "bench",
        "population": args.population,
        "generations": args.generations,
        "seed": args.seed,
        "scenarios": [args.scenario],
        "solver": {
            "max_cpu_time": args.max_cpu_time,
            "max_iterations": args.max_iterations,
            "retry": not args.no_retry,
        },
        "design_space": SPACE,
    }
    data.update(over)
    return RunConfig.from_dict(data)


def part_throughput(args: argparse.Namespace, tmp: Path) -> None:
    cfg = config(args)
    print(f"\n[throughput] population {cfg.population} x {cfg.generations} generations, "
          f"scenario {args.scenario}, 2 local workers, warm start "
          f"{'on' if cfg.warm_start else 'off'}")  # fmt: skip
    res = run_codesign(cfg, tmp / "throughput", workers=2, progress=args.progress)
    rows = ResultStore(tmp / "throughput" / "results.sqlite").results()
    s = res.extra
    tos = s["solves"]
    hours = res.wall_time / 3600
    per_gen = [r.solved / r.wall_time * 3600 for r in res.history if r.solved]
    times = [r["solve_time"] for r in rows]
    ok = sum(r["success"] for r in rows)
    print(f"  {tos} TOs ({ok} succeeded), {s['looked_up']} looked up, {s['evaluated_designs']} "
          f"designs in {res.wall_time:.1f} s")  # fmt: skip
    print(
        f"  median TO wall time {med(times):.2f} s (per worker), "
        f"TOs per hour {tos / hours:.0f} (median over generations {med(per_gen):.0f})"
    )
    statuses = collections.Counter(r["status"] for r in rows)
    print("  statuses: " + ", ".join(f"{k} {v}" for k, v in statuses.most_common()))
    ok_t = [r["solve_time"] for r in rows if r["success"]]
    bad_t = [r["solve_time"] for r in rows if not r["success"]]
    warm = [r for r in rows if r["extra"].get("warm_started")]
    print(f"  median TO wall time: succeeded {med(ok_t):.2f} s, failed {med(bad_t):.2f} s; "
          f"{len(warm)} warm-started ({sum(r['success'] for r in warm)} succeeded)")  # fmt: skip
    n_s = 5
    print(f"  design evaluations per hour with {n_s} scenarios each: {tos / hours / n_s:.0f}")
    proj = PAPER_TOS / (tos / hours)
    print(f"  projected 100 x 100 search ({PAPER_TOS} TOs like the paper's runs) with 2 workers: "
          f"{proj:.1f} h ({proj / 24:.1f} days); quick preset (<= 840 TOs): "
          f"{840 / (tos / hours) * 60:.0f} min")  # fmt: skip


def _pairs(args: argparse.Namespace) -> list[tuple]:
    """(parent, child) designs with the same joints: the parent is a shipped example that flies
    (or one wing/psi gene away from it), the child 1-2 further wing/psi genes away (a mutation
    as the search makes them; random designs of the full space mostly fail to fly)."""
    space = DesignSpace.paper()
    bases = []
    for name in args.parents.split(","):
        try:
            bases.append(space.encode(load_example(name)))
        except CodesignError as exc:  # an example off the paper's grid
            raise SystemExit(f"--parents {name}: {exc}") from None
    rng = random.Random(args.seed)
    genes = [0, 1, 2, 3, 4, 5, 6, space.n_genes - 1]  # wing and psi: the joint count stays
    out = []
    while len(out) < args.pairs:
        parent = list(bases[len(out) % len(bases)])
        if len(out) >= len(bases):
            g = rng.choice(genes)
            parent[g] = rng.randint(0, space.upper[g])
        child = list(parent)
        for g in rng.sample(genes, rng.randint(1, 2)):
            child[g] = rng.randint(0, space.upper[g])
        if child != parent:
            out.append((space.decode(parent), space.decode(child)))
    return out


def part_warm(args: argparse.Namespace) -> None:
    scenario = load_scenario(args.scenario)
    opts = SolveOptions(
        max_cpu_time=args.max_cpu_time, max_iterations=args.max_iterations, retry=not args.no_retry
    )
    print(
        f"\n[warm] {args.pairs} (parent, mutated child) pairs, scenario {args.scenario}, "
        "one process"
    )
    cold_t, warm_t, cold_it, warm_it, cold_ok, warm_ok, d_energy = [], [], [], [], 0, 0, []
    used, flew = 0, []
    for parent, child in _pairs(args):
        p = solve(parent, scenario, opts)
        if not p.success:
            continue  # only successful trajectories are kept as warm starts by the search
        used += 1
        c = solve(child, scenario, opts)
        w = solve(child, scenario, opts, warm_start=p)
        cold_t.append(c.solve_time)
        warm_t.append(w.solve_time)
        cold_it.append(c.iterations)
        warm_it.append(w.iterations)
        cold_ok += c.success
        warm_ok += w.success
        flew.append(c.success or w.success)
        if c.success and w.success:
            d_energy.append(abs(w.energy - c.energy) / c.energy)
        print(f"  pair {used}: cold {c.solve_time:6.2f} s {c.iterations:4d} it "
              f"{'ok ' if c.success else 'FAIL'} | warm {w.solve_time:6.2f} s {w.iterations:4d} it "
              f"{'ok' if w.success else 'FAIL'}")  # fmt: skip
    if not used:
        print("  no parent solved; nothing to compare")
        return
    both = [(c, w) for c, w, ok in zip(cold_t, warm_t, flew, strict=True) if ok]
    print(
        f"  {used} pairs with a solved parent; success cold {cold_ok}/{used}, warm "
        f"{warm_ok}/{used}; median iterations {med(cold_it):.0f} cold vs {med(warm_it):.0f} warm"
    )
    if both:
        print(f"  children that flew ({len(both)}): median solve time cold "
              f"{med([c for c, _ in both]):.2f} s, warm {med([w for _, w in both]):.2f} s, "
              f"median ratio warm/cold {med([w / c for c, w in both]):.2f}; median |energy "
              f"difference| {100 * med(d_energy):.2f} %")  # fmt: skip
    fails = [(c, w) for c, w, ok in zip(cold_t, warm_t, flew, strict=True) if not ok]
    if fails:
        print(
            f"  children that failed ({len(fails)}): median cold {med([c for c, _ in fails]):.2f}"
            f" s, warm {med([w for _, w in fails]):.2f} s (warm then needs the cold solve too)"
        )


def part_dask(args: argparse.Namespace, tmp: Path) -> None:
    from distributed import LocalCluster

    cfg = config(args, warm_start=False)
    space = cfg.design_space
    scenario = load_scenario(args.scenario)
    rng = random.Random(args.seed + 1)
    designs = []
    while len(designs) < args.tasks:
        d = space.decode([rng.randint(0, up) for up in space.upper])
        if d.design_id() not in {x.design_id() for x in designs}:
            designs.append(d)
    tasks = [Task(Candidate(d), scenario, d.design_id(), scenario.scenario_id()) for d in designs]
    opts = dataclasses.replace(cfg, warm_start=False).sweep_options()
    print(
        f"\n[dask] {len(tasks)} TOs of distinct designs, scenario {args.scenario}, "
        "LocalCluster (processes, 1 thread each)"
    )
    wall = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster:  # fmt: skip
            store = ResultStore(tmp / f"dask{n}.sqlite")
            t0 = time.perf_counter()
            summary = run_sweep(tasks, evaluate, store, scheduler=cluster, progress=False,
                                options=opts)  # fmt: skip
            wall[n] = time.perf_counter() - t0
            solve_times = [r["solve_time"] for r in store.results()]
            print(f"  {n} worker(s): {wall[n]:.1f} s wall, {summary.succeeded}/{summary.total} "
                  f"succeeded, median TO {med(solve_times):.2f} s, "
                  f"sum of TOs {sum(solve_times):.1f} s")  # fmt: skip
    print(
        f"  speed-up {wall[1] / wall[2]:.2f}, parallel efficiency "
        f"{wall[1] / (2 * wall[2]):.0%} (2 cores shared with other work; load {load()})"
    )


def part_preset(args: argparse.Namespace, tmp: Path) -> None:
    """A preset itself (default paper-fast) cut to --preset-generations offspring generations, on 2
    local workers: the time of each generation and the projection of the whole run (generation 0,
    then the median later generation times the remaining generation count). Run files may
    override solver options and keys (--set key=yaml_value)."""
    import yaml

    data = {"preset": args.preset, "generations": args.preset_generations}
    for item in args.set or []:
        key, _, value = item.partition("=")
        data[key] = yaml.safe_load(value)
    cfg = RunConfig.from_dict(data)
    full = load_preset(args.preset).generations
    out = Path(args.out) if args.out else tmp / "preset"
    print(f"\n[preset] {args.preset}: population {cfg.population}, {cfg.generations} of {full} "
          f"generations, {len(cfg.scenarios)} scenarios, 2 local workers; overrides "
          f"{args.set or 'none'}; run folder {out}")  # fmt: skip
    res = run_codesign(cfg, out, workers=2, progress=args.progress)
    for r in res.history:
        print(f"  gen {r.generation}: {r.wall_time:7.1f} s, {r.new_designs} new designs, "
              f"{r.solved} solves ({r.failed} failed, {getattr(r, 'prechecked', 0)} by precheck), "
              f"{r.skipped} skipped, {r.looked_up} looked up")  # fmt: skip
    later = [r.wall_time for r in res.history[1:]]
    if later:
        proj = res.history[0].wall_time + med(later) * full
        last = res.history[0].wall_time + later[-1] * full
        print(f"  projected {args.preset} preset ({full} generations): {proj / 3600:.1f} h "
              f"(generation 0 {res.history[0].wall_time:.0f} s + {full} x median later "
              f"{med(later):.0f} s), {last / 3600:.1f} h at the last generation's "
              f"{later[-1]:.0f} s (generations grow dearer while more designs fly); "
              f"load {load()}")  # fmt: skip
    s = res.extra
    print(f"  {s['solves']} solves, {s['failed_solves']} failed, front "
          f"{[(round(e, 1), round(t, 2)) for e, t, _ in res.history[-1].front][:5]}")  # fmt: skip


def part_overhead(args: argparse.Namespace, tmp: Path) -> None:
    cfg = config(args, evaluator="surrogate", population=24, generations=4)
    print("\n[overhead] surrogate evaluator, population 24 x 4 generations, 2 local workers")
    res = run_codesign(cfg, tmp / "overhead", workers=2, progress=False)
    per_gen = [r.wall_time for r in res.history]
    print(f"  median {med(per_gen):.2f} s per generation (worker start-up, store, selection); "
          f"x {load_preset('paper-fast').generations + 1} generations = "
          f"{med(per_gen) * 101 / 60:.1f} min of a 100 x 100 run")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    ap.add_argument("--part", choices=("all", "throughput", "warm", "dask", "overhead", "preset"),
                    default="all", help="all = every part but preset (hours)")  # fmt: skip
    ap.add_argument(
        "--preset",
        default="paper-fast",
        help="preset of --part preset (paper: no shortcut, many times slower)",
    )
    ap.add_argument("--preset-generations", type=int, default=2,
                    help="offspring generations of --part preset")  # fmt: skip
    ap.add_argument("--set", action="append", metavar="KEY=VALUE",
                    help="run-file override for --part preset, e.g. precheck=true or "
                         "'solver={max_iterations: 300}' (repeatable)")  # fmt: skip
    ap.add_argument("--out", help="run folder of --part preset (default: a temporary one)")
    ap.add_argument("--scenario", default="slalom:v=10,pitch=0", help="the mission of every TO")
    ap.add_argument("--population", type=int, default=4, help="of the throughput search")
    ap.add_argument("--generations", type=int, default=1, help="of the throughput search")
    ap.add_argument("--pairs", type=int, default=4, help="warm-start pairs")
    ap.add_argument(
        "--parents",
        default="twist,dihedral_sweep_twist",
        help="shipped examples the warm-start pairs start from (ones that fly)",
    )
    ap.add_argument("--tasks", type=int, default=4, help="TOs per Dask measurement")
    ap.add_argument("--max-cpu-time", type=float, default=60.0, help="per solve attempt [s]")
    ap.add_argument(
        "--max-iterations",
        type=int,
        default=200,
        help="per solve attempt (200: the quick and paper-fast presets; paper: 1000)",
    )
    ap.add_argument(
        "--no-retry",
        action="store_true",
        help="one attempt per solve (as every preset); default: the solver's retry",
    )
    ap.add_argument("--seed", type=int, default=1, help="of the searches and random designs")
    ap.add_argument("--progress", action="store_true", help="show the search's progress bars")
    args = ap.parse_args()
    print(f"bench_codesign: scenario {args.scenario}, max CPU time {args.max_cpu_time:g} s, "
          f"max iterations {args.max_iterations}, retry {not args.no_retry}, "
          f"load average {load()}")  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="bench_codesign_") as d:
        tmp = Path(d)
        if args.part in ("all", "overhead"):
            part_overhead(args, tmp)
        if args.part in ("all", "warm"):
            part_warm(args)
        if args.part in ("all", "dask"):
            part_dask(args, tmp)
        if args.part in ("all", "throughput"):
            part_throughput(args, tmp)
        if args.part == "preset":
            part_preset(args, tmp)


if __name__ == "__main__":
    main()
