"""The generated model against Pinocchio, and its derivatives against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from morphdrone.design import Design, JointSpec, WingGeometry  # noqa: E402
from morphdrone.design.design import joint_name  # noqa: E402
from morphdrone.model import Model  # noqa: E402
from morphdrone.model.knot import knot_variable_sizes, previous_variable_sizes  # noqa: E402

KIND_CHAINS = {
    0: (),
    1: ("sweep",),
    2: ("twist", "dihedral"),
    3: ("sweep", "dihedral", "twist"),
}
SERVOS = ("XL330-M288-T", "XC330-M181-T", "XM430-W210")


def make_design(n: int) -> Design:
    return Design(
        wing=WingGeometry(chord=0.2, aspect_ratio=4.5, x=-0.3, z=0.01, roll=4, pitch=-2, yaw=6),
        joints=tuple(JointSpec(k, SERVOS[i]) for i, k in enumerate(KIND_CHAINS[n])),
        propulsion_unit="T-LF40 2450kv T-5150R propeller",
        name=f"test_n{n}",
    )


def pinocchio_model(design: Design):
    model = pin.buildModelFromXML(design.to_urdf(), pin.JointModelFreeFlyer())
    return model, model.createData()


def our_joint_order(design: Design) -> list[str]:
    return [joint_name(k, j.kind, side) for side in ("right", "left") for k, j in
            enumerate(design.joints)]  # fmt: skip


def index_maps(design: Design, pmodel):
    """Pinocchio's q and v indices of our joint order."""
    iq, iv = [], []
    for name in our_joint_order(design):
        jid = pmodel.getJointId(name)
        iq.append(pmodel.joints[jid].idx_q)
        iv.append(pmodel.joints[jid].idx_v)
    return np.array(iq, dtype=int), np.array(iv, dtype=int)


def random_state(rng, nj: int):
    qpos = np.zeros(7 + nj)
    qpos[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    qpos[7:] = rng.uniform(-0.5, 0.5, nj)
    qvel = rng.normal(size=6 + nj)
    qacc = rng.normal(size=6 + nj)
    return qpos, qvel, qacc


def to_pinocchio(qpos, qvel, iq, iv, pmodel):
    q = np.zeros(pmodel.nq)
    q[:3] = qpos[:3]
    q[3:7] = [qpos[4], qpos[5], qpos[6], qpos[3]]  # x y z w
    v = np.zeros(pmodel.nv)
    v[:6] = qvel[:6]
    q[iq] = qpos[7:]
    v[iv] = qvel[6:]
    return q, v


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_dynamics_match_pinocchio(n):
    design = make_design(n)
    model = Model(design.to_description(aero="zeros"))
    pmodel, pdata = pinocchio_model(design)
    pmodel.gravity.linear = np.array([0, 0, -9.81])
    iq, iv = index_maps(design, pmodel)
    perm = np.concatenate([np.arange(6), iv])  # our v index -> Pinocchio's
    rng = np.random.default_rng(n)
    friction = np.array([j.servomotor.viscous_friction for j in model.description.joints])
    for _ in range(100):
        qpos, qvel, qacc = random_state(rng, 2 * n)
        q, v = to_pinocchio(qpos, qvel, iq, iv, pmodel)
        a = np.zeros(pmodel.nv)
        a[perm] = qacc
        M_pin = pin.crba(pmodel, pdata, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        M = model.mass_matrix(qpos)
        M_ref = M_pin[np.ix_(perm, perm)]
        assert np.linalg.norm(M - M_ref) <= 1e-9 * np.linalg.norm(M_ref)
        h_pin = pin.rnea(pmodel, pdata, q, v, np.zeros(pmodel.nv))[perm]
        h = model.bias(qpos, qvel)
        h_ref = h_pin + np.concatenate([np.zeros(6), friction * qvel[6:]])
        assert np.linalg.norm(h - h_ref) <= 1e-9 * np.linalg.norm(h_ref)
        tau_pin = pin.rnea(pmodel, pdata, q, v, a)[perm]
        tau = model.rnea(qpos, qvel, qacc)
        assert np.linalg.norm(tau - tau_pin) <= 1e-9 * np.linalg.norm(tau_pin)


@pytest.mark.parametrize("n", [1, 3])
def test_kinematics_and_jacobians_match_pinocchio(n):
    design = make_design(n)
    model = Model(design.to_description(aero="zeros"))
    pmodel, pdata = pinocchio_model(design)
    iq, iv = index_maps(design, pmodel)
    perm = np.concatenate([np.arange(6), iv])
    frames = ["aero_frame_fuselage", "aero_frame_right_wing", "aero_frame_left_wing", "prop_frame"]
    points = ["collision_nose", "collision_tail", "collision_right_wing_leading_edge",
              "collision_right_wing_trailing_edge", "collision_left_wing_leading_edge",
              "collision_left_wing_trailing_edge"]  # fmt: skip
    rng = np.random.default_rng(10 + n)
    for _ in range(20):
        qpos, qvel, _ = random_state(rng, 2 * n)
        q, v = to_pinocchio(qpos, qvel, iq, iv, pmodel)
        pin.forwardKinematics(pmodel, pdata, q, v)
        pin.updateFramePlacements(pmodel, pdata)
        pin.computeJointJacobians(pmodel, pdata, q)
        kin = model.kinematics(qpos)
        J = model.frame_jacobians(qpos)
        for i, name in enumerate(frames):
            fid = pmodel.getFrameId(name)
            np.testing.assert_allclose(kin.frame_positions[i], pdata.oMf[fid].translation,
                                       atol=1e-12)  # fmt: skip
            np.testing.assert_allclose(kin.frame_rotations[i], pdata.oMf[fid].rotation, atol=1e-12)
            Jp = pin.getFrameJacobian(pmodel, pdata, fid, pin.LOCAL_WORLD_ALIGNED)[:, perm]
            # Pinocchio's free-flyer velocity is local: our rows map qvel the same way
            np.testing.assert_allclose(J[6 * i : 6 * i + 6], Jp, atol=1e-10)
        for i, name in enumerate(points):
            fid = pmodel.getFrameId(name)
            np.testing.assert_allclose(kin.collision_points[:, i], pdata.oMf[fid].translation,
                                       atol=1e-12)  # fmt: skip


def knot_point(rng, model: Model):
    """A knot in plausible flight: forward speed, small angles, so every function is smooth."""
    nj = model.n_joints
    sizes = dict(knot_variable_sizes(nj))
    parts = {name: rng.normal(scale=0.1, size=size) for name, size in knot_variable_sizes(nj)}
    parts["v"] = np.array([10.0, 0.5, -0.3]) + rng.normal(scale=0.2, size=3)
    q = np.array([1.0, 0.02, 0.05, -0.03]) + rng.normal(scale=0.02, size=4)
    parts["q"] = q / np.linalg.norm(q)
    parts["u"] = np.array([2.0])
    parts["air_velocity"] = np.tile([11.0, 0.3, 0.4], 3) + rng.normal(scale=0.2, size=9)
    x = np.concatenate([parts[name] for name in sizes])
    xprev_parts = {name: parts[name] + rng.normal(scale=0.01, size=size)
                   for name, size in previous_variable_sizes(nj)}  # fmt: skip
    xp = np.concatenate([xprev_parts[name] for name, _ in previous_variable_sizes(nj)])
    return x, xp, 0.05


@pytest.mark.parametrize("n", [0, 2, 3])
def test_knot_derivatives_match_finite_differences(n):
    from morphdrone import _core

    rng = np.random.default_rng(100 + n)
    model = Model(make_design(n).to_description(aero="zeros"))
    params = model.parameters.copy()
    # non-zero aerodynamic coefficients so the aerodynamic terms are exercised
    from morphdrone.model.parameters import ParameterLayout

    layout = ParameterLayout(n)
    for b in range(3):  # the basis part and the rate terms (the body rates' damping)
        for block in ("coefficients", "rate_coefficients"):
            k, size = layout.offsets[f"aero{b}.{block}"]
            params[k : k + size] = rng.normal(scale=0.05, size=size)
    x, xp, dt = knot_point(rng, model)
    z = np.concatenate([x, xp, [dt]])
    nx, nxp = x.size, xp.size

    def y_of(zz):
        return _core.knot(n, zz[:nx], zz[nx : nx + nxp], zz[-1], params)[:, 0]

    def jac_of(zz):
        return _core.knot_jacobian(n, zz[:nx], zz[nx : nx + nxp], zz[-1], params)

    J = jac_of(z)
    h = 1e-6
    J_fd = np.zeros_like(J)
    for i in range(z.size):
        e = np.zeros(z.size)
        e[i] = h
        J_fd[:, i] = (y_of(z + e) - y_of(z - e)) / (2 * h)
    assert np.max(np.abs(J - J_fd)) <= 1e-5 * max(1.0, np.max(np.abs(J)))

    lam = rng.normal(size=J.shape[0])
    # the coefficient outputs are values for the result, left out of the Lagrangian
    from morphdrone.model.knot import output_sizes

    k = 0
    for name, size in output_sizes(model.n_joints):
        if name == "aero_coefficients":
            lam[k : k + size] = 0.0
        k += size
    H = _core.knot_hessian(n, x, xp, dt, params, lam)
    H = np.tril(H) + np.tril(H, -1).T
    H_fd = np.zeros_like(H)
    for i in range(z.size):
        e = np.zeros(z.size)
        e[i] = h
        H_fd[:, i] = (jac_of(z + e).T @ lam - jac_of(z - e).T @ lam) / (2 * h)
    assert np.max(np.abs(H - H_fd)) <= 1e-5 * max(1.0, np.max(np.abs(H)))


# ---- the aerodynamic wrenches mapped into the dynamics -----------------------------------------

AERO_FRAMES = ("aero_frame_fuselage", "aero_frame_right_wing", "aero_frame_left_wing")


def aero_body_wrenches(model: Model):
    """CasADi function (qpos, qvel, params) -> 6 x 3: per aerodynamic body (fuselage, right wing,
    left wing), the force and the moment about its aerodynamic frame's origin, in that frame's
    coordinates, from the same symbolic model the generated code is built from."""
    import casadi as ca
    from morphdrone.model.symbolic import quat_to_rotation

    sym = model.variant.symbolic()
    qpos, qvel = ca.SX.sym("qpos", model.nq), ca.SX.sym("qvel", model.nv)
    s, s_dot = qpos[7:], qvel[6:]
    Rs, ps = sym.forward_kinematics(quat_to_rotation(qpos[3:7]), qpos[:3], s)
    vs, ws, _ = sym.link_velocities(s, qvel[:3], qvel[3:6], s_dot)
    columns = []
    for b, va in enumerate(sym.aero_relative_velocities(Rs, vs, ws)):
        f_link, m_link = sym.aero_wrench(b, va, sym.aero_coefficients(b, va, s))
        Ra, pa = sym.aero_frame(b)  # the body's frame in its link: back from the link origin
        columns.append(ca.vertcat(Ra.T @ f_link, Ra.T @ (m_link - ca.cross(pa, f_link))))
    return ca.Function("aero_body_wrenches", [qpos, qvel, sym.params], [ca.horzcat(*columns)])


def flight_state(rng, nj: int):
    """Forward flight at 8-14 m/s with attitudes, rates and joint angles well inside the ranges the
    aerodynamic models are fitted over, so that every body has a wrench of its own."""
    qpos = np.zeros(7 + nj)
    qpos[:3] = rng.normal(size=3)
    rpy = rng.uniform(-0.3, 0.3, 3)
    cr, sr, cp, sp = np.cos(rpy[0] / 2), np.sin(rpy[0] / 2), np.cos(rpy[1] / 2), np.sin(rpy[1] / 2)
    cy, sy = np.cos(rpy[2] / 2), np.sin(rpy[2] / 2)
    qpos[3:7] = [cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                 cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy]  # fmt: skip
    qpos[7:] = rng.uniform(-0.15, 0.15, nj)
    qvel = np.concatenate([
        [rng.uniform(8, 14)], rng.normal(scale=0.8, size=2), rng.normal(scale=0.5, size=3),
        rng.normal(scale=0.5, size=nj)])  # fmt: skip
    return qpos, qvel


def check_aero_mapping(design: Design, pmodel, seed: int, frame_rotation: np.ndarray) -> None:
    """`frame_rotation`: Pinocchio's aerodynamic frames in ours (the same origins)."""
    model = Model(design)  # its shipped aerodynamic models
    pdata = pmodel.createData()
    iq, iv = index_maps(design, pmodel)
    perm = np.concatenate([np.arange(6), iv])
    wrenches = aero_body_wrenches(model)
    frames = [pmodel.getFrameId(name) for name in AERO_FRAMES]
    to_pinocchio_frame = np.kron(np.eye(2), frame_rotation.T)  # force and moment alike
    rng = np.random.default_rng(seed)
    for _ in range(5):
        qpos, qvel = flight_state(rng, model.n_joints)
        q, _ = to_pinocchio(qpos, qvel, iq, iv, pmodel)
        pin.computeJointJacobians(pmodel, pdata, q)
        pin.updateFramePlacements(pmodel, pdata)
        kin = model.kinematics(qpos)
        for b, fid in enumerate(frames):  # the wrench's reference point and axes
            np.testing.assert_allclose(pdata.oMf[fid].translation, kin.frame_positions[b],
                                       atol=1e-12)  # fmt: skip
            np.testing.assert_allclose(kin.frame_rotations[b].T @ pdata.oMf[fid].rotation,
                                       frame_rotation, atol=1e-12)  # fmt: skip
        W = np.array(wrenches(qpos, qvel, model.parameters))
        # each body's wrench is its own (not a copy of another's, and not negligible)
        assert np.all(np.linalg.norm(W[:3], axis=0) > 0.05), W
        expected = sum(
            pin.getFrameJacobian(pmodel, pdata, fid, pin.LOCAL)[:, perm].T
            @ (to_pinocchio_frame @ W[:, b])
            for b, fid in enumerate(frames)
        )
        ours = model.aero(qpos, qvel).generalized_force
        np.testing.assert_allclose(ours, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


@pytest.mark.parametrize("name", ["twist", "sweep_twist", "dihedral_sweep_twist"])
def test_aero_generalized_force_is_the_frame_jacobians_times_the_body_wrenches(name):
    """Our aero() output (the wrenches pushed through our Newton-Euler pass) equals, on the
    URDF we export, sum over bodies of Pinocchio's frame Jacobian (LOCAL: the frame's own axes,
    about its origin) transposed times that body's wrench, for a shipped example with its shipped
    aerodynamic models."""
    from morphdrone.design import load_builtin

    design = load_builtin(name)
    check_aero_mapping(design, pinocchio_model(design)[0], seed=len(name), frame_rotation=np.eye(3))


def test_aero_generalized_force_of_opt1_on_its_published_urdf(reference_dir):
    """The same on the published opt1: Pinocchio reads the published URDF, not our export. Its
    aerodynamic frames have our origins and are ours rotated by pi about y (x back, z up;
    morphdrone.aero.conventions), so each wrench is rotated into them first."""
    urdf = reference_dir / "designs" / "opt1.urdf"
    if not urdf.is_file():
        pytest.skip(f"opt1's published URDF not found at {urdf}")
    design = Design.from_urdf(urdf, urdf.with_suffix(".toml"))
    pmodel = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    check_aero_mapping(design, pmodel, seed=1, frame_rotation=np.diag([-1.0, 1.0, -1.0]))
