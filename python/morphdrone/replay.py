"""Re-simulation of a planned trajectory: its controls flown open loop through the continuous
multibody dynamics with a fine RK4 integrator, to check the optimiser's discretisation.

The optimiser integrates with backward Euler at its knots (tens of milliseconds apart). Here the
base is flown through the full multibody dynamics with the planned thrust (interpolated
linearly: it is a state of the plan) while the joints follow the planned joint accelerations,
as position-controlled servomotors would (constant over each knot interval, as in the plan):
replaying the joint torques open loop is ill-posed, since the light wing links turn a torque
error of a few mN m into runaway accelerations. The model is integrated with RK4 at `step` (1 ms
by default); the drift between the replayed and the planned base positions measures the
discretisation error plus the open loop's sensitivity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Model
from .solver import model_environment


@dataclass
class Replay:
    time: np.ndarray  # knot times [s]
    position: np.ndarray  # (3, N+1) replayed base positions at the knot times
    drift: np.ndarray  # (N+1,) distance to the planned position [m]; NaN after a divergence
    diverged_at: float | None = None  # time [s] the open loop blew up (state not finite), if so

    @property
    def max_drift(self) -> float:
        return float(np.nanmax(self.drift)) if self.diverged_at is None else float("inf")


def _rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def _quat_rate(q: np.ndarray, w_body: np.ndarray) -> np.ndarray:
    qw, qv = q[0], q[1:]
    return 0.5 * np.concatenate([[-qv @ w_body], qw * w_body + np.cross(qv, w_body)])


def replay(design, scenario, trajectory, step: float = 1e-3) -> Replay:
    """Fly `trajectory`'s thrust and joint motion open loop from its initial state with RK4."""
    model = Model(design, model_environment(scenario))
    nj = model.n_joints
    t_knots = np.asarray(trajectory.time)
    thrust = np.asarray(trajectory.thrust)

    s_ddot = np.asarray(trajectory.joint_accelerations).reshape(nj, -1)

    def derivative(t: float, state: np.ndarray, k: int) -> np.ndarray:
        qpos, qvel = state[: 7 + nj], state[7 + nj :]
        qpos = qpos.copy()
        qpos[3:7] /= np.linalg.norm(qpos[3:7])
        u = float(np.interp(t, t_knots, thrust))
        M = model.mass_matrix(qpos)
        h = model.bias(qpos, qvel)
        f = model.aero(qpos, qvel).generalized_force.copy()
        f[:6] += model.propulsion_wrench(u)  # the propeller is on the base link
        acc_joints = s_ddot[:, k]  # backward Euler: the rate of interval k is the one at knot k
        # base rows: M_bb a_b = f_b - h_b - M_bj s_ddot
        acc_base = np.linalg.solve(M[:6, :6], f[:6] - h[:6] - M[:6, 6:] @ acc_joints)
        acc = np.concatenate([acc_base, acc_joints])
        R = _rotation(qpos[3:7])
        dq = np.concatenate([R @ qvel[:3], _quat_rate(qpos[3:7], qvel[3:6]), qvel[6:]])
        return np.concatenate([dq, acc])

    q0 = np.asarray(trajectory.quaternion)[:, 0]
    R0 = _rotation(q0)
    state = np.concatenate([
        np.asarray(trajectory.position)[:, 0], q0, np.asarray(trajectory.joint_positions)[:, 0]
        if nj else np.zeros(0),
        R0.T @ np.asarray(trajectory.velocity)[:, 0],
        R0.T @ np.asarray(trajectory.angular_velocity)[:, 0],
        np.asarray(trajectory.joint_velocities)[:, 0] if nj else np.zeros(0),
    ])  # fmt: skip
    positions = [state[:3].copy()]
    t = 0.0
    diverged_at = None
    for k in range(1, t_knots.size):
        if diverged_at is not None:
            positions.append(np.full(3, np.nan))
            continue
        n_steps = max(1, int(np.ceil((t_knots[k] - t_knots[k - 1]) / step)))
        h = (t_knots[k] - t_knots[k - 1]) / n_steps
        for _ in range(n_steps):
            if not np.all(np.isfinite(state)) or np.abs(state).max() > 1e6:
                diverged_at = t
                break
            try:
                k1 = derivative(t, state, k)
                k2 = derivative(t + h / 2, state + h / 2 * k1, k)
                k3 = derivative(t + h / 2, state + h / 2 * k2, k)
                k4 = derivative(t + h, state + h * k3, k)
            except ValueError:  # the model refuses non-finite states: the open loop blew up
                diverged_at = t
                break
            state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            state[3:7] /= np.linalg.norm(state[3:7])
            t += h
        positions.append(state[:3].copy() if diverged_at is None else np.full(3, np.nan))
    pos = np.array(positions).T
    drift = np.linalg.norm(pos - np.asarray(trajectory.position), axis=0)
    return Replay(t_knots, pos, drift, diverged_at)
