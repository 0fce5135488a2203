"""Layout of the runtime parameter vector of the generated model.

Every design quantity (lengths, masses, inertias, joint axes, catalog figures, aerodynamic
coefficients) and the environment (gravity, wind, air) is an entry of one flat vector, so one
compiled code serves every design with the same number of joints per wing. The same layout object
packs numbers (numpy) and unpacks symbols (CasADi), so the two cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..aero.rate_basis import N_RATE
from .description import N_BASIS, Inertia, ModelDescription, Placement

N_AERO_BODIES = 3
N_COLLISION_POINTS_PER_BODY = 2  # nose and tail; wing-tip leading and trailing edge
N_COLLISION_POINTS = 3 * N_COLLISION_POINTS_PER_BODY
POWER_SMOOTHING = 1e-2  # [W] width of the smooth max(P, 0)


@dataclass(frozen=True)
class Environment:
    gravity: float = 9.81
    wind: tuple[float, float, float] = (-1.0, 0.0, 0.0)
    air_density: float = 1.225
    air_viscosity: float = 1.8375e-5


# The blocks every variant shares, and those of one joint and one aerodynamic body (without its
# coefficients): the layouts below and the writers `put_environment`, `put_joint`,
# `put_aero_frame` follow these lists.
COMMON_FIELDS: list[tuple[str, int]] = [
    ("gravity", 1),
    ("wind", 3),
    ("air_density", 1),
    ("air_viscosity", 1),
    ("power_smoothing", 1),
    ("base.inertia", 10),
]
PROPELLER_FIELDS: list[tuple[str, int]] = [
    ("propeller.rotation", 9),
    ("propeller.translation", 3),
    ("propeller.power", 3),
    ("propeller.torque_ratio", 1),
    ("collision_points", 3 * N_COLLISION_POINTS),
]


def joint_fields(prefix: str) -> list[tuple[str, int]]:
    sizes = [("rotation", 9), ("translation", 3), ("axis", 3), ("inertia", 10), ("friction", 1),
             ("copper_loss", 1)]  # fmt: skip
    return [(f"{prefix}.{name}", n) for name, n in sizes]


def aero_frame_fields(prefix: str) -> list[tuple[str, int]]:
    sizes = [("rotation", 9), ("translation", 3), ("area", 1), ("chord", 1), ("span", 1)]
    return [(f"{prefix}.{name}", n) for name, n in sizes]


def _fields(joints_per_wing: int) -> list[tuple[str, int]]:
    """(name, size) of every parameter block, in order."""
    f = list(COMMON_FIELDS)
    for side in ("right", "left"):
        for j in range(joints_per_wing):
            f += joint_fields(f"{side}.joint{j}")
    for b in range(N_AERO_BODIES):
        f += [*aero_frame_fields(f"aero{b}"), (f"aero{b}.coefficients", 6 * N_BASIS),
              (f"aero{b}.rate_coefficients", 6 * N_RATE)]  # fmt: skip
    return f + PROPELLER_FIELDS


class ParameterLayout:
    """Offsets of the named blocks of the parameter vector for one joint count."""

    def __init__(self, joints_per_wing: int):
        if joints_per_wing not in (0, 1, 2, 3):
            raise ValueError(f"joints_per_wing must be 0, 1, 2 or 3, got {joints_per_wing!r}")
        self.joints_per_wing = joints_per_wing
        self._set_fields(_fields(joints_per_wing))

    def _set_fields(self, fields: list[tuple[str, int]]) -> None:
        self.offsets: dict[str, tuple[int, int]] = {}
        k = 0
        for name, size in fields:
            self.offsets[name] = (k, size)
            k += size
        self.size = k

    def get(self, vector, name: str):
        k, n = self.offsets[name]
        return vector[k : k + n]

    def names(self) -> list[str]:
        return list(self.offsets)


def block_writer(offsets: dict, values: np.ndarray):
    """put(name, data): writes one named block of a parameter vector, checking size and values."""

    def put(name: str, data) -> None:
        k, n = offsets[name]
        data = np.asarray(data, dtype=float).ravel()
        if data.size != n:
            raise ValueError(f"parameter block {name} expects {n} values, got {data.size}")
        if not np.all(np.isfinite(data)):
            raise ValueError(f"parameter block {name} has non-finite values: {data}")
        values[k : k + n] = data

    return put


def put_environment(put, env: Environment) -> None:
    """The blocks every variant shares: environment and power smoothing."""
    put("gravity", env.gravity)
    put("wind", env.wind)
    put("air_density", env.air_density)
    put("air_viscosity", env.air_viscosity)
    put("power_smoothing", POWER_SMOOTHING)


def put_joint(put, prefix: str, joint) -> None:
    """The blocks of one servo-driven joint: placement, axis, child inertia, servo losses."""
    rot, tr = _placement_entries(joint.placement)
    put(prefix + ".rotation", rot)
    put(prefix + ".translation", tr)
    axis = np.asarray(joint.axis, dtype=float)
    put(prefix + ".axis", axis / np.linalg.norm(axis))
    put(prefix + ".inertia", _inertia_entries(joint.child_inertia))
    servo = joint.servomotor
    put(prefix + ".friction", servo.viscous_friction)
    # DC-motor copper loss R * (tau / k_t)^2; see docs/model.md for the paper's form.
    put(prefix + ".copper_loss", servo.resistance / servo.torque_constant**2)


def put_aero_frame(put, prefix: str, body) -> None:
    """The blocks of one aerodynamic body but its coefficients: frame and reference sizes."""
    rot, tr = _placement_entries(body.frame)
    put(prefix + ".rotation", rot)
    put(prefix + ".translation", tr)
    put(prefix + ".area", body.area)
    put(prefix + ".chord", body.chord)
    put(prefix + ".span", body.span)


def _inertia_entries(inertia: Inertia) -> list[float]:
    I = np.asarray(inertia.inertia, dtype=float)
    return [
        inertia.mass,
        *np.asarray(inertia.com, dtype=float),
        I[0, 0],
        I[1, 1],
        I[2, 2],
        I[0, 1],
        I[0, 2],
        I[1, 2],
    ]


def _placement_entries(p: Placement) -> tuple[list[float], list[float]]:
    # Column-major, as CasADi reshapes.
    R = np.asarray(p.rotation, dtype=float)
    return list(R.flatten(order="F")), list(np.asarray(p.translation, dtype=float))


def pack_morphing(
    description: ModelDescription, environment: Environment | None = None
) -> np.ndarray:
    """The parameter vector of a described morphing drone in an environment (any variant:
    `morphdrone.model.variants.pack`)."""
    layout = ParameterLayout(description.joints_per_wing)
    values = np.zeros(layout.size)
    put = block_writer(layout.offsets, values)
    put_environment(put, environment or Environment())
    put("base.inertia", _inertia_entries(description.base_inertia))
    for wing in description.wings:
        if len(wing.joints) != description.joints_per_wing:
            raise ValueError("both wings must have the same number of joints")
        for j, joint in enumerate(wing.joints):
            put_joint(put, f"{wing.side}.joint{j}", joint)
    if len(description.aero_bodies) != N_AERO_BODIES:
        raise ValueError(f"expected {N_AERO_BODIES} aerodynamic bodies (fuselage, right, left)")
    for b, body in enumerate(description.aero_bodies):
        p = f"aero{b}"
        put_aero_frame(put, p, body)
        put(
            p + ".coefficients",
            np.asarray(body.model.coefficients, dtype=float).reshape(6, N_BASIS),
        )
        # a body model without rate terms (older files, the paper's tables): no rate damping
        rates = getattr(body.model, "rate_coefficients", None)
        if rates is None:
            rates = np.zeros((6, N_RATE))
        put(p + ".rate_coefficients", np.asarray(rates, dtype=float).reshape(6, N_RATE))
    prop = description.propulsion
    rot, tr = _placement_entries(prop.frame)
    put("propeller.rotation", rot)
    put("propeller.translation", tr)
    put("propeller.power", prop.power_coefficients)
    put("propeller.torque_ratio", prop.torque_thrust_ratio)
    points = [np.asarray(description.base_collision_points, dtype=float).reshape(-1, 3)]
    points += [
        np.asarray(w.collision_points, dtype=float).reshape(-1, 3) for w in description.wings
    ]
    for pts in points:
        if pts.shape[0] != N_COLLISION_POINTS_PER_BODY:
            raise ValueError(
                f"each body needs {N_COLLISION_POINTS_PER_BODY} collision points, "
                f"got {pts.shape[0]}"
            )
    put("collision_points", np.concatenate(points))
    return values
