"""Refine a design's continuous wing parameters by gradient, over several scenarios at once.

The co-design's genetic search samples the wing's chord, position and orientation on the grid of
the paper's Table I. `refine_design` moves them off the grid, within their ranges, to lower the
co-design objective (the mean over the scenarios of each solve's psi * time + energy):

1. every scenario is solved for the design, and the objective's gradient comes from those solves
   (`morphdrone.sensitivity`, the envelope theorem: no extra solve);
2. a BFGS step in the parameters scaled to their ranges (those at a bound that the gradient
   pushes outwards held there), with an Armijo backtracking line search: a trial design is flown
   through every scenario, each solve warm-started from the current design's trajectory of that
   scenario, so that the path stays in one basin of local optima; a trial is accepted when every
   solve succeeds and the objective falls enough;
3. until a step no longer moves the parameters (the projected gradient vanishes), the objective
   stops falling, or `max_iterations`.

The refined design is then checked independently: every scenario is flown again by the ordinary
solver from its initial guess, as any user's solve would be, and compared with the original
design flown the same way. The figures of the check are the ones to trust; where the check lands
in another local optimum than the refinement's path, `RefineResult.agreement` shows it.

This is the nested formulation: the trajectories are re-solved at each design step and the design
gradient comes from their optimality conditions, rather than one NLP holding the design and every
trajectory at once. Joint kinds, servos, propulsion unit and psi stay as they are.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .sensitivity import (
    PARAMETERS,
    check_parameters,
    check_solved,
    design_sensitivities,
    with_wing,
)


@dataclass(frozen=True)
class RefineStep:
    """One accepted design of the refinement's path (iteration 0 is the original)."""

    iteration: int
    parameters: dict[str, float]
    objective: float
    trials: int  # designs flown to find this step (line-search trials)


@dataclass
class RefineResult:
    original: Any  # Design
    refined: Any  # Design
    parameters: list[str]
    scenarios: list[str]
    scenario_ids: list[str]
    history: list[RefineStep]
    stop_reason: str
    # the ordinary solves (from the initial guess) of both designs, one per scenario
    original_check: list[Any] = field(repr=False)
    refined_check: list[Any] = field(repr=False)
    refined_path: list[Any] = field(repr=False)  # the refinement's own last trajectories
    # where the wall time went [s]: the checks (both designs from the guess), the path's
    # warm-started solves, the sensitivities; and how many designs the path flew
    timing: dict[str, float] = field(default_factory=dict)
    designs_flown: int = 0

    @property
    def original_objective(self) -> float:
        return float(np.mean([t.objective for t in self.original_check]))

    @property
    def refined_objective(self) -> float:
        return float(np.mean([t.objective for t in self.refined_check]))

    @property
    def agreement(self) -> list[float]:
        """Per scenario: the check's objective over the refinement path's, minus 1 (0: the
        ordinary solve finds the optimum the refinement followed)."""
        return [c.objective / p.objective - 1.0
                for c, p in zip(self.refined_check, self.refined_path, strict=True)]  # fmt: skip

    def off_grid(self) -> dict[str, float]:
        """The refined parameters that lie off the paper's grid (Table I steps)."""
        from .design.family import RANGES

        return {p: getattr(self.refined.wing, p) for p in self.parameters
                if not RANGES[p].on_grid(getattr(self.refined.wing, p))}  # fmt: skip

    def parameter_table(self) -> str:
        from .design.family import RANGES

        lines = ["| parameter | original | refined | change | range |", "|---|---|---|---|---|"]
        for p in self.parameters:
            a, b = getattr(self.original.wing, p), getattr(self.refined.wing, p)
            r = RANGES[p]
            lines.append(f"| {p} | {a:.4g} {r.unit} | {b:.4g} {r.unit} | {b - a:+.4g} "
                         f"{r.unit} | {r.describe()} |")  # fmt: skip
        return "\n".join(lines)

    def scenario_table(self) -> str:
        lines = ["| scenario | original: objective, energy, time | refined: objective, energy, "
                 "time | change of objective | refinement path's objective |",
                 "|---|---|---|---|---|"]  # fmt: skip
        for name, a, b, p in zip(self.scenarios, self.original_check, self.refined_check,
                                 self.refined_path, strict=True):  # fmt: skip
            lines.append(
                f"| {name} | {a.objective:.2f}, {a.energy:.1f} J, {a.mission_time:.3f} s "
                f"| {b.objective:.2f}, {b.energy:.1f} J, {b.mission_time:.3f} s | "
                f"{100 * (b.objective / a.objective - 1):+.2f} % | {p.objective:.2f} |"
            )
        lines.append(f"| mean | {self.original_objective:.2f} | {self.refined_objective:.2f} | "
                     f"{100 * (self.refined_objective / self.original_objective - 1):+.2f} % | "
                     f"{np.mean([t.objective for t in self.refined_path]):.2f} |")  # fmt: skip
        return "\n".join(lines)

    def report(self) -> str:
        """What a user reads: the steps, the objective before and after (both flown by the
        ordinary solver), the tables, the check's agreement and the parameters off the grid."""
        off = self.off_grid()
        worst = max(abs(a) for a in self.agreement)
        change = 100 * (self.refined_objective / self.original_objective - 1)
        grid = (
            "off the paper's grid (Table I steps): "
            + ", ".join(f"{k} {v:.4g}" for k, v in off.items())
            + "; the mass model is continuous there, and the aerodynamic models stay those of "
            "the design's aspect ratio"
            if off
            else "every parameter on the paper's grid"
        )
        return "\n".join([
            f"{self.original.name}: {len(self.history) - 1} steps ({self.stop_reason}); "
            f"objective {self.original_objective:.4g} -> {self.refined_objective:.4g} "
            f"({change:+.2f} %), both designs flown by the ordinary solver",
            "", self.parameter_table(), "", self.scenario_table(), "",
            f"check: the ordinary solves of the refined design agree with the refinement's "
            f"path to {100 * worst:.2f} % (objective, the worst scenario)",
            grid,
            f"time: {sum(self.timing.values()):.1f} s ("
            + ", ".join(f"{k} {v:.1f} s" for k, v in self.timing.items())
            + f"); {self.designs_flown} designs flown on the path",
        ])  # fmt: skip

    def summary(self) -> dict[str, Any]:
        """The figures as plain data (JSON)."""
        return {
            "design": self.original.name,
            "refined": self.refined.name,
            "stop_reason": self.stop_reason,
            "original_objective": self.original_objective,
            "refined_objective": self.refined_objective,
            "parameters": {
                p: {
                    "original": getattr(self.original.wing, p),
                    "refined": getattr(self.refined.wing, p),
                }
                for p in self.parameters
            },  # fmt: skip
            "scenarios": [
                {
                    "name": n,
                    "id": i,
                    "original": a.summary(),
                    "refined": b.summary(),
                    "path_objective": c.objective,
                }
                for n, i, a, b, c in zip(
                    self.scenarios,
                    self.scenario_ids,
                    self.original_check,
                    self.refined_check,
                    self.refined_path,
                    strict=True,
                )
            ],  # fmt: skip
            "history": [dataclasses.asdict(s) for s in self.history],
            "timing_s": dict(self.timing),
            "designs_flown": self.designs_flown,
        }

    def write(self, out: str | Path) -> dict[str, Path]:
        """The refined design (YAML, URDF) and its checked trajectories (trajectories/
        <scenario_id>.npz, as validate names them) into `out`; returns the paths written."""
        out = Path(out)
        trajectories = out / "trajectories"
        trajectories.mkdir(parents=True, exist_ok=True)
        written = {"yaml": out / "refined.yaml", "urdf": out / "refined.urdf"}
        self.refined.to_yaml(written["yaml"])
        self.refined.to_urdf(written["urdf"])
        for sid, t in zip(self.scenario_ids, self.refined_check, strict=True):
            t.save(trajectories / f"{sid}.npz")
        return written


def refine_design(
    design: Any,
    scenarios: Sequence[Any],
    options: Any = None,
    parameters: Sequence[str] = tuple(PARAMETERS),
    max_iterations: int = 20,
    progress: Callable[[RefineStep], None] | None = None,
    original: Sequence[Any] | None = None,
) -> RefineResult:
    """Refine `design`'s wing `parameters` over `scenarios` (Scenarios or built-in names), see
    the module's docstring. `original`: the design's ordinary solves of the scenarios, one per
    scenario with these options, when they are at hand (a co-design's stored trajectories);
    otherwise they are flown first. Raises ValueError for bad input, and NoOptimumError (a
    ValueError) when the original design fails a scenario: a failed solve has no gradient."""
    from .design.family import RANGES
    from .scenarios import load_scenario
    from .solver import SolveOptions, solve

    names = list(parameters)
    if not (isinstance(max_iterations, int) and max_iterations >= 1):
        raise ValueError(f"max_iterations must be an int >= 1, got {max_iterations!r}")
    options = options or SolveOptions()
    scenarios = [load_scenario(s) if isinstance(s, str) else s for s in scenarios]
    check_parameters(design, names)
    if not scenarios:
        raise ValueError("refining a design needs at least one scenario")
    options.validate()
    lo = np.array([RANGES[n].lo for n in names])
    width = np.array([RANGES[n].hi - RANGES[n].lo for n in names])

    clock = time.perf_counter
    timing = {"checks": 0.0, "path solves": 0.0, "sensitivities": 0.0}
    t0 = clock()
    if original is None:
        original_check = [solve(design, s, options) for s in scenarios]
    elif len(original) != len(scenarios):
        raise ValueError(
            f"original holds {len(original)} trajectories for {len(scenarios)} scenarios"
        )
    else:
        original_check = list(original)
    timing["checks"] += clock() - t0
    check_solved(
        design,
        scenarios,
        original_check,
        "a failed solve has no gradient; refine over scenarios the design flies",
    )

    def gradient(d: Any, trajectories: list[Any]) -> np.ndarray:
        """d objective / d u, u the parameters scaled to their ranges."""
        t0 = clock()
        s = design_sensitivities(d, scenarios, options, names, trajectories=trajectories)
        timing["sensitivities"] += clock() - t0
        return np.array([x.derivative for x in s.sensitivities]) * width

    def objective(trajectories: list[Any]) -> float:
        return float(np.mean([t.objective for t in trajectories]))

    u = (np.array([getattr(design.wing, n) for n in names]) - lo) / width
    current, path = design, original_check
    J, g = objective(path), gradient(design, path)

    def values(u: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(names, lo + u * width, strict=True)}

    history = [RefineStep(0, values(u), J, 1)]
    if progress:
        progress(history[-1])
    # BFGS on the parameters off their bounds: H approximates the inverse Hessian in u; it
    # starts as a gradient step that moves the most sensitive parameter by 2 % of its range
    H = np.eye(len(names)) * 0.02 / max(float(np.abs(g).max()), 1e-12)
    stop = "the step limit"
    designs_flown = 0
    for k in range(1, max_iterations + 1):
        # a parameter at a bound that the gradient pushes outwards stays there
        held = ((u <= 0.0) & (g > 0)) | ((u >= 1.0) & (g < 0))
        free = ~held
        direction = np.zeros_like(u)
        direction[free] = -H[np.ix_(free, free)] @ g[free]
        if float(g @ direction) >= 0:  # not a descent direction: restart from a gradient step
            H = np.eye(len(names)) * 0.02 / max(float(np.abs(g[free]).max(initial=0)), 1e-12)
            direction[free] = -H[np.ix_(free, free)] @ g[free]
        trials, accepted, length = 0, False, 1.0
        for _ in range(10):
            trial = np.clip(u + length * direction, 0.0, 1.0)
            step = trial - u
            if np.abs(step).max() < 1e-5:
                stop = "converged: a step no longer moves the parameters (1e-5 of a range)"
                break
            trials += 1
            d = with_wing(design, **dict(zip(names, lo + trial * width, strict=True)))
            t0 = clock()
            flown = [solve(d, s, options, warm_start=t)
                     for s, t in zip(scenarios, path, strict=True)]  # fmt: skip
            timing["path solves"] += clock() - t0
            designs_flown += 1
            if all(x.success for x in flown) and objective(flown) <= J + 1e-4 * float(g @ step):
                g_new = gradient(d, flown)
                y = g_new - g
                if float(step @ y) > 1e-12 * np.linalg.norm(step) * np.linalg.norm(y):
                    rho = 1.0 / float(step @ y)
                    eye = np.eye(len(names))
                    H = (eye - rho * np.outer(step, y)) @ H @ (eye - rho * np.outer(y, step))
                    H += rho * np.outer(step, step)
                u, current, path, g = trial, d, flown, g_new
                J_old, J = J, objective(flown)
                accepted = True
                break
            length *= 0.25
        else:
            stop = "no descent step within 10 trials"
        if not accepted:
            break
        history.append(RefineStep(k, values(u), J, trials))
        if progress:
            progress(history[-1])
        if J_old - J < 1e-6 * abs(J_old):
            stop = "converged: the objective stopped falling"
            break
    refined = dataclasses.replace(current, name=f"{design.name}_refined")
    t0 = clock()
    refined_check = [solve(refined, s, options) for s in scenarios]
    timing["checks"] += clock() - t0
    return RefineResult(original=design, refined=refined, parameters=names,
                        scenarios=[s.name for s in scenarios],
                        scenario_ids=[s.scenario_id() for s in scenarios], history=history,
                        stop_reason=stop, original_check=original_check,
                        refined_check=refined_check, refined_path=path, timing=timing,
                        designs_flown=designs_flown)  # fmt: skip
