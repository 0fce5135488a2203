"""The fixed-wing model variant: one rigid airframe with aileron, elevator and rudder.

The tree is the base (the whole airframe with its payload, propulsion unit and servomotors) plus
three light control-surface links hinged on it, each a revolute joint driven by a servomotor with
the same limits, friction and power model as the morphing joints. The aerodynamics are those of
the whole airframe, one body at the airframe's aerodynamic reference point, whose coefficients
depend on the deflections (the joint positions) through the control terms of
`morphdrone.aero.control_basis`. The optimiser's layout has three aerodynamic bodies and six
collision points, so:

* body 0: the airframe (base link), coefficients C(alpha, beta, Re, delta) plus the rate
  damping terms of `morphdrone.aero.rate_basis` in the nondimensional body rates p b/2V, q c/2V,
  r b/2V (the base's angular velocity in the airframe's FRD frame);
* bodies 1 and 2: flow probes at the right and left wing tips (base link) with no force; their
  (alpha, beta) are outputs (local flow at the tips, which sees the roll rate) with loose bounds;
* collision points: nose and tail, right tip leading and trailing edge, left tip LE and TE.

Joint order: aileron, elevator, rudder. The aileron joint drives both ailerons (mechanically
linked, opposite deflections): its link carries the hinge inertia of both.

`FixedWingModel` is a `symbolic.TreeModel` as the morphing `SymbolicModel` is, so
`knot.knot_function` and `functions.model_functions` build its functions unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..aero import basis, control_basis, rate_basis
from .description import (
    N_BASIS,
    AeroBody,
    AeroModelCoefficients,
    Inertia,
    Joint,
    Propulsion,
)
from .parameters import (
    COMMON_FIELDS,
    N_AERO_BODIES,
    N_COLLISION_POINTS,
    PROPELLER_FIELDS,
    Environment,
    ParameterLayout,
    _inertia_entries,
    _placement_entries,
    aero_frame_fields,
    block_writer,
    joint_fields,
    put_aero_frame,
    put_environment,
    put_joint,
)
from .symbolic import Link, TreeModel, _inertia, _rotation

SX = ca.SX
CONTROL_JOINTS = ("aileron", "elevator", "rudder")
N_CONTROL_JOINTS = len(CONTROL_JOINTS)


@dataclass
class ControlAeroModelCoefficients(AeroModelCoefficients):
    """Coefficients of a body whose aerodynamics depend on the control deflections: the product
    basis part (6, N_BASIS) plus the control terms (6, control_basis.N_CONTROL)."""

    control_coefficients: np.ndarray | None = None
    rate_coefficients: np.ndarray | None = None  # (6, rate_basis.N_RATE)


@dataclass
class FixedWingDescription:
    """Numeric description of a fixed-wing drone (frames as in description.py: base FLU at the
    nose; aerodynamic frames FRD)."""

    name: str
    base_inertia: Inertia  # airframe, payload, propulsion unit, servomotors
    control_joints: list[Joint]  # aileron, elevator, rudder; joint frames in the base
    aero_bodies: list[AeroBody]  # [airframe, right tip probe, left tip probe]
    propulsion: Propulsion
    collision_points: np.ndarray  # (6, 3) in the base frame
    controller_weight: float = 10.0
    speed_limit: float = 25.0
    angular_rate_limit: float = 1.0
    angular_acceleration_limit: float = 10.0

    @property
    def variant(self) -> str:
        """The model variant's key (model/variants.py)."""
        return "fw"

    def to_description(self) -> FixedWingDescription:
        return self

    @property
    def joints(self) -> list[Joint]:
        return list(self.control_joints)

    @property
    def n_joints(self) -> int:
        return len(self.control_joints)

    def total_mass(self) -> float:
        return self.base_inertia.mass + sum(j.child_inertia.mass for j in self.control_joints)


def _fields() -> list[tuple[str, int]]:
    f = list(COMMON_FIELDS)
    for j in range(N_CONTROL_JOINTS):
        f += joint_fields(f"control{j}")
    for b in range(N_AERO_BODIES):
        f += aero_frame_fields(f"aero{b}")
    f += [
        ("aero0.coefficients", 6 * N_BASIS),
        ("aero0.control_coefficients", 6 * control_basis.N_CONTROL),
        ("aero0.rate_coefficients", 6 * rate_basis.N_RATE),
    ]
    return f + PROPELLER_FIELDS


class FixedWingLayout(ParameterLayout):
    """Offsets of the named blocks of the fixed-wing parameter vector."""

    def __init__(self) -> None:
        self._set_fields(_fields())


def pack_fixed_wing(desc: FixedWingDescription, environment: Environment | None = None):
    """The parameter vector of a fixed-wing drone in an environment."""
    layout = FixedWingLayout()
    values = np.zeros(layout.size)
    put = block_writer(layout.offsets, values)
    put_environment(put, environment or Environment())
    put("base.inertia", _inertia_entries(desc.base_inertia))
    if len(desc.control_joints) != N_CONTROL_JOINTS:
        raise ValueError(
            f"a fixed-wing drone has {N_CONTROL_JOINTS} control joints "
            f"({', '.join(CONTROL_JOINTS)}), got {len(desc.control_joints)}"
        )
    for j, joint in enumerate(desc.control_joints):
        put_joint(put, f"control{j}", joint)
    if len(desc.aero_bodies) != N_AERO_BODIES:
        raise ValueError(f"expected {N_AERO_BODIES} aerodynamic bodies (airframe, two probes)")
    for b, body in enumerate(desc.aero_bodies):
        put_aero_frame(put, f"aero{b}", body)
    model = desc.aero_bodies[0].model
    put("aero0.coefficients", np.asarray(model.coefficients, dtype=float).reshape(6, N_BASIS))
    control = getattr(model, "control_coefficients", None)
    if control is None:
        control = np.zeros((6, control_basis.N_CONTROL))
    put("aero0.control_coefficients", np.asarray(control, dtype=float))
    rates = getattr(model, "rate_coefficients", None)
    if rates is None:
        rates = np.zeros((6, rate_basis.N_RATE))
    put("aero0.rate_coefficients", np.asarray(rates, dtype=float).reshape(6, rate_basis.N_RATE))
    prop = desc.propulsion
    rot, tr = _placement_entries(prop.frame)
    put("propeller.rotation", rot)
    put("propeller.translation", tr)
    put("propeller.power", prop.power_coefficients)
    put("propeller.torque_ratio", prop.torque_thrust_ratio)
    pts = np.asarray(desc.collision_points, dtype=float).reshape(-1, 3)
    if pts.shape[0] != N_COLLISION_POINTS:
        raise ValueError(f"a fixed-wing drone needs {N_COLLISION_POINTS} collision points, "
                         f"got {pts.shape[0]}")  # fmt: skip
    put("collision_points", pts)
    return values


class FixedWingModel(TreeModel):
    """The fixed-wing expressions over symbolic parameters: its own tree, friction, power and
    airframe coefficients on the algorithms every variant shares."""

    def __init__(self) -> None:
        self.key = "fw"  # names the generated functions (model/variants.py)
        self.nj = N_CONTROL_JOINTS
        self.layout = FixedWingLayout()
        self.params = SX.sym("params", self.layout.size)
        P = lambda name: self.layout.get(self.params, name)  # noqa: E731
        self.P = P
        self.links: list[Link] = [
            Link("base", -1, SX.eye(3), SX.zeros(3), None, _inertia(P("base.inertia")), None)
        ]
        for j, name in enumerate(CONTROL_JOINTS):
            p = f"control{j}"
            self.links.append(Link(name, 0, _rotation(P(p + ".rotation")), P(p + ".translation"),
                                   P(p + ".axis"), _inertia(P(p + ".inertia")), j))  # fmt: skip
        self.wing_tip_link = {"right": 0, "left": 0}
        self.aero_links = [0, 0, 0]
        self.collision_links = [0, 0, 0]

    def friction(self, s_dot):
        return ca.vertcat(
            *[self.P(f"control{j}.friction") * s_dot[j] for j in range(N_CONTROL_JOINTS)]
        )

    def joint_power(self, s_dot, tau):
        return [
            self.smooth_positive(
                tau[j] * s_dot[j] + self.P(f"control{j}.copper_loss") * tau[j] * tau[j]
            )
            for j in range(N_CONTROL_JOINTS)
        ]

    def aero_relative_velocities(self, R_links, v_links, w_links):
        """As TreeModel's, and keeps the airframe's angular velocity in its FRD frame for
        the rate terms of `aero_coefficients` (the knot and the model functions both compute the
        air velocities from the link velocities before the coefficients)."""
        Ra, _ = self.aero_frame(0)
        self._airframe_rates = Ra.T @ w_links[self.aero_links[0]]
        return super().aero_relative_velocities(R_links, v_links, w_links)

    def aero_coefficients(self, b, va, s=None, w=None):
        """Airframe (b = 0): basis plus control terms in the deflections s (aileron, elevator,
        rudder) plus rate terms in its angular velocity w (FRD; by default the one of the last
        `aero_relative_velocities`); the tip probes (b = 1, 2) carry no force."""
        if b != 0:
            return SX.zeros(6)
        if s is None:
            raise ValueError("the fixed-wing airframe's coefficients need the deflections s")
        if w is None:
            w = getattr(self, "_airframe_rates", None)
            if w is None:
                raise ValueError("the fixed-wing airframe's coefficients need its body rates: "
                                 "call aero_relative_velocities first or pass w")  # fmt: skip
        cos_a, sin_a, cos_b, sin_b, speed2 = self._flow_angles(va)
        reynolds = self.P("air_density") * ca.sqrt(speed2) * self.P("aero0.chord")
        reynolds = reynolds / self.P("air_viscosity")
        re_term = (reynolds - basis.REYNOLDS_OFFSET) ** basis.REYNOLDS_EXPONENT
        A = ca.reshape(self.P("aero0.coefficients"), basis.N_BASIS, 6).T
        D = ca.reshape(self.P("aero0.control_coefficients"), control_basis.N_CONTROL, 6).T
        clean = basis.evaluate([A[r, :] for r in range(6)], cos_a, sin_a, cos_b, sin_b, re_term)
        ctrl = control_basis.evaluate([D[r, :] for r in range(6)], sin_a, sin_b, s[0], s[1], s[2])
        E = ca.reshape(self.P("aero0.rate_coefficients"), rate_basis.N_RATE, 6).T
        half_over_speed = 0.5 / ca.sqrt(speed2)
        span, chord = self.P("aero0.span"), self.P("aero0.chord")
        rate = rate_basis.evaluate(
            [E[r, :] for r in range(6)], sin_a, w[0] * span * half_over_speed,
            w[1] * chord * half_over_speed, w[2] * span * half_over_speed,
        )  # fmt: skip
        return ca.vertcat(*[clean[r] + ctrl[r] + rate[r] for r in range(6)])
