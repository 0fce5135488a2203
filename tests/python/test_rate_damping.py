"""Rate damping of the morphing drones' bodies: the shipped models' rate blocks, and the whole
drone's damping derivatives from the compiled model against the VLM with body rates and the
textbook estimates (bench/bench_rate_damping.py prints the full table)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from morphdrone.aero import rate_basis
from morphdrone.aero.models import AeroModel, available_shipped, load_shipped

# opt1 at 10 m/s, body alpha 4 deg, joints at 0, about its centre of mass; reference sizes S =
# both wings, c = the chord, b = tip to tip. `PYTHONPATH=python python3
# bench/bench_rate_damping.py`: AeroSandbox's VLM of the whole drone with body rates, and the
# textbook estimates (strip theory for the wings' roll, tail volumes for pitch and yaw).
VLM_OPT1 = {"Cl_p": -0.6267, "Cm_q": -2.4131, "Cn_r": -0.0129}
TEXTBOOK_OPT1 = {"Cl_p": -0.6816, "Cm_q": -1.1846, "Cn_r": -0.0081}
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


def test_shipped_models_carry_rate_terms():
    names = [("fuselage", None)] + [("wing", ar) for ar in available_shipped()["wing"]]
    for body, ar in names:
        m = load_shipped(body, ar)
        assert m.rate_damping == "vlm", (body, ar)
        d = m.rate_derivatives(0.0)
        assert d["Cl_p"] < 0 and d["Cm_q"] < 0 and d["CL_q"] > 0, (body, ar, d)
        # mirror parity: longitudinal rows take q only, lateral rows p and r only
        E = m.rate_matrix()
        assert np.all(E[[0, 1, 4]][:, list(rate_basis.ODD_TERMS)] == 0.0)
        assert np.all(E[[2, 3, 5]][:, list(rate_basis.EVEN_TERMS)] == 0.0)
    # the fuselage's tails damp its yaw; a wing alone rolls damped more the longer it is
    assert load_shipped("fuselage").rate_derivatives(0.0)["Cn_r"] < 0
    clp = [load_shipped("wing", ar).rate_derivatives(0.0)["Cl_p"]
           for ar in available_shipped()["wing"]]  # fmt: skip
    assert all(b < a for a, b in zip(clp, clp[1:], strict=False))


def test_model_without_rates_block_has_none_and_round_trips(tmp_path):
    m = load_shipped("wing", 3.0)
    d = m.to_dict()
    assert d["rate_damping"] == "vlm" and d["rates"]["terms"] == list(rate_basis.TERMS)
    back = AeroModel.from_dict(d)
    np.testing.assert_array_equal(back.rate_matrix(), m.rate_matrix())
    del d["rates"]
    d["rate_damping"] = "none"
    old = AeroModel.from_dict(d)
    assert old.rates is None and old.rate_damping == "none"
    assert not np.any(old.rate_matrix())
    e = old.evaluate(4.0, 0.0, 2e5, q_hat=0.1)
    f = m.evaluate(4.0, 0.0, 2e5, q_hat=0.1)
    assert float(f["Cm"]) < float(e["Cm"])  # damping: nose-up pitch rate, nose-down moment
    d["rate_damping"] = "vlm"
    with pytest.raises(ValueError, match="no rates block"):
        AeroModel.from_dict(d)


def _opt1(reference_dir):
    from morphdrone.design import Design

    urdf = reference_dir / "designs" / "opt1.urdf"
    toml = urdf.with_suffix(".toml")
    return Design.from_urdf(urdf, toml if toml.exists() else None)


def _centre_of_mass(desc, params) -> np.ndarray:
    from morphdrone.model.symbolic import SymbolicModel

    sm = SymbolicModel(desc.joints_per_wing)
    s = np.zeros(2 * desc.joints_per_wing)
    Rs, ps = sm.forward_kinematics(ca.SX.eye(3), ca.SX.zeros(3), s)
    com = sum((link.inertia[0] * (ps[i] + Rs[i] @ link.inertia[1])
               for i, link in enumerate(sm.links)), ca.SX.zeros(3))  # fmt: skip
    com = com / sum(link.inertia[0] for link in sm.links)
    return np.asarray(ca.Function("com", [sm.params], [com])(params)).ravel()


def test_whole_drone_damping_of_opt1_against_vlm_and_textbook(reference_dir):
    """C_l_p, C_m_q, C_n_r of the compiled model (its aero function: every body's wrench with
    its own rotation) within 25 % of the VLM's, and of the textbook estimates' sign and order."""
    from morphdrone.model import Environment, Model

    desc = _opt1(reference_dir).to_description()
    model = Model(desc, Environment(wind=(0.0, 0.0, 0.0)))
    com = _centre_of_mass(desc, model.parameters)
    V, a = 10.0, math.radians(4.0)
    wing = desc.aero_bodies[1]
    kin = model.kinematics(model.neutral())
    tips = [abs(float(kin.frame_positions[i][1])) + wing.span / 2 for i in (1, 2)]  # aero y
    S, c, b = 2 * wing.area, wing.chord, 2 * max(tips)
    qS = 0.5 * 1.225 * V**2 * S
    lengths = np.array([b, c, b])
    v_com = FLU_TO_FRD @ (V * np.array([math.cos(a), 0.0, math.sin(a)]))  # FRD -> FLU

    def moment_about_com(w_frd):
        w = FLU_TO_FRD @ w_frd
        qvel = np.zeros(model.nv)
        qvel[0:3] = v_com - np.cross(w, com)  # the base origin's velocity
        qvel[3:6] = w
        gen = np.asarray(model.aero(model.neutral(), qvel).generalized_force).ravel()
        force, moment = gen[0:3], gen[3:6]
        return FLU_TO_FRD @ (moment - np.cross(com, force))

    h = 0.01
    got = {}
    for k, name in enumerate(("Cl_p", "Cm_q", "Cn_r")):
        w = np.zeros(3)
        w[k] = h * 2 * V / lengths[k]
        d = (moment_about_com(w)[k] - moment_about_com(-w)[k]) / (2 * h)
        got[name] = d / (qS * lengths[k])
    for name, ref in VLM_OPT1.items():
        assert got[name] < 0, (name, got)
        assert abs(got[name] - ref) <= 0.25 * abs(ref), (name, got[name], ref)
        tb = TEXTBOOK_OPT1[name]
        assert 0.5 <= got[name] / tb <= 3.0, (name, got[name], tb)
