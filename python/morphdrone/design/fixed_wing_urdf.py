"""URDF export of a `FixedWingDesign`: the same model as its `to_description()`.

Root link `base` (nose, FLU) carries the whole airframe (structure, payload, servomotors,
propulsion unit); three revolute joints `joint_aileron`, `joint_elevator`, `joint_rudder` carry
the control-surface links `aileron`, `elevator`, `rudder`. Massless fixed links: `prop_frame`
(thrust along +x), `aero_frame_airframe` and the two tip probes `aero_frame_<side>_tip` (FRD),
and the six collision frames.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from morphdrone.design.urdf import BASE_LINK, _f, _fixed, _link, _origin, _vec
from morphdrone.model.description import Placement

COLLISION_NAMES = ("collision_nose", "collision_tail", "collision_right_tip_leading_edge",
                   "collision_right_tip_trailing_edge", "collision_left_tip_leading_edge",
                   "collision_left_tip_trailing_edge")  # fmt: skip
AERO_NAMES = ("aero_frame_airframe", "aero_frame_right_tip", "aero_frame_left_tip")


def fixed_wing_to_urdf(design, path: str | Path | None = None) -> str:
    desc = design.to_description(aero="zeros")
    robot = ET.Element("robot", name=design.name)
    _link(robot, BASE_LINK, desc.base_inertia)
    _fixed(robot, BASE_LINK, "prop_frame", desc.propulsion.frame)
    for name, body in zip(AERO_NAMES, desc.aero_bodies, strict=True):
        _fixed(robot, BASE_LINK, name, body.frame)
    for name, point in zip(COLLISION_NAMES, desc.collision_points, strict=True):
        _fixed(robot, BASE_LINK, name, Placement(np.eye(3), point))
    for j in desc.control_joints:
        joint = ET.SubElement(robot, "joint", name=j.name, type="revolute")
        ET.SubElement(joint, "parent", link=BASE_LINK)
        ET.SubElement(joint, "child", link=j.kind)
        _origin(joint, j.placement)
        ET.SubElement(joint, "axis", xyz=_vec(j.axis))
        ET.SubElement(joint, "limit", effort=_f(j.servomotor.torque_limit),
                      velocity=_f(j.servomotor.speed_limit), lower=_f(j.position_limits[0]),
                      upper=_f(j.position_limits[1]))  # fmt: skip
        # damping is metadata: the model applies b_v itself (Pinocchio ignores it)
        ET.SubElement(joint, "dynamics", damping=_f(j.servomotor.viscous_friction), friction="0")
        _link(robot, j.kind, j.child_inertia)
    ET.indent(robot, space=" ")
    xml = ET.tostring(robot, encoding="unicode") + "\n"
    if path is not None:
        Path(path).write_text(xml)
    return xml
