"""morphdrone.sensitivity and `morphdrone sensitivity`: the derivative of a solve's optimal
objective with respect to the wing's continuous parameters (envelope theorem, from one solve)
against difference quotients of solves re-flown at the changed parameters, warm-started from the
original optimum so that they stay in its basin; its refusals of bad input; the command."""

from __future__ import annotations

import dataclasses

import pytest
from morphdrone.design import load_builtin, load_example
from morphdrone.sensitivity import PARAMETERS, design_sensitivities
from morphdrone.solver import SolveOptions, solve

DESIGN = "twist"
MISSION = "slalom:v=10,pitch=0"


def resolved_quotient(design, name: str, h: float, start) -> float:
    """(J*(theta + h) - J*(theta - h)) / 2h, each solve warm-started from `start`."""
    wing = design.wing

    def objective(v: float) -> float:
        changed = dataclasses.replace(design, wing=dataclasses.replace(wing, **{name: v}))
        tr = solve(changed, MISSION, SolveOptions(), warm_start=start)
        assert tr.success, tr.status_text
        return tr.objective

    value = getattr(wing, name)
    return (objective(value + h) - objective(value - h)) / (2 * h)


def test_derivatives_agree_with_resolved_difference_quotients():
    design = load_example(DESIGN)
    result = design_sensitivities(design, [MISSION], parameters=["chord", "x", "pitch"])
    start = result.trajectories[0]
    assert result.objective == pytest.approx(start.objective)
    # small steps: over +-1 mm of chord the re-solved optima already jump between neighbouring
    # local optima (one-sided quotients 240-550 per m against 342 at +-0.25 mm)
    for s, h in zip(result.sensitivities, (2.5e-4, 2.5e-4, 0.02), strict=True):
        assert not s.one_sided
        reference = resolved_quotient(design, s.parameter, h, start)
        # the quotients carry the solver's tolerance and the curvature over +-h: a few percent
        assert s.derivative == pytest.approx(
            reference, rel=0.05, abs=0.02 * abs(reference) + 0.5
        ), (s.parameter, s.derivative, reference)
    assert "| chord | " in result.table()


def test_bad_input_is_refused_with_what_is_allowed():
    design = load_example(DESIGN)
    with pytest.raises(ValueError, match="allowed are chord, x, z, roll, pitch, yaw"):
        design_sensitivities(design, [MISSION], parameters=["aspect_ratio"])
    with pytest.raises(ValueError, match="fixed-wing"):
        design_sensitivities(load_builtin("bix3"), [MISSION])
    with pytest.raises(ValueError, match="at least one scenario"):
        design_sensitivities(design, [])
    failed = solve(design, MISSION, SolveOptions(max_iterations=2, retry=False))
    with pytest.raises(ValueError, match="no optimum to differentiate"):
        design_sensitivities(design, [MISSION], trajectories=[failed])
    assert set(PARAMETERS) == {"chord", "x", "z", "roll", "pitch", "yaw"}


def test_command_prints_the_table(capsys):
    from morphdrone.cli import main

    argv = ["sensitivity", DESIGN, "--scenarios", MISSION, "--parameters", "chord", "yaw"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "twist: objective" in out and "| chord | 0.2 m |" in out and "| yaw |" in out
    assert main(["sensitivity", DESIGN, "--scenarios", MISSION, "--max-iterations", "2",
                 "--no-retry"]) == 1  # fmt: skip
    assert "no optimum to differentiate" in capsys.readouterr().err
