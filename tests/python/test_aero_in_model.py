"""The drone model evaluated with the paper's tables (fitted by our tool) and with our own
models: lift and drag of the wings in level flight at 10 m/s differ by less than 10%."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import yaml
from morphdrone.aero import fit_database
from morphdrone.aero.conventions import from_paper
from morphdrone.design import AeroModels, Design, JointSpec, WingGeometry
from morphdrone.model import Model
from morphdrone.model.parameters import Environment


def wing_forces(design: Design) -> np.ndarray:
    """World (drag, lift) of the whole drone minus the fuselage's, level flight at 10 m/s in
    still air, base at 2 deg nose up (FLU: pitch -2 deg)."""
    env = Environment(wind=(0.0, 0.0, 0.0))
    model = Model(design, env)
    q = model.neutral()
    a = np.radians(-2.0)
    q[3:7] = [np.cos(a / 2), 0.0, np.sin(a / 2), 0.0]
    R = np.array(model.kinematics(q).frame_rotations[3])  # propeller frame = base axes
    qvel = np.zeros(model.nv)
    qvel[:3] = R.T @ np.array([10.0, 0.0, 0.0])
    force = R @ model.aero(q, qvel).generalized_force[:3]
    return np.array([-force[0], force[2]])


def test_wing_lift_and_drag_with_paper_tables_and_ours(reference_dir, tmp_path):
    csv = reference_dir / "aero" / "wing_naca0009_ar4.5.csv"
    paper_wing = fit_database(from_paper(pd.read_csv(csv)), body="wing", aspect_ratio=4.5)
    paper_wing.to_yaml(tmp_path / "wing.yaml")
    base = Design(
        wing=WingGeometry(chord=0.2, aspect_ratio=4.5, x=-0.35, pitch=-4.0),
        joints=(JointSpec("twist", "XC330-M181-T"),),
        propulsion_unit="T-LF40 2450kv T-5150R propeller",
    )
    # zero wing coefficients give the fuselage's share, the same (ours) in every case
    data = yaml.safe_load((tmp_path / "wing.yaml").read_text())
    data["coefficients"] = {k: [0.0] * len(v) for k, v in data["coefficients"].items()}
    (tmp_path / "no_wing.yaml").write_text(yaml.safe_dump(data))

    def with_wing(path):
        return dataclasses.replace(base, aero_models=AeroModels(wing=str(path)))

    fuselage = wing_forces(with_wing(tmp_path / "no_wing.yaml"))
    drag_ours, lift_ours = wing_forces(base) - fuselage
    drag_paper, lift_paper = wing_forces(with_wing(tmp_path / "wing.yaml")) - fuselage
    print(
        f"wing lift {lift_ours:.3f} N (ours) vs {lift_paper:.3f} N (paper), "
        f"drag {drag_ours:.4f} vs {drag_paper:.4f} N"
    )
    assert lift_ours > 1.0 and drag_ours > 0.0
    assert abs(lift_paper - lift_ours) / lift_ours < 0.10, (lift_paper, lift_ours)
    assert abs(drag_paper - drag_ours) / drag_ours < 0.10, (drag_paper, drag_ours)
