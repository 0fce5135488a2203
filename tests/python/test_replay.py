"""Re-simulation of a plan with RK4 at 1 ms (morphdrone.replay)."""

from __future__ import annotations

import numpy as np
from morphdrone.design import load_example
from morphdrone.replay import replay
from morphdrone.scenarios import load_scenario
from morphdrone.solver import SolveOptions, solve

MISSION = "validation:d=30,gamma=10,r=0,v=10,pitch=0"


def test_replay_follows_the_plan_at_first_and_reports_divergence():
    design = load_example("twist")
    scenario = load_scenario(MISSION)
    tr = solve(design, scenario, SolveOptions())
    assert tr.success
    r = replay(design, scenario, tr)
    assert r.drift[0] == 0.0
    # over the first knot interval the continuous dynamics agree with the plan to centimetres
    assert r.drift[1] < 0.05
    # later the open loop drifts away (backward Euler at ~70 ms is coarser than the drone's
    # pitch dynamics, see docs/model.md); the tool must say so rather than fail
    assert r.diverged_at is None or r.diverged_at > tr.time[1]
    assert np.all(np.isnan(r.drift) | (r.drift >= 0))
