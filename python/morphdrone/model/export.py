"""A drone's model as a plain text file for the C++ API (`morphdrone::load_model_file`), so that
tools embedding the C++ core need no Python at run time.

Format `morphdrone-model/1`: one entry a line, `name value...`: the variant's entries
(`joints_per_wing N`, or `kind fixed_wing` for the fixed-wing variant: `ModelVariant.
model_file_head`), `controller_weight`, `parameters` (the runtime parameter vector of the
variant's layout) and the limits of the optimiser (`joint_position_lower`, ..., `speed`, ...).
The command is `morphdrone export-model DESIGN -o FILE`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .parameters import Environment
from .variants import Description, as_description, variant_of

FORMAT = "morphdrone-model/1"


def limit_entries(desc: Description) -> dict[str, list[float]]:
    joints = desc.joints
    return {
        "joint_position_lower": [j.position_limits[0] for j in joints],
        "joint_position_upper": [j.position_limits[1] for j in joints],
        "joint_velocity": [j.servomotor.speed_limit for j in joints],
        "joint_acceleration": [j.acceleration_limit for j in joints],
        "joint_torque": [j.servomotor.torque_limit for j in joints],
        "joint_torque_rate": [j.torque_rate_limit or 2 * j.servomotor.torque_limit for j in joints],
        "thrust": [desc.propulsion.thrust_limit],
        "thrust_rate": [desc.propulsion.thrust_rate_limit or 2 * desc.propulsion.thrust_limit],
        "alpha": [np.radians(a) for b in desc.aero_bodies for a in b.alpha_limits],
        "beta": [np.radians(a) for b in desc.aero_bodies for a in b.beta_limits],
        "speed": [desc.speed_limit],
        "angular_rate": [desc.angular_rate_limit],
        "angular_acceleration": [desc.angular_acceleration_limit],
    }


def export_model(design_or_description, path: str | Path,
                 environment: Environment | None = None) -> Path:  # fmt: skip
    desc = as_description(design_or_description)
    variant = variant_of(desc)
    lines = [FORMAT, f"name {desc.name}", *variant.model_file_head(),
             f"controller_weight {desc.controller_weight!r}"]  # fmt: skip
    values = variant.pack(desc, environment)
    lines.append("parameters " + " ".join(repr(float(v)) for v in values))
    for name, vals in limit_entries(desc).items():
        lines.append(name + "".join(f" {float(v)!r}" for v in vals))
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path
