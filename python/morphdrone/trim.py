"""Steady level flight (trim) of a morphing-wing drone, and its speed envelope.

A drone trims at a speed when some pitch attitude, thrust and symmetric wing deflection balance
the forces along x and z and the pitching moment (not the propeller's reaction torque in roll,
which needs asymmetric deflection: a relaxation, erring towards "flies") with every limit the
trajectory optimisation imposes on a knot held: angles of attack of every body within their
bounds, thrust within the propulsion unit's, joint positions within their range and the torque
that holds each wing within its servomotor's. It is evaluated with the same generated knot
function as the optimiser (zero accelerations and rates, wind included): the optimiser's model,
not a separate one.

A drone without a tail balances its pitching moment only through its wing placement and
morphing; many random designs of the paper's space cannot, at any speed, and cannot sustain
flight at all. ``flight_envelope`` finds this in about a second, where a trajectory optimisation
runs to its iteration limit; the co-design's ``precheck`` uses it to judge such designs without
flying them. The search for a trim is local (least squares from a few starts per speed), so it
could miss one that exists: docs/codesign.md has how often it agreed with the optimiser.

    from morphdrone.trim import flight_envelope
    env = flight_envelope(load_example("twist"))
    env.feasible, env.speeds          # can it fly level, and at which speeds
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .model import Model
from .model.knot import knot_variable_sizes, output_sizes, previous_variable_sizes

# a trim holds when the force residuals are below this fraction of the weight (and the moment
# below it times weight x chord) and no limit is exceeded
TRIM_TOLERANCE = 1e-4


def _offsets(sizes):
    out, k = {}, 0
    for name, n in sizes:
        out[name] = (k, n)
        k += n
    return out, k


@dataclass
class SteadyFlight:
    """One trim: the state found at `speed` (ground speed along x, level) and whether it holds."""

    speed: float
    feasible: bool
    pitch: float  # nose-up attitude [deg]
    thrust: float  # [N]
    joint_positions: np.ndarray  # per wing, the same on both (mirror) [rad]
    joint_torques: np.ndarray  # holding torques, right wing then left [N m]
    angles_of_attack: np.ndarray  # fuselage, right wing, left wing [deg]
    residual: float  # largest scaled imbalance or limit excess (0 when feasible)
    limiting: str  # what is out of balance or beyond its limit at the best point ("" if none)
    unknowns: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)


@dataclass
class FlightEnvelope:
    """Trims over a range of speeds; `feasible` when the drone can fly level at one of them."""

    design: str
    trims: list[SteadyFlight] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return any(t.feasible for t in self.trims)

    @property
    def speeds(self) -> list[float]:
        return [t.speed for t in self.trims if t.feasible]

    def reason(self) -> str:
        """Why it cannot fly level (empty when it can): the limit at the closest trim."""
        if self.feasible or not self.trims:
            return ""
        best = min(self.trims, key=lambda t: t.residual)
        lo, hi = self.trims[0].speed, self.trims[-1].speed
        return (
            f"no steady level flight between {lo:g} and {hi:g} m/s (closest at {best.speed:g} "
            f"m/s: {best.limiting})"
        )


class _Trimmer:
    """The knot function of one model set up for level flight; unknowns are pitch, thrust and
    the per-wing joint positions."""

    def __init__(self, model: Model):
        from . import _core

        desc = model.description
        if not model.variant.supports_trim:
            raise ValueError(f"trim: only morphing-wing designs, not variant {model.variant.key} "
                             "(a fixed wing has control surfaces)")  # fmt: skip
        self._knot = _core.knot
        self.model = model
        self.jpw = desc.joints_per_wing
        self.nj = 2 * self.jpw
        self.xo, self.nx = _offsets(knot_variable_sizes(self.nj))
        self.yo, _ = _offsets(output_sizes(self.nj))
        _, self.nxp = _offsets(previous_variable_sizes(self.nj))
        joints = desc.joints
        right, left = joints[: self.jpw], joints[self.jpw :]  # mirror joints: the same limits
        self.s_lo = np.array([max(r.position_limits[0], q.position_limits[0])
                              for r, q in zip(right, left, strict=True)])  # fmt: skip
        self.s_hi = np.array([min(r.position_limits[1], q.position_limits[1])
                              for r, q in zip(right, left, strict=True)])  # fmt: skip
        self.torque_limit = np.array([j.servomotor.torque_limit for j in joints])
        self.thrust_limit = float(desc.propulsion.thrust_limit)
        self.alpha = np.radians([b.alpha_limits for b in desc.aero_bodies])
        self.weight = float(desc.total_mass() * model.environment.gravity)
        self.chord = max(float(desc.aero_bodies[1].chord), 0.05)

    def state(self, speed: float, z: np.ndarray) -> np.ndarray:
        pitch, thrust, s = z[0], z[1], z[2:]
        x = np.zeros(self.nx)

        def put(name, value):
            k, n = self.xo[name]
            x[k : k + n] = value

        put("v", [speed, 0.0, 0.0])
        # nose up by `pitch` about the base y axis (FLU: a negative rotation about y)
        put("q", [math.cos(pitch / 2), 0.0, -math.sin(pitch / 2), 0.0])
        put("u", [thrust])
        put("s", np.concatenate([s, s]))
        return x

    def outputs(self, speed: float, z: np.ndarray) -> np.ndarray:
        x = self.state(speed, z)
        xp, params = np.zeros(self.nxp), self.model.parameters
        y = np.asarray(self._knot(self.jpw, x, xp, 0.1, params)).ravel()
        k, n = self.yo["air_velocity"]
        ka, _ = self.xo["air_velocity"]
        x[ka : ka + n] -= y[k : k + n]  # the lifted air velocities, consistent
        return np.asarray(self._knot(self.jpw, x, xp, 0.1, params)).ravel()

    def residual(self, speed: float, z: np.ndarray) -> tuple[np.ndarray, list[str]]:
        y = self.outputs(speed, z)
        dyn = y[: 6 + self.nj]
        r = [dyn[0] / self.weight, dyn[2] / self.weight, dyn[4] / (self.weight * self.chord)]
        names = [f"force along x off by {100 * abs(r[0]):.1f}% of the weight",
                 f"force along z off by {100 * abs(r[1]):.1f}% of the weight",
                 f"pitching moment off by {100 * abs(r[2]):.1f}% of weight x chord"]  # fmt: skip
        tau = dyn[6:]
        for j in range(self.nj):  # the joint rows with tau = 0: the torque that holds the wing
            r.append(max(0.0, abs(tau[j]) / self.torque_limit[j] - 1.0))
            names.append(f"holding torque of joint {j} ({abs(tau[j]):.3g} > "
                         f"{self.torque_limit[j]:.3g} N m)")  # fmt: skip
        k, _ = self.yo["aero_angles"]
        for b, body in enumerate(("fuselage", "right wing", "left wing")):
            a = y[k + 2 * b]
            lo, hi = self.alpha[b]
            r.append(max(0.0, a - hi, lo - a) * 10.0)
            names.append(f"angle of attack of the {body} ({math.degrees(a):.1f} deg, allowed "
                         f"{math.degrees(lo):.0f}..{math.degrees(hi):.0f})")  # fmt: skip
        return np.array(r), names


def steady_flight(
    model: Model, speed: float, trimmer: _Trimmer | None = None, start: np.ndarray | None = None
) -> SteadyFlight:
    """The best level-flight trim of `model` at ground speed `speed` [m/s]; `start` (pitch [rad],
    thrust, joint positions) is tried first, e.g. the trim at a neighbouring speed."""
    from scipy.optimize import least_squares

    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"trim: speed must be a finite number > 0, got {speed!r}")
    t = trimmer or _Trimmer(model)
    lo = np.concatenate([[-0.5, 0.0], t.s_lo])
    hi = np.concatenate([[0.5, t.thrust_limit], t.s_hi])
    best = None
    # a few starts: the given one, level with neutral wings, nose up and deflected wings
    starts = [] if start is None else [np.asarray(start, dtype=float)]
    starts.append(np.concatenate([[0.05, 0.3 * t.thrust_limit], np.zeros(t.jpw)]))
    starts.append(np.concatenate([[0.2, 0.6 * t.thrust_limit], 0.3 * t.s_hi]))
    for z0 in starts:
        z0 = np.clip(z0, lo, hi)
        sol = least_squares(lambda z: t.residual(speed, z)[0], z0, bounds=(lo, hi),
                            x_scale=np.maximum(hi - lo, 1e-3), xtol=1e-10, ftol=1e-12,
                            gtol=1e-12, max_nfev=60)  # fmt: skip
        r, names = t.residual(speed, sol.x)
        worst = float(np.max(np.abs(r)))
        if best is None or worst < best[0]:
            best = (worst, sol.x, r, names)
        if worst < TRIM_TOLERANCE:
            break
    worst, z, r, names = best
    y = t.outputs(speed, z)
    k, _ = t.yo["aero_angles"]
    return SteadyFlight(
        speed=float(speed),
        feasible=worst < TRIM_TOLERANCE,
        pitch=math.degrees(z[0]),
        thrust=float(z[1]),
        joint_positions=np.array(z[2:]),
        joint_torques=np.array(y[6 : 6 + t.nj]),
        angles_of_attack=np.degrees(y[k : k + 6 : 2]),
        residual=0.0 if worst < TRIM_TOLERANCE else worst,
        unknowns=np.array(z),
        limiting="" if worst < TRIM_TOLERANCE else names[int(np.argmax(np.abs(r)))],
    )


def flight_envelope(
    design, speeds=None, environment=None, stop_at_first: bool = False
) -> FlightEnvelope:
    """Trims of a design (a Design, ModelDescription or Model) over `speeds` (default 4 m/s to
    the speed limit in 1 m/s steps), in `environment` (a model.Environment; default or, for a
    Model, its own). With `stop_at_first` it ends at the first speed that trims
    (trying them from the middle of the range outwards), which is all a yes/no check needs."""
    if speeds is not None and len(speeds) == 0:
        raise ValueError("trim: no speeds given")
    model = design if isinstance(design, Model) else Model(design, environment)
    t = _Trimmer(model)
    if speeds is None:
        speeds = np.arange(4.0, float(model.description.speed_limit) + 1e-9, 1.0)
    speeds = [float(v) for v in speeds]
    middle = 0.5 * (min(speeds) + max(speeds)) if speeds else 0.0
    order = sorted(speeds, key=lambda v: abs(v - middle)) if stop_at_first else speeds
    env = FlightEnvelope(design=model.description.name)
    start = None
    for v in order:  # each speed starts from the trim at the previous one
        trim = steady_flight(model, v, t, start)
        start = trim.unknowns
        env.trims.append(trim)
        if stop_at_first and trim.feasible:
            break
    env.trims.sort(key=lambda tr: tr.speed)
    return env
