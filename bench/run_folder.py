"""What the benchmarks that replay a finished co-design run share: opening its output folder,
sampling the missions it flew, solving them in a pool of processes, and reading option sets
given on the command line."""

from __future__ import annotations

import argparse
import json
import multiprocessing
import random
import sqlite3
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml


def add_run_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "run", type=Path, help="a co-design output folder (results.sqlite, run.yaml)"
    )


def open_run(run: Path) -> tuple[dict[str, Any], sqlite3.Connection]:
    """The run file (run.yaml) as a dict, and the result store opened read-only: a benchmark never
    writes to the run it replays."""
    for name in ("run.yaml", "results.sqlite"):
        if not (run / name).is_file():
            raise SystemExit(f"{run}: no {name} there; expected a co-design output folder")
    run_file = yaml.safe_load((run / "run.yaml").read_text())
    return run_file, sqlite3.connect(f"file:{run / 'results.sqlite'}?mode=ro", uri=True)


def option_set(text: str) -> tuple[dict[str, Any], dict[str, str]]:
    """A JSON object of options: keys "solve.NAME" set the SolveOptions field NAME, the others
    are Ipopt options. Returns (SolveOptions fields, Ipopt options as strings)."""
    try:
        given = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SystemExit(f"option set {text!r} is not JSON: {exc}") from None
    if not isinstance(given, dict):
        raise SystemExit(f"option set {text!r}: expected a JSON object")
    fields = {k.removeprefix("solve."): v for k, v in given.items() if k.startswith("solve.")}
    ipopt = {k: str(v) for k, v in given.items() if not k.startswith("solve.")}
    return fields, ipopt


def flown_missions(db: sqlite3.Connection, count: int, seed: int) -> list[tuple[str, str]]:
    """`count` (design YAML, scenario name) pairs the run solved, drawn at random with `seed`:
    successes and failures in the run's proportion, precheck rejections and screened-out pairs
    left out."""
    names = dict(db.execute("select scenario_id, name from scenarios"))
    designs = dict(db.execute("select design_id, yaml from designs"))
    rows = db.execute(
        "select design_id, scenario_id from results where status not like 'not flown%' and not "
        "coalesce(json_extract(extra, '$.prechecked'), 0) order by id"
    ).fetchall()  # fmt: skip
    random.Random(seed).shuffle(rows)
    return [(designs[d], names[s]) for d, s in rows[:count]]


def primal_only(trajectory: Any) -> Any:
    """The trajectory without its multipliers: a warm start from the primal alone (Ipopt's usual
    barrier start rather than a primal-dual one)."""
    import dataclasses

    import numpy as np

    empty = np.zeros(0)
    return dataclasses.replace(
        trajectory,
        constraint_multipliers=empty,
        bound_multipliers_lower=empty,
        bound_multipliers_upper=empty,
    )


def run_jobs(function: Callable[[dict], Any], jobs: list[dict], workers: int) -> list[Any]:
    """function(job) for every job in `workers` spawned processes, in order, with a counter on
    stderr."""
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        results = []
        for k, r in enumerate(pool.imap(function, jobs), 1):
            results.append(r)
            print(f"\r{k}/{len(jobs)}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return results
