"""Mass properties: wing, fuselage, servomotors and propulsion unit against the published URDFs."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from morphdrone.design import Design, load_example
from morphdrone.design.catalogs import load_propulsion_units, load_servomotors
from morphdrone.design.design import rpy_matrix
from morphdrone.design.mass import (
    WingSection,
    combine,
    fuselage_inertia,
    naca4_section,
    propulsion_inertia,
    transform,
    wing_inertia,
)
from morphdrone.model.description import Inertia, Placement

PUBLISHED = ("opt1", "opt2", "opt3", "opt4")
REL = 1e-6


def _inertial(urdf: Path, link: str) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    root = ET.parse(urdf).getroot()
    el = next(lk for lk in root.findall("link") if lk.get("name") == link).find("inertial")
    o = el.find("origin")
    xyz = np.array([float(v) for v in o.get("xyz").split()])
    rpy = np.array([float(v) for v in o.get("rpy").split()])
    i = el.find("inertia").attrib
    diag = np.array([float(i["ixx"]), float(i["iyy"]), float(i["izz"])])
    return float(el.find("mass").get("value")), xyz, rpy, diag


def _toml_wing(reference_dir: Path, name: str) -> tuple[float, float]:
    import tomllib

    t = tomllib.loads((reference_dir / "designs" / f"{name}.toml").read_text())
    chord = t["aerodynamics"]["chord"][1]
    return chord, t["aerodynamics"]["cross_section"][1] / chord


@pytest.mark.parametrize("name", PUBLISHED)
def test_wing_matches_published(name: str, reference_dir: Path) -> None:
    urdf = reference_dir / "designs" / f"{name}.urdf"
    chord, span = _toml_wing(reference_dir, name)
    ours = wing_inertia(chord, span)
    mass, com, _, diag = _inertial(urdf, "right_wing")
    assert ours.mass == pytest.approx(mass, rel=REL)
    # the published wing frame has x aft and z down: same diagonal, x of the COM negated
    assert np.allclose(np.diag(ours.inertia), diag, rtol=REL, atol=0)
    assert np.allclose(ours.inertia, np.diag(np.diag(ours.inertia)))
    assert np.allclose(ours.com * [-1, 1, -1], com, rtol=REL, atol=1e-15)
    print(name, "max rel. inertia error", np.max(np.abs(np.diag(ours.inertia) / diag - 1)))


def test_opt1_wing_figures() -> None:
    w = wing_inertia(0.2, 0.9)
    assert w.mass == pytest.approx(0.06666562745484482, rel=1e-12)
    expected = [0.004501152907351681, 0.00014765917768521603, 0.004646365981592641]
    assert np.allclose(np.diag(w.inertia), expected, rtol=1e-7)
    assert w.com[0] == pytest.approx(-0.034436664, rel=1e-12)


def test_naca0009_integration_near_published_constants() -> None:
    """The exact NACA0009 integrals are within about 1 % of the published wing constants (which
    we keep as defaults, see docs/design.md)."""
    s = naca4_section(0.09)
    pub = WingSection()
    assert s.area == pytest.approx(0.0616575, rel=1e-6)  # open trailing edge, exact
    assert s.area * pub.density == pytest.approx(pub.area * pub.density, rel=0.011)
    assert s.centroid_from_leading_edge - 0.25 == pytest.approx(pub.centroid, rel=0.011)
    assert s.x2 == pytest.approx(pub.x2, rel=0.006)
    assert s.z2 == pytest.approx(pub.z2, rel=0.017)
    closed = naca4_section(0.09, closed_trailing_edge=True)
    assert closed.area < s.area


@pytest.mark.parametrize("name", PUBLISHED)
def test_fuselage_and_propulsion_match_published(name: str, reference_dir: Path) -> None:
    urdf = reference_dir / "designs" / f"{name}.urdf"
    design = Design.from_urdf(urdf, reference_dir / "designs" / f"{name}.toml")
    bodies = design.mass_properties().bodies
    # fuselage: published link is FRD (pi about x from the FLU root)
    mass, com, _, diag = _inertial(urdf, "fuselage")
    flip = np.diag([1.0, -1.0, -1.0])
    assert bodies["fuselage"].mass == mass
    assert np.allclose(bodies["fuselage"].com, flip @ com)
    assert np.allclose(bodies["fuselage"].inertia, flip @ np.diag(diag) @ flip)
    # propulsion unit: prop_frame with rpy (pi, -pi/2, 0) in the fuselage, thrust along its z
    mass, com, _, diag = _inertial(urdf, "prop_frame_fuselage_0")
    R = flip @ rpy_matrix(np.pi, -np.pi / 2, 0.0)
    assert np.allclose(R[:, 2], [1.0, 0.0, 0.0])  # published thrust axis = base x
    assert bodies["propulsion_unit"].mass == pytest.approx(mass, rel=1e-12)
    assert np.allclose(bodies["propulsion_unit"].inertia, R @ np.diag(diag) @ R.T, atol=1e-15)


@pytest.mark.parametrize("name", PUBLISHED)
def test_total_mass_matches_published(name: str, reference_dir: Path) -> None:
    urdf = reference_dir / "designs" / f"{name}.urdf"
    root = ET.parse(urdf).getroot()
    total = sum(float(m.get("value")) for m in root.iter("mass"))
    design = Design.from_urdf(urdf, reference_dir / "designs" / f"{name}.toml")
    assert design.mass_properties().mass == pytest.approx(total, rel=1e-9)
    assert design.to_description(aero="zeros").total_mass() == pytest.approx(total, rel=1e-9)


def test_servo_on_parent_link() -> None:
    """The servo of joint j is on the parent link of joint j: the first servos are part of the
    base, the last link carries the wing alone."""
    design = load_example("dihedral_sweep_twist")
    desc = design.to_description(aero="zeros")
    servos = design.servomotors()
    unit = load_propulsion_units()[design.propulsion_unit]
    assert desc.base_inertia.mass == pytest.approx(0.55 + unit.mass + 2 * servos[0].mass)
    for wing in desc.wings:
        assert wing.joints[0].child_inertia.mass == servos[1].mass
        assert wing.joints[1].child_inertia.mass == servos[2].mass
        assert wing.joints[2].child_inertia.mass == pytest.approx(
            wing_inertia(design.wing.chord, design.wing.span).mass
        )


def test_rigid_wing_merged_into_base() -> None:
    design = load_example("rigid_wing")
    desc = design.to_description(aero="zeros")
    mp = design.mass_properties()
    assert desc.n_joints == 0
    assert desc.base_inertia.mass == pytest.approx(mp.mass, rel=1e-14)
    assert np.allclose(desc.base_inertia.com, mp.com)
    assert np.allclose(desc.base_inertia.inertia, mp.inertia)
    assert all(b.link == "base" for b in desc.aero_bodies)


def test_servo_inertia_formula() -> None:
    s = load_servomotors()["MX-28R/T"]
    d = (35.6 + 50.6 + 35.5) / 3 / 1000
    assert s.inertia == pytest.approx(0.072 * d**2 / 6, rel=1e-14)


def test_combine_parallel_axis() -> None:
    a = Inertia(1.0, np.array([1.0, 0.0, 0.0]), np.zeros((3, 3)))
    b = Inertia(1.0, np.array([-1.0, 0.0, 0.0]), np.zeros((3, 3)))
    c = combine([a, b])
    assert c.mass == 2.0 and np.allclose(c.com, 0.0)
    assert np.allclose(c.inertia, np.diag([0.0, 2.0, 2.0]))
    R = rpy_matrix(0.0, 0.0, np.pi / 2)
    t = transform(c, Placement(R, np.array([0.0, 0.0, 1.0])))
    assert np.allclose(t.com, [0.0, 0.0, 1.0])
    assert np.allclose(t.inertia, np.diag([2.0, 0.0, 2.0]))


def test_defaults_are_the_published_figures() -> None:
    f = fuselage_inertia()
    assert f.mass == 0.55 and f.com[0] == -0.344
    assert tuple(np.diag(f.inertia)) == (0.00029015955, 0.0074080147, 0.0074511885)
    p = propulsion_inertia(load_propulsion_units()["T-LF40 2450kv T-5150R propeller"])
    assert tuple(np.diag(p.inertia)) == (7.5e-05, 3.7625e-05, 3.7625e-05)
