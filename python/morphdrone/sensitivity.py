"""How a design's optimal objective changes with its continuous wing parameters, from one solve.

At a trajectory optimisation's solution x* with multipliers lambda*, the derivative of the optimal
objective J*(theta) = psi * time + energy with respect to a design parameter theta is the partial
derivative of the Lagrangian (the envelope theorem, valid while the set of active constraints
stays the same):

    dJ*/dtheta = d/dtheta [ f(x*; theta) + lambda*^T g(x*; theta) ]

The variable bounds do not depend on the wing's chord, position or orientation, so their
multipliers drop out. The partial derivative is taken by central differences in theta with the
trajectory held fixed: the model is rebuilt at theta +- h and the assembled NLP evaluated at x*,
which costs a few function evaluations and no solve. A parameter at an end of its range is
differenced one-sided, into the range.

It is a local figure: it tells how the optimum found moves, not whether another local optimum
is better. Solved again after a change, a mission may land in another optimum: on the twist
example's slalom, re-solves warm-started from the optimum at chord +-0.25 mm give a difference
quotient of 341.6 per m, as this derivative does, while at +-1 mm the one-sided quotients range
from 350 to 550 per m (docs/refine.md).

    from morphdrone.sensitivity import design_sensitivities
    result = design_sensitivities(design, ["slalom:v=10,pitch=0"])
    for s in result.sensitivities:
        print(s.parameter, s.derivative, s.unit)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

# the wing's continuous parameters (WingGeometry fields) and their difference steps; the aspect
# ratio is left out: the shipped aerodynamic models are fitted per aspect ratio
PARAMETERS: dict[str, float] = {
    "chord": 1e-4,  # m
    "x": 1e-4,  # m
    "z": 1e-4,  # m
    "roll": 1e-2,  # deg
    "pitch": 1e-2,  # deg
    "yaw": 1e-2,  # deg
}


@dataclass(frozen=True)
class Sensitivity:
    """d objective / d parameter, in objective units (J, with psi * s) per unit of the parameter,
    as the mean over the scenarios and per scenario (in the order given)."""

    parameter: str  # "chord", "x", ... (fields of the design's wing)
    value: float
    unit: str
    derivative: float
    per_scenario: tuple[float, ...]
    one_sided: bool = False  # the parameter sits at an end of its range


@dataclass
class SensitivityResult:
    design: str
    scenarios: list[str]
    objectives: list[float]  # psi * time + energy of each scenario's solve
    sensitivities: list[Sensitivity] = field(default_factory=list)
    trajectories: list[Any] = field(default_factory=list, repr=False)

    @property
    def objective(self) -> float:
        """The co-design objective: the mean over the scenarios."""
        return float(np.mean(self.objectives))

    def table(self) -> str:
        """A Markdown table of the parameters, their values and derivatives."""
        lines = ["| parameter | value | d objective / d parameter | per scenario |",
                 "|---|---|---|---|"]  # fmt: skip
        for s in self.sensitivities:
            each = ", ".join(f"{d:.4g}" for d in s.per_scenario)
            mark = " (one-sided)" if s.one_sided else ""
            lines.append(f"| {s.parameter} | {s.value:g} {s.unit} | {s.derivative:.4g} per "
                         f"{s.unit}{mark} | {each} |")  # fmt: skip
        return "\n".join(lines)


class NoOptimumError(ValueError):
    """A solve a derivative needs failed: a failed solve has no optimum to differentiate."""


def check_solved(
    design: Any,
    scenarios: Sequence[Any],
    trajectories: Sequence[Any],
    why: str = "a failed solve has no optimum to differentiate",
) -> None:
    """Raises NoOptimumError naming every scenario whose trajectory is not a success."""
    failed = [f"{s.name} ({t.status_text})"
              for s, t in zip(scenarios, trajectories, strict=True) if not t.success]  # fmt: skip
    if failed:
        raise NoOptimumError(
            f"{design.name}: {len(failed)} of {len(scenarios)} solves failed "
            f"({', '.join(failed)}); {why}"
        )


def with_wing(design: Any, **values: float) -> Any:
    """`design` with the wing parameters in `values` changed."""
    values = {n: float(v) for n, v in values.items()}
    return dataclasses.replace(design, wing=dataclasses.replace(design.wing, **values))


def check_parameters(design: Any, parameters: Sequence[str]) -> None:
    """Raises ValueError unless `design` is of the morphing family and every name in
    `parameters` is one of PARAMETERS."""
    from .design import Design

    if not isinstance(design, Design):
        raise ValueError(
            f"design sensitivities need a design of the morphing-wing family (a Design), got "
            f"{type(design).__name__}: a fixed-wing airframe has no wing parameters to vary"
        )
    unknown = [p for p in parameters if p not in PARAMETERS]
    if unknown or not parameters:
        raise ValueError(
            f"parameters {', '.join(map(repr, unknown)) or '(none)'}: allowed are "
            f"{', '.join(PARAMETERS)}"
        )


def _stepped(design: Any, name: str, step: float) -> tuple[Any, Any, float, bool]:
    """The designs at theta + h and theta - h (one of them theta itself at a range end), the
    distance between them, and whether the difference is one-sided."""
    from .design.family import RANGES

    wing, r = design.wing, RANGES[name]
    value = getattr(wing, name)
    up, down = value + step, value - step
    one_sided = False
    if up > r.hi:
        up, one_sided = value, True
    if down < r.lo:
        down, one_sided = value, True

    return with_wing(design, **{name: up}), with_wing(design, **{name: down}), up - down, one_sided


def design_sensitivities(
    design: Any,
    scenarios: Sequence[Any],
    options: Any = None,
    parameters: Sequence[str] = tuple(PARAMETERS),
    trajectories: Sequence[Any] | None = None,
) -> SensitivityResult:
    """d J*/d theta for each wing parameter in `parameters`, J* the mean over `scenarios`
    (Scenarios or built-in names) of each solve's objective. `trajectories` (one successful
    Trajectory per scenario, solved with `options`) skips the solves. Raises ValueError for a
    design outside the morphing family or an unknown parameter, and NoOptimumError (a
    ValueError) when a solve failed."""
    from . import _core
    from .model import Model
    from .scenarios import load_scenario
    from .solver import (
        SolveOptions,
        _core_options,
        core_scenario,
        limits_of,
        model_environment,
        solve,
    )

    check_parameters(design, list(parameters))
    options = options or SolveOptions()
    options.validate()
    scenarios = [load_scenario(s) if isinstance(s, str) else s for s in scenarios]
    if not scenarios:
        raise ValueError("design sensitivities need at least one scenario")
    if trajectories is None:
        trajectories = [solve(design, s, options) for s in scenarios]
    if len(trajectories) != len(scenarios):
        raise ValueError(f"{len(trajectories)} trajectories for {len(scenarios)} scenarios")
    check_solved(design, scenarios, trajectories)
    psi = options.controller_weight or design.controller_weight
    core_options = _core_options(options, psi)

    def lagrangian(d: Any, scenario: Any, x: np.ndarray, lam: np.ndarray) -> float:
        model = Model(d, model_environment(scenario))
        nlp = _core.Transcription(model.core, core_scenario(scenario),
                                  limits_of(model.description, options), core_options)  # fmt: skip
        return float(nlp.objective(x) + lam @ nlp.constraints(x))

    points = []  # (x*, lambda*) per scenario, in the transcription's variable order
    for tr in trajectories:
        x = np.concatenate([np.asarray(tr.variables).T.ravel(), np.asarray(tr.time_steps)[1:]])
        points.append((x, np.asarray(tr.constraint_multipliers)))
    result = SensitivityResult(design=design.name, scenarios=[s.name for s in scenarios],
                               objectives=[float(t.objective) for t in trajectories],
                               trajectories=list(trajectories))  # fmt: skip
    from .design.family import RANGES

    for name in parameters:
        up, down, width, one_sided = _stepped(design, name, PARAMETERS[name])
        per = tuple(
            (lagrangian(up, s, x, lam) - lagrangian(down, s, x, lam)) / width
            for s, (x, lam) in zip(scenarios, points, strict=True)
        )
        result.sensitivities.append(Sensitivity(
            parameter=name, value=getattr(design.wing, name), unit=RANGES[name].unit,
            derivative=float(np.mean(per)), per_scenario=per, one_sided=one_sided,
        ))  # fmt: skip
    return result
