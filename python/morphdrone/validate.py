"""Validation sweeps: fly designs across many scenarios (paper VI.B, Fig. 8) into a result store.

    from morphdrone.validate import ValidateOptions, run_validation, summarize, format_table
    summary = run_validation(designs, scenarios, "results/validate", workers=2)
    rows = summarize(ResultStore("results/validate/results.sqlite"))
    print(format_table(rows))

A run folder holds `results.sqlite` (morphdrone.store.ResultStore: one row per design x scenario,
committed as it arrives), `trajectories/<design_id>/<scenario_id>.npz` and the box-plot figure
`validation_boxes.png`. Rerunning into the same folder computes only what is missing.

Energy and time are normalised by the scenario's length d (paper Fig. 9): the `d` of a built-in
name (validation, slalom), else the straight-line distance from the start to the last checkpoint.
Statistics are over the successful solves of each design.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import statistics
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .store import ResultStore
from .sweep import SweepSummary, Task, options_hash, run_sweep

STORE_NAME = "results.sqlite"
BOXES_NAME = "validation_boxes.png"
TRAJECTORY_DIR = "trajectories"


@dataclass
class ValidateOptions:
    """What each validation task needs besides its design and scenario.

    solve: keyword arguments of morphdrone.solver.SolveOptions. run_dir: where trajectories are
    written (absolute; with Dask it must be a folder every worker can write, e.g. a shared file
    system), None to keep none. task_timeout: wall-clock seconds after which a solve is killed and
    stored as failed (status "timeout ..."); it runs in a child process then, because a solve in
    the compiled core cannot be interrupted otherwise (Ipopt's max_cpu_time does not always stop
    it, e.g. in its restoration phase). Not applied inside Dask workers (no children there).
    `solve` and `task_timeout` key the results in the store; `run_dir` does not, so a run folder
    can be moved or trajectories switched off freely.

    persistent_solver: each worker process keeps one morphdrone.Solver per (design, solve
    options, scenario structure) and re-solves it with each scenario's numbers from the initial
    guess, so the result is the one a fresh solve gives (the same iterations and point; it does
    not key the store). It pays only where the solve runs in the worker itself: without
    task_timeout, or inside Dask workers; with a timeout each solve runs in its own child
    process, which starts with no solver.
    """

    solve: dict[str, Any] = field(default_factory=dict)
    run_dir: str | None = None
    task_timeout: float | None = None
    persistent_solver: bool = False

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"solve": dict(sorted(self.solve.items()))}
        if self.task_timeout is not None:  # absent when unset: older stores keep their keys
            d["task_timeout"] = float(self.task_timeout)
        return d

    def solve_options(self) -> Any:
        from .solver import SolveOptions

        return SolveOptions(**self.solve)


def trajectory_relpath(design_id: str, scenario_id: str) -> str:
    return f"{TRAJECTORY_DIR}/{design_id}/{scenario_id}.npz"


def evaluate(design: Any, scenario: Any, options: ValidateOptions | None) -> dict[str, Any]:
    """Solve one task (the `evaluate` of run_sweep); a solver failure is a result, not an error.
    With options.task_timeout the solve runs in a child process that is killed at the deadline."""
    options = options or ValidateOptions()
    if not options.task_timeout or _in_dask_worker():
        # Dask workers are daemonic processes (no children): there the guard is Dask's business.
        return _evaluate_here(design, scenario, options)
    return _evaluate_with_timeout(design, scenario, options, float(options.task_timeout))


_CHILD_CONTEXT: Any = None


def _in_dask_worker() -> bool:
    if multiprocessing.current_process().daemon:
        return True
    try:
        from distributed import get_worker
    except ImportError:
        return False
    try:
        get_worker()
    except ValueError:
        return False
    return True


def _child_context() -> Any:
    # forkserver with the solver preloaded: each child forks from a process that already holds
    # the compiled core, so the guard costs milliseconds per task, and never forks our threads.
    global _CHILD_CONTEXT
    if _CHILD_CONTEXT is None:
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        if ctx.get_start_method() == "forkserver":
            ctx.set_forkserver_preload(["morphdrone.validate", "morphdrone.solver"])
        _CHILD_CONTEXT = ctx
    return _CHILD_CONTEXT


def _child(conn: Any, design: Any, scenario: Any, options: ValidateOptions) -> None:
    try:
        conn.send(("ok", _evaluate_here(design, scenario, options)))
    except BaseException as e:  # sent back and raised in the parent: stored as an error result
        conn.send(("error", f"{type(e).__name__}: {e}"))
    finally:
        conn.close()


def _evaluate_with_timeout(design: Any, scenario: Any, options: ValidateOptions,
                           timeout: float) -> dict[str, Any]:  # fmt: skip
    ctx = _child_context()
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, design, scenario, options), daemon=True)
    proc.start()
    send.close()  # ours: EOF on recv when the child dies
    try:
        if not recv.poll(timeout):
            proc.kill()
            return {"success": False, "status": f"timeout: no result after {timeout:g} s (wall)",
                    "solve_time": timeout, "design_name": design.name,
                    "scenario_name": scenario.name, "timeout": True}  # fmt: skip
        try:
            kind, payload = recv.recv()
        except EOFError:
            proc.join(5)
            raise RuntimeError(f"solver process died (exit code {proc.exitcode})") from None
        if kind != "ok":
            raise RuntimeError(payload)
        return payload
    finally:
        recv.close()
        proc.join(5)
        if proc.is_alive():
            proc.kill()
            proc.join()


# This process's persistent solvers (ValidateOptions.persistent_solver), the most recent last.
_SOLVERS: dict[tuple[Any, ...], Any] = {}
_MAX_SOLVERS = 16  # a sweep of the paper's 972 scenarios has 6 structures per design


def _solve(design: Any, scenario: Any, options: ValidateOptions) -> Any:
    from .solver import Solver, solve, structure_key

    if not options.persistent_solver:
        return solve(design, scenario, options.solve_options())
    key = (design.design_id(), options_hash(options.to_dict()), structure_key(scenario))
    solver = _SOLVERS.pop(key, None)
    if solver is None:
        solver = Solver(design, scenario, options.solve_options())
    else:
        solver.set_scenario(scenario)
    _SOLVERS[key] = solver
    while len(_SOLVERS) > _MAX_SOLVERS:
        del _SOLVERS[next(iter(_SOLVERS))]
    return solver.solve("guess")


def _evaluate_here(design: Any, scenario: Any, options: ValidateOptions) -> dict[str, Any]:
    traj = _solve(design, scenario, options)
    res: dict[str, Any] = {
        "success": bool(traj.success),
        "status": traj.status_text,
        "mission_time": traj.mission_time,
        "energy": traj.energy,
        "solve_time": traj.solve_time,
        "iterations": traj.iterations,
        "max_violation": traj.max_violation,
        # extra (JSON) columns
        "design_name": design.name,
        "scenario_name": scenario.name,
        "propeller_energy": traj.propeller_energy,
        "objective": traj.objective,
        "attempts": traj.attempts,
        "mumps_fallbacks": traj.mumps_fallbacks,
    }
    if traj.diagnosis:
        res["diagnosis"] = traj.diagnosis
    models = getattr(design, "aero_models", None)
    if models is not None and models.disabled():  # flown without some aerodynamics, on purpose
        res["aerodynamics_off"] = list(models.disabled())
    if options.run_dir:
        rel = trajectory_relpath(design.design_id(), scenario.scenario_id())
        path = Path(options.run_dir) / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        traj.save(path)
        res["trajectory_path"] = rel  # relative to the run folder, so the folder can move
    return res


def make_tasks(designs: Sequence[Any], scenarios: Sequence[Any]) -> list[Task]:
    """Every design x scenario, designs outermost (so a partial run covers whole designs first)."""
    return [Task.of(d, s) for d in designs for s in scenarios]


def run_validation(
    designs: Sequence[Any],
    scenarios: Sequence[Any],
    run_dir: str | Path,
    workers: int = 2,
    scheduler: Any = None,
    solve: dict[str, Any] | None = None,
    trajectories: bool = True,
    progress: bool = True,
    task_timeout: float | None = None,
    persistent_solver: bool = False,
) -> tuple[SweepSummary, ResultStore, ValidateOptions]:
    """Run (or resume) the sweep into run_dir/results.sqlite; returns the sweep summary, the store
    and the options (whose hash keys this run's results). persistent_solver: see
    ValidateOptions."""
    run = Path(run_dir).resolve()
    options = ValidateOptions(solve=dict(solve or {}), run_dir=str(run) if trajectories else None,
                              task_timeout=task_timeout,
                              persistent_solver=persistent_solver)  # fmt: skip
    options.solve_options().validate()  # a bad option: one clear error before anything is written
    run.mkdir(parents=True, exist_ok=True)
    store = ResultStore(run / STORE_NAME)
    tasks = make_tasks(designs, scenarios)
    # Which designs/scenarios/options this folder is about: the report reads it back.
    store.set_meta("validate", {
        "designs": [{"id": t.design_id(), "name": t.name} for t in designs],
        "scenarios": len(scenarios),
        "options": options.to_dict(),
        "options_hash": options_hash(options),
    })  # fmt: skip
    summary = run_sweep(tasks, evaluate, store, workers=workers, scheduler=scheduler,
                        progress=progress, options=options)  # fmt: skip
    return summary, store, options


# -- summaries -----------------------------------------------------------------------------------


def scenario_length(name: str | None, yaml_text: str | None = None) -> float:
    """The length d that normalises energy and time: a built-in's `d` parameter, else the
    distance from the start to the last checkpoint's position target (NaN when unknown)."""
    from .scenarios import Scenario, parse_name

    if name:
        try:
            _, params = parse_name(name)
            if "d" in params:
                return float(params["d"])
        except ValueError:
            pass
    if yaml_text:
        s = Scenario.from_yaml(yaml_text)
        targets = [c.position for c in s.checkpoints if c.position is not None]
        if targets:
            diff = [a - b for a, b in zip(targets[-1].value, s.initial.position, strict=True)]
            return math.sqrt(sum(x * x for x in diff))
    return math.nan


@dataclass
class DesignSummary:
    design_id: str
    name: str
    tasks: int
    succeeded: int
    energy_per_d: list[float]  # of the successful solves [J/m]
    time_per_d: list[float]  # [s/m]
    solve_times: list[float]  # every solve [s]

    @property
    def success_rate(self) -> float:
        return self.succeeded / self.tasks if self.tasks else math.nan

    def stats(self) -> dict[str, float]:
        def mean(v: list[float]) -> float:
            return statistics.fmean(v) if v else math.nan

        def median(v: list[float]) -> float:
            return statistics.median(v) if v else math.nan

        return {
            "success_rate": self.success_rate,
            "energy_per_d_mean": mean(self.energy_per_d),
            "energy_per_d_median": median(self.energy_per_d),
            "time_per_d_mean": mean(self.time_per_d),
            "time_per_d_median": median(self.time_per_d),
            "solve_time_median": median(self.solve_times),
        }


def _design_names(store: ResultStore) -> dict[str, str]:
    import yaml

    names = {}
    for did in store.design_ids():
        text = store.design_yaml(did)
        try:
            names[did] = (yaml.safe_load(text) or {}).get("name") or did if text else did
        except yaml.YAMLError:
            names[did] = did
    return names


def summarize(
    store: ResultStore,
    options_hash_: str | None = None,
    keys: Iterable[tuple[str, str]] | None = None,
) -> list[DesignSummary]:
    """Per design: tasks, successes, energy/d and time/d of the successes. Restricted to one
    options hash (default: the last validate run's, else all rows) and to `keys` when given."""
    if options_hash_ is None:
        options_hash_ = (store.get_meta("validate") or {}).get("options_hash")
    wanted = set(keys) if keys is not None else None
    names = _design_names(store)
    lengths: dict[str, float] = {}
    out: dict[str, DesignSummary] = {}
    for r in store.results():
        if options_hash_ is not None and r["options_hash"] != options_hash_:
            continue
        if wanted is not None and (r["design_id"], r["scenario_id"]) not in wanted:
            continue
        did, sid = r["design_id"], r["scenario_id"]
        ds = out.get(did) or out.setdefault(
            did, DesignSummary(did, names.get(did, did), 0, 0, [], [], [])
        )
        ds.tasks += 1
        if r.get("solve_time") is not None:
            ds.solve_times.append(r["solve_time"])
        if not r["success"]:
            continue
        ds.succeeded += 1
        if sid not in lengths:
            lengths[sid] = scenario_length(r.get("scenario_name"), store.scenario_yaml(sid))
        d = lengths[sid]
        if r.get("energy") is not None and d > 0:
            ds.energy_per_d.append(r["energy"] / d)
        if r.get("mission_time") is not None and d > 0:
            ds.time_per_d.append(r["mission_time"] / d)
    return list(out.values())


def format_table(rows: Sequence[DesignSummary]) -> str:
    """A plain-text table, one line per design (statistics over successful solves)."""
    head = (f"{'design':<22} {'id':<16} {'ok/n':>9} {'success':>7} {'E/d mean':>9} "
            f"{'E/d med':>9} {'t/d mean':>9} {'t/d med':>9} {'solve med':>9}")  # fmt: skip
    units = f"{'':<22} {'':<16} {'':>9} {'':>7} {'[J/m]':>9} {'[J/m]':>9} {'[s/m]':>9} " \
            f"{'[s/m]':>9} {'[s]':>9}"  # fmt: skip
    lines = [head, units, "-" * len(head)]
    for r in rows:
        s = r.stats()
        lines.append(
            f"{r.name[:22]:<22} {r.design_id:<16} {f'{r.succeeded}/{r.tasks}':>9} "
            f"{s['success_rate']:>7.1%} {s['energy_per_d_mean']:>9.3f} "
            f"{s['energy_per_d_median']:>9.3f} {s['time_per_d_mean']:>9.4f} "
            f"{s['time_per_d_median']:>9.4f} {s['solve_time_median']:>9.2f}"
        )
    return "\n".join(lines)


def box_groups(rows: Sequence[DesignSummary]) -> dict[str, dict[str, Any]]:
    """The input of reports.plots.plot_validation_boxes; labels are unique design names."""
    groups: dict[str, dict[str, Any]] = {}
    for r in rows:
        label = r.name if r.name not in groups else f"{r.name} ({r.design_id[:6]})"
        groups[label] = {"energy_per_d": r.energy_per_d, "time_per_d": r.time_per_d,
                         "n": r.tasks}  # fmt: skip
    return groups


def write_boxes(rows: Sequence[DesignSummary], path: str | Path) -> Path:
    from .reports.plots import plot_validation_boxes

    return plot_validation_boxes(box_groups(rows), path)


def summary_dicts(rows: Sequence[DesignSummary]) -> list[dict[str, Any]]:
    """JSON-ready per-design statistics (without the per-solve lists)."""
    out = []
    for r in rows:
        d = {k: v for k, v in dataclasses.asdict(r).items()
             if k not in ("energy_per_d", "time_per_d", "solve_times")}  # fmt: skip
        d.update({k: (None if isinstance(v, float) and math.isnan(v) else v)
                  for k, v in r.stats().items()})  # fmt: skip
        out.append(d)
    return out


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)
