"""The memetic part of a co-design: designs of the front, refined by gradient, join the population.

After the generations that `RefineSettings.due` names, `choose` takes up to `designs` designs
spread along the population's first front (designs that fly every scenario, and none that an
earlier refinement took). Each is refined in a worker process by `morphdrone.refine.
refine_design`, starting from the design's stored trajectories, over the run's scenarios and with
the run's solver options. The refined design becomes a new individual: its chromosome holds the
nearest grid index of each wing value, and the exact values ride beside it (space.py, "Off the
grid"). Its fitness comes from the refinement's check, the ordinary solves of the refined design
from the initial guess with the run's options, stored in the run's store as any evaluation is.

Resume and determinism: the designs chosen after a generation and each refinement's outcome are
kept in the store's meta data (`codesign/refinement/<generation>`) as they finish, so a resumed
run takes the same designs and looks up the refinements it has, and a refinement draws no random
numbers.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from .evaluate import Candidate, cannot_fly_level, trajectory_path, trajectory_record
from .front import knee_index


def meta_key(generation: int) -> str:
    return f"codesign/refinement/{generation:04d}"


def choose(front: list[Any], count: int, refined_before: set[str]) -> list[Any]:
    """Up to `count` individuals of `front` spread along it by energy (both ends first, the knee
    for one), among those that fly every scenario and were not refined before."""
    candidates = sorted(
        (i for i in front if i.n_failed == 0 and i.design_id not in refined_before),
        key=lambda i: (i.fitness.values, i.design_id),
    )
    n = len(candidates)
    if n <= count:
        return candidates
    if count == 1:
        return [candidates[knee_index([i.fitness.values for i in candidates])]]
    picks = sorted({round(j * (n - 1) / (count - 1)) for j in range(count)})
    return [candidates[j] for j in picks]


def refine_candidate(
    design: Any,
    scenarios: list[str],
    sweep_options: dict[str, Any],
    parameters: tuple[str, ...],
    steps: int,
    trajectory_dir: str,
    folder: str,
) -> dict[str, Any]:
    """One refinement, in a worker process: the outcome (plain data) and the stored results of
    the refined design's check, one per scenario id. The refinement's outputs (refined.yaml,
    refined.urdf, trajectories/, refine.json, report.md) go to `folder`."""
    from morphdrone.refine import refine_design
    from morphdrone.scenarios import load_scenario
    from morphdrone.sensitivity import NoOptimumError
    from morphdrone.solver import SolveOptions, Trajectory

    t0 = time.perf_counter()
    flown = [load_scenario(s) for s in scenarios]
    parent = design.design_id()
    original: list[Any] | None = []
    for sc in flown:
        try:
            path = trajectory_path(trajectory_dir, parent, sc.scenario_id())
            original.append(Trajectory.load(path))
        except (OSError, ValueError, KeyError):  # not kept (e.g. solved on a Dask worker)
            original = None
            break
    options = SolveOptions(**sweep_options.get("solver", {}))
    try:
        result = refine_design(design, flown, options, parameters, steps, original=original)
    except NoOptimumError as exc:
        return {"parent": parent, "error": str(exc), "wall_time": time.perf_counter() - t0}
    # named as the run names every design (decode), so the store, front/ and this agree
    refined = result.refined = dataclasses.replace(
        result.refined, name=f"cd_{result.refined.design_id()}"
    )
    out = Path(folder)
    result.write(out)
    (out / "refine.json").write_text(json.dumps(result.summary(), indent=2, default=str))
    (out / "report.md").write_text(result.report() + "\n")
    candidate = Candidate(refined, trajectory_dir)
    records = {}
    for sc, traj in zip(flown, result.refined_check, strict=True):
        reason = cannot_fly_level(refined, sc) if sweep_options.get("precheck") else ""
        if reason:  # judged as the run judges every design
            records[sc.scenario_id()] = {"success": False, "status": f"not flown: {reason}",
                                         "prechecked": True, "solve_time": 0.0}  # fmt: skip
        else:
            records[sc.scenario_id()] = trajectory_record(
                candidate, sc, traj, traj.solve_time, [f"refinement check: {traj.status_text}"]
            )
    return {
        "parent": parent,
        "refined": refined.design_id(),
        "design_yaml": refined.to_yaml(),
        "wing": {p: getattr(refined.wing, p) for p in parameters},
        "objective": [result.original_objective, result.refined_objective],
        "steps": len(result.history) - 1,
        "stop_reason": result.stop_reason,
        "agreement": max(abs(a) for a in result.agreement),
        "wall_time": time.perf_counter() - t0,
        "folder": str(out),
        "records": records,
    }
