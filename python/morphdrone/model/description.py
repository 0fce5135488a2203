"""Numeric description of a drone's multibody model: what the generated code needs.

This is the boundary between the engineering description of a drone (`morphdrone.design`: chord,
aspect ratio, servomotor names, ...) and the generated model (`morphdrone.model.symbolic`). A
`ModelDescription` holds only numbers in SI units, in the frames defined here once:

* World frame: z up, gravity along -z.
* Base frame B: origin at the fuselage nose, x forward, y left, z up (FLU).
* Link frames: a revolute joint rotates its child link about `axis` (expressed in the joint frame,
  which sits at `placement` in the parent link frame). All link frames of a wing coincide with its
  root frame when every joint is at zero.
* Aerodynamic frames: x forward, y right, z down (FRD, the aeronautical body axes), at the body's
  aerodynamic reference point. Angles and coefficients follow the convention of
  `morphdrone.aero.conventions` (alpha = atan2(w, u), beta = asin(v / |V|) with (u, v, w) the
  velocity of the frame relative to the air).
* Propeller frame: thrust along +x of the frame.

The tree has a fixed topology for a given number of joints per wing (0 to 3): base, then for each
wing (right, then left) a chain of `len(joints)` revolute joints. With no joints the wing is part of
the base body and its frames are expressed in the base frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..aero.basis import N_BASIS  # noqa: F401  (size of the aerodynamic product basis)

AERO_COEFFICIENTS = ("CD", "CL", "CY", "Cl", "Cm", "Cn")


@dataclass
class Placement:
    """Pose of a child frame in its parent: p_parent = rotation @ p_child + translation."""

    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def as_matrix(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.translation
        return T


@dataclass
class Inertia:
    """Rigid-body inertia: mass, centre of mass and rotational inertia about the centre of mass,
    both in the link frame."""

    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass
class Servomotor:
    """Derived servomotor figures that the model uses (see morphdrone.design.catalogs)."""

    resistance: float  # R [ohm]
    velocity_constant: float  # k_v [rad/s/V]
    torque_constant: float  # k_t [N m/A]
    torque_limit: float  # usable tau_max [N m]
    speed_limit: float  # usable omega_max [rad/s]
    viscous_friction: float  # b_v [N m s/rad]
    mass: float = 0.0


@dataclass
class Joint:
    name: str
    kind: str  # "dihedral" | "twist" | "sweep" (or a control surface for the fixed-wing kind)
    axis: np.ndarray  # unit vector in the joint frame
    placement: Placement  # joint frame in the parent link frame
    child_inertia: Inertia  # the link after this joint, with everything mounted on it
    servomotor: Servomotor
    position_limits: tuple[float, float] = (-np.pi / 6, np.pi / 6)
    acceleration_limit: float = 8.0  # |s_ddot| [rad/s^2]
    torque_rate_limit: float = 0.0  # |tau_dot| [N m/s]; 0 means 2 * torque_limit


@dataclass
class AeroModelCoefficients:
    """Coefficients of the six aerodynamic coefficient functions on the product basis of
    `morphdrone.aero.basis`, rows in the order of AERO_COEFFICIENTS."""

    coefficients: np.ndarray  # (6, N_BASIS)
    name: str = ""


@dataclass
class RateAeroModelCoefficients(AeroModelCoefficients):
    """Plus the body's rate-damping terms (6, morphdrone.aero.rate_basis.N_RATE) in the
    nondimensional rates of its own angular velocity in its aero frame; None: no rate terms."""

    rate_coefficients: np.ndarray | None = None


@dataclass
class AeroBody:
    name: str  # "fuselage", "right_wing", "left_wing"
    link: str  # "base", "right_wing" or "left_wing" (the last link of that wing's chain)
    frame: Placement  # aerodynamic frame (FRD) in the link frame
    area: float  # reference area S [m^2]
    chord: float  # reference chord c [m] (C_m and Reynolds number)
    span: float  # reference span b [m] (C_l and C_n)
    model: AeroModelCoefficients
    alpha_limits: tuple[float, float] = (-12.0, 12.0)  # degrees
    beta_limits: tuple[float, float] = (-120.0, 120.0)  # degrees


@dataclass
class Wing:
    side: str  # "right" | "left"
    joints: list[Joint]
    # inertia of the wing body itself when it has no joints is merged into the base inertia;
    # with joints it is part of joints[-1].child_inertia.
    collision_points: np.ndarray  # (k, 3) in the wing's last link frame (base if no joints)


@dataclass
class Propulsion:
    frame: Placement  # in the base frame, thrust along +x
    thrust_limit: float  # u_max [N]
    thrust_rate_limit: float  # |u_dot| [N/s]
    power_coefficients: tuple[float, float, float]  # W_p = c0 + c1 u + c2 u^2 [W]
    torque_thrust_ratio: float  # k_u [m]: reaction torque = k_u * u about the thrust axis
    mass: float = 0.0


@dataclass
class ModelDescription:
    name: str
    base_inertia: Inertia  # fuselage, payload, propulsion unit, first servos (and wings w/o joints)
    wings: list[Wing]  # [right, left], equal joint counts
    aero_bodies: list[AeroBody]  # [fuselage, right_wing, left_wing]
    propulsion: Propulsion
    base_collision_points: np.ndarray  # (k, 3) in the base frame
    controller_weight: float = 20.0  # psi, weight of time against energy
    speed_limit: float = 25.0  # |v| [m/s]
    angular_rate_limit: float = 1.0  # |omega| [rad/s]
    angular_acceleration_limit: float = 10.0  # |omega_dot| [rad/s^2]

    @property
    def variant(self) -> str:
        """The model variant's key (model/variants.py): "n<joints per wing>"."""
        return f"n{self.joints_per_wing}"

    def to_description(self) -> ModelDescription:
        return self

    @property
    def joints_per_wing(self) -> int:
        return len(self.wings[0].joints)

    @property
    def n_joints(self) -> int:
        return sum(len(w.joints) for w in self.wings)

    @property
    def joints(self) -> list[Joint]:
        return [j for w in self.wings for j in w.joints]

    def total_mass(self) -> float:
        return self.base_inertia.mass + sum(j.child_inertia.mass for j in self.joints)
