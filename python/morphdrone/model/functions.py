"""The model functions of the Python and C++ `Model` API, for one variant.

Inputs follow Pinocchio's free-flyer conventions so that results can be compared with it directly:
``qpos = [p, quaternion (w x y z), s]``, ``qvel = [v, omega, s_dot]`` in base coordinates and
``qacc`` its time derivative (spatial acceleration).
"""

from __future__ import annotations

import casadi as ca

from .symbolic import TreeModel, quat_to_rotation

SX = ca.SX


def _base_state(model: TreeModel, qpos, qvel):
    R = quat_to_rotation(qpos[3:7])
    return R, qpos[0:3], qpos[7:], qvel[0:3], qvel[3:6], qvel[6:]


def model_functions(model: TreeModel) -> list[ca.Function]:
    nj = model.nj
    nq, nv = 7 + nj, 6 + nj
    qpos, qvel, qacc = SX.sym("qpos", nq), SX.sym("qvel", nv), SX.sym("qacc", nv)
    params = model.params
    R, p, s, v, w, s_dot = _base_state(model, qpos, qvel)
    g = ca.vertcat(0, 0, model.P("gravity"))

    def rnea(acc, vel_v, vel_w, vel_s, external=None, gravity=True):
        a_b = acc[0:3] + ca.cross(vel_w, vel_v)  # classical from spatial acceleration
        if gravity:
            a_b = a_b + R.T @ g
        return model.rnea(s, vel_v, vel_w, vel_s, a_b, acc[3:6], acc[6:], external)

    tau = rnea(qacc, v, w, s_dot)
    zero_v = SX.zeros(3)
    M = ca.jacobian(rnea(qacc, zero_v, zero_v, SX.zeros(nj), gravity=False), qacc)
    bias = rnea(SX.zeros(nv), v, w, s_dot)
    if nj:
        bias = bias + ca.vertcat(SX.zeros(6), model.friction(s_dot))

    Rs, ps = model.forward_kinematics(R, p, s)
    frames = model.frames(Rs, ps)
    frame_pos = ca.horzcat(*[f[1] for f in frames])
    frame_rot = ca.horzcat(*[ca.reshape(f[0], 9, 1) for f in frames])
    points = ca.horzcat(*model.collision_points(Rs, ps))

    # world velocities of the frame origins and of the frames' rotation, linear in qvel
    vs, ws, _ = model.link_velocities(s, v, w, s_dot)
    jac_rows = []
    links = [*model.aero_links, 0]
    for fi, (_, pf) in enumerate(frames):
        li = links[fi]
        r_local = Rs[li].T @ (pf - ps[li])
        v_world = Rs[li] @ (vs[li] + ca.cross(ws[li], r_local))
        w_world = Rs[li] @ ws[li]
        jac_rows.append(ca.jacobian(ca.vertcat(v_world, w_world), qvel))
    jacobians = ca.vertcat(*jac_rows)  # (6 * 4) x nv

    external, angles = model.aero_wrenches(Rs, vs, ws, s)
    zero_acc = SX.zeros(nv)
    generalized_aero = rnea(zero_acc, v, w, s_dot) - rnea(zero_acc, v, w, s_dot, external)
    alpha_beta = ca.vertcat(*[a for pair in angles for a in pair])

    tau_in, thrust = SX.sym("tau", nj), SX.sym("thrust")
    fp, n_p = model.propeller_wrench(thrust)
    joint_power = model.joint_power(s_dot, tau_in)
    powers = ca.vertcat(model.propeller_power(thrust), *joint_power)

    pre = f"md_model_{model.key}_"
    functions = [
        ca.Function(pre + "rnea", [qpos, qvel, qacc, params], [tau]),
        ca.Function(pre + "mass_matrix", [qpos, params], [M]),
        ca.Function(pre + "bias", [qpos, qvel, params], [bias]),
        ca.Function(pre + "kinematics", [qpos, params], [frame_pos, frame_rot, points]),
        ca.Function(pre + "frame_jacobians", [qpos, qvel, params], [jacobians]),
        ca.Function(pre + "aero", [qpos, qvel, params], [generalized_aero, alpha_beta]),
        ca.Function(pre + "propulsion", [thrust, params], [ca.vertcat(fp, n_p)]),
        ca.Function(pre + "power", [qvel, tau_in, thrust, params], [powers]),
    ]
    # dense outputs: the C++ side reads them as plain column-major arrays
    return [
        ca.Function(f.name(), f.sx_in(), [ca.densify(o) for o in f.call(f.sx_in())])
        for f in functions
    ]
