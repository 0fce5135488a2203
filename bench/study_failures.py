"""Study: a validate run's failed solves flown again with the bounds relaxed together, with the
design's servomotors made stronger, and with both.

    PYTHONPATH=python python bench/study_failures.py RUN_DIR [--servo-factor 4] [--workers 2]

RUN_DIR is a `morphdrone validate` run folder. Each failed solve in its store (but those whose
initial state no trajectory can hold) is flown again with the run's solver options changed, in
turn, until one solves:

1. the bounds relaxed together: the angular-rate bound x2, the time-step bound x1.5, the
   angular-acceleration bound x2 and the speed bound x1.5;
2. the design's servomotors `--servo-factor` times as strong (stall torque and stall current,
   so the torque constant stays; a user catalog of those copies is written to a temporary
   folder), the bounds as the run had them;
3. both.

The table shows which step solved each: where only 2 or 3 do, the mission is feasible for such a
drone with stronger servos, and its own servos are what it lacks.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import yaml

BROAD = {"angular_rate_limit": 2.0, "angular_acceleration_limit": 20.0, "speed_limit": 37.5}


def stronger(design: Any, factor: float, folder: Path) -> Any:
    """`design` with each servomotor replaced by a copy `factor` times as strong."""
    from morphdrone.design import JointSpec

    entries = []
    for spec in design.servomotors():
        entry = dataclasses.asdict(spec)
        entry.update(name=f"{spec.name} x{factor:g}", stall_torque=spec.stall_torque * factor,
                     stall_current=spec.stall_current * factor,
                     dimensions_mm=list(spec.dimensions_mm))  # fmt: skip
        entries.append(entry)
    unique = list({e["name"]: e for e in entries}.values())
    path = folder / f"servos-{design.design_id()}.yaml"
    path.write_text(yaml.safe_dump({"servomotors": unique}))
    joints = tuple(JointSpec(j.kind, f"{j.servomotor} x{factor:g}") for j in design.joints)
    return dataclasses.replace(design, catalog=str(path), joints=joints)


def fly(job: tuple[str, str, dict[str, Any], float, str]) -> tuple[str, str, str]:
    from morphdrone.design import Design
    from morphdrone.scenarios import load_scenario
    from morphdrone.solver import SolveOptions, solve

    design_yaml, scenario, options, factor, folder = job
    design = Design.from_dict(yaml.safe_load(design_yaml))
    strong = stronger(design, factor, Path(folder))
    mission = load_scenario(scenario)
    broad = {**options, **BROAD, "time_step_max": 1.5 * options.get("time_step_max", 0.1)}
    t = solve(design, mission, SolveOptions(**broad))
    if t.success:
        return scenario, "the bounds", f"{t.objective:.1f}, {t.mission_time:.2f} s"
    t = solve(strong, mission, SolveOptions(**options))
    if t.success:
        return scenario, f"servos x{factor:g}", f"{t.objective:.1f}, {t.mission_time:.2f} s"
    t = solve(strong, mission, SolveOptions(**broad))
    if t.success:
        return (
            scenario,
            f"servos x{factor:g} and the bounds",
            f"{t.objective:.1f}, {t.mission_time:.2f} s",
        )
    return scenario, "unresolved", t.status_text


def main(argv: list[str] | None = None) -> int:
    from morphdrone.store import ResultStore

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="validate run folder")
    ap.add_argument("--servo-factor", type=float, default=4.0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    if not (args.run / "results.sqlite").is_file():
        ap.error(f"{args.run} holds no results.sqlite: not a validate run folder")
    if args.servo_factor <= 1.0:
        ap.error("--servo-factor must be > 1")
    store = ResultStore(args.run / "results.sqlite")
    meta = store.get_meta("validate")
    options = meta["options"]["solve"]
    names = {d["id"]: d["name"] for d in meta["designs"]}
    rows = [
        {"design": names.get(r["design_id"], r["design_id"]), "design_id": r["design_id"],
         "scenario": r["scenario_name"] or r["scenario_id"]}
        for r in store.results()
        if r["options_hash"] == meta["options_hash"] and not r["success"]
        and not str(r["status"]).startswith("Initial_State_Infeasible")
    ]  # fmt: skip
    if not rows:
        print("no failed solves in", args.run)
        return 0
    with tempfile.TemporaryDirectory() as folder:
        jobs = [(store.design_yaml(r["design_id"]), r["scenario"], options, args.servo_factor,
                 folder) for r in rows]  # fmt: skip
        with get_context("spawn").Pool(args.workers) as pool:
            results = pool.map(fly, jobs)
    print("| design | scenario | solved by | objective, mission time (or status) |")
    print("|---|---|---|---|")
    for r, (scenario, how, figures) in zip(rows, results, strict=True):
        print(f"| {r['design']} | {scenario} | {how} | {figures} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
