"""Built-in scenarios of the paper (docs/methodology.md, section 5), by name.

Names are `family:key=value,...`, e.g. `slalom:v=8,pitch=0` or
`validation:d=40,gamma=10,r=2,v=10,pitch=0`. Parameters may be given in any order and omitted ones
take their defaults; `Scenario.name` is always the canonical spelling, so equal scenarios have equal
names and ids.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from .model import (
    Checkpoint,
    Cylinder,
    Environment,
    HalfSpace,
    InitialState,
    Scenario,
    ScenarioError,
    Sphere,
    Target,
)


def _fmt(x: float) -> str:
    # 8.0 -> "8", 0.5 -> "0.5", -5.0 -> "-5": names must be canonical.
    x = float(x) + 0.0
    return str(int(x)) if x.is_integer() else repr(x)


@dataclass(frozen=True)
class _Family:
    build: Callable[..., Scenario]
    defaults: dict[str, float]
    always: tuple[str, ...]  # parameters always spelled out in the canonical name
    doc: str

    def canonical_name(self, family: str, params: dict[str, float]) -> str:
        shown = [k for k in self.defaults if k in self.always or params[k] != self.defaults[k]]
        return f"{family}:" + ",".join(f"{k}={_fmt(params[k])}" for k in shown)


def slalom(d: float = 20.0, r: float = 4.0, v: float = 10.0, pitch: float = 0.0) -> Scenario:
    """The co-design slalom (paper VI.A): two cylinders at (d, 0), (2d, 0), ground z >= -2."""
    n = round(3 * d + 30)  # N = 3d + 30 as published
    fam = _FAMILIES["slalom"]
    name = fam.canonical_name("slalom", {"d": d, "r": r, "v": v, "pitch": pitch})
    box = np.full(3, float(r))
    return Scenario(
        name=name,
        knots=n,
        initial=InitialState(velocity=[v, 0.0, 0.0], attitude_deg=[0.0, pitch, 0.0]),
        checkpoints=(
            Checkpoint(n // 3, position=Target([d, 1.5 * r, 0.0], tolerance=box)),
            Checkpoint(2 * n // 3, position=Target([2 * d, -1.5 * r, 0.0], tolerance=box)),
            Checkpoint(
                n,
                position=Target([3 * d, 0.0, 0.0], tolerance=0.1),
                velocity=Target([10.0, 0.0, 0.0], tolerance=0.1),
                velocity_frame="world",
            ),
        ),
        obstacles=(
            Cylinder([d, 0.0], r),
            Cylinder([2 * d, 0.0], r),
            HalfSpace([0.0, 0.0, 1.0], -2.0),
        ),
        environment=Environment(),
        description=(
            f"Slalom between two infinite vertical cylinders of radius {_fmt(r)} m at "
            f"x = {_fmt(d)} and {_fmt(2 * d)} m over the ground z >= -2 m; "
            f"start at {_fmt(v)} m/s, pitch {_fmt(pitch)} deg; "
            f"finish at ({_fmt(3 * d)}, 0, 0) at 10 m/s (paper VI.A)."
        ),
    )


def validation(
    d: float = 40.0, gamma: float = 0.0, r: float = 0.0, v: float = 10.0, pitch: float = 0.0
) -> Scenario:
    """The parametric validation scenario (paper VI.B, Fig. 8): two legs of length d at +-gamma."""
    n = round(2 * d + 30)  # N = 2d + 30 as published; an odd N puts the apex at knot floor(N/2)
    g = math.radians(gamma)
    c, s = math.cos(g), math.sin(g)
    fam = _FAMILIES["validation"]
    name = fam.canonical_name(
        "validation", {"d": d, "gamma": gamma, "r": r, "v": v, "pitch": pitch}
    )
    obstacles: tuple = ()
    if r > 0:  # r = 0 means no obstacle
        obstacles = (
            Sphere([d / 2 * c, d / 2 * s, 0.0], r),
            Sphere([3 * d / 2 * c, d / 2 * s, 0.0], r),
        )
    return Scenario(
        name=name,
        knots=n,
        initial=InitialState(velocity=[v, 0.0, 0.0], attitude_deg=[0.0, pitch, 0.0]),
        checkpoints=(
            Checkpoint(n // 2, position=Target([d * c, d * s, 0.0], tolerance=0.1)),
            Checkpoint(
                n,
                position=Target([2 * d * c, 0.0, 0.0], tolerance=0.1),
                velocity=Target([10.0, 0.0, 0.0], weight=5.0),  # soft, body frame (published runs)
                velocity_frame="body",
            ),
        ),
        obstacles=obstacles,
        environment=Environment(),
        description=(
            f"Validation scenario (paper VI.B): apex ({_fmt(d)} m at {_fmt(gamma)} deg), "
            f"end on the x axis at {2 * d * c:.4g} m, "
            + (f"two spheres of radius {_fmt(r)} m mid-leg" if r > 0 else "no obstacles")
            + f"; start at {_fmt(v)} m/s, pitch {_fmt(pitch)} deg."
        ),
    )


_FAMILIES: dict[str, _Family] = {
    "slalom": _Family(
        slalom,
        {"d": 20.0, "r": 4.0, "v": 10.0, "pitch": 0.0},
        ("v", "pitch"),
        "slalom[:d=20,r=4,v=10,pitch=0]",
    ),
    "validation": _Family(
        validation,
        {"d": 40.0, "gamma": 0.0, "r": 0.0, "v": 10.0, "pitch": 0.0},
        ("d", "gamma", "r", "v", "pitch"),
        "validation[:d=40,gamma=0,r=0,v=10,pitch=0]",
    ),
}


def builtin_names() -> list[str]:
    """Patterns of the built-in scenario names (with their defaults)."""
    return [f.doc for f in _FAMILIES.values()]


def parse_name(name: str) -> tuple[str, dict[str, float]]:
    """'slalom:v=8,pitch=0' -> ('slalom', {'d': 20.0, 'r': 4.0, 'v': 8.0, 'pitch': 0.0})."""
    family, _, rest = name.strip().partition(":")
    if family not in _FAMILIES:
        raise ScenarioError(
            f"scenario {name!r}: unknown built-in; built-ins are {', '.join(builtin_names())} "
            "(or give the path of a YAML file)"
        )
    fam = _FAMILIES[family]
    params = dict(fam.defaults)
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq or key not in fam.defaults:
            raise ScenarioError(
                f"scenario {name!r}: bad parameter {item!r}; {family} takes "
                f"{', '.join(f'{k}=<number>' for k in fam.defaults)}"
            )
        try:
            x = float(val)
        except ValueError:
            raise ScenarioError(f"scenario {name!r}: {key}={val!r} is not a number") from None
        if not math.isfinite(x):
            raise ScenarioError(f"scenario {name!r}: {key} must be finite, got {val!r}")
        params[key] = x
    return family, params


def get_scenario(name: str) -> Scenario:
    """A built-in scenario by name, e.g. 'slalom', 'slalom:v=8,pitch=0',
    'validation:d=40,gamma=10,r=2,v=10,pitch=0'."""
    family, params = parse_name(name)
    try:
        return _FAMILIES[family].build(**params)
    except ScenarioError as e:
        raise ScenarioError(f"scenario {name!r}: {e}") from None


CODESIGN_CONDITIONS = ((8.0, 0.0), (10.0, 0.0), (12.0, 0.0), (10.0, 5.0), (10.0, -5.0))


def codesign_scenarios() -> list[Scenario]:
    """The five co-design scenarios (paper VI.A): the slalom from (v [m/s], pitch [deg])."""
    return [get_scenario(f"slalom:v={_fmt(v)},pitch={_fmt(p)}") for v, p in CODESIGN_CONDITIONS]


VALIDATION_GRIDS: dict[str, dict[str, tuple[float, ...]]] = {
    "paper": {
        "d": (30, 40, 50),
        "gamma": (0, 10, 20, 30, 40, 50),
        "r": (0, 0.5, 2, 4, 6, 8),
        "v": (8, 10, 12),
        "pitch": (-5, 0, 5),
    },
}


def validation_sweep(grid: str = "paper") -> list[str]:
    """Names of the validation scenarios of a grid; 'paper' is the 972 of paper VI.B."""
    if grid not in VALIDATION_GRIDS:
        raise ScenarioError(
            f"validation grid {grid!r}: unknown; known: {', '.join(VALIDATION_GRIDS)}"
        )
    g = VALIDATION_GRIDS[grid]
    fam = _FAMILIES["validation"]
    names = []
    for d in g["d"]:
        for gamma in g["gamma"]:
            for r in g["r"]:
                for v in g["v"]:
                    for p in g["pitch"]:
                        params = {"d": d, "gamma": gamma, "r": r, "v": v, "pitch": p}
                        names.append(fam.canonical_name("validation", params))
    return names


def data_path(filename: str) -> Path:
    """Path of a YAML file shipped in morphdrone/scenarios/data (importlib.resources)."""
    p = resources.files("morphdrone.scenarios") / "data" / filename
    if not p.is_file():
        shipped = sorted(
            f.name
            for f in (resources.files("morphdrone.scenarios") / "data").iterdir()
            if f.name.endswith((".yaml", ".yml"))
        )
        raise FileNotFoundError(f"no packaged scenario file {filename!r}; shipped: {shipped}")
    return Path(str(p))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario name, or the path of a YAML scenario file."""
    s = str(name_or_path)
    p = Path(s)
    if isinstance(name_or_path, Path) or s.endswith((".yaml", ".yml")) or p.is_file():
        if not p.is_file():
            raise ScenarioError(f"scenario file {s!r}: not found")
        try:
            return Scenario.from_yaml(p.read_text())
        except ScenarioError as e:
            raise ScenarioError(f"{s}: {e}") from None
    return get_scenario(s)
