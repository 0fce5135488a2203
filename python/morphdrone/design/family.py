"""The morphing-wing family's shared definition: the search space (paper Table I), the wing's
geometry and attachment, the joint axes, names and collision points of the wing chains, and the
bodies fixed to each link.

`Design` (design.py) and the URDF reader and writer (urdf.py) both build on it, so neither needs
the other. Frames as in design.py's docstring.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from morphdrone.design import mass as massmod
from morphdrone.design.errors import DesignError
from morphdrone.model.description import Inertia, Placement

if TYPE_CHECKING:
    from morphdrone.design.design import Design

WING_Y = 0.05  # lateral offset of the wing roots [m], fixed (as in the paper's search)
JOINT_KINDS = ("dihedral", "twist", "sweep")
MAX_JOINTS = 3
CONTROLLER_WEIGHTS = (1.0, 5.0, 10.0, 20.0, 50.0, 75.0, 100.0)  # the paper's set for psi
JOINT_POSITION_LIMIT = math.pi / 6  # +-30 deg
JOINT_ACCELERATION_LIMIT = 8.0  # rad/s^2
TORQUE_RATE_FACTOR = 2.0  # |tau_dot| <= 2 tau_max
THRUST_RATE_FACTOR = 2.0  # |u_dot| <= 2 u_max
# the leading-edge / trailing-edge collision points sit at the tip, 0.25 c ahead of and 0.75 c
# behind the quarter-chord line (the published URDFs' collision_frame_2..5)
LEADING_EDGE = 0.25
TRAILING_EDGE = -0.75
FUSELAGE_AERO_SPAN = massmod.FUSELAGE_WIDTH  # S = 0.075 = length 0.75 x width 0.10
FUSELAGE_AERO_AREA = 0.075
FUSELAGE_AERO_CHORD = massmod.FUSELAGE_LENGTH
FUSELAGE_BETA_LIMITS = (-30.0, 30.0)
WING_BETA_LIMITS = (-120.0, 120.0)
ALPHA_LIMITS = (-12.0, 12.0)
FRD = np.diag([1.0, -1.0, -1.0])  # FLU <-> FRD
_TOL = 1e-9


@dataclass(frozen=True)
class Range:
    lo: float
    hi: float
    step: float
    unit: str

    def contains(self, x: float) -> bool:
        return self.lo - _TOL <= x <= self.hi + _TOL

    def on_grid(self, x: float) -> bool:
        k = (x - self.lo) / self.step
        return self.contains(x) and abs(k - round(k)) < 1e-6

    def describe(self) -> str:
        return f"[{self.lo:g}, {self.hi:g}]{' ' + self.unit if self.unit else ''}"


# Paper Table I (aspect ratio: the paper searches 2..5; we also accept 1.0 and 1.5)
RANGES: dict[str, Range] = {
    "chord": Range(0.1, 0.4, 0.05, "m"),
    "aspect_ratio": Range(1.0, 5.0, 0.5, ""),
    "x": Range(-0.4, -0.1, 0.05, "m"),
    "z": Range(-0.03, 0.03, 0.01, "m"),
    "roll": Range(-10.0, 10.0, 2.0, "deg"),
    "pitch": Range(-10.0, 10.0, 2.0, "deg"),
    "yaw": Range(-10.0, 10.0, 2.0, "deg"),
}
PAPER_ASPECT_RATIO_MIN = 2.0


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DesignError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise DesignError(f"{name} must be finite, got {value!r}")
    return x


def _optional_path(value: Any, name: str) -> str | None:
    if value is None:
        return None
    if isinstance(value, Path):
        return str(value)
    if not isinstance(value, str) or not value:
        raise DesignError(f"{name} must be a file path (string) or null, got {value!r}")
    return value


def _mapping(value: Any, name: str, required: set[str], optional: set[str]) -> dict:
    if not isinstance(value, dict):
        raise DesignError(f"{name} must be a mapping, got {type(value).__name__} {value!r}")
    keys = set(value)
    unknown = sorted(map(str, keys - required - optional))
    if unknown:
        prefix = f"{name}." if name != "design" else ""
        allowed = ", ".join(sorted(required | optional))
        raise DesignError(
            f"unknown key(s) {', '.join(prefix + k for k in unknown)} in {name} "
            f"(allowed: {allowed})"
        )
    missing = sorted(required - keys)
    if missing:
        prefix = f"{name}." if name != "design" else ""
        raise DesignError(f"missing key(s) {', '.join(prefix + k for k in missing)}")
    return value


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll), angles in radians (URDF rpy)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by `angle` about the unit vector `axis` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


# joint axes in the root frames (see the module docstring)
JOINT_AXES: dict[str, dict[str, tuple[float, float, float]]] = {
    "right": {"dihedral": (-1.0, 0.0, 0.0), "twist": (0.0, 1.0, 0.0), "sweep": (0.0, 0.0, -1.0)},
    "left": {"dihedral": (1.0, 0.0, 0.0), "twist": (0.0, -1.0, 0.0), "sweep": (0.0, 0.0, -1.0)},
}
SIDES = ("right", "left")


@dataclass(frozen=True)
class WingGeometry:
    """Wing size and attachment. Angles in degrees: the static orientation of the RIGHT wing."""

    chord: float  # m
    aspect_ratio: float  # span of ONE wing / chord
    x: float  # m, wing root in the base frame (negative: behind the nose)
    z: float = 0.0  # m, base z up
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            name = f"wing.{f.name}"
            value = _number(getattr(self, f.name), name)
            r = RANGES[f.name]
            if not r.contains(value):
                raise DesignError(f"{name} = {value:g} is out of range {r.describe()}")
            object.__setattr__(self, f.name, value)

    @property
    def span(self) -> float:
        """Span of one wing [m]."""
        return self.aspect_ratio * self.chord

    def root_placement(self, side: str) -> Placement:
        """Root frame of a wing in the base frame at zero joint positions."""
        r, p, y = (math.radians(a) for a in (self.roll, self.pitch, self.yaw))
        if side == "right":
            return Placement(rpy_matrix(r, p, y), np.array([self.x, -WING_Y, self.z]))
        # mirror through the x-z plane, then turn about x so that the wing runs along -y
        return Placement(rpy_matrix(-r, p, -y) @ FRD, np.array([self.x, WING_Y, self.z]))


@dataclass(frozen=True)
class JointSpec:
    kind: str  # dihedral | twist | sweep
    servomotor: str  # catalog name


NO_AERO = "none"  # an AeroModels entry that flies the body without aerodynamics (an opt-in)


@dataclass(frozen=True)
class AeroModels:
    """Fitted aerodynamic model files; None = the shipped model; "none" (NO_AERO) = no
    aerodynamic forces on that body, an explicit opt-in. Both wings share `wing`."""

    fuselage: str | None = None
    wing: str | None = None

    def disabled(self) -> tuple[str, ...]:
        """The bodies flown without aerodynamics ("none"), e.g. ("wing",)."""
        return tuple(b for b in ("fuselage", "wing") if getattr(self, b) == NO_AERO)


# ---- wing chains --------------------------------------------------------------------------------


def joint_name(index: int, kind: str, side: str) -> str:
    return f"joint_{index}_{kind}_{side}_wing"


def link_name(side: str, index: int, n_joints: int) -> str:
    """Link after `index` joints of a wing chain; the last one is '<side>_wing'."""
    return f"{side}_wing" if index == n_joints else f"{side}_wing_link_{index}"


def wing_collision_points(design: Design) -> np.ndarray:
    """Leading and trailing edge of the wing tip, in the wing's link frame (both sides)."""
    c, b = design.wing.chord, design.wing.span
    return np.array([[LEADING_EDGE * c, -b, 0.0], [TRAILING_EDGE * c, -b, 0.0]])


def base_collision_points() -> np.ndarray:
    return np.array([[0.0, 0.0, 0.0], [-massmod.FUSELAGE_LENGTH, 0.0, 0.0]])


def link_bodies(design: Design) -> list[Inertia]:
    """What is fixed to link k of a wing chain (k = 0 is the base side of joint 0), in the link
    frame: the servo of joint k sits on the parent link of joint k, the wing on the last link.
    The same for both wings (the left link frames are the mirror ones, wing section symmetric)."""
    servos = design.servomotors()
    n = len(servos)
    wing = massmod.wing_inertia(design.wing.chord, design.wing.span)
    bodies = [massmod.servo_inertia(s) for s in servos] + [wing]
    return bodies[: n + 1]
