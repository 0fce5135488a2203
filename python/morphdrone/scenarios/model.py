"""Scenario data model: what a trajectory optimisation is asked to fly.

A `Scenario` is plain data (no solver state): initial state, checkpoints, obstacles, environment.
It is validated when it is built, so the optimiser can trust every field. Units are SI except the
attitude/orientation angles, which are in degrees (roll, pitch, yaw) because that is how scenarios
are written by people; the optimiser converts them.

Frames: world frame z up, gravity along -z. Positions refer to the base frame B (fuselage nose).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import yaml

SCHEMA_VERSION = 1
VELOCITY_FRAMES = ("world", "body")


class ScenarioError(ValueError):
    """An invalid scenario. The message starts with the offending field (`checkpoints[1].knot`)."""


# --------------------------------------------------------------------------------------------
# Coercion helpers: every array is a read-only float64 copy, so a scenario cannot be mutated
# behind its id's back.


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


def _vec(x: Any, n: int, name: str, *, allow_scalar: bool = False) -> np.ndarray:
    if isinstance(x, (str, bytes, bool, np.bool_)) or x is None:
        raise ScenarioError(f"{name}: expected a list of {n} numbers, got {type(x).__name__} {x!r}")
    if allow_scalar and _is_number(x):
        x = [x] * n
    if isinstance(x, np.ndarray):
        if x.dtype.kind not in "iuf":
            raise ScenarioError(f"{name}: expected {n} numbers, got an array of dtype {x.dtype}")
    elif isinstance(x, Sequence):
        if not all(_is_number(v) for v in x):
            raise ScenarioError(f"{name}: expected a list of {n} numbers, got {list(x)!r}")
    else:
        raise ScenarioError(f"{name}: expected a list of {n} numbers, got {type(x).__name__} {x!r}")
    arr = np.array(x, dtype=np.float64)
    if arr.shape != (n,):
        raise ScenarioError(f"{name}: expected {n} numbers, got shape {arr.shape}")
    arr.setflags(write=False)
    return arr


def _num(x: Any, name: str) -> float:
    if not _is_number(x):
        raise ScenarioError(f"{name}: expected a number, got {type(x).__name__} {x!r}")
    return float(x)


def _finite(arr: np.ndarray | float, name: str) -> None:
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{name}: must be finite (no NaN or inf), got {_show(arr)}")


def _show(x: Any) -> str:
    if isinstance(x, np.ndarray):
        return str(x.tolist())
    return repr(x)


def _check_keys(d: Any, allowed: Sequence[str], name: str, required: Sequence[str] = ()) -> None:
    if not isinstance(d, Mapping):
        raise ScenarioError(f"{name}: expected a mapping, got {type(d).__name__} {d!r}")
    unknown = [k for k in d if k not in allowed]
    if unknown:
        raise ScenarioError(
            f"{name}: unknown key(s) {', '.join(map(repr, unknown))}; allowed: {', '.join(allowed)}"
        )
    missing = [k for k in required if k not in d]
    if missing:
        raise ScenarioError(f"{name}: missing required key(s) {', '.join(missing)}")


def _prefixed(prefix: str, err: ScenarioError) -> ScenarioError:
    msg = str(err)
    return ScenarioError(f"{prefix}.{msg}" if prefix else msg)


# --------------------------------------------------------------------------------------------
# Targets and checkpoints


@dataclass(frozen=True, eq=False)
class Target:
    """A 3-vector target: hard (|x - value| <= tolerance per axis) or soft (weight * |x - value|^2).

    Exactly one of `tolerance` and `weight` is given. A scalar tolerance is broadcast to 3 axes.
    """

    value: np.ndarray
    tolerance: np.ndarray | None = None
    weight: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _vec(self.value, 3, "value"))
        if self.tolerance is not None:
            tol = _vec(self.tolerance, 3, "tolerance", allow_scalar=True)
            object.__setattr__(self, "tolerance", tol)
        if self.weight is not None:
            object.__setattr__(self, "weight", _num(self.weight, "weight"))

    @property
    def hard(self) -> bool:
        return self.tolerance is not None

    def check(self, name: str) -> None:
        _finite(self.value, f"{name}.value")
        if (self.tolerance is None) == (self.weight is None):
            raise ScenarioError(
                f"{name}: give exactly one of tolerance (hard target) or weight (soft target), "
                f"got {'both' if self.tolerance is not None else 'neither'}"
            )
        if self.tolerance is not None:
            _finite(self.tolerance, f"{name}.tolerance")
            if np.any(self.tolerance <= 0):
                raise ScenarioError(
                    f"{name}.tolerance: must be > 0 on every axis, got {_show(self.tolerance)}"
                )
        if self.weight is not None:
            _finite(self.weight, f"{name}.weight")
            if self.weight <= 0:
                raise ScenarioError(f"{name}.weight: must be > 0, got {self.weight!r}")

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"value": self.value.tolist()}
        if self.tolerance is not None:
            d["tolerance"] = self.tolerance.tolist()
        if self.weight is not None:
            d["weight"] = float(self.weight)
        return d

    @classmethod
    def from_dict(cls, d: Any, name: str = "target") -> Target:
        _check_keys(d, ("value", "tolerance", "weight"), name, required=("value",))
        try:
            t = cls(d["value"], d.get("tolerance"), d.get("weight"))
        except ScenarioError as e:
            raise _prefixed(name, e) from None
        t.check(name)
        return t

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Target) and self.to_dict() == other.to_dict()


_TARGET_FIELDS = ("position", "velocity", "orientation", "angular_velocity")


@dataclass(frozen=True, eq=False)
class Checkpoint:
    """Targets the drone must meet (hard) or approach (soft) at knot `knot`.

    position: base-frame origin in world [m]; velocity [m/s] in `velocity_frame` (world or body);
    orientation: roll, pitch, yaw [deg]; angular_velocity: world frame [rad/s].
    """

    knot: int
    position: Target | None = None
    velocity: Target | None = None
    velocity_frame: Literal["world", "body"] = "world"
    orientation: Target | None = None
    angular_velocity: Target | None = None

    def targets(self) -> dict[str, Target]:
        return {k: getattr(self, k) for k in _TARGET_FIELDS if getattr(self, k) is not None}

    def check(self, name: str) -> None:
        if not isinstance(self.knot, (int, np.integer)) or isinstance(self.knot, (bool, np.bool_)):
            raise ScenarioError(
                f"{name}.knot: expected an integer, got {type(self.knot).__name__} {self.knot!r}"
            )
        for k in _TARGET_FIELDS:
            t = getattr(self, k)
            if t is not None and not isinstance(t, Target):
                raise ScenarioError(
                    f"{name}.{k}: expected a Target or None, got {type(t).__name__}"
                )
            if t is not None:
                t.check(f"{name}.{k}")
        if self.velocity_frame not in VELOCITY_FRAMES:
            raise ScenarioError(
                f"{name}.velocity_frame: must be one of {', '.join(VELOCITY_FRAMES)}, "
                f"got {self.velocity_frame!r}"
            )
        if not self.targets():
            raise ScenarioError(
                f"{name}: has no target; give at least one of {', '.join(_TARGET_FIELDS)}"
            )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"knot": int(self.knot)}
        for k, t in self.targets().items():
            d[k] = t.to_dict()
            if k == "velocity":
                d["velocity_frame"] = self.velocity_frame
        return d

    @classmethod
    def from_dict(cls, d: Any, name: str = "checkpoint") -> Checkpoint:
        _check_keys(d, ("knot", *_TARGET_FIELDS, "velocity_frame"), name, required=("knot",))
        kw: dict[str, Any] = {"knot": d["knot"]}
        for k in _TARGET_FIELDS:
            if d.get(k) is not None:
                kw[k] = Target.from_dict(d[k], f"{name}.{k}")
        if "velocity_frame" in d:
            kw["velocity_frame"] = d["velocity_frame"]
        c = cls(**kw)
        c.check(name)
        return c

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Checkpoint) and self.to_dict() == other.to_dict()


# --------------------------------------------------------------------------------------------
# Obstacles. `signed_distance(p) < 0` means p is inside the forbidden region.


@dataclass(frozen=True, eq=False)
class Sphere:
    """Forbidden ball |x - center| < radius."""

    center: np.ndarray
    radius: float

    kind = "sphere"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec(self.center, 3, "center"))
        object.__setattr__(self, "radius", _num(self.radius, "radius"))

    def check(self, name: str) -> None:
        _finite(self.center, f"{name}.center")
        _check_radius(self.radius, name)

    def signed_distance(self, p: np.ndarray) -> float:
        return float(np.linalg.norm(np.asarray(p, float) - self.center) - self.radius)

    def contains_box(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        # The ball is convex: a box is inside iff its 8 corners are.
        return all(self.signed_distance(c) < 0 for c in _corners(lo, hi))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "center": self.center.tolist(), "radius": float(self.radius)}


@dataclass(frozen=True, eq=False)
class Cylinder:
    """Forbidden infinite vertical cylinder: |(x, y) - center| < radius, any z."""

    center: np.ndarray
    radius: float

    kind = "cylinder"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec(self.center, 2, "center"))
        object.__setattr__(self, "radius", _num(self.radius, "radius"))

    def check(self, name: str) -> None:
        _finite(self.center, f"{name}.center")
        _check_radius(self.radius, name)

    def signed_distance(self, p: np.ndarray) -> float:
        return float(np.linalg.norm(np.asarray(p, float)[:2] - self.center) - self.radius)

    def contains_box(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        return all(self.signed_distance(c) < 0 for c in _corners(lo, hi))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "center": self.center.tolist(), "radius": float(self.radius)}


@dataclass(frozen=True, eq=False)
class HalfSpace:
    """Allowed region normal . x >= offset. The normal is normalised at construction (and the
    offset scaled with it, so the region is unchanged). Ground at z = -2: HalfSpace((0,0,1), -2)."""

    normal: np.ndarray
    offset: float

    kind = "half_space"

    def __post_init__(self) -> None:
        n = _vec(self.normal, 3, "normal")
        off = _num(self.offset, "offset")
        norm = float(np.linalg.norm(n))
        if not math.isfinite(norm) or norm == 0.0:
            raise ScenarioError(f"normal: must be a finite non-zero vector, got {n.tolist()}")
        if not math.isfinite(off):
            raise ScenarioError(f"offset: must be finite (no NaN or inf), got {off!r}")
        unit = n / norm
        unit.setflags(write=False)
        object.__setattr__(self, "normal", unit)
        object.__setattr__(self, "offset", off / norm)

    def check(self, name: str) -> None:
        _finite(self.normal, f"{name}.normal")
        _finite(self.offset, f"{name}.offset")

    def signed_distance(self, p: np.ndarray) -> float:
        return float(self.normal @ np.asarray(p, float) - self.offset)

    def contains_box(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        return all(self.signed_distance(c) < 0 for c in _corners(lo, hi))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.kind, "normal": self.normal.tolist(), "offset": float(self.offset)}


Obstacle = Sphere | Cylinder | HalfSpace
_OBSTACLE_TYPES: dict[str, tuple[type, tuple[str, ...]]] = {
    "sphere": (Sphere, ("center", "radius")),
    "cylinder": (Cylinder, ("center", "radius")),
    "half_space": (HalfSpace, ("normal", "offset")),
}


def _check_radius(r: float, name: str) -> None:
    _finite(r, f"{name}.radius")
    if r <= 0:
        raise ScenarioError(
            f"{name}.radius: must be > 0, got {r!r} (a zero-radius obstacle constrains nothing: "
            "leave it out)"
        )


def _corners(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    return [
        np.array([a, b, c]) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])
    ]


def obstacle_from_dict(d: Any, name: str = "obstacle") -> Obstacle:
    if not isinstance(d, Mapping):
        raise ScenarioError(f"{name}: expected a mapping, got {type(d).__name__} {d!r}")
    kind = d.get("type")
    if kind not in _OBSTACLE_TYPES:
        raise ScenarioError(
            f"{name}.type: must be one of {', '.join(_OBSTACLE_TYPES)}, got {kind!r}"
        )
    cls, keys = _OBSTACLE_TYPES[kind]
    _check_keys(d, ("type", *keys), name, required=keys)
    try:
        ob = cls(*(d[k] for k in keys))
    except ScenarioError as e:
        raise _prefixed(name, e) from None
    ob.check(name)
    return ob


# --------------------------------------------------------------------------------------------
# Initial state and environment


@dataclass(frozen=True, eq=False)
class InitialState:
    """State at knot 0. velocity is in the WORLD frame; attitude is roll, pitch, yaw in degrees;
    joint_positions None means all joints at zero (the number of joints depends on the design)."""

    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    attitude_deg: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    joint_positions: np.ndarray | None = None

    _VECS = ("position", "attitude_deg", "velocity", "angular_velocity")

    def __post_init__(self) -> None:
        for k in self._VECS:
            object.__setattr__(self, k, _vec(getattr(self, k), 3, k))
        if self.joint_positions is not None:
            jp = self.joint_positions
            if isinstance(jp, (str, bytes)) or not isinstance(jp, (Sequence, np.ndarray)):
                raise ScenarioError(
                    f"joint_positions: expected a list of numbers or null, got {jp!r}"
                )
            n = len(jp)
            object.__setattr__(self, "joint_positions", _vec(jp, n, "joint_positions"))

    def check(self, name: str) -> None:
        for k in self._VECS:
            _finite(getattr(self, k), f"{name}.{k}")
        if self.joint_positions is not None:
            _finite(self.joint_positions, f"{name}.joint_positions")

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {k: getattr(self, k).tolist() for k in self._VECS}
        d["joint_positions"] = (
            None if self.joint_positions is None else self.joint_positions.tolist()
        )
        return d

    @classmethod
    def from_dict(cls, d: Any, name: str = "initial") -> InitialState:
        _check_keys(d, (*cls._VECS, "joint_positions"), name)
        try:
            s = cls(**{k: v for k, v in d.items() if v is not None or k == "joint_positions"})
        except ScenarioError as e:
            raise _prefixed(name, e) from None
        s.check(name)
        return s


@dataclass(frozen=True, eq=False)
class Environment:
    """Uniform wind [m/s, world], air density [kg/m^3], dynamic viscosity [Pa s], g [m/s^2]."""

    wind: np.ndarray = field(default_factory=lambda: np.array([-1.0, 0.0, 0.0]))
    air_density: float = 1.225
    air_viscosity: float = 1.8375e-5
    gravity: float = 9.81

    _SCALARS = ("air_density", "air_viscosity", "gravity")

    def __post_init__(self) -> None:
        object.__setattr__(self, "wind", _vec(self.wind, 3, "wind"))
        for k in self._SCALARS:
            object.__setattr__(self, k, _num(getattr(self, k), k))

    def check(self, name: str) -> None:
        _finite(self.wind, f"{name}.wind")
        for k in self._SCALARS:
            v = getattr(self, k)
            _finite(v, f"{name}.{k}")
            if k != "gravity" and v <= 0:
                raise ScenarioError(f"{name}.{k}: must be > 0, got {v!r}")
            if k == "gravity" and v < 0:
                raise ScenarioError(f"{name}.gravity: must be >= 0 (it points along -z), got {v!r}")

    def to_dict(self) -> dict[str, Any]:
        return {"wind": self.wind.tolist(), **{k: float(getattr(self, k)) for k in self._SCALARS}}

    @classmethod
    def from_dict(cls, d: Any, name: str = "environment") -> Environment:
        _check_keys(d, ("wind", *cls._SCALARS), name)
        try:
            e = cls(**d)
        except ScenarioError as err:
            raise _prefixed(name, err) from None
        e.check(name)
        return e


# --------------------------------------------------------------------------------------------
# Scenario


_SCENARIO_KEYS = (
    "schema",
    "name",
    "description",
    "knots",
    "initial",
    "environment",
    "checkpoints",
    "obstacles",
)


def _canon(x: Any) -> Any:
    # 12 significant digits: the id must not change with the last ulp of a cos() on another libm.
    if isinstance(x, float):
        return float(f"{x:.12g}") + 0.0  # + 0.0 folds -0.0 into 0.0
    if isinstance(x, dict):
        return {k: _canon(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_canon(v) for v in x]
    return x


@dataclass(frozen=True, eq=False)
class Scenario:
    """A mission: fly from `initial` through `checkpoints` avoiding `obstacles` in `environment`.

    The trajectory has knots 0..`knots` (N = knots); checkpoints are sorted by strictly increasing
    knot in 1..N and the last one is at N. Validated at construction (raises ScenarioError).
    """

    name: str
    knots: int
    initial: InitialState = field(default_factory=InitialState)
    checkpoints: tuple[Checkpoint, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    environment: Environment = field(default_factory=Environment)
    description: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.checkpoints, (list, tuple)):
            object.__setattr__(self, "checkpoints", tuple(self.checkpoints))
        if isinstance(self.obstacles, (list, tuple)):
            object.__setattr__(self, "obstacles", tuple(self.obstacles))
        self.validate()

    # -- validation ---------------------------------------------------------------------------

    def validate(self) -> Scenario:
        """Check every field; raise ScenarioError naming the first bad one. Returns self."""
        if not isinstance(self.name, str) or not self.name:
            raise ScenarioError(f"name: expected a non-empty string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise ScenarioError(f"description: expected a string, got {self.description!r}")
        n = self.knots
        if not isinstance(n, (int, np.integer)) or isinstance(n, (bool, np.bool_)) or n < 1:
            raise ScenarioError(f"knots: expected an integer >= 1, got {n!r}")
        if not isinstance(self.initial, InitialState):
            raise ScenarioError(
                f"initial: expected an InitialState, got {type(self.initial).__name__}"
            )
        self.initial.check("initial")
        if not isinstance(self.environment, Environment):
            raise ScenarioError(
                f"environment: expected an Environment, got {type(self.environment).__name__}"
            )
        self.environment.check("environment")
        if not isinstance(self.checkpoints, tuple):
            raise ScenarioError(
                f"checkpoints: expected a list, got {type(self.checkpoints).__name__}"
            )
        if not self.checkpoints:
            raise ScenarioError(
                "checkpoints: empty; a scenario needs at least one checkpoint, "
                f"the last one at knot N = {n}"
            )
        if not isinstance(self.obstacles, tuple):
            raise ScenarioError(f"obstacles: expected a list, got {type(self.obstacles).__name__}")
        for i, ob in enumerate(self.obstacles):
            if not isinstance(ob, (Sphere, Cylinder, HalfSpace)):
                raise ScenarioError(
                    f"obstacles[{i}]: expected a Sphere, Cylinder or HalfSpace, "
                    f"got {type(ob).__name__}"
                )
            ob.check(f"obstacles[{i}]")
        prev = 0
        for i, cp in enumerate(self.checkpoints):
            name = f"checkpoints[{i}]"
            if not isinstance(cp, Checkpoint):
                raise ScenarioError(f"{name}: expected a Checkpoint, got {type(cp).__name__}")
            cp.check(name)
            if not prev < cp.knot <= n:
                allowed = f"{prev + 1}..{n}" if prev + 1 <= n else "none left"
                raise ScenarioError(
                    f"{name}.knot: must be in 1..N = {n} and strictly greater than the previous "
                    f"checkpoint's knot ({prev}); allowed {allowed}, got {cp.knot}"
                )
            prev = int(cp.knot)
        if prev != n:
            raise ScenarioError(
                f"checkpoints[{len(self.checkpoints) - 1}].knot: the last checkpoint must be at "
                f"knot N = {n}, got {prev}"
            )
        self._check_feasible()
        return self

    def _check_feasible(self) -> None:
        # Only the obviously impossible: a start point inside an obstacle, or a hard position box
        # with no admissible point in it because one obstacle covers it entirely.
        p0 = self.initial.position
        for j, ob in enumerate(self.obstacles):
            if ob.signed_distance(p0) < 0:
                raise ScenarioError(
                    f"initial.position: {p0.tolist()} is inside obstacles[{j}] ({ob.kind}, "
                    f"signed distance {ob.signed_distance(p0):.3g} m); it must be outside (>= 0)"
                )
        for i, cp in enumerate(self.checkpoints):
            t = cp.position
            if t is None or not t.hard:
                continue
            lo, hi = t.value - t.tolerance, t.value + t.tolerance
            for j, ob in enumerate(self.obstacles):
                if ob.contains_box(lo, hi):
                    raise ScenarioError(
                        f"checkpoints[{i}].position: the box {lo.tolist()}..{hi.tolist()} lies "
                        f"entirely inside obstacles[{j}] ({ob.kind}): impossible scenario; "
                        "move the target or widen its tolerance so part of the box is outside"
                    )

    # -- helpers for the optimiser ------------------------------------------------------------

    def segments(self) -> list[tuple[int, int]]:
        """(first, last) knot of each segment between consecutive checkpoints, from knot 0.
        The solver uses one time step per segment, as the published runs did."""
        knots = [0] + [int(c.knot) for c in self.checkpoints]
        return list(zip(knots[:-1], knots[1:], strict=True))

    def guess_positions(self) -> np.ndarray:
        """(N+1, 3) positions interpolated linearly in knots through the initial position and the
        checkpoints' position targets (the published initial guess); constant after the last."""
        with_pos = [c for c in self.checkpoints if c.position is not None]
        ks = np.array([0] + [c.knot for c in with_pos], dtype=float)
        ps = np.array([self.initial.position] + [c.position.value for c in with_pos])
        k = np.arange(self.knots + 1, dtype=float)
        return np.column_stack([np.interp(k, ks, ps[:, i]) for i in range(3)])

    # -- serialisation ------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA_VERSION,
            "name": self.name,
            "description": self.description,
            "knots": int(self.knots),
            "initial": self.initial.to_dict(),
            "environment": self.environment.to_dict(),
            "checkpoints": [c.to_dict() for c in self.checkpoints],
            "obstacles": [o.to_dict() for o in self.obstacles],
        }

    @classmethod
    def from_dict(cls, d: Any) -> Scenario:
        _check_keys(d, _SCENARIO_KEYS, "scenario", required=("name", "knots", "checkpoints"))
        schema = d.get("schema", SCHEMA_VERSION)
        if schema != SCHEMA_VERSION:
            raise ScenarioError(
                f"schema: this version reads schema {SCHEMA_VERSION}, got {schema!r}"
            )
        cps = d["checkpoints"]
        if not isinstance(cps, list):
            raise ScenarioError(f"checkpoints: expected a list, got {type(cps).__name__} {cps!r}")
        obs = d.get("obstacles") or []
        if not isinstance(obs, list):
            raise ScenarioError(f"obstacles: expected a list, got {type(obs).__name__} {obs!r}")
        return cls(
            name=d["name"],
            knots=d["knots"],
            initial=InitialState.from_dict(d.get("initial") or {}, "initial"),
            checkpoints=tuple(
                Checkpoint.from_dict(c, f"checkpoints[{i}]") for i, c in enumerate(cps)
            ),
            obstacles=tuple(obstacle_from_dict(o, f"obstacles[{i}]") for i, o in enumerate(obs)),
            environment=Environment.from_dict(d.get("environment") or {}, "environment"),
            description=d.get("description", "") or "",
        )

    def to_yaml(self) -> str:
        return yaml.dump(self.to_dict(), Dumper=_Dumper, sort_keys=False, width=100)

    @classmethod
    def from_yaml(cls, text: str) -> Scenario:
        try:
            d = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ScenarioError(f"scenario: not valid YAML: {e}") from None
        return cls.from_dict(d)

    def canonical_dict(self) -> dict[str, Any]:
        """The dict the id hashes: everything but the free-text description."""
        d = self.to_dict()
        del d["description"]
        return _canon(d)

    def scenario_id(self) -> str:
        """Stable 16-hex-digit id (sha256 of the canonical dict as sorted JSON)."""
        text = json.dumps(self.canonical_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(self.scenario_id())


class _Dumper(yaml.SafeDumper):
    """Vectors on one line ([10.0, 0.0, 0.0]); mappings in block style."""


def _repr_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(isinstance(v, (int, float)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _repr_list)
