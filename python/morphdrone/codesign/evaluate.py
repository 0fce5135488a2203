"""Evaluation of one (design, scenario) pair, run by `run_sweep` in a worker process.

The sweep hands the evaluator a `Candidate` (the design plus where to keep trajectories and
which parent trajectory to start from) so that the per-task warm start stays out of the sweep
options, which key the results in the store and must be the same for every task of a run.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from morphdrone.design import Design

G = 9.81
RHO = 1.225


@dataclass(frozen=True)
class Candidate:
    """What the worker needs besides the scenario. `design_id()`/`to_yaml()` are the design's,
    so the sweep registers the design itself in the store."""

    design: Design
    trajectory_dir: str | None = None  # the run's trajectories/ folder (None: do not keep)
    warm_start: str | None = None  # trajectory file of a parent for this scenario
    warm_start_from: str | None = None  # that parent's design id

    def design_id(self) -> str:
        return self.design.design_id()

    def to_yaml(self) -> str:
        return self.design.to_yaml()


def trajectory_path(trajectory_dir: str | Path, design_id: str, scenario_id: str) -> Path:
    return Path(trajectory_dir) / scenario_id / f"{design_id}.npz"


def evaluate(candidate: Candidate, scenario: Any, options: dict[str, Any]) -> dict[str, Any]:
    """The sweep's evaluate(): dispatch on options['evaluator']."""
    if options.get("evaluator") == "surrogate":
        return surrogate(candidate, scenario, options)
    return solve_candidate(candidate, scenario, options)


def solve_candidate(candidate: Candidate, scenario: Any, options: dict[str, Any]) -> dict[str, Any]:
    """Trajectory optimisation of the candidate through the scenario. With a parent's trajectory
    the first attempt is warm, alone (no retry, a quarter of the iterations); if it fails, the
    normal cold solve follows (with the configured retry), so a design is never judged by a
    parent's poor guess and a useless warm start costs at most a quarter attempt. With
    warm_start own the design's own trajectory of the first scenario is the start of the one
    solve (with the configured budget and retry)."""
    from morphdrone.solver import SolveOptions, Trajectory, solve

    opts = SolveOptions(**options.get("solver", {}))
    t0 = time.perf_counter()
    if options.get("precheck"):
        reason = cannot_fly_level(candidate.design, scenario)
        if reason:
            return {"success": False, "status": f"not flown: {reason}", "prechecked": True,
                    "solve_time": time.perf_counter() - t0}  # fmt: skip
    warm, warm_note = None, None
    own = options.get("warm_start") == "own"
    if options.get("warm_start") and candidate.warm_start:
        if own and not Path(candidate.warm_start).is_file():
            # the first scenario failed (then screening skips this one) or its trajectory could
            # not be saved (a Dask worker without the run folder)
            warm_note = "no trajectory of the first scenario: solved cold"
        else:
            try:
                warm = Trajectory.load(candidate.warm_start)
            except (OSError, ValueError, KeyError) as exc:  # missing or partial file: cold
                warm_note = f"warm start unreadable: {exc}"
    traj, attempts, cold_after_warm = None, [], False
    warm_fallbacks = 0
    if warm is not None and own:
        # The same design through a neighbouring mission, with the whole budget and no cold
        # solve after a failure (that would cost more than the start saves). On 260 missions of
        # a paper-fast run: 11 % fewer iterations, but 4 fewer solved; hence not the default
        # (docs/codesign.md, "Warm starts").
        traj = solve(candidate.design, scenario, opts, warm_start=warm)
        attempts.append(f"own x{traj.attempts}: {traj.status_text}")
    elif warm is not None:
        # The warm starts that worked in bench_codesign took 10-21 iterations: a quarter of the
        # budget bounds what a useless one adds to a child that cannot fly.
        warm_opts = dataclasses.replace(
            opts, retry=False, max_iterations=max(30, opts.max_iterations // 4)
        )
        traj = solve(candidate.design, scenario, warm_opts, warm_start=warm)
        attempts.append(f"warm: {traj.status_text}")
        if not traj.success:
            warm_fallbacks = traj.mumps_fallbacks
            traj, cold_after_warm = None, True
    if traj is None:
        traj = solve(candidate.design, scenario, opts)
        attempts.append(f"cold x{traj.attempts}: {traj.status_text}")
    out = trajectory_record(candidate, scenario, traj, time.perf_counter() - t0, attempts)
    out.update(
        warm_started=warm is not None,
        warm_start_from=candidate.warm_start_from if warm is not None else None,
        cold_after_warm=cold_after_warm,
        # runs our LDL^T failed and MUMPS redid, the failed warm solve's included
        mumps_fallbacks=int(traj.mumps_fallbacks) + warm_fallbacks,
    )
    if warm_note:
        out["warm_start_note"] = warm_note
    return out


def trajectory_record(
    candidate: Candidate, scenario: Any, traj: Any, solve_time: float, attempts: list[str]
) -> dict[str, Any]:
    """The stored result of a solve of the candidate through the scenario; a successful
    trajectory is kept in the run's trajectories/ folder (the warm starts of the children)."""
    out: dict[str, Any] = {
        "success": bool(traj.success),
        "status": traj.status_text,
        "mission_time": float(traj.mission_time),
        "energy": float(traj.energy),
        "solve_time": solve_time,
        "iterations": int(traj.iterations),
        "max_violation": float(traj.max_violation),
        "warm_started": False,
        "warm_start_from": None,
        "cold_after_warm": False,
        "attempts": attempts,
        "mumps_fallbacks": int(traj.mumps_fallbacks),
    }
    if traj.diagnosis:
        out["diagnosis"] = traj.diagnosis
    if traj.success and candidate.trajectory_dir:
        path = trajectory_path(
            candidate.trajectory_dir, candidate.design_id(), scenario.scenario_id()
        )
        try:
            out["trajectory_path"] = str(_save_atomic(traj, path))
        except OSError as exc:  # e.g. a Dask worker without the run folder: no warm starts
            out["trajectory_note"] = f"not saved: {exc}"
    return out


_LEVEL_FLIGHT: dict[tuple, str] = {}  # per worker process: (design, environment, speeds) -> why

# How far from the mission's speeds (initial speed, velocity targets) a trim may lie. On the paper
# preset's first four generations every design that flew the nominal slalom (61) trimmed at 10
# m/s, while 55 of the 152 that failed it (and trim somewhere) trim only outside 8-12 m/s.
PRECHECK_SPEED_MARGIN = 2.0


def mission_speeds(scenario: Any) -> tuple[float, float]:
    """The range of speeds a mission flies at: its initial speed and the speeds of its
    checkpoints' velocity targets, widened by PRECHECK_SPEED_MARGIN (at least 1 m/s)."""
    speeds = [float(np.linalg.norm(scenario.initial.velocity))]
    for c in scenario.checkpoints:
        if c.velocity is not None:
            speeds.append(float(np.linalg.norm(c.velocity.value)))
    lo = max(1.0, min(speeds) - PRECHECK_SPEED_MARGIN)
    return lo, max(speeds) + PRECHECK_SPEED_MARGIN


def cannot_fly_level(design: Design, scenario: Any) -> str:
    """Why the design cannot fly steady level flight at the mission's speeds (mission_speeds, by
    1 m/s) in the scenario's environment (morphdrone.trim), or "" when it can. Computed once per
    design, environment and speed range in a worker."""
    from morphdrone.solver import model_environment
    from morphdrone.trim import flight_envelope

    env = model_environment(scenario)
    lo, hi = mission_speeds(scenario)
    key = (design.design_id(), env, lo, hi)
    if key not in _LEVEL_FLIGHT:
        speeds = np.arange(math.ceil(lo), math.floor(hi) + 1e-9, 1.0)
        envelope = flight_envelope(design, speeds=speeds, environment=env, stop_at_first=True)
        _LEVEL_FLIGHT[key] = envelope.reason()
    return _LEVEL_FLIGHT[key]


def _save_atomic(traj: Any, path: Path) -> Path:
    # A worker killed mid-write must not leave a truncated file that a child then loads.
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    traj.save(tmp)
    os.replace(tmp, path)
    return path


def surrogate(candidate: Candidate, scenario: Any, options: dict[str, Any]) -> dict[str, Any]:
    """A closed-form stand-in for the trajectory optimisation, to test and benchmark the search
    machinery in milliseconds. NOT a flight model: steady level flight at a speed set by psi
    between stall and the thrust limit, over the straight distance to the last checkpoint.
    Deterministic; 'fails' when the drone cannot fly (stall speed above top speed or above the
    mission's initial speed)."""
    delay = float(options.get("delay", 0.0))
    if delay:
        time.sleep(delay)
    d = candidate.design
    m = d.mass_properties().mass
    unit = d.propulsion()
    c, b = d.wing.chord, d.wing.span
    area = 2.0 * c * b
    cd0 = 0.03 + 0.02 * len(d.joints)  # gaps and servos cost drag
    k_induced = 1.0 / (math.pi * 0.8 * 2.0 * d.wing.aspect_ratio)
    v_stall = math.sqrt(m * G / (0.5 * RHO * area * 1.1))
    v_top = min(25.0, math.sqrt(unit.max_thrust / (0.5 * RHO * area * cd0)))
    if v_stall >= v_top:
        return {
            "success": False,
            "status": "surrogate: stall speed above top speed",
            "solve_time": delay,
        }
    if v_stall > float(np.linalg.norm(scenario.initial.velocity)):  # cannot fly the start
        return {
            "success": False,
            "status": "surrogate: stall speed above the mission's initial speed",
            "solve_time": delay,
        }
    psi = d.controller_weight
    v = v_stall + (v_top - v_stall) * psi / (psi + 20.0)
    q = 0.5 * RHO * v * v
    cl = m * G / (q * area)
    drag = q * area * (cd0 + k_induced * cl * cl)
    xi0, xi1, xi2 = unit.power_coefficients
    power = xi0 + xi1 * drag + xi2 * drag * drag + 0.5 * len(d.joints)
    distance = float(abs(scenario.checkpoints[-1].position.value[0])) or 1.0
    t = distance / v
    return {
        "success": True,
        "status": "surrogate",
        "mission_time": t,
        "energy": power * t,
        "solve_time": delay,
    }
