"""Every registered model variant through the same checks (Crocoddyl's factory habit): its
description names it, its packed parameters fit its layout and the compiled functions, its core
model has its joints, and it flies a short straight mission."""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone.model import VARIANTS, Environment, Model, as_description, get_variant, variant_of
from morphdrone.model.description import ModelDescription
from morphdrone.model.fixed_wing import FixedWingDescription
from morphdrone.scenarios import Checkpoint, InitialState, Scenario, Target
from morphdrone.solver import SolveOptions, solve
from variant_examples import KEYS, design_of


def test_registry_holds_every_generated_variant():
    assert tuple(VARIANTS) == KEYS
    with pytest.raises(ValueError, match="allowed: n0, n1, n2, n3, fw"):
        get_variant("n4")
    with pytest.raises(TypeError, match="names no model variant"):
        variant_of(object())
    with pytest.raises(TypeError, match="neither a design nor a model description"):
        as_description(42)


@pytest.mark.parametrize("key", KEYS)
def test_variant_packs_what_its_compiled_functions_take(key):
    variant = get_variant(key)
    design = design_of(key)
    desc = design.to_description(aero="zeros")
    assert design.variant == desc.variant == key
    assert variant_of(design) is variant_of(desc) is variant
    assert as_description(desc) is desc
    params = variant.pack(desc, Environment(gravity=9.7, wind=(0.5, -0.25, 0.0)))
    assert params.size == variant.layout().size == variant.core_parameter_count()
    # the environment block the C++ core overwrites from the scenario sits where the layout says
    layout = variant.layout()
    assert layout.get(params, "gravity")[0] == 9.7
    np.testing.assert_array_equal(layout.get(params, "wind"), [0.5, -0.25, 0.0])
    core = variant.core_model(params)
    assert core.n_joints == variant.n_joints == desc.n_joints
    assert len(variant.joint_labels(desc)) == variant.n_joints
    assert variant.morphing_wings == variant.supports_trim == isinstance(desc, ModelDescription)
    assert variant.joints_per_wing == (desc.joints_per_wing if variant.morphing_wings else None)
    # a description of another variant is refused, naming both
    other = get_variant("fw" if key != "fw" else "n1")
    with pytest.raises(TypeError, match=f"variant {other.key} packs a"):
        other.pack(desc)


def test_pack_refuses_a_description_whose_wings_disagree_with_its_variant():
    desc = design_of("n2").to_description(aero="zeros")
    desc.wings[1].joints = desc.wings[1].joints[:1]
    with pytest.raises(ValueError, match="both wings must have the same number of joints"):
        get_variant("n2").pack(desc)
    assert isinstance(design_of("fw").to_description(aero="zeros"), FixedWingDescription)


def _straight() -> Scenario:
    return Scenario(
        name="straight",
        knots=20,
        initial=InitialState(velocity=np.array([10.0, 0, 0])),
        checkpoints=(Checkpoint(knot=20, position=Target(np.array([10.0, 0, 0]), tolerance=1.0)),),
    )


@pytest.mark.parametrize("key", KEYS)
def test_variant_flies_a_short_straight_mission(key):
    design = design_of(key)
    model = Model(design)
    assert model.variant is get_variant(key)
    tr = solve(design, _straight(), SolveOptions(max_cpu_time=30), model=model)
    assert tr.success, tr.status_text
    assert tr.meta["variant"] == key and tr.meta["kind"] == model.variant.family
    assert tr.joint_positions.shape[0] == model.variant.n_joints
    assert abs(tr.position[0, -1] - 10.0) <= 1.0 + 1e-6
