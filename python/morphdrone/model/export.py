"""A drone's model as a plain text file for the C++ API (`morphdrone::load_model_file`), so that
tools embedding the C++ core need no Python at run time.

Format `morphdrone-model/1`: one entry a line, `name value...`: `joints_per_wing` (or
`kind fixed_wing` for the fixed-wing variant),
`controller_weight`, `parameters` (the runtime parameter vector of parameters.py) and the limits
of the optimiser (`joint_position_lower`, ..., `time_step_max`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .description import ModelDescription
from .parameters import Environment, pack

FORMAT = "morphdrone-model/1"


def limit_entries(desc: ModelDescription) -> dict[str, list[float]]:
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
    desc = design_or_description
    if not isinstance(desc, ModelDescription) and not hasattr(desc, "control_joints"):
        desc = desc.to_description()
    if getattr(desc, "kind", "morphing") == "fixed_wing":
        head = ["kind fixed_wing"]
    else:
        head = [f"joints_per_wing {desc.joints_per_wing}"]
    lines = [FORMAT, f"name {desc.name}", *head,
             f"controller_weight {desc.controller_weight!r}"]  # fmt: skip
    values = pack(desc, environment)
    lines.append("parameters " + " ".join(repr(float(v)) for v in values))
    for name, vals in limit_entries(desc).items():
        lines.append(name + "".join(f" {float(v)!r}" for v in vals))
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


def main(argv=None) -> int:
    import argparse
    import sys

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("design", help="design YAML, published-family URDF or shipped example")
    parser.add_argument("-o", "--output", required=True, type=Path)
    args = parser.parse_args(argv)
    from ..design import Design, design_from_yaml, design_names, load_builtin

    try:
        if args.design in design_names():
            design = load_builtin(args.design)
        elif args.design.endswith(".urdf"):
            toml = Path(args.design).with_suffix(".toml")
            design = Design.from_urdf(args.design, toml if toml.exists() else None)
        else:
            design = design_from_yaml(args.design)
    except (ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(export_model(design, args.output))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
