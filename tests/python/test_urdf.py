"""URDF export/import: Pinocchio dynamics of our URDF against the published URDFs, and the
exported URDF against `to_description()` (the same model)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from morphdrone.design import Design, DesignError, example_names, load_example
from morphdrone.design.design import forward_kinematics

pin = pytest.importorskip("pinocchio")

PUBLISHED = ("opt1", "opt2", "opt3", "opt4")
TOL = 1e-6


def _model(xml: str):
    model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    return model, model.createData()


def _joint_dofs(model) -> dict[str, int]:
    """Velocity index of every revolute joint, by name."""
    return {
        model.names[j]: model.joints[j].idx_v
        for j in range(2, model.njoints)  # 0 universe, 1 free-flyer
    }


def _random_state(rng, nj: int) -> tuple[np.ndarray, np.ndarray]:
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = np.concatenate([rng.normal(size=3), quat, rng.uniform(-0.5, 0.5, nj)])
    v = rng.normal(size=6 + nj)
    return q, v


def _reorder(q_ours, v_ours, ours_idx, pub_idx, names, nq_free=7, nv_free=6):
    """q, v of the published model from ours (joints matched by name)."""
    q = q_ours.copy()
    v = v_ours.copy()
    for n in names:
        q[nq_free + pub_idx[n] - nv_free] = q_ours[nq_free + ours_idx[n] - nv_free]
        v[pub_idx[n]] = v_ours[ours_idx[n]]
    return q, v


@pytest.mark.parametrize("name", PUBLISHED)
def test_pinocchio_dynamics_match_published(name: str, reference_dir: Path) -> None:
    urdf = reference_dir / "designs" / f"{name}.urdf"
    design = Design.from_urdf(urdf, reference_dir / "designs" / f"{name}.toml")
    ours, od = _model(design.to_urdf())
    pub, pd = _model(urdf.read_text())
    assert ours.nv == pub.nv
    oi, pi_ = _joint_dofs(ours), _joint_dofs(pub)
    revolute = sorted(oi)
    assert revolute == sorted(pi_)
    # a permutation matrix P with v_pub = P v_ours
    P = np.zeros((ours.nv, ours.nv))
    P[:6, :6] = np.eye(6)
    for n in revolute:
        P[pi_[n], oi[n]] = 1.0
    mass_ours = sum(i.mass for i in ours.inertias)
    mass_pub = sum(i.mass for i in pub.inertias)
    assert abs(mass_ours - mass_pub) <= TOL * mass_pub
    assert abs(mass_ours - design.mass_properties().mass) <= 1e-12
    rng = np.random.default_rng(1)
    worst_m = worst_h = 0.0
    for _ in range(10):
        q, v = _random_state(rng, ours.nv - 6)
        qp, vp = _reorder(q, v, oi, pi_, revolute)
        M_o = pin.crba(ours, od, q)
        M_o = np.triu(M_o) + np.triu(M_o, 1).T
        M_p = pin.crba(pub, pd, qp)
        M_p = np.triu(M_p) + np.triu(M_p, 1).T
        M_p_in_ours = P.T @ M_p @ P
        worst_m = max(worst_m, np.linalg.norm(M_o - M_p_in_ours) / np.linalg.norm(M_p))
        h_o = pin.rnea(ours, od, q, v, np.zeros(ours.nv))
        h_p = P.T @ pin.rnea(pub, pd, qp, vp, np.zeros(pub.nv))
        assert np.allclose(h_o, pin.nonLinearEffects(ours, od, q, v), atol=1e-12)
        worst_h = max(worst_h, np.linalg.norm(h_o - h_p) / np.linalg.norm(h_p))
    print(f"{name}: max relative |dM| {worst_m:.2e}, |dh| {worst_h:.2e}")
    assert worst_m < TOL
    assert worst_h < TOL


@pytest.mark.parametrize("name", PUBLISHED)
def test_wing_kinematics_match_published(name: str, reference_dir: Path) -> None:
    """Same wing pose (and collision points, aero frame origins) for the same joint angles."""
    urdf = reference_dir / "designs" / f"{name}.urdf"
    design = Design.from_urdf(urdf, reference_dir / "designs" / f"{name}.toml")
    ours, od = _model(design.to_urdf())
    pub, pd = _model(urdf.read_text())
    oi, pi_ = _joint_dofs(ours), _joint_dofs(pub)
    rng = np.random.default_rng(2)
    pairs = {
        "right_wing": "right_wing",
        "left_wing": "left_wing",
        "collision_right_wing_leading_edge": "collision_frame_3",
        "collision_right_wing_trailing_edge": "collision_frame_2",
        "collision_left_wing_leading_edge": "collision_frame_5",
        "collision_left_wing_trailing_edge": "collision_frame_4",
        "collision_nose": "collision_frame_0",
        "collision_tail": "collision_frame_1",
        "aero_frame_right_wing": "aero_frame_right_wing",
        "aero_frame_left_wing": "aero_frame_left_wing",
        "aero_frame_fuselage": "aero_frame_fuselage",
    }
    for _ in range(5):
        q, v = _random_state(rng, ours.nv - 6)
        qp, _ = _reorder(q, v, oi, pi_, sorted(oi))
        pin.framesForwardKinematics(ours, od, q)
        pin.framesForwardKinematics(pub, pd, qp)
        for a, b in pairs.items():
            Ma = od.oMf[ours.getFrameId(a)]
            Mb = pd.oMf[pub.getFrameId(b)]
            assert np.allclose(Ma.translation, Mb.translation, atol=1e-9), (a, b)
        # the wing link frames differ by the published pi turn about y
        for side in ("right", "left"):
            Ra = od.oMf[ours.getFrameId(f"{side}_wing")].rotation
            Rb = pd.oMf[pub.getFrameId(f"{side}_wing")].rotation
            assert np.allclose(Ra, Rb @ np.diag([-1.0, 1.0, -1.0]), atol=1e-9)
            # published aero frames are x aft, z up: ours (FRD) turned by pi about y
            Ra = od.oMf[ours.getFrameId(f"aero_frame_{side}_wing")].rotation
            Rb = pd.oMf[pub.getFrameId(f"aero_frame_{side}_wing")].rotation
            assert np.allclose(Ra @ np.diag([-1.0, 1.0, -1.0]), Rb, atol=1e-9)


DESIGNS = [*example_names()]


def _description_and_model(name: str):
    design = load_example(name)
    return design, design.to_description(aero="zeros"), *_model(design.to_urdf())


@pytest.mark.parametrize("name", DESIGNS)
def test_urdf_is_the_description(name: str) -> None:
    design, desc, model, data = _description_and_model(name)
    assert abs(sum(i.mass for i in model.inertias) - desc.total_mass()) < 1e-12
    # body 1 (free-flyer) carries everything fixed to the base
    base = model.inertias[1]
    assert abs(base.mass - desc.base_inertia.mass) < 1e-12
    assert np.allclose(base.lever, desc.base_inertia.com, atol=1e-12)
    assert np.allclose(base.inertia, desc.base_inertia.inertia, atol=1e-12)
    ids = {model.names[j]: j for j in range(model.njoints)}
    pin.forwardKinematics(model, data, pin.neutral(model))
    assert len(ids) - 2 == desc.n_joints
    for joint in desc.joints:
        j = ids[joint.name]
        placement = model.jointPlacements[j]
        assert np.allclose(placement.rotation, joint.placement.rotation, atol=1e-12)
        assert np.allclose(placement.translation, joint.placement.translation, atol=1e-12)
        # revolute axis of the Pinocchio joint in its own frame (motion subspace, angular part)
        axis = np.asarray(data.joints[j].S).reshape(6)[3:]
        assert np.allclose(axis, joint.axis, atol=1e-12), (joint.name, axis, joint.axis)
        body = model.inertias[j]
        assert abs(body.mass - joint.child_inertia.mass) < 1e-12
        assert np.allclose(body.lever, joint.child_inertia.com, atol=1e-12)
        assert np.allclose(body.inertia, joint.child_inertia.inertia, atol=1e-12)
        iv = model.joints[j].idx_v
        assert model.effortLimit[iv] == pytest.approx(joint.servomotor.torque_limit)
        assert model.velocityLimit[iv] == pytest.approx(joint.servomotor.speed_limit)
    # aero frames and collision points
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for body in desc.aero_bodies:
        f = data.oMf[model.getFrameId(f"aero_frame_{body.name}")]
        link = model.getFrameId(body.link) if body.link != "base" else None
        parent = data.oMf[link] if link is not None else pin.SE3.Identity()
        expected = parent.rotation @ body.frame.rotation
        assert np.allclose(f.rotation, expected, atol=1e-12)
        assert np.allclose(
            f.translation, parent.rotation @ body.frame.translation + parent.translation, atol=1e-12
        )
    for wing in desc.wings:
        link = f"{wing.side}_wing"
        parent = data.oMf[model.getFrameId(link)] if wing.joints else pin.SE3.Identity()
        for label, p in zip(("leading_edge", "trailing_edge"), wing.collision_points, strict=True):
            f = data.oMf[model.getFrameId(f"collision_{wing.side}_wing_{label}")]
            assert np.allclose(f.translation, parent.rotation @ p + parent.translation, atol=1e-12)


@pytest.mark.parametrize("name", DESIGNS)
def test_mass_properties_match_pinocchio(name: str) -> None:
    """The whole-drone inertia at zero joint positions is the 6x6 block of M at the identity."""
    design, _, model, data = _description_and_model(name)
    mp = design.mass_properties()
    q = pin.neutral(model)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    expected = pin.Inertia(mp.mass, mp.com, mp.inertia).matrix()
    assert np.allclose(M[:6, :6], expected, atol=1e-12)
    assert np.allclose(pin.centerOfMass(model, data, q), mp.com, atol=1e-12)


@pytest.mark.parametrize("name", DESIGNS)
def test_forward_kinematics_mirror(name: str) -> None:
    """Symmetric joint commands give mirror-image wings."""
    design = load_example(name)
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.5, 0.5, len(design.joints))
    right = forward_kinematics(design, "right", q)
    left = forward_kinematics(design, "left", q)
    M = np.diag([1.0, -1.0, 1.0])
    D = np.diag([1.0, 1.0, -1.0])
    assert np.allclose(M @ right.rotation @ D, left.rotation, atol=1e-12)
    assert np.allclose(M @ right.translation, left.translation, atol=1e-12)


def test_joint_signs() -> None:
    """Positive dihedral lifts the tip, positive sweep moves it aft, positive twist lowers the
    leading edge (both wings)."""
    base = load_example("dihedral_sweep_twist").to_dict()
    base["wing"].update(roll=0, pitch=0, yaw=0)
    for kind, check in {
        "dihedral": lambda tip, le: tip[2] > 0,
        "sweep": lambda tip, le: tip[0] < 0,
        "twist": lambda tip, le: le[2] < 0,
    }.items():
        d = Design.from_dict({**base, "joints": [{"kind": kind, "servomotor": "XL430-W250"}]})
        for side in ("right", "left"):
            pose = forward_kinematics(d, side, [0.3])
            tip = pose.rotation @ np.array([0.0, -1.0, 0.0])
            le = pose.rotation @ np.array([1.0, 0.0, 0.0])
            assert check(tip, le), (kind, side)


def test_to_urdf_writes_file(tmp_path: Path) -> None:
    design = load_example("sweep_twist")
    xml = design.to_urdf(tmp_path / "d.urdf")
    assert (tmp_path / "d.urdf").read_text() == xml


def test_from_urdf_bad_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='root_link'/></robot>")
    with pytest.raises(DesignError, match="not a URDF of the published family"):
        Design.from_urdf(bad)
    with pytest.raises(DesignError, match="cannot read"):
        Design.from_urdf(tmp_path / "missing.urdf")
