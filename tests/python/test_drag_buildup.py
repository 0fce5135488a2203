"""The fixed-wing drag build-up against hand-computed components, the drag calibration, the rate
damping against textbook estimates, and the thrust-line option (docs/fixed_wing.md)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from morphdrone.aero import drag_buildup as db
from morphdrone.aero.fixed_wing import airframe_buildup, reynolds_of
from morphdrone.design import FixedWingDesign
from morphdrone.design.fixed_wing import load_fixed_wing_example

RHO, MU = 1.225, 1.8375e-5


@pytest.fixture(scope="module")
def bix3() -> FixedWingDesign:
    return load_fixed_wing_example("bix3")


@pytest.fixture(scope="module")
def model(bix3):
    return bix3.load_aero_model()


def _dict(design):
    return copy.deepcopy(design.to_dict())


# ---------------------------------------------------------------- build-up
def test_skin_friction_formulas():
    import aerosandbox.library.aerodynamics as asb_aero

    re = np.array([3e4, 1.2e5, 5e5])
    np.testing.assert_allclose(db.cf_laminar(re), asb_aero.Cf_flat_plate(re, "blasius"),
                               rtol=1e-12)  # fmt: skip
    # Raymer's turbulent C_f within 15 % of the Prandtl 1/5-power law (Cengel's table)
    assert np.all(np.abs(db.cf_turbulent(re) / asb_aero.Cf_flat_plate(re, "turbulent") - 1) < 0.15)
    # a rough surface is turbulent at no more than its cut-off Reynolds number
    smooth = db.skin_friction(3e5, 0.2, 0.0, None)
    rough = db.skin_friction(3e5, 0.2, 0.0, 5e-4)
    assert rough > smooth and db.cutoff_reynolds(0.2, 5e-4) < 3e5


def test_tail_boom_by_hand(bix3):
    """One component from the formulas: Re, C_f, FF, S_wet / S_ref."""
    g, spec = bix3.airframe, bix3.drag_buildup
    L, d, k = spec.tail_boom_length, spec.tail_boom_diameter, spec.roughness
    V = 10.0
    re = RHO * V * L / MU
    re_cut = 38.21 * (L / k) ** 1.053
    cf = 0.455 / math.log10(min(re, re_cut)) ** 2.58  # rough foam: turbulent from the start
    f = L / d
    ff = 1 + 60 / f**3 + f / 400
    s_wet = math.pi * d * L * (1 - 2 / f) ** (2 / 3) * (1 + 1 / f**2)
    hand = cf * ff * s_wet / g.wing_area
    parts = airframe_buildup(g, spec).contributions(np.array([RHO * V / MU]), g.wing_area)
    assert float(parts["tail boom"][0]) == pytest.approx(hand, rel=1e-12)
    assert 5e-4 < hand < 2e-3  # a 3.5 cm boom on a 0.28 m^2 wing


def test_pylon_canopy_and_leakage_by_hand(bix3):
    g, spec = bix3.airframe, bix3.drag_buildup
    V = 10.0
    c, h, t = spec.pylon_chord, spec.pylon_height, spec.pylon_thickness_ratio
    re = RHO * V * c / MU
    cf = 0.455 / math.log10(min(re, 38.21 * (c / spec.roughness) ** 1.053)) ** 2.58
    ff = 1 + 0.6 / 0.3 * t + 100 * t**4
    s_wet = c * h * (1.977 + 0.52 * t)
    pylon = cf * ff * spec.pylon_interference * s_wet / g.wing_area
    b = airframe_buildup(g, spec)
    parts = b.contributions(np.array([RHO * V / MU]), g.wing_area)
    assert float(parts["pylon"][0]) == pytest.approx(pylon, rel=1e-12)
    canopy = spec.canopy_frontal_area * spec.canopy_drag_coefficient / g.wing_area
    assert float(parts["canopy"][0]) == pytest.approx(canopy, rel=1e-12)
    # leakage and protuberances: its fraction of the flat-plate parasite total of all parts
    parasite = sum(
        float(v[0])
        for k, v in parts.items()
        if k not in ("surface finish", "interference", "leakage and protuberances")
    )
    parasite += sum(p.interference * float(db.flat_plate_drag(p, RHO * V / MU, g.wing_area,
                                                                b.finish))
                    for p in b.database_parts)  # fmt: skip
    assert float(parts["leakage and protuberances"][0]) == pytest.approx(
        spec.leakage_fraction * parasite, rel=1e-12
    )
    # the finish increment is positive (rough skin against the smooth database) and falls with Re
    fin = b.contributions(np.array([0.6e5, 2.6e5]) / g.mean_chord, g.wing_area)["surface finish"]
    assert np.all(fin > 0)


def test_buildup_is_in_the_model_and_said_to_be_an_estimate(model, bix3):
    zl = model.drag["zero_lift"]
    parts = zl["buildup (estimates)"]
    for k in ("tail boom", "motor pod", "pylon", "canopy", "skid", "control-surface gaps",
              "surface finish", "interference", "leakage and protuberances"):  # fmt: skip
        assert parts[k] > 0, k
    g = bix3.airframe
    re = reynolds_of(10.0, g.mean_chord)
    b = airframe_buildup(g, bix3.drag_buildup).contributions(np.array([re / g.mean_chord]),
                                                             g.wing_area)  # fmt: skip
    for k, v in b.items():
        assert parts[k] == pytest.approx(float(v[0]), rel=1e-9)
    total = zl["vlm_neuralfoil (estimate)"] + sum(parts.values()) + zl["calibration"]
    assert total == pytest.approx(zl["total"], rel=1e-9)
    cal = model.drag["calibration"]
    assert "wind-tunnel fit of the published bix3 model" in cal["source"]
    assert cal["zero_lift_drag"] == 0.0477 and cal["drag_slope_per_rad"] == 0.3346


def test_calibration_meets_its_two_points(model, bix3):
    """C_D at zero lift is the measured 0.0477; at the level-flight C_L, on the measured line."""
    from morphdrone.aero.fixed_wing import _zero_lift_alpha, level_lift_coefficient

    g = bix3.airframe
    cal = bix3.drag_calibration
    re = reynolds_of(cal.airspeed, g.mean_chord)
    a0 = _zero_lift_alpha(model, re)
    assert float(model.evaluate(a0, 0.0, re)["CD"]) == pytest.approx(cal.zero_lift_drag, abs=1e-6)
    a1 = model.drag["calibration"]["alpha_level_deg"]
    cl = float(model.evaluate(a1, 0.0, re)["CL"])
    assert cl == pytest.approx(level_lift_coefficient(bix3.total_mass, g.wing_area, 10.0), 1e-6)
    line = cal.zero_lift_drag + cal.drag_slope_per_rad * math.radians(a1 - a0)
    assert float(model.evaluate(a1, 0.0, re)["CD"]) == pytest.approx(line, abs=1e-6)


def test_buildup_and_calibration_round_trip(bix3):
    again = FixedWingDesign.from_dict(bix3.to_dict())
    assert again.drag_buildup == bix3.drag_buildup
    assert again.drag_calibration == bix3.drag_calibration
    assert again.design_id() == bix3.design_id()
    d = _dict(bix3)
    d["drag_buildup"]["tail_boom"]["length"] = 0.5
    assert FixedWingDesign.from_dict(d).design_id() != bix3.design_id()


# ---------------------------------------------------------------- rate damping
def _helmbold(ar: float) -> float:
    """Lift slope of a straight wing of aspect ratio ar [1/rad] (2 pi section slope)."""
    return 2 * math.pi * ar / (2 + math.sqrt(ar**2 + 4))


def _rate(model, coeff: str, rate: str, alpha_deg: float = 0.0) -> float:
    """d C / d rate^ of the shipped model at alpha (beta 0)."""
    kw = {f"{rate}_hat": 0.01}
    plus = model.evaluate(alpha_deg, 0.0, 1.2e5, **kw)[coeff]
    kw = {f"{rate}_hat": -0.01}
    minus = model.evaluate(alpha_deg, 0.0, 1.2e5, **kw)[coeff]
    return float((plus - minus) / 0.02)


def test_damping_signs_and_sizes_against_textbook_estimates(model, bix3):
    g = bix3.airframe
    S, b, c = g.wing_area, g.span, g.mean_chord
    x_cg = -bix3.cg[0]  # aft of the nose
    ar = b**2 / S
    a_w = _helmbold(ar)
    # roll: strip theory C_l_p = -(2 a / (S b^2)) int c(y) y^2 dy over the span
    a0, a1 = g.aileron_span
    half = b / 2
    integral = 2 * (g.wing_root_chord * a0**3 + g.wing_aileron_chord * (a1**3 - a0**3)
                    + g.wing_tip_chord * (half**3 - a1**3)) / 3  # fmt: skip
    clp_strip = -2 * a_w * integral / (S * b**2)
    clp = _rate(model, "Cl", "p")
    assert clp < 0
    assert 0.55 < clp / clp_strip < 1.1, (clp, clp_strip)  # strip theory ignores tip relief
    # pitch: C_m_q = -2 a_t V_H l_t / c (tail) ; C_L_q = a_w + 2 a_t V_H (wing about c/4, tail)
    s_t = 2 * g.htail_half_span * g.htail_chord
    a_t = _helmbold((2 * g.htail_half_span) ** 2 / s_t)
    l_t = g.htail_le_x + 0.25 * g.htail_chord - x_cg
    v_h = s_t * l_t / (S * c)
    cmq_tail = -2 * a_t * v_h * l_t / c
    cmq = _rate(model, "Cm", "q", 2.0)
    assert cmq < 0
    assert 0.8 < cmq / cmq_tail < 1.4, (cmq, cmq_tail)  # plus the wing's own (small) part
    clq = _rate(model, "CL", "q", 2.0)
    assert 0.7 < clq / (a_w + 2 * a_t * v_h) < 1.3, clq
    # yaw: the fin, C_n_r = -2 a_v V_v l_v / b and C_Y_r = 2 a_v (S_v / S) l_v / b
    s_v = g.vtail_height * g.vtail_chord
    a_v = _helmbold(2 * g.vtail_height**2 / s_v)  # the horizontal tail as an end plate
    l_v = g.vtail_le_x + 0.25 * g.vtail_chord - x_cg
    cnr_fin = -2 * a_v * (s_v * l_v / (S * b)) * l_v / b
    cnr = _rate(model, "Cn", "r", 2.0)
    assert cnr < 0
    assert 0.6 < cnr / cnr_fin < 1.6, (cnr, cnr_fin)
    cyr = _rate(model, "CY", "r", 2.0)
    assert 0.6 < cyr / (2 * a_v * s_v / S * l_v / b) < 1.6, cyr
    # cross terms grow with lift: C_l_r ~ C_L / 4, C_n_p ~ -C_L / 8 (wing, strip theory)
    cl4 = float(model.evaluate(4.0, 0.0, 1.2e5)["CL"])
    assert 0.6 < _rate(model, "Cl", "r", 4.0) / (cl4 / 4) < 1.4
    assert 0.6 < _rate(model, "Cn", "p", 4.0) / (-cl4 / 8) < 1.6
    # mirror parity: no q in the lateral coefficients, no p, r in the longitudinal ones
    assert _rate(model, "Cl", "q") == 0.0 and _rate(model, "Cm", "p") == 0.0


def test_generated_model_carries_the_damping(bix3):
    """The generated airframe wrench (force and moment) with body rates follows the fitted
    model, rate terms included."""
    from morphdrone.aero.conventions import wind_axes
    from morphdrone.model import Model

    fm = bix3.load_aero_model()
    model = Model(bix3)
    desc = model.description
    body = desc.aero_bodies[0]
    qpos = model.neutral()
    qpos[7:] = np.radians([2.0, -3.0, 1.0])
    qvel = np.zeros(model.nv)
    qvel[:3] = [10.0, 0.3, -0.2]
    qvel[3:6] = [0.8, -0.5, 0.6]  # roll, pitch, yaw rates (FLU)
    a = model.aero(qpos, qvel)
    alpha, beta = a.angles[0, 0], a.angles[1, 0]
    r = np.asarray(bix3.cg, float)
    v_air = qvel[:3] + np.cross(qvel[3:6], r) + np.array([1.0, 0.0, 0.0])  # wind (-1, 0, 0)
    speed = np.linalg.norm(v_air)
    FRD = np.diag([1.0, -1.0, -1.0])
    p, q, rr = FRD @ qvel[3:6]
    re = 1.225 * speed * body.chord / 1.8375e-5
    c = fm.evaluate(np.degrees(alpha), np.degrees(beta), re, 2.0, -3.0, 1.0,
                    p * body.span / (2 * speed), q * body.chord / (2 * speed),
                    rr * body.span / (2 * speed))  # fmt: skip
    c = {k: float(v) for k, v in c.items()}
    qs = 0.5 * 1.225 * speed**2 * body.area
    f_flu = FRD @ (qs * wind_axes(alpha, beta) @ np.array([-c["CD"], c["CY"], -c["CL"]]))
    m_flu = FRD @ (qs * np.array([body.span * c["Cl"], body.chord * c["Cm"], body.span * c["Cn"]]))
    np.testing.assert_allclose(a.generalized_force[:3], f_flu, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.generalized_force[3:6], m_flu + np.cross(r, f_flu), rtol=1e-9,
                               atol=1e-12)  # fmt: skip
    # and the damping is in it: the same state without the rate terms rolls less against p
    assert abs(fm.rate_matrix()[3, 0]) > 0.3


# ---------------------------------------------------------------- thrust line
def test_thrust_line_option(bix3):
    from morphdrone.model import Model

    d = _dict(bix3)
    assert d["thrust_pitch_deg"] == 0.0
    x0 = Model(bix3.to_description(aero="zeros")).propulsion_wrench(1.0)[:3]
    np.testing.assert_allclose(x0, [1.0, 0.0, 0.0], atol=1e-15)
    d["thrust_pitch_deg"] = 25.0  # the published model's thrust line
    published = FixedWingDesign.from_dict(d)
    assert published.design_id() != bix3.design_id()
    w = Model(published.to_description(aero="zeros")).propulsion_wrench(1.0)

    # the published propeller frame: rpy (pi, -2.007128639793479, 0) in the FRD fuselage frame,
    # which is rpy (pi, 0, 0) from the root; thrust along its +z
    def rpy(r, p, y):
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        return rz @ ry @ rx

    thrust_published = rpy(np.pi, 0, 0) @ rpy(np.pi, -2.007128639793479, 0) @ [0.0, 0.0, 1.0]
    np.testing.assert_allclose(w[:3], thrust_published, atol=1e-12)
    np.testing.assert_allclose(w[:3], [0.9063, 0.0, -0.4226], atol=1e-4)
    # forward and down from above the CG: the thrust line passes near the CG
    pos = np.asarray(published.propeller_position)
    t = (bix3.cg[0] - pos[0]) / w[0]
    assert abs(pos[2] + t * w[2] - bix3.cg[2]) < 0.01
