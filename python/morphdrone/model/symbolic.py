"""The drone model in CasADi symbolics, written once: dynamics, kinematics, aerodynamics, power.

Conventions (see description.py for frames):

* Configuration ``qpos = [p (3, world), quaternion (4, w x y z, base to world), s (n_joints)]``.
* Velocity ``qvel = [v (3), omega (3), s_dot]`` with v and omega the base's linear velocity (of its
  origin) and angular velocity in BASE coordinates, as Pinocchio's free-flyer ("local").
* Joint order: right wing joints root to tip, then left wing joints.
* The inverse dynamics is a recursive Newton-Euler pass (Featherstone, body coordinates, classical
  accelerations), so the trajectory optimiser can impose M(q) nu_dot + h = [0; tau] + external
  forces as a residual without forming M or Jacobians; aerodynamic and propeller wrenches enter as
  external forces on their links.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from ..aero import basis, rate_basis
from .parameters import N_AERO_BODIES, N_COLLISION_POINTS_PER_BODY, ParameterLayout

SX = ca.SX


def skew(v):
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def quat_to_rotation(q):
    """Rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        ca.horzcat(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def quat_multiply(a, b):
    aw, av = a[0], a[1:4]
    bw, bv = b[0], b[1:4]
    return ca.vertcat(aw * bw - ca.dot(av, bv), aw * bv + bw * av + ca.cross(av, bv))


def quat_exp(phi):
    """Exp of a rotation vector as a quaternion, by its Taylor series: smooth at zero and exact to
    1e-11 for |phi| <= 0.1 rad (|omega| dt is at most 1 rad/s * 0.1 s in the optimiser)."""
    t2 = ca.dot(phi, phi)
    c = 1 - t2 / 8 + t2 * t2 / 384 - t2 * t2 * t2 / 46080
    s = 0.5 - t2 / 48 + t2 * t2 / 3840 - t2 * t2 * t2 / 645120
    return ca.vertcat(c, s * phi)


def axis_rotation(axis, angle):
    """Rodrigues' rotation about a unit axis."""
    K = skew(axis)
    return SX.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def _inertia(block):
    m, c = block[0], block[1:4]
    I = ca.vertcat(
        ca.horzcat(block[4], block[7], block[8]),
        ca.horzcat(block[7], block[5], block[9]),
        ca.horzcat(block[8], block[9], block[6]),
    )
    return m, c, I


def _rotation(block):
    return ca.reshape(block, 3, 3)


@dataclass
class Link:
    """One moving body of the tree, with its joint from the parent."""

    name: str
    parent: int  # index in the link list, -1 for the world (base link only)
    rotation: SX  # joint frame in the parent link frame, before the joint rotation
    translation: SX
    axis: SX | None  # None for the floating base
    inertia: tuple
    joint_index: int | None


class TreeModel(ABC):
    """The algorithms every variant shares, over its tree of links and its aerodynamic bodies:
    kinematics, velocities, the Newton-Euler pass, the aerodynamic and propeller wrenches, power
    and frames. A variant (SymbolicModel, fixed_wing.FixedWingModel) sets up its links and
    parameters and supplies what differs: `friction`, `joint_power` and `aero_coefficients`."""

    key: str  # the registry key that names the generated functions (model/variants.py)
    nj: int  # joints
    params: SX  # the symbolic parameter vector of the variant's layout
    P: Callable[[str], SX]  # a named block of params
    links: list[Link]
    aero_links: list[int]  # link of each aerodynamic body
    collision_links: list[int]  # link of each pair of collision points

    # ------------------------------------------------------------------ kinematics
    def forward_kinematics(self, R_base, p_base, s):
        """World rotation and position of every link."""
        Rs, ps = [R_base], [p_base]
        for link in self.links[1:]:
            R_joint = link.rotation @ axis_rotation(link.axis, s[link.joint_index])
            Rp, pp = Rs[link.parent], ps[link.parent]
            Rs.append(Rp @ R_joint)
            ps.append(pp + Rp @ link.translation)
        return Rs, ps

    def link_velocities(self, s, v_base, w_base, s_dot):
        """Linear velocity of each link origin and angular velocity, in link coordinates; also the
        joint rotations (child in parent)."""
        vs, ws, Rj = [v_base], [w_base], [SX.eye(3)]
        for link in self.links[1:]:
            R = link.rotation @ axis_rotation(link.axis, s[link.joint_index])
            vp, wp = vs[link.parent], ws[link.parent]
            Rj.append(R)
            ws.append(R.T @ wp + link.axis * s_dot[link.joint_index])
            vs.append(R.T @ (vp + ca.cross(wp, link.translation)))
        return vs, ws, Rj

    # ------------------------------------------------------------------ dynamics
    def rnea(self, s, v_base, w_base, s_dot, a_base, alpha_base, s_ddot, external=None):
        """Generalised forces [base wrench (force, moment) in base coordinates; joint torques].

        ``a_base`` is the CLASSICAL acceleration of the base origin in base coordinates, already
        including minus gravity; ``external`` maps link index -> (force, moment about the link
        origin) in link coordinates, subtracted from the inertial forces."""
        external = external or {}
        vs, ws, Rj = self.link_velocities(s, v_base, w_base, s_dot)
        accs, alphas = [a_base], [alpha_base]
        for i, link in enumerate(self.links[1:], start=1):
            R, t = Rj[i], link.translation
            ap, alp, wp = accs[link.parent], alphas[link.parent], ws[link.parent]
            jd = link.axis * s_dot[link.joint_index]
            alphas.append(R.T @ alp + link.axis * s_ddot[link.joint_index] + ca.cross(R.T @ wp, jd))
            accs.append(R.T @ (ap + ca.cross(alp, t) + ca.cross(wp, ca.cross(wp, t))))
        forces, moments = [], []
        for i, link in enumerate(self.links):
            m, c, I = link.inertia
            w, al = ws[i], alphas[i]
            a_com = accs[i] + ca.cross(al, c) + ca.cross(w, ca.cross(w, c))
            f = m * a_com
            n = I @ al + ca.cross(w, I @ w) + ca.cross(c, f)
            if i in external:
                fe, ne = external[i]
                f, n = f - fe, n - ne
            forces.append(f)
            moments.append(n)
        taus = [None] * self.nj
        for i in range(len(self.links) - 1, 0, -1):
            link = self.links[i]
            taus[link.joint_index] = ca.dot(link.axis, moments[i])
            fR = Rj[i] @ forces[i]
            forces[link.parent] = forces[link.parent] + fR
            moments[link.parent] = (
                moments[link.parent] + Rj[i] @ moments[i] + ca.cross(link.translation, fR)
            )
        return (
            ca.vertcat(forces[0], moments[0], *taus)
            if self.nj
            else ca.vertcat(forces[0], moments[0])
        )

    # ------------------------------------------------------------------ aerodynamics
    def aero_frame(self, b):
        pre = f"aero{b}"
        return _rotation(self.P(pre + ".rotation")), self.P(pre + ".translation")

    def aero_relative_velocities(self, R_links, v_links, w_links):
        """Velocity of each aerodynamic frame relative to the air, in its FRD coordinates.

        Also keeps each body's angular velocity in its aero frame (`aero_body_rates`) for the
        rate terms of `aero_coefficients`: the knot and the model functions both compute the air
        velocities from the link velocities before the coefficients."""
        wind = self.P("wind")
        out = []
        for b, li in enumerate(self.aero_links):
            Ra, pa = self.aero_frame(b)
            v_frame = v_links[li] + ca.cross(w_links[li], pa)
            out.append(Ra.T @ (v_frame - R_links[li].T @ wind))
        self._aero_body_rates = self.aero_body_rates(w_links)
        return out

    def aero_body_rates(self, w_links):
        """Angular velocity of each aerodynamic body in its FRD aero frame (its link's)."""
        return [self.aero_frame(b)[0].T @ w_links[li] for b, li in enumerate(self.aero_links)]

    @staticmethod
    def _flow_angles(va):
        u, v, w = va[0], va[1], va[2]
        vxz2 = u * u + w * w
        speed2 = vxz2 + v * v
        vxz, speed = ca.sqrt(vxz2), ca.sqrt(speed2)
        return u / vxz, w / vxz, vxz / speed, v / speed, speed2

    def aero_angles(self, va):
        """(alpha, beta) in radians: alpha = atan2(w, u), beta = asin(v / |V|)."""
        u, v, w = va[0], va[1], va[2]
        return ca.atan2(w, u), ca.asin(v / ca.sqrt(ca.dot(va, va)))

    def aero_wrench(self, b, va, C):
        """Wrench of body b on its link (force, moment about the link origin, link coordinates)
        from its relative air velocity and its six coefficients."""
        Ra, pa = self.aero_frame(b)
        pre = f"aero{b}"
        area, chord, span = self.P(pre + ".area"), self.P(pre + ".chord"), self.P(pre + ".span")
        cos_a, sin_a, cos_b, sin_b, speed2 = self._flow_angles(va)
        CD, CL, CY, Cl, Cm, Cn = (C[i] for i in range(6))
        qS = 0.5 * self.P("air_density") * speed2 * area
        x_w = ca.vertcat(cos_a * cos_b, sin_b, sin_a * cos_b)
        y_w = ca.vertcat(-cos_a * sin_b, cos_b, -sin_a * sin_b)
        z_w = ca.vertcat(-sin_a, 0, cos_a)
        force = qS * (-CD * x_w + CY * y_w - CL * z_w)
        moment = qS * ca.vertcat(span * Cl, chord * Cm, span * Cn)
        f_link = Ra @ force
        return f_link, Ra @ moment + ca.cross(pa, f_link)

    def add_external(self, external, link, wrench):
        if link in external:
            external[link] = (external[link][0] + wrench[0], external[link][1] + wrench[1])
        else:
            external[link] = wrench

    def aero_wrenches(self, R_links, v_links, w_links, s=None):
        """Aerodynamic wrenches on the links (link index -> (force, moment)) and (alpha, beta) of
        each body, evaluated directly (not lifted)."""
        external, angles = {}, []
        for b, va in enumerate(self.aero_relative_velocities(R_links, v_links, w_links)):
            C = self.aero_coefficients(b, va, s)
            self.add_external(external, self.aero_links[b], self.aero_wrench(b, va, C))
            angles.append(self.aero_angles(va))
        return external, angles

    def propeller_wrench(self, thrust):
        """Thrust along the propeller axis and its reaction torque, on the base link."""
        Rp = _rotation(self.P("propeller.rotation"))
        pp = self.P("propeller.translation")
        axis = Rp[:, 0]
        f = thrust * axis
        n = ca.cross(pp, f) + self.P("propeller.torque_ratio") * thrust * axis
        return f, n

    # ------------------------------------------------------------------ power
    def smooth_positive(self, x):
        eps = self.P("power_smoothing")
        return 0.5 * (x + ca.sqrt(x * x + eps * eps))

    def propeller_power(self, thrust):
        c = self.P("propeller.power")
        return self.smooth_positive(c[0] + c[1] * thrust + c[2] * thrust * thrust)

    def collision_points(self, Rs, ps):
        pts = ca.reshape(self.P("collision_points"), 3, -1)
        out = []
        for body, li in enumerate(self.collision_links):
            for k in range(N_COLLISION_POINTS_PER_BODY):
                out.append(ps[li] + Rs[li] @ pts[:, body * N_COLLISION_POINTS_PER_BODY + k])
        return out

    def frames(self, Rs, ps):
        """World poses of the aerodynamic frames (3) and the propeller frame."""
        out = []
        for b, li in enumerate(self.aero_links):
            Ra, pa = self.aero_frame(b)
            out.append((Rs[li] @ Ra, ps[li] + Rs[li] @ pa))
        Rp = _rotation(self.P("propeller.rotation"))
        out.append((Rs[0] @ Rp, ps[0] + Rs[0] @ self.P("propeller.translation")))
        return out

    # ------------------------------------------------------------------ a variant's own
    @abstractmethod
    def friction(self, s_dot):
        """Viscous friction torque of each joint."""

    @abstractmethod
    def joint_power(self, s_dot, tau):
        """Electrical power of each servomotor."""

    @abstractmethod
    def aero_coefficients(self, b, va, s=None, w=None):
        """(C_D, C_L, C_Y, C_l, C_m, C_n) of aerodynamic body b."""


class SymbolicModel(TreeModel):
    """The morphing drone's expressions (joints per wing 0..3) over symbolic parameters."""

    """The expressions of one model variant (joints per wing 0..3) over symbolic parameters."""

    def __init__(self, joints_per_wing: int):
        self.n = joints_per_wing
        self.key = f"n{joints_per_wing}"  # names the generated functions (model/variants.py)
        self.nj = 2 * joints_per_wing
        self.layout = ParameterLayout(joints_per_wing)
        self.params = SX.sym("params", self.layout.size)
        P = lambda name: self.layout.get(self.params, name)  # noqa: E731
        self.P = P
        self.links: list[Link] = [
            Link("base", -1, SX.eye(3), SX.zeros(3), None, _inertia(P("base.inertia")), None)
        ]
        # last link of each wing: where its aerodynamic frame and collision points live
        self.wing_tip_link = {}
        j = 0
        for side in ("right", "left"):
            parent = 0
            for k in range(self.n):
                pre = f"{side}.joint{k}"
                self.links.append(
                    Link(
                        f"{side}_link{k}",
                        parent,
                        _rotation(P(pre + ".rotation")),
                        P(pre + ".translation"),
                        P(pre + ".axis"),
                        _inertia(P(pre + ".inertia")),
                        j,
                    )
                )
                parent = len(self.links) - 1
                j += 1
            self.wing_tip_link[side] = parent
        self.aero_links = [0, self.wing_tip_link["right"], self.wing_tip_link["left"]]
        self.collision_links = [0, self.wing_tip_link["right"], self.wing_tip_link["left"]]

    def friction(self, s_dot):
        return ca.vertcat(
            *[self.P(f"{side}.joint{k}.friction") * s_dot[j] for j, (side, k) in self._joints()]
        )

    def _joints(self):
        return enumerate([(side, k) for side in ("right", "left") for k in range(self.n)])

    def aero_coefficient_matrix(self, b):
        return ca.reshape(self.P(f"aero{b}.coefficients"), basis.N_BASIS, 6).T

    def aero_coefficients(self, b, va, s=None, w=None):
        """(C_D, C_L, C_Y, C_l, C_m, C_n) of body b at relative air velocity va (FRD) and body
        rates w (its angular velocity in its FRD aero frame; by default the one of the last
        `aero_relative_velocities`): the basis part plus the rate terms of
        `morphdrone.aero.rate_basis` in p b/2V, q c/2V, r b/2V. The joint positions s are an input
        for variants whose coefficients depend on them (control surfaces); the morphing variants'
        bodies do not use them."""
        if w is None:
            rates = getattr(self, "_aero_body_rates", None)
            if rates is None:
                raise ValueError(f"body {b}'s coefficients need its body rates: call "
                                 "aero_relative_velocities first or pass w")  # fmt: skip
            w = rates[b]
        cos_a, sin_a, cos_b, sin_b, speed2 = self._flow_angles(va)
        speed = ca.sqrt(speed2)
        pre = f"aero{b}"
        reynolds = self.P("air_density") * speed * self.P(pre + ".chord")
        reynolds = reynolds / self.P("air_viscosity")
        re_term = (reynolds - basis.REYNOLDS_OFFSET) ** basis.REYNOLDS_EXPONENT
        A = self.aero_coefficient_matrix(b)
        rows = [A[r, :] for r in range(6)]
        clean = basis.evaluate(rows, cos_a, sin_a, cos_b, sin_b, re_term)
        E = ca.reshape(self.P(pre + ".rate_coefficients"), rate_basis.N_RATE, 6).T
        half_over_speed = 0.5 / speed
        span, chord = self.P(pre + ".span"), self.P(pre + ".chord")
        rate = rate_basis.evaluate(
            [E[r, :] for r in range(6)], sin_a, w[0] * span * half_over_speed,
            w[1] * chord * half_over_speed, w[2] * span * half_over_speed,
        )  # fmt: skip
        return ca.vertcat(*[clean[r] + rate[r] for r in range(6)])

    def joint_power(self, s_dot, tau):
        """Electrical power of each servomotor: mechanical tau * s_dot plus copper loss, no
        regeneration. tau is the motor torque, which also overcomes the joint friction."""
        return [
            self.smooth_positive(
                tau[j] * s_dot[j] + self.P(f"{side}.joint{k}.copper_loss") * tau[j] * tau[j]
            )
            for j, (side, k) in self._joints()
        ]


assert N_AERO_BODIES == 3
