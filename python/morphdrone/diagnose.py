"""Why solves of a sweep failed: each failed solve flown again with one setting relaxed at a time.

A failed trajectory optimisation says what stopped Ipopt (its status), not why the mission could
not be flown. `diagnose_failures` takes every failed solve of a run and tries the relaxations of
`RELAXATIONS` in order, each from the run's own options, until one solves:

1. MUMPS instead of our LDL^T linear solver: a numerical failure of our factorisation;
2. four times the iterations and CPU time: the solve was on its way and was stopped;
3. the angular-rate bound 1.5 times larger: the turns the mission needs are tighter than the
   bound allows at the speeds it must fly;
4. the time-step bound 1.5 times larger: the knots could not span the mission at the bound.

The first two solve the same problem, so a success proves the mission feasible and the failure
the solver's; the last two change the problem, so a success names the bound that made it
infeasible (or too hard to solve) as posed. The first that solves names the cause; a failure
that none resolves keeps its Ipopt status. A start that no solver can hold
(`Initial_State_Infeasible`, diagnosed by the solver itself) is not flown again. The relaxed
solves go into their own store, `diagnosis/results.sqlite` in the run folder, so the run's
results stay as they were and a rerun continues where it stopped; the verdicts go into
`failures.csv`.

    from morphdrone.diagnose import diagnose_failures, format_causes
    found = diagnose_failures(store, drones, scenarios, options, run_dir, workers=2)
    print(format_causes(found))
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from .store import ResultStore

DIAGNOSIS_DIR = "diagnosis"
FAILURES_CSV = "failures.csv"
INITIAL_STATE = "Initial_State_Infeasible"


@dataclass(frozen=True)
class Relaxation:
    """One setting relaxed: `change` maps the run's solve options to the relaxed ones; `cause`
    is what a success under it says about the original failure."""

    name: str
    change: Callable[[dict[str, Any]], dict[str, Any]]
    cause: str


def _scaled(options: dict[str, Any], key: str, factor: float, default: float) -> float:
    return float(options.get(key) or default) * factor


RELAXATIONS: tuple[Relaxation, ...] = (
    Relaxation(
        "linear_solver mumps",
        lambda o: {**o, "linear_solver": "mumps"},
        "linear solver: solves with MUMPS",
    ),
    Relaxation(
        "max_iterations x4",
        lambda o: {
            **o,
            "max_iterations": int(_scaled(o, "max_iterations", 4, 500)),
            "max_cpu_time": _scaled(o, "max_cpu_time", 4, 60.0),
        },
        "iteration limit: solves with four times the iterations",
    ),
    Relaxation(
        "angular_rate_limit x1.5",
        lambda o: {**o, "angular_rate_limit": _scaled(o, "angular_rate_limit", 1.5, 1.0)},
        "angular-rate bound: the turns need more than the bound at the speeds flown",
    ),
    Relaxation(
        "time_step_max x1.5",
        lambda o: {**o, "time_step_max": _scaled(o, "time_step_max", 1.5, 0.1)},
        "time-step bound: the knots cannot span the mission at the bound",
    ),
)


@dataclass
class FailureDiagnosis:
    """One failed solve and what resolved it (solved_by empty: nothing did)."""

    design: str
    design_id: str
    scenario: str
    scenario_id: str
    status: str  # the run's Ipopt status
    solver_diagnosis: str  # what the solver said, if anything
    cause: str
    solved_by: str = ""
    relaxed_energy: float | None = None
    relaxed_mission_time: float | None = None


def _failures(store: ResultStore, keys: set[tuple[str, str]], ohash: str) -> list[dict[str, Any]]:
    return [
        r
        for r in store.results()
        if r["options_hash"] == ohash
        and (r["design_id"], r["scenario_id"]) in keys
        and not r["success"]
    ]


def diagnose_failures(
    store: ResultStore,
    drones: Mapping[str, Any],
    scenarios: Mapping[str, Any],
    options: Any,
    run_dir: str | Path,
    *,
    workers: int = 2,
    scheduler: Any = None,
    progress: bool = True,
    relaxations: Sequence[Relaxation] = RELAXATIONS,
) -> list[FailureDiagnosis]:
    """Diagnose the failed solves in `store` of the designs `drones` (id -> design) over
    `scenarios` (id -> scenario) flown with `options` (a validate.ValidateOptions). Writes
    `failures.csv` into run_dir and returns one FailureDiagnosis per failure."""
    from .sweep import Task, options_hash, run_sweep
    from .validate import STORE_NAME, ValidateOptions, evaluate

    run = Path(run_dir).resolve()
    keys = {(d, s) for d in drones for s in scenarios}
    failed = _failures(store, keys, options_hash(options))
    found: dict[tuple[str, str], FailureDiagnosis] = {}
    pending: list[tuple[str, str]] = []
    for r in failed:
        key = (r["design_id"], r["scenario_id"])
        status = str(r.get("status") or "")
        extra = r.get("extra") or {}
        f = FailureDiagnosis(
            design=drones[key[0]].name, design_id=key[0],
            scenario=r.get("scenario_name") or getattr(scenarios[key[1]], "name", key[1]),
            scenario_id=key[1], status=status,
            solver_diagnosis=str(extra.get("diagnosis") or extra.get("error") or ""), cause="",
        )  # fmt: skip
        found[key] = f
        if status.startswith(INITIAL_STATE):
            f.cause = "initial state: no thrust and joint torques within the limits hold it"
        else:
            pending.append(key)
    if pending:
        diag_store = ResultStore(run / DIAGNOSIS_DIR / STORE_NAME)
        for relax in relaxations:
            if not pending:
                break
            relaxed = ValidateOptions(solve=relax.change(dict(options.solve)),
                                      task_timeout=options.task_timeout)  # fmt: skip
            relaxed.solve_options().validate()
            tasks = [Task(drones[d], scenarios[s], d, s) for d, s in pending]
            run_sweep(tasks, evaluate, diag_store, workers=workers, scheduler=scheduler,
                      progress=progress, options=relaxed)  # fmt: skip
            still = []
            for key in pending:
                res = diag_store.get(key[0], key[1], options_hash(relaxed))
                if res and res.get("success"):
                    f = found[key]
                    f.cause, f.solved_by = relax.cause, relax.name
                    f.relaxed_energy = res.get("energy")
                    f.relaxed_mission_time = res.get("mission_time")
                else:
                    still.append(key)
            pending = still
        for key in pending:
            found[key].cause = f"unresolved: {found[key].status}"
    out = sorted(found.values(), key=lambda f: (f.design, f.scenario))
    write_failures(out, run / FAILURES_CSV)
    return out


def write_failures(found: Sequence[FailureDiagnosis], path: Path) -> Path:
    fields = list(FailureDiagnosis.__dataclass_fields__)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for f in found:
            w.writerow({k: ("" if v is None else v) for k, v in asdict(f).items()})
    return path


def cause_counts(found: Sequence[FailureDiagnosis]) -> dict[str, dict[str, int]]:
    """design -> cause -> number of failures."""
    out: dict[str, dict[str, int]] = {}
    for f in found:
        per = out.setdefault(f.design, {})
        per[f.cause] = per.get(f.cause, 0) + 1
    return out


def format_causes(found: Sequence[FailureDiagnosis]) -> str:
    """A Markdown table: per design, how many failures each cause explains."""
    if not found:
        return "no failed solves"
    lines = ["| design | failures | cause |", "|---|---|---|"]
    for design, per in cause_counts(found).items():
        total = sum(per.values())
        text = "; ".join(f"{n} {c}" for c, n in sorted(per.items(), key=lambda x: -x[1]))
        lines.append(f"| {design} | {total} | {text} |")
    return "\n".join(lines)
