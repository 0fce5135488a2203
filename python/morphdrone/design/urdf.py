"""URDF export of a `Design`, and import of URDFs of the published family.

Export: the same model as `Design.to_description()`. The root link `base` is the base frame B
(nose, FLU) and carries the fuselage; a free-flyer is added by the loader, e.g.
`pinocchio.buildModelFromXML(xml, pinocchio.JointModelFreeFlyer())`. Each wing is a chain
`<side>_wing_link_0 -> ... -> <side>_wing` of revolute joints `joint_<i>_<kind>_<side>_wing`
(a wing without joints is one link `<side>_wing` fixed to the base). Frames without mass are
massless fixed links: `prop_frame` (thrust along +x), `aero_frame_fuselage`,
`aero_frame_<side>_wing` (FRD), `collision_nose`, `collision_tail`,
`collision_<side>_wing_leading_edge`, `collision_<side>_wing_trailing_edge`.

Import (`Design.from_urdf`): URDFs like the paper's published opt*.urdf, whose fuselage
link is FRD (pi about x from the FLU root_link) and whose wing link frames are ours turned by pi
about their y axis (x aft). See docs/design.md.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import tomllib

from morphdrone.design import mass as massmod
from morphdrone.design.errors import DesignError
from morphdrone.design.family import (
    FRD,
    JOINT_AXES,
    JOINT_KINDS,
    JOINT_POSITION_LIMIT,
    SIDES,
    WING_Y,
    AeroModels,
    JointSpec,
    WingGeometry,
    base_collision_points,
    joint_name,
    link_bodies,
    link_name,
    rpy_matrix,
    wing_collision_points,
)
from morphdrone.model.description import Inertia, Placement

if TYPE_CHECKING:
    from morphdrone.design.design import Design

BASE_LINK = "base"


def matrix_to_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-12:  # gimbal lock: put everything in yaw
        return 0.0, pitch, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _f(x: float) -> str:
    return repr(float(x) + 0.0)


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _origin(parent: ET.Element, placement: Placement) -> None:
    rpy = matrix_to_rpy(np.asarray(placement.rotation, dtype=float))
    ET.SubElement(parent, "origin", xyz=_vec(placement.translation), rpy=_vec(rpy))


def _link(robot: ET.Element, name: str, body: Inertia | None = None) -> None:
    link = ET.SubElement(robot, "link", name=name)
    if body is None or body.mass == 0.0:
        return
    inertial = ET.SubElement(link, "inertial")
    _origin(inertial, Placement(np.eye(3), np.asarray(body.com, dtype=float)))
    ET.SubElement(inertial, "mass", value=_f(body.mass))
    I = np.asarray(body.inertia, dtype=float)
    ET.SubElement(
        inertial,
        "inertia",
        ixx=_f(I[0, 0]),
        ixy=_f(I[0, 1]),
        ixz=_f(I[0, 2]),
        iyy=_f(I[1, 1]),
        iyz=_f(I[1, 2]),
        izz=_f(I[2, 2]),
    )


def _fixed(
    robot: ET.Element, parent: str, child: str, placement: Placement, body: Inertia | None = None
) -> None:
    joint = ET.SubElement(robot, "joint", name=f"fixed_joint_{child}", type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    _origin(joint, placement)
    _link(robot, child, body)


def design_to_urdf(design: Design, path: str | Path | None = None) -> str:
    """URDF of the design; written to `path` if given. Same model as `to_description()`."""
    robot = ET.Element("robot", name=design.name)
    _link(robot, BASE_LINK, massmod.fuselage_inertia())
    _fixed(
        robot, BASE_LINK, "prop_frame", Placement(), massmod.propulsion_inertia(design.propulsion())
    )
    _fixed(
        robot,
        BASE_LINK,
        "aero_frame_fuselage",
        Placement(FRD.copy(), np.array(massmod.FUSELAGE_COM)),
    )
    for name, point in zip(
        ("collision_nose", "collision_tail"), base_collision_points(), strict=True
    ):
        _fixed(robot, BASE_LINK, name, Placement(np.eye(3), point))

    servos = design.servomotors()
    n = len(servos)
    bodies = link_bodies(design)
    centroid = massmod.wing_centroid(design.wing.chord, design.wing.span)
    for side in SIDES:
        root = design.wing.root_placement(side)
        first = link_name(side, 0, n)
        joint = ET.SubElement(robot, "joint", name=f"fixed_joint_{side}_wing_root", type="fixed")
        ET.SubElement(joint, "parent", link=BASE_LINK)
        ET.SubElement(joint, "child", link=first)
        _origin(joint, root)
        _link(robot, first, bodies[0])
        for k, (spec, servo) in enumerate(zip(design.joints, servos, strict=True)):
            child = link_name(side, k + 1, n)
            joint = ET.SubElement(
                robot, "joint", name=joint_name(k, spec.kind, side), type="revolute"
            )
            ET.SubElement(joint, "parent", link=link_name(side, k, n))
            ET.SubElement(joint, "child", link=child)
            _origin(joint, Placement())
            ET.SubElement(joint, "axis", xyz=_vec(JOINT_AXES[side][spec.kind]))
            ET.SubElement(
                joint,
                "limit",
                effort=_f(servo.torque_limit),
                velocity=_f(servo.speed_limit),
                lower=_f(-JOINT_POSITION_LIMIT),
                upper=_f(JOINT_POSITION_LIMIT),
            )
            # damping is metadata here: the model applies b_v itself (Pinocchio ignores it)
            ET.SubElement(joint, "dynamics", damping=_f(servo.viscous_friction), friction="0")
            _link(robot, child, bodies[k + 1])
        wing = f"{side}_wing"
        aero_rot = FRD.copy() if side == "right" else np.eye(3)
        _fixed(robot, wing, f"aero_frame_{side}_wing", Placement(aero_rot, centroid.copy()))
        for label, point in zip(
            ("leading_edge", "trailing_edge"), wing_collision_points(design), strict=True
        ):
            _fixed(robot, wing, f"collision_{side}_wing_{label}", Placement(np.eye(3), point))

    ET.indent(robot, space=" ")
    xml = ET.tostring(robot, encoding="unicode") + "\n"
    if path is not None:
        Path(path).write_text(xml)
    return xml


# ---- import of the published family -----------------------------------------------------------


def _parse_origin(el: ET.Element | None) -> Placement:
    if el is None or el.find("origin") is None:
        return Placement()
    o = el.find("origin")
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    return Placement(rpy_matrix(*rpy), np.array(xyz))


def _compose(a: Placement, b: Placement) -> Placement:
    return Placement(a.rotation @ b.rotation, a.rotation @ b.translation + a.translation)


class _Urdf:
    def __init__(self, path: Path) -> None:
        try:
            self.root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as exc:
            raise DesignError(f"urdf {path}: cannot read ({exc})") from exc
        self.path = path
        self.links = {link.get("name"): link for link in self.root.findall("link")}
        self.joints = {j.get("name"): j for j in self.root.findall("joint")}
        self.parent_joint = {j.find("child").get("link"): j for j in self.joints.values()}
        self.children: dict[str, list[ET.Element]] = {}
        for j in self.joints.values():
            self.children.setdefault(j.find("parent").get("link"), []).append(j)

    def error(self, msg: str) -> DesignError:
        return DesignError(f"urdf {self.path.name}: {msg}")

    def pose(self, link: str) -> Placement:
        """Pose of a link in the root link at zero joint positions."""
        if link not in self.parent_joint:
            return Placement()
        j = self.parent_joint[link]
        return _compose(self.pose(j.find("parent").get("link")), _parse_origin(j))

    def inertia(self, link: str) -> Inertia:
        inertial = self.links[link].find("inertial")
        if inertial is None:
            return Inertia()
        mass = float(inertial.find("mass").get("value"))
        origin = _parse_origin(inertial)
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        I = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        return Inertia(mass, origin.translation, origin.rotation @ I @ origin.rotation.T)


def _close(a: float, b: float, rel: float = 1e-6) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def _wing_chain(u: _Urdf, side: str) -> tuple[Placement, list[tuple[str, np.ndarray, ET.Element]]]:
    """Root pose (published wing frame) and the revolute joints (kind, axis, element) in order."""
    name = f"fixed_joint_{side}_wing"
    if name not in u.joints:
        raise u.error(f"no joint {name!r}: not a URDF of the published family")
    link = u.joints[name].find("child").get("link")
    root = u.pose(link)
    chain = []
    while link != f"{side}_wing":
        nxt = [j for j in u.children.get(link, []) if j.get("name").startswith("joint_")]
        if len(nxt) != 1:
            raise u.error(f"cannot follow the {side} wing chain after link {link!r}")
        j = nxt[0]
        if j.get("type") == "revolute":
            parts = j.get("name").split("_")  # joint_<i>_<kind>_<side>_wing
            kind = parts[2] if len(parts) == 5 else ""
            if kind not in JOINT_KINDS:
                raise u.error(f"joint {j.get('name')!r}: kind {kind!r} not one of {JOINT_KINDS}")
            axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
            chain.append((kind, axis, j))
        elif j.get("type") != "fixed":
            raise u.error(f"joint {j.get('name')!r}: type {j.get('type')!r} not supported")
        if np.linalg.norm(_parse_origin(j).translation) > 1e-12 or not np.allclose(
            _parse_origin(j).rotation, np.eye(3)
        ):
            raise u.error(f"joint {j.get('name')!r}: the chain's joints must share the root frame")
        link = j.find("child").get("link")
    return root, chain


# published wing link frames = our root frames turned by pi about their y axis
_PUBLISHED_TURN = {"right": np.diag([-1.0, 1.0, -1.0]), "left": np.diag([-1.0, 1.0, -1.0])}


def _identify_servo(u: _Urdf, body: Inertia, joint: ET.Element, catalog) -> str:
    limit = joint.find("limit")
    effort, velocity = float(limit.get("effort")), float(limit.get("velocity"))
    found = [
        s.name
        for s in catalog.values()
        if _close(s.mass, body.mass, 1e-9)
        and np.allclose(body.inertia, s.inertia_matrix, rtol=1e-6, atol=1e-15)
        and _close(s.torque_limit, effort, 1e-9)
        and _close(s.speed_limit, velocity, 1e-9)
    ]
    if len(found) != 1:
        raise u.error(
            f"joint {joint.get('name')!r}: servomotor (mass {body.mass:g}, effort {effort:g}, "
            f"velocity {velocity:g}) matches {found or 'no'} catalog entr{'ies' if found else 'y'}"
        )
    return found[0]


def design_fields_from_urdf(
    urdf_path: str | Path, toml_path: str | Path | None = None
) -> dict[str, Any]:
    """The fields of a `Design` (`Design(**fields)`, which `Design.from_urdf` builds) from a URDF
    of the published family (and its TOML, for the chord, the thrust limit and the controller
    weight; without it they come from the wing inertial, the propulsion unit's mass and the
    default psi)."""
    urdf_path = Path(urdf_path)
    u = _Urdf(urdf_path)
    toml: dict[str, Any] = {}
    if toml_path is not None:
        try:
            toml = tomllib.loads(Path(toml_path).read_text())
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise DesignError(f"toml {toml_path}: cannot read ({exc})") from exc
    from morphdrone.design.catalogs import propulsion_catalog, servomotor_catalog

    servo_cat, prop_cat = servomotor_catalog(), propulsion_catalog()

    kinds: dict[str, list[str]] = {}
    servos: dict[str, list[str]] = {}
    roots: dict[str, Placement] = {}
    for side in SIDES:
        root_pub, chain = _wing_chain(u, side)
        R = root_pub.rotation @ _PUBLISHED_TURN[side]  # our root frame
        roots[side] = Placement(R, root_pub.translation)
        kinds[side] = [k for k, _, _ in chain]
        servos[side] = []
        for kind, axis, j in chain:
            ours = _PUBLISHED_TURN[side] @ axis
            if not np.allclose(ours, JOINT_AXES[side][kind], atol=1e-9):
                raise u.error(f"joint {j.get('name')!r}: axis {axis} is not the {kind} axis")
            body = u.inertia(j.find("parent").get("link"))
            servos[side].append(_identify_servo(u, body, j, servo_cat))
    if kinds["right"] != kinds["left"] or servos["right"] != servos["left"]:
        raise u.error("the two wings have different joint chains")

    right = roots["right"]
    roll, pitch, yaw = (round(math.degrees(a), 9) + 0.0 for a in matrix_to_rpy(right.rotation))
    x, y, z = (round(float(v), 12) + 0.0 for v in right.translation)
    if not _close(y, -WING_Y, 1e-9):
        raise u.error(f"right wing root at y = {y:g}, the family has {-WING_Y:g}")

    wing = u.inertia("right_wing")
    if toml:
        chord = float(toml["aerodynamics"]["chord"][1])
        span = float(toml["aerodynamics"]["cross_section"][1]) / chord
    else:
        chord = -wing.com[0] / massmod.WingSection().centroid
        span = -2.0 * wing.com[1]
    # published wing frames have x aft: its COM x is +0.172 c
    chord = round(abs(chord), 9) + 0.0
    aspect_ratio = round(span / chord, 9) + 0.0
    geometry = WingGeometry(chord, aspect_ratio, x, z, roll, pitch, yaw)

    prop_links = [n for n in u.links if n.startswith("prop_frame")]
    if len(prop_links) != 1:
        raise u.error(f"expected one propeller link, found {prop_links}")
    prop_mass = u.inertia(prop_links[0]).mass
    thrust = float(toml["propellers"]["thrust_limits_ub"][0]) if toml else None
    units = [
        p.name
        for p in prop_cat.values()
        if _close(p.mass, prop_mass, 1e-9) and (thrust is None or _close(p.max_thrust, thrust))
    ]
    if len(units) != 1:
        raise u.error(f"propulsion unit (mass {prop_mass:g}, thrust {thrust}) matches {units}")
    weight = float(toml.get("controller_parameters", {}).get("weight_time_energy", 20.0))

    fields = dict(
        wing=geometry,
        joints=tuple(JointSpec(k, s) for k, s in zip(kinds["right"], servos["right"], strict=True)),
        propulsion_unit=units[0],
        controller_weight=weight,
        name=urdf_path.stem,
        aero_models=AeroModels(),
    )
    # the rebuilt design must reproduce the file's wings and left root
    ours = massmod.wing_inertia(geometry.chord, geometry.span)
    if not _close(ours.mass, wing.mass, 1e-6):
        raise u.error(f"wing mass {wing.mass:g} differs from chord/span's {ours.mass:g}")
    left = geometry.root_placement("left")
    if not (
        np.allclose(left.rotation, roots["left"].rotation, atol=1e-9)
        and np.allclose(left.translation, roots["left"].translation, atol=1e-9)
    ):
        raise u.error("the left wing is not the mirror image of the right one")
    return fields
