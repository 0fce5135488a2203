"""The fixed-wing variant: bix3 design, control-surface basis, aerodynamic model, generated model
against Pinocchio and finite differences, and a slalom solve."""

from __future__ import annotations

import copy

import casadi as ca
import numpy as np
import pytest
from morphdrone.aero import control_basis
from morphdrone.design import DesignError, FixedWingDesign, load_builtin
from morphdrone.design.fixed_wing import load_fixed_wing_example
from morphdrone.model import Model
from morphdrone.model.fixed_wing import FixedWingLayout
from morphdrone.model.knot import output_sizes


@pytest.fixture(scope="module")
def bix3() -> FixedWingDesign:
    return load_fixed_wing_example("bix3")


def _dict(design):
    return copy.deepcopy(design.to_dict())


# ---------------------------------------------------------------- design
def test_bix3_public_figures(bix3):
    mp = bix3.mass_properties()
    assert mp.mass == pytest.approx(1.012, abs=1e-12)
    np.testing.assert_allclose(mp.com, bix3.cg, atol=1e-12)
    assert bix3.airframe.span == 1.55
    assert load_builtin("bix3").design_id() == bix3.design_id()
    desc = bix3.to_description()
    assert desc.total_mass() == pytest.approx(1.012, abs=1e-12)
    assert [j.kind for j in desc.joints] == ["aileron", "elevator", "rudder"]
    assert desc.propulsion.thrust_limit == pytest.approx(6.142)
    # every inertia positive definite, control-surface links light but not massless
    assert np.all(np.linalg.eigvalsh(desc.base_inertia.inertia) > 0)
    for j in desc.joints:
        assert 0 < j.child_inertia.mass < 0.02
        assert np.all(np.linalg.eigvalsh(j.child_inertia.inertia) > 0)


def test_round_trip_and_thrust_override(bix3, tmp_path):
    path = tmp_path / "bix3.yaml"
    bix3.to_yaml(path)
    again = FixedWingDesign.from_yaml(path)
    assert again.design_id() == bix3.design_id()
    d = _dict(bix3)
    d["thrust_limit"] = 7.0
    seven = FixedWingDesign.from_dict(d)
    assert seven.to_description(aero="zeros").propulsion.thrust_limit == 7.0
    assert seven.design_id() != bix3.design_id()


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda d: d["airframe"].update(span=-1.0), "airframe.span"),
        (lambda d: d["airframe"].update(aileron_span=[0.5, 0.9]), "airframe.aileron_span"),
        (lambda d: d["airframe"].update(elevator_hinge=1.2), "airframe.elevator_hinge"),
        (lambda d: d["airframe"].pop("htail_chord"), "htail_chord"),
        (lambda d: d.update(servomotor="nope"), "servomotor"),
        (lambda d: d.update(propulsion_unit="nope"), "propulsion_unit"),
        (lambda d: d["mass"].update(total=0.3), "mass.total"),
        (lambda d: d.update(deflection_limit_deg=90), "deflection_limit_deg"),
        (lambda d: d.update(wings=3), "wings"),
        (lambda d: d["control_surfaces"]["rudder"].update(mass="x"), "control_surfaces.rudder"),
        (lambda d: d["mass"]["cg"].append(1.0), "mass.cg"),
        # the drag build-up and its calibration (aero/drag_buildup.py)
        (
            lambda d: d["drag_buildup"]["tail_boom"].update(diameter=-0.01),
            "drag_buildup.tail_boom.diameter",
        ),
        (
            lambda d: d["drag_buildup"]["interference"].update(tail=0.5),
            "drag_buildup.interference.tail",
        ),
        (lambda d: d["drag_buildup"]["surface_finish"].pop("roughness"), "roughness"),
        (lambda d: d["drag_buildup"]["canopy"].update(shape="bubble"), "shape"),
        (
            lambda d: d["drag_buildup"].update(control_surface_gaps="yes"),
            "drag_buildup.control_surface_gaps",
        ),
        (lambda d: d["drag_calibration"].update(source=""), "drag_calibration.source"),
        (
            lambda d: d["drag_calibration"].update(zero_lift_drag=2.0),
            "drag_calibration.zero_lift_drag",
        ),
        (lambda d: d.update(thrust_pitch_deg=45.0), "thrust_pitch_deg"),
    ],
)
def test_bad_input_names_the_field(bix3, change, field):
    d = _dict(bix3)
    change(d)
    with pytest.raises(DesignError, match=field.replace(".", r"\.")):
        FixedWingDesign.from_dict(d)


def test_aero_model_must_match_the_airframe(bix3):
    d = _dict(bix3)
    d["airframe"]["span"] = 1.60  # the shipped model was built for 1.55 m
    other = FixedWingDesign.from_dict(d)
    with pytest.raises(DesignError, match="aero_model reference"):
        other.to_description()
    d = _dict(bix3)
    d["deflection_limit_deg"] = 30  # the model was identified up to 20 deg
    with pytest.raises(DesignError, match="deflection_limit_deg"):
        FixedWingDesign.from_dict(d).to_description()


# ---------------------------------------------------------------- control basis
def test_control_terms_parity_and_symbolic_equal_numeric():
    rng = np.random.default_rng(0)
    a, b, da, de, dr = rng.uniform(-0.3, 0.3, 5)
    t = np.array(control_basis.terms(np.sin(a), np.sin(b), da, de, dr))
    m = np.array(control_basis.terms(np.sin(a), np.sin(-b), -da, de, -dr))  # the mirror image
    np.testing.assert_allclose(m[list(control_basis.EVEN_TERMS)],
                               t[list(control_basis.EVEN_TERMS)])  # fmt: skip
    np.testing.assert_allclose(m[list(control_basis.ODD_TERMS)],
                               -t[list(control_basis.ODD_TERMS)])  # fmt: skip
    x = ca.SX.sym("x", 5)
    f = ca.Function("f", [x], [ca.vertcat(*control_basis.terms(ca.sin(x[0]), ca.sin(x[1]),
                                                             x[2], x[3], x[4]))])  # fmt: skip
    np.testing.assert_allclose(np.asarray(f([a, b, da, de, dr])).ravel(), t, rtol=1e-14)
    assert np.all(control_basis.design_matrix(a, b, 0.0, 0.0, 0.0) == 0.0)  # vanish at delta 0


# ---------------------------------------------------------------- aerodynamic model
def test_shipped_model_fit_and_physics(bix3):
    fm = bix3.load_aero_model()
    # R^2 over the whole database (all deflections): docs/fixed_wing.md
    for k, r2 in {"CL": 0.9999, "Cm": 0.999, "Cl": 0.999, "Cn": 0.99, "CY": 0.98,
                  "CD": 0.98}.items():  # fmt: skip
        assert fm.fit_metrics[k]["r2"] > r2, (k, fm.fit_metrics[k])
    from morphdrone.aero.fixed_wing import derivatives

    d = derivatives(fm, 1.2e5)
    assert 4.0 < d["CL_alpha"] < 6.5
    assert d["Cm_alpha"] < 0 and d["Cn_beta"] > 0 and d["CY_beta"] < 0  # stable airframe
    # aeronautical signs of the deflections (control_basis docstring)
    assert d["CL_elevator"] > 0 and d["Cm_elevator"] < 0
    assert d["Cl_aileron"] < 0
    assert d["CY_rudder"] > 0 and d["Cn_rudder"] < 0
    clean = fm.clean.evaluate(3.0, 5.0, 1.2e5)
    full = fm.evaluate(3.0, 5.0, 1.2e5, 0.0, 0.0, 0.0)
    for k in clean:
        assert float(full[k]) == pytest.approx(float(clean[k]), abs=1e-15)


def test_model_coefficients_are_the_fitted_ones(bix3):
    """The generated model's airframe wrench follows the fitted model, deflections included."""
    fm = bix3.load_aero_model()
    model = Model(bix3)
    desc = model.description
    qpos = model.neutral()
    qpos[7:] = np.radians([5.0, -4.0, 3.0])  # aileron, elevator, rudder
    qvel = np.zeros(model.nv)
    qvel[:3] = [10.0, 0.8, 0.6]  # base velocity; the wind is (-1, 0, 0) in the world
    a = model.aero(qpos, qvel)
    alpha, beta = a.angles[0, 0], a.angles[1, 0]
    v_air = np.array([11.0, 0.8, 0.6])  # FLU air-relative velocity of the base
    speed = np.linalg.norm(v_air)
    re = 1.225 * speed * desc.aero_bodies[0].chord / 1.8375e-5
    c = fm.evaluate(np.degrees(alpha), np.degrees(beta), re, 5.0, -4.0, 3.0)
    from morphdrone.aero.conventions import wind_axes

    qs = 0.5 * 1.225 * speed**2 * desc.aero_bodies[0].area
    W = wind_axes(alpha, beta)
    f_frd = qs * (W @ np.array([-c["CD"], c["CY"], -c["CL"]]).ravel())
    f_flu = np.diag([1.0, -1.0, -1.0]) @ f_frd
    np.testing.assert_allclose(a.generalized_force[:3], f_flu, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.degrees(alpha), np.degrees(np.arctan2(-0.6, 11.0)), atol=1e-9)


def test_reference_comparison(reference_dir):
    """Our bix3 model against the published one (docs/fixed_wing.md, table and tolerances)."""
    from morphdrone.aero.compare_fixed_wing import comparison

    table = comparison(reference_dir / "aero").set_index("key")
    ratio = table["ratio"]
    # within 25%: lift slope, elevator lift, aileron roll; within 35%: rudder side force and yaw
    for key in ("CL_alpha", "CL_elevator", "Cl_aileron"):
        assert 0.75 < ratio[key] < 1.25, (key, ratio[key])
    for key in ("CY_rudder", "Cn_rudder"):
        assert 0.65 < ratio[key] < 1.35, (key, ratio[key])
    # pitch stability: the slopes (each about its own reference point) both stable, the neutral
    # points within 10 %, and bix3's centre of mass at the published static margin (2 points)
    assert table.loc["Cm_alpha", "ours"] < 0 and table.loc["Cm_alpha", "published"] < 0
    assert 0.9 < ratio["neutral_point_aft"] < 1.1
    margin = table.loc["static_margin"]
    assert abs(margin["ours"] - margin["published"]) < 0.02, margin
    # the elevator's moment has the same sign
    assert table.loc["Cm_elevator", "ours"] < 0 and table.loc["Cm_elevator", "published"] < 0
    # drag: database + build-up + calibration to the wind-tunnel fit; zero-lift drag within 15 %
    # of the published 0.048 and L/D at the level-flight C_L at 10 m/s within 15 %
    from morphdrone.aero.compare_fixed_wing import drag_comparison

    drag = drag_comparison(reference_dir / "aero").set_index("key")
    assert table.loc["CD_zero_lift", "published"] == pytest.approx(0.0477, abs=1e-4)
    assert 0.85 < drag.loc["CD_zero_lift", "ratio"] < 1.15
    assert drag.loc["LD_level", "published"] == pytest.approx(6.39, abs=0.01)
    assert 0.85 < drag.loc["LD_level", "ratio"] < 1.15


# ---------------------------------------------------------------- generated model
def test_layout_sizes_match_the_generated_functions(bix3):
    from morphdrone import _core

    model = Model(bix3)
    assert model.core.kind == _core.ModelKind.fixed_wing
    assert (model.nq, model.nv, model.n_joints) == (10, 9, 3)
    assert model.parameters.size == FixedWingLayout().size
    assert _core.Model.parameter_count(_core.ModelKind.fixed_wing) == FixedWingLayout().size
    with pytest.raises(ValueError, match="model parameters"):
        _core.Model.fixed_wing(np.zeros(5))
    rng = np.random.default_rng(3)
    from test_model import knot_point

    x, xp, dt = knot_point(rng, model)
    y = _core.knot("fw", x, xp, dt, model.parameters)
    assert y.shape[0] == sum(n for _, n in output_sizes(3))
    with pytest.raises(ValueError, match="'fw'"):
        _core.knot("fixed", x, xp, dt, model.parameters)


def test_dynamics_match_pinocchio(bix3):
    pin = pytest.importorskip("pinocchio")
    from test_model import random_state

    model = Model(bix3.to_description(aero="zeros"))
    pmodel = pin.buildModelFromXML(bix3.to_urdf(), pin.JointModelFreeFlyer())
    pdata = pmodel.createData()
    pmodel.gravity.linear = np.array([0, 0, -9.81])
    names = ["joint_aileron", "joint_elevator", "joint_rudder"]
    iq = np.array([pmodel.joints[pmodel.getJointId(n)].idx_q for n in names])
    iv = np.array([pmodel.joints[pmodel.getJointId(n)].idx_v for n in names])
    perm = np.concatenate([np.arange(6), iv])
    friction = np.array([j.servomotor.viscous_friction for j in model.description.joints])
    rng = np.random.default_rng(7)
    for _ in range(100):
        qpos, qvel, qacc = random_state(rng, 3)
        q = np.zeros(pmodel.nq)
        q[:3] = qpos[:3]
        q[3:7] = [qpos[4], qpos[5], qpos[6], qpos[3]]
        q[iq] = qpos[7:]
        v = np.zeros(pmodel.nv)
        v[:6] = qvel[:6]
        v[iv] = qvel[6:]
        a = np.zeros(pmodel.nv)
        a[perm] = qacc
        M_pin = pin.crba(pmodel, pdata, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        M_ref = M_pin[np.ix_(perm, perm)]
        M = model.mass_matrix(qpos)
        assert np.linalg.norm(M - M_ref) <= 1e-9 * np.linalg.norm(M_ref)
        h_ref = pin.rnea(pmodel, pdata, q, v, np.zeros(pmodel.nv))[perm]
        h_ref = h_ref + np.concatenate([np.zeros(6), friction * qvel[6:]])
        h = model.bias(qpos, qvel)
        assert np.linalg.norm(h - h_ref) <= 1e-9 * np.linalg.norm(h_ref)
        tau_ref = pin.rnea(pmodel, pdata, q, v, a)[perm]
        assert np.linalg.norm(model.rnea(qpos, qvel, qacc) - tau_ref) <= 1e-9 * np.linalg.norm(
            tau_ref
        )
    # frames and collision points
    pin.forwardKinematics(pmodel, pdata, q)
    pin.updateFramePlacements(pmodel, pdata)
    kin = model.kinematics(qpos)
    for i, name in enumerate(["aero_frame_airframe", "aero_frame_right_tip",
                              "aero_frame_left_tip", "prop_frame"]):  # fmt: skip
        fid = pmodel.getFrameId(name)
        np.testing.assert_allclose(kin.frame_positions[i], pdata.oMf[fid].translation, atol=1e-12)
        np.testing.assert_allclose(kin.frame_rotations[i], pdata.oMf[fid].rotation, atol=1e-12)


def test_knot_derivatives_match_finite_differences(bix3):
    from morphdrone import _core
    from test_model import knot_point

    rng = np.random.default_rng(11)
    model = Model(bix3)  # the shipped coefficients, control terms included
    params = model.parameters
    x, xp, dt = knot_point(rng, model)
    x[:3] = [0.1, -0.05, 0.08]  # deflections
    z = np.concatenate([x, xp, [dt]])
    nx, nxp = x.size, xp.size

    def y_of(zz):
        return _core.knot("fw", zz[:nx], zz[nx : nx + nxp], zz[-1], params)[:, 0]

    def jac_of(zz):
        return _core.knot_jacobian("fw", zz[:nx], zz[nx : nx + nxp], zz[-1], params)

    J = jac_of(z)
    h = 1e-6
    J_fd = np.stack([(y_of(z + h * e) - y_of(z - h * e)) / (2 * h) for e in np.eye(z.size)], 1)
    assert np.max(np.abs(J - J_fd)) <= 1e-5 * max(1.0, np.max(np.abs(J)))
    # the aerodynamic coefficients depend on the deflections (columns s of x)
    k = dict((n, i) for i, n in enumerate(name for name, _ in output_sizes(3)))
    assert k  # output order known
    lam = rng.normal(size=J.shape[0])
    off = 0
    for name, size in output_sizes(3):
        if name == "aero_coefficients":
            assert np.max(np.abs(J[off : off + 6, :3])) > 1e-3
            lam[off : off + size] = 0.0
        off += size
    H = _core.knot_hessian("fw", x, xp, dt, params, lam)
    H = np.tril(H) + np.tril(H, -1).T
    H_fd = np.stack([(jac_of(z + h * e).T @ lam - jac_of(z - h * e).T @ lam) / (2 * h)
                     for e in np.eye(z.size)], 1)  # fmt: skip
    assert np.max(np.abs(H - H_fd)) <= 1e-5 * max(1.0, np.max(np.abs(H)))


def test_export_model_file(bix3, tmp_path):
    from morphdrone.model.export import export_model

    path = export_model(bix3, tmp_path / "bix3.model")
    text = path.read_text()
    assert "kind fixed_wing" in text and "joints_per_wing" not in text


# ---------------------------------------------------------------- optimiser
def test_bix3_flies_the_slalom(bix3):
    from morphdrone.solver import SolveOptions, solve

    traj = solve(bix3, "slalom:v=10,pitch=0", SolveOptions())
    assert traj.success, traj.status_text
    # docs/fixed_wing.md: 6.47 s, 291.5 J with the shipped model (the published table: 284 J)
    assert 5.0 < traj.mission_time < 7.5
    assert 200.0 < traj.energy < 420.0
    lim = np.radians(bix3.deflection_limit_deg)
    assert np.all(np.abs(traj.joint_positions) <= lim + 1e-6)
    assert traj.meta["kind"] == "fixed_wing"
