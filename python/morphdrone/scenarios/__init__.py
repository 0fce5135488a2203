"""Scenarios: the missions a drone's trajectory optimisation flies (docs/scenarios.md).

>>> from morphdrone.scenarios import get_scenario
>>> s = get_scenario("slalom:v=8,pitch=0")
>>> s.knots, [c.knot for c in s.checkpoints]
(90, [30, 60, 90])
"""

from __future__ import annotations

from .builtin import (
    CODESIGN_CONDITIONS,
    VALIDATION_GRIDS,
    builtin_names,
    codesign_scenarios,
    data_path,
    get_scenario,
    load_scenario,
    parse_name,
    validation_sweep,
)
from .model import (
    SCHEMA_VERSION,
    VELOCITY_FRAMES,
    Checkpoint,
    Cylinder,
    Environment,
    HalfSpace,
    InitialState,
    Obstacle,
    Scenario,
    ScenarioError,
    Sphere,
    Target,
    obstacle_from_dict,
)

__all__ = [
    "CODESIGN_CONDITIONS",
    "SCHEMA_VERSION",
    "VALIDATION_GRIDS",
    "VELOCITY_FRAMES",
    "Checkpoint",
    "Cylinder",
    "Environment",
    "HalfSpace",
    "InitialState",
    "Obstacle",
    "Scenario",
    "ScenarioError",
    "Sphere",
    "Target",
    "builtin_names",
    "codesign_scenarios",
    "data_path",
    "get_scenario",
    "load_scenario",
    "obstacle_from_dict",
    "parse_name",
    "validation_sweep",
]
