"""Rate damping of a morphing drone: C_l_p, C_m_q, C_n_r of the whole drone about its centre of
mass, from the model against a vortex-lattice solve with body rates and a textbook estimate.

    PYTHONPATH=python python bench/bench_rate_damping.py [--design URDF] [--speed 10]
        [--alpha 4] [--twist 0] [--no-rates]

* model: the symbolic model's aerodynamic wrench (the expressions the generated code is made
  of, with the design's parameters, in still air) at small body rates; each body sees the
  velocity of its aero frame, so rotation about the centre of mass changes the flow at each aero
  point, and its own rotation about its own point through its model's rate terms (zero for a
  model without a rates block; `--no-rates` drops them to show their share).
* VLM: AeroSandbox's vortex lattice of the same surfaces (the wings where the model puts them,
  the fuselage's box, flanks and tails of `aero.build.fuselage_geometry`) with the body rates
  about the centre of mass: per body (the model's superposition) and the whole drone together.
* textbook: strip theory for the wings' roll damping (3D lift slope of each wing, lift at each
  strip's distance from the roll axis), the tail-volume estimates C_m_q = -2 a_h V_h l_h / c
  and C_n_r = -2 a_v V_v l_v / b for the fuselage's tails (Etkin & Reid; Nelson).

Reference sizes of the whole drone: S = both wings, c = the chord, b = tip to tip.
Nondimensional rates p^ = p b / 2V, q^ = q c / 2V, r^ = r b / 2V.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
DEFAULT_DESIGN = ROOT.parent / "shared" / "reference" / "designs" / "opt1.urdf"
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])
FLU_TO_GEO = np.diag([-1.0, -1.0, 1.0])  # AeroSandbox geometry axes: x back, y right, z up


class ModelWrench:
    """Aerodynamic force and moment about the centre of mass (FRD body axes) of the symbolic
    model, at base velocity v (FRD), body rates w (FRD), joint positions s."""

    def __init__(self, description):
        from morphdrone.model import Environment, pack
        from morphdrone.model.symbolic import SymbolicModel

        # still air: the airspeed is the speed of the centre of mass, as in the VLM
        self.params = pack(description, Environment(wind=(0.0, 0.0, 0.0)))
        jpw = description.joints_per_wing
        sm = SymbolicModel(jpw)
        self.sm = sm
        s, v, w = ca.SX.sym("s", 2 * jpw), ca.SX.sym("v", 3), ca.SX.sym("w", 3)
        F = ca.DM(FLU_TO_FRD)
        Rs, ps = sm.forward_kinematics(ca.SX.eye(3), ca.SX.zeros(3), s)
        com = sum((link.inertia[0] * (ps[i] + Rs[i] @ link.inertia[1])
                   for i, link in enumerate(sm.links)), ca.SX.zeros(3))  # fmt: skip
        com = com / sum(link.inertia[0] for link in sm.links)
        # v is the velocity of the centre of mass: the base origin (the nose) moves with
        # v - w x com, so that the rates rotate the drone about its centre of mass
        w_b = F @ w
        v_b = F @ v - ca.cross(w_b, com)
        vs, ws, _ = sm.link_velocities(s, v_b, w_b, ca.SX.zeros(2 * jpw))
        total_f, total_m, per_body, frames = ca.SX.zeros(3), ca.SX.zeros(3), [], []
        for b, va in enumerate(sm.aero_relative_velocities(Rs, vs, ws)):
            f, m = sm.aero_wrench(b, va, sm.aero_coefficients(b, va, s))
            li = sm.aero_links[b]
            fb, mb = Rs[li] @ f, Rs[li] @ m + ca.cross(ps[li], Rs[li] @ f)
            mc = mb - ca.cross(com, fb)
            total_f, total_m = total_f + fb, total_m + mc
            per_body.append(F @ mc)
            Ra, pa = sm.aero_frame(b)
            frames.append(ca.horzcat(ps[li] + Rs[li] @ pa, Rs[li] @ Ra))
        self.fn = ca.Function("wrench", [s, v, w, sm.params],
                              [F @ total_f, F @ total_m, *per_body])  # fmt: skip
        self.geo = ca.Function("geometry", [s, sm.params], [com, *frames])

    def __call__(self, s, v, w):
        out = self.fn(s, v, w, self.params)
        return [np.asarray(o).ravel() for o in out]

    def geometry(self, s):
        out = self.geo(s, self.params)
        return np.asarray(out[0]).ravel(), [np.asarray(o) for o in out[1:]]


def vlm_surfaces(description, geometry, s):
    """AeroSandbox wings (geometry axes, origin at the centre of mass) per body."""
    import aerosandbox as asb
    from morphdrone.aero.build import fuselage_geometry

    com, frames = geometry(s)
    bodies = {}
    # fuselage: the database geometry, nose at the base origin
    fus = fuselage_geometry()
    nose_geo = FLU_TO_GEO @ (-com)
    wings = []
    for srf in fus.surfaces:
        x0, y0, z0 = np.asarray(srf.root_le) + nose_geo
        root = (x0, y0, z0 - srf.span) if (srf.vertical and srf.mirrored) else (x0, y0, z0)
        tip = (x0, y0, z0 + srf.span) if srf.vertical else (x0, y0 + srf.span, z0)
        af = asb.Airfoil(srf.airfoil)
        xs = [asb.WingXSec(xyz_le=list(p), chord=srf.chord, twist=srf.incidence_deg, airfoil=af)
              for p in (root, tip)]  # fmt: skip
        w = asb.Wing(name=srf.name, xsecs=xs, symmetric=srf.mirrored and not srf.vertical)
        wings.append((w.subdivide_sections(srf.spanwise_panels), srf.chordwise_panels))
    bodies["fuselage"] = wings
    for b, body in enumerate(description.aero_bodies[1:], start=1):
        frame = frames[b]
        p, R = frame[:, 0], frame[:, 1:]  # aero frame (FRD) in base (FLU) coordinates
        c, span = body.chord, body.span
        le = [p + R @ np.array([(0.25 + 0.17218332) * c, y, 0.0]) for y in (-span / 2, span / 2)]
        chord_dir = FLU_TO_GEO @ (R @ np.array([-1.0, 0.0, 0.0]))
        twist = math.degrees(math.atan2(chord_dir[2], chord_dir[0])) * -1.0
        pts = [FLU_TO_GEO @ (q - com) for q in le]
        if pts[0][1] > pts[1][1]:
            pts = pts[::-1]
        af = asb.Airfoil("naca0009")
        xs = [asb.WingXSec(xyz_le=list(q), chord=c, twist=twist, airfoil=af) for q in pts]
        w = asb.Wing(name=body.name, xsecs=xs, symmetric=False)
        bodies[body.name] = [(w.subdivide_sections(24, spacing_function=asb.numpy.cosspace), 8)]
    return bodies


def vlm_moment(surfaces, speed, alpha, rates_frd):
    """Moment about the origin (the centre of mass), FRD body axes, of the VLM."""
    import aerosandbox as asb

    wings = [w for w, _ in surfaces]
    plane = asb.Airplane(wings=wings)
    p, q, r = rates_frd
    op = asb.OperatingPoint(velocity=speed, alpha=alpha, beta=0.0, p=p, q=q, r=r)
    vlm = asb.VortexLatticeMethod(plane, op, xyz_ref=[0.0, 0.0, 0.0], spanwise_resolution=1,
                                  chordwise_resolution=max(n for _, n in surfaces))  # fmt: skip
    res = vlm.run()
    return np.asarray(res["M_b"], dtype=float) / float(op.atmosphere.density())


def main(argv=None) -> int:
    from morphdrone.aero.models import load_shipped
    from morphdrone.design import Design

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--design", type=Path, default=DEFAULT_DESIGN)
    ap.add_argument("--speed", type=float, default=10.0)
    ap.add_argument("--alpha", type=float, default=4.0, help="body angle of attack [deg]")
    ap.add_argument("--twist", type=float, default=0.0, help="joint positions [deg]")
    ap.add_argument("--no-rates", action="store_true", help="the model without its bodies' rate "
                    "terms (as with models that have no rates block)")  # fmt: skip
    args = ap.parse_args(argv)
    toml = args.design.with_suffix(".toml")
    design = Design.from_urdf(args.design, toml if toml.exists() else None)
    desc = design.to_description()
    if args.no_rates:
        for body in desc.aero_bodies:
            body.model.rate_coefficients = None
    mw = ModelWrench(desc)
    s = np.full(2 * desc.joints_per_wing, math.radians(args.twist))
    V, a = args.speed, math.radians(args.alpha)
    v = V * np.array([math.cos(a), 0.0, math.sin(a)])
    wing = desc.aero_bodies[1]
    c, bw = wing.chord, wing.span
    com, frames = mw.geometry(s)
    y_tip = max(abs(float(frames[1][1, 0])) + bw / 2, abs(float(frames[2][1, 0])) + bw / 2)
    S, b = 2 * wing.area, 2 * y_tip
    rho = 1.225
    qS = 0.5 * rho * V**2 * S
    lengths = np.array([b, c, b])
    h = 0.01  # nondimensional rate step
    names = ("fuselage", "right_wing", "left_wing")

    def model_derivs():
        out = np.zeros((4, 3))  # rows: total, fuselage, right, left; columns p, q, r
        for k in range(3):
            w = np.zeros(3)
            w[k] = h * 2 * V / lengths[k]
            plus, minus = mw(s, v, w), mw(s, v, -w)
            for row, idx in enumerate((1, 2, 3, 4)):
                out[row, k] = (plus[idx][k] - minus[idx][k]) / (2 * h) / (qS * lengths[k])
        return out

    md = model_derivs()
    surfaces = vlm_surfaces(desc, mw.geometry, s)
    alpha_deg = args.alpha

    def vlm_derivs(srf):
        d = np.zeros(3)
        for k in range(3):
            w = np.zeros(3)
            w[k] = h * 2 * V / lengths[k]
            mp = vlm_moment(srf, V, alpha_deg, w)
            mm = vlm_moment(srf, V, alpha_deg, -w)
            d[k] = (mp[k] - mm[k]) / (2 * h) / (0.5 * V**2 * S * lengths[k])
        return d

    vb = {n: vlm_derivs(surfaces[n]) for n in names}
    v_all = vlm_derivs([x for n in names for x in surfaces[n]])

    # textbook: strip theory (roll), tail volumes (pitch, yaw)
    from morphdrone.aero.build import HTAIL, VTAIL

    ar = round(wing.span / wing.chord * 2) / 2
    cla_w = _lift_slope(load_shipped("wing", ar))
    y0 = [abs(float(frames[i][1, 0])) - bw / 2 for i in (1, 2)]
    strip = sum((y + bw) ** 3 - y**3 for y in y0) / 3.0  # int y^2 dy over both wings
    clp_tb = -cla_w * c * strip / (S * b**2) * 2.0  # dC_l / d(p b / 2V)
    x_com = -com[0]  # behind the nose
    l_h = HTAIL["le_x"] + 0.25 * HTAIL["chord"] - x_com
    s_h = 2 * HTAIL["chord"] * HTAIL["half_span"]
    ar_h = (2 * HTAIL["half_span"] + 0.10) ** 2 / (s_h + 0.10 * HTAIL["chord"])
    a_h = _helmbold(ar_h)
    cmq_tb = -2.0 * a_h * (s_h * l_h / (S * c)) * l_h / c
    l_v = VTAIL["le_x"] + 0.25 * VTAIL["chord"] - x_com
    s_v = VTAIL["chord"] * VTAIL["height"]
    a_v = _helmbold(2 * VTAIL["height"] / VTAIL["chord"])  # end plate of the body: 2 h / c
    cnr_tb = -2.0 * a_v * (s_v * l_v / (S * b)) * l_v / b

    print(f"{design.name}: V {V:g} m/s, body alpha {args.alpha:g} deg, joints {args.twist:g} "
          f"deg; S {S:.3f} m^2, c {c:.3f} m, b {b:.3f} m; COM {x_com:.3f} m behind the nose; "
          f"rate terms {'off' if args.no_rates else 'on'}")  # fmt: skip
    print(f"tails: l_h {l_h:.3f} m, a_h {a_h:.2f}/rad (AR {ar_h:.1f}); l_v {l_v:.3f} m, "
          f"a_v {a_v:.2f}/rad; wing a {cla_w:.2f}/rad\n")  # fmt: skip
    print("| derivative | model total | model fuselage | model wings | VLM per body sum |"
          " VLM fuselage | VLM wings | VLM whole drone | textbook |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    tb = {0: (clp_tb, "strip theory, wings"), 1: (cmq_tb, "tail volume"),
          2: (cnr_tb, "vertical tail volume")}  # fmt: skip
    for k, name in enumerate(("C_l_p", "C_m_q", "C_n_r")):
        vsum = sum(vb[n][k] for n in names)
        print(f"| {name} | {md[0, k]:+.4f} | {md[1, k]:+.4f} | {md[2, k] + md[3, k]:+.4f} |"
              f" {vsum:+.4f} | {vb['fuselage'][k]:+.4f} |"
              f" {vb['right_wing'][k] + vb['left_wing'][k]:+.4f} | {v_all[k]:+.4f} |"
              f" {tb[k][0]:+.4f} ({tb[k][1]}) |")  # fmt: skip
    return 0


def _lift_slope(model, reynolds=2e5):
    e = model.evaluate(np.array([-1.0, 1.0]), 0.0, reynolds)
    return float(e["CL"][1] - e["CL"][0]) / math.radians(2.0)


def _helmbold(ar: float) -> float:
    """Lift slope [1/rad] of a straight wing of aspect ratio `ar` (Helmbold, 2D slope 2 pi)."""
    k = 2 * math.pi / (math.pi * ar)
    return 2 * math.pi / (math.sqrt(1 + k**2) + k)


if __name__ == "__main__":
    sys.exit(main())
