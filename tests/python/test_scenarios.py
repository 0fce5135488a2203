"""Scenarios: the paper's built-ins, YAML round trips, ids, and validation errors."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from morphdrone.scenarios import (
    Checkpoint,
    Cylinder,
    HalfSpace,
    Scenario,
    ScenarioError,
    Sphere,
    Target,
    codesign_scenarios,
    data_path,
    get_scenario,
    load_scenario,
    validation_sweep,
)

REPO_ROOT = Path(__file__).resolve().parents[2]


def _base() -> dict:
    return get_scenario("slalom").to_dict()


# -- built-ins --------------------------------------------------------------------------------


def test_slalom_matches_method_section_5():
    s = get_scenario("slalom")
    assert s.name == "slalom:v=10,pitch=0"
    assert s.knots == 90
    assert [c.knot for c in s.checkpoints] == [30, 60, 90]
    c1, c2, c3 = s.checkpoints
    np.testing.assert_array_equal(c1.position.value, [20, 6, 0])
    np.testing.assert_array_equal(c1.position.tolerance, [4, 4, 4])
    np.testing.assert_array_equal(c2.position.value, [40, -6, 0])
    np.testing.assert_array_equal(c3.position.value, [60, 0, 0])
    np.testing.assert_array_equal(c3.position.tolerance, [0.1] * 3)
    np.testing.assert_array_equal(c3.velocity.value, [10, 0, 0])
    np.testing.assert_array_equal(c3.velocity.tolerance, [0.1] * 3)
    assert c3.velocity_frame == "world"
    cyl = [o for o in s.obstacles if isinstance(o, Cylinder)]
    assert [o.center.tolist() for o in cyl] == [[20, 0], [40, 0]]
    assert all(o.radius == 4 for o in cyl)
    (ground,) = [o for o in s.obstacles if isinstance(o, HalfSpace)]
    assert ground.normal.tolist() == [0, 0, 1] and ground.offset == -2
    np.testing.assert_array_equal(s.environment.wind, [-1, 0, 0])
    assert s.environment.air_density == 1.225 and s.environment.air_viscosity == 1.8375e-5
    np.testing.assert_array_equal(s.initial.velocity, [10, 0, 0])
    np.testing.assert_array_equal(s.initial.attitude_deg, [0, 0, 0])
    assert s.initial.joint_positions is None
    for arr in (s.initial.position, c1.position.value, ground.normal):
        assert arr.dtype == np.float64 and arr.shape in ((3,),)


def test_codesign_scenarios_differ_only_in_initial_state():
    sc = codesign_scenarios()
    assert [s.name for s in sc] == [
        "slalom:v=8,pitch=0",
        "slalom:v=10,pitch=0",
        "slalom:v=12,pitch=0",
        "slalom:v=10,pitch=5",
        "slalom:v=10,pitch=-5",
    ]
    assert len({s.scenario_id() for s in sc}) == 5
    ref = sc[0].to_dict()
    for s in sc:
        d = s.to_dict()
        assert d["checkpoints"] == ref["checkpoints"] and d["obstacles"] == ref["obstacles"]
    assert sc[3].initial.attitude_deg.tolist() == [0, 5, 0]
    assert sc[2].initial.velocity.tolist() == [12, 0, 0]


def test_names_are_canonical():
    a = get_scenario("slalom:pitch=0,v=10")
    assert a.name == "slalom:v=10,pitch=0" and a == get_scenario("slalom")
    assert get_scenario("slalom:d=25").name == "slalom:d=25,v=10,pitch=0"
    assert get_scenario("slalom:d=25").knots == 105
    v = get_scenario("validation:pitch=0,v=10.0,r=2,gamma=10,d=40")
    assert v.name == "validation:d=40,gamma=10,r=2,v=10,pitch=0"


def test_validation_scenario_geometry():
    s = get_scenario("validation:d=40,gamma=10,r=2,v=12,pitch=-5")
    g = math.radians(10)
    assert s.knots == 110
    c1, c2 = s.checkpoints
    assert c1.knot == 55 and c2.knot == 110
    np.testing.assert_allclose(c1.position.value, [40 * math.cos(g), 40 * math.sin(g), 0])
    np.testing.assert_allclose(c2.position.value, [80 * math.cos(g), 0, 0])
    np.testing.assert_array_equal(c1.position.tolerance, [0.1] * 3)
    assert c2.velocity.weight == 5 and c2.velocity.tolerance is None
    assert c2.velocity_frame == "body" and c2.velocity.value.tolist() == [10, 0, 0]
    centres = [o.center for o in s.obstacles]
    np.testing.assert_allclose(centres[0], [20 * math.cos(g), 20 * math.sin(g), 0])
    np.testing.assert_allclose(centres[1], [60 * math.cos(g), 20 * math.sin(g), 0])
    assert all(isinstance(o, Sphere) and o.radius == 2 for o in s.obstacles)
    assert s.initial.velocity.tolist() == [12, 0, 0]
    assert s.initial.attitude_deg.tolist() == [0, -5, 0]
    assert get_scenario("validation:d=40,gamma=10,r=0,v=12,pitch=-5").obstacles == ()


def test_validation_sweep_paper_is_972_valid_distinct_scenarios():
    names = validation_sweep("paper")
    assert len(names) == 972 == len(set(names))
    scenarios = [get_scenario(n) for n in names]  # each one validated: none is impossible
    assert [s.name for s in scenarios] == names
    assert len({s.scenario_id() for s in scenarios}) == 972
    # Smallest clearance of the start point and checkpoints to a sphere is d/2 - r = 15 - 8 m.
    clear = min(
        ob.signed_distance(p)
        for s in scenarios
        for ob in s.obstacles
        for p in [s.initial.position] + [c.position.value for c in s.checkpoints]
    )
    assert clear == pytest.approx(7.0)
    with pytest.raises(ScenarioError, match="known: paper"):
        validation_sweep("nope")


def test_unknown_names_list_the_builtins():
    with pytest.raises(ScenarioError, match=r"built-ins are slalom.*validation"):
        get_scenario("slolam")
    with pytest.raises(ScenarioError, match=r"bad parameter 'speed=3'.*v=<number>"):
        get_scenario("slalom:speed=3")
    with pytest.raises(ScenarioError, match="not a number"):
        get_scenario("slalom:v=fast")


# -- serialisation and ids --------------------------------------------------------------------


@pytest.mark.parametrize("name", ["slalom", "slalom:v=8,pitch=5", "validation:d=50,gamma=50,r=8"])
def test_yaml_and_dict_round_trip(name):
    s = get_scenario(name)
    for back in (Scenario.from_yaml(s.to_yaml()), Scenario.from_dict(copy.deepcopy(s.to_dict()))):
        assert back == s
        assert back.scenario_id() == s.scenario_id()
        assert back.to_yaml() == s.to_yaml()


def test_scenario_id_is_stable_and_sensitive():
    s = get_scenario("slalom")
    # Pinned: a change here invalidates every stored result keyed by it. Change on purpose only.
    assert s.scenario_id() == "c9d9a96aeeae6c55"
    d = s.to_dict()
    d["description"] = "another text"
    assert Scenario.from_dict(d).scenario_id() == s.scenario_id()  # description is free text
    d["checkpoints"][0]["position"]["value"][1] = 6.5
    assert Scenario.from_dict(d).scenario_id() != s.scenario_id()
    d = s.to_dict()
    d["initial"]["velocity"][0] = 10.0 + 1e-15  # below the 12 significant digits hashed
    assert Scenario.from_dict(d).scenario_id() == s.scenario_id()


def test_shipped_yaml_files():
    assert load_scenario(data_path("slalom.yaml")) == get_scenario("slalom")
    v = load_scenario(str(data_path("validation_d40_gamma10_r2.yaml")))
    assert v == get_scenario("validation:d=40,gamma=10,r=2,v=10,pitch=0")
    ex = load_scenario(data_path("example_custom.yaml"))
    assert ex.checkpoints[1].velocity_frame == "body"
    assert ex.checkpoints[0].orientation.weight == 0.01
    np.testing.assert_array_equal(ex.checkpoints[1].position.tolerance, [0.5] * 3)
    assert {o.kind for o in ex.obstacles} == {"sphere", "cylinder", "half_space"}
    with pytest.raises(FileNotFoundError, match="shipped"):
        data_path("nope.yaml")


def test_docs_example_is_the_shipped_file():
    doc = (REPO_ROOT / "docs" / "scenarios.md").read_text()
    assert data_path("example_custom.yaml").read_text().strip() in doc


def test_load_scenario_by_name_and_bad_path(tmp_path):
    assert load_scenario("slalom:v=12") == get_scenario("slalom:v=12,pitch=0")
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nknots: 3\ncheckpoints: [{knot: 3, position: {value: [1, 2]}}]\n")
    with pytest.raises(ScenarioError, match=r"bad.yaml: checkpoints\[0\].position.value"):
        load_scenario(bad)
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(bad)


def test_arrays_are_read_only():
    s = get_scenario("slalom")
    with pytest.raises(ValueError):
        s.checkpoints[0].position.value[0] = 1.0


def test_half_space_normalised_region_unchanged():
    h = HalfSpace([0, 0, 2], -4)
    assert h.normal.tolist() == [0, 0, 1] and h.offset == -2
    assert h.signed_distance([0, 0, -2]) == 0


# -- validation errors ------------------------------------------------------------------------


def _edit(path: str, value):
    d = _base()
    node = d
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    elif value is _DELETE:
        del node[last]
    else:
        node[last] = value
    return d


_DELETE = object()


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("initial.velocity", [float("nan"), 0, 0], r"initial.velocity: must be finite"),
        ("environment.wind", [0, float("inf"), 0], r"environment.wind: must be finite"),
        ("checkpoints.1.knot", 20, r"checkpoints\[1\].knot: .*strictly greater.*allowed 31..90"),
        ("checkpoints.0.knot", 0, r"checkpoints\[0\].knot: must be in 1..N = 90"),
        ("checkpoints.2.knot", 91, r"checkpoints\[2\].knot: must be in 1..N = 90"),
        ("checkpoints.2.knot", 89, r"checkpoints\[2\].knot: the last checkpoint must be at knot N"),
        ("checkpoints.0.knot", 30.0, r"checkpoints\[0\].knot: expected an integer"),
        ("obstacles.0.radius", -1, r"obstacles\[0\].radius: must be > 0"),
        (
            "checkpoints.0.position.tolerance",
            [4, 0, 4],
            r"checkpoints\[0\].position.tolerance: must",
        ),
        (
            "checkpoints.0.position.tolerance",
            -1,
            r"checkpoints\[0\].position.tolerance: must be > 0",
        ),
        ("checkpoints.0.position.weight", 2.0, r"checkpoints\[0\].position: give exactly one"),
        ("checkpoints.0.position.tolerance", None, r"checkpoints\[0\].position: .*neither"),
        ("checkpoints.2.velocity_frame", "wind", r"velocity_frame: must be one of world, body"),
        ("checkpoints.0.speed", 3, r"checkpoints\[0\]: unknown key\(s\) 'speed'; allowed: knot"),
        ("extra", 1, r"scenario: unknown key\(s\) 'extra'"),
        ("initial.pos", [0, 0, 0], r"initial: unknown key\(s\) 'pos'"),
        ("obstacles.0.type", "cone", r"obstacles\[0\].type: must be one of sphere, cylinder"),
        ("knots", "90", r"knots: expected an integer >= 1"),
        ("knots", True, r"knots: expected an integer >= 1"),
        ("initial.position", "origin", r"initial.position: expected a list of 3 numbers"),
        ("initial.position", [0, "a", 0], r"initial.position: expected a list of 3 numbers"),
        ("obstacles.1.center", [40, 0, 0], r"obstacles\[1\].center: expected 2 numbers"),
        ("checkpoints", [], r"checkpoints: empty"),
        ("checkpoints", _DELETE, r"scenario: missing required key\(s\) checkpoints"),
        ("checkpoints.0", {"knot": 30}, r"checkpoints\[0\]: has no target"),
        ("environment.air_density", 0, r"environment.air_density: must be > 0"),
        ("name", "", r"name: expected a non-empty string"),
        ("schema", 2, r"schema: this version reads schema 1"),
        ("obstacles.2.normal", [0, 0, 0], r"obstacles\[2\].normal: must be a finite non-zero"),
    ],
)
def test_validation_errors_name_the_field(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        Scenario.from_dict(_edit(path, value))


def test_start_inside_an_obstacle_is_impossible():
    d = _edit("initial.position", [20, 1, 0])
    with pytest.raises(
        ScenarioError, match=r"initial.position: .*inside obstacles\[0\] \(cylinder"
    ):
        Scenario.from_dict(d)
    d = _edit("initial.position", [0, 0, -3])
    with pytest.raises(ScenarioError, match=r"inside obstacles\[2\] \(half_space"):
        Scenario.from_dict(d)


def test_checkpoint_box_inside_an_obstacle_is_impossible():
    # The slalom's +-4 m box only overlaps its cylinder: fine. Moved onto the axis with +-1 m, the
    # box is entirely inside it.
    d = _edit("checkpoints.0.position", {"value": [20, 0, 0], "tolerance": [1, 1, 1]})
    with pytest.raises(ScenarioError, match=r"checkpoints\[0\].position: the box .*obstacles\[0\]"):
        Scenario.from_dict(d)
    d = _edit("checkpoints.0.position", {"value": [20, 10, -10], "tolerance": [1, 1, 1]})
    with pytest.raises(ScenarioError, match=r"entirely inside obstacles\[2\] \(half_space"):
        Scenario.from_dict(d)
    # A soft target may sit inside an obstacle (it is only pulled towards it).
    Scenario.from_dict(_edit("checkpoints.0.position", {"value": [20, 0, 0], "weight": 1.0}))


def test_sphere_box_check():
    ok = Scenario(
        "s",
        10,
        checkpoints=[Checkpoint(10, position=Target([5, 0, 0], tolerance=0.7))],
        obstacles=[Sphere([5, 0, 0], 1.0)],
    )  # corners at 1.21 m: part of the box is outside
    assert ok.knots == 10
    with pytest.raises(ScenarioError, match="entirely inside obstacles"):
        Scenario(
            "s",
            10,
            checkpoints=[Checkpoint(10, position=Target([5, 0, 0], tolerance=0.5))],
            obstacles=[Sphere([5, 0, 0], 1.0)],
        )


def test_constructor_validates_and_coerces():
    with pytest.raises(ScenarioError, match="checkpoints: empty"):
        Scenario("x", 10)
    with pytest.raises(ScenarioError, match=r"value: expected 3 numbers"):
        Target([1, 2], tolerance=1)
    t = Target([1, 2, 3], tolerance=0.1)
    assert t.tolerance.tolist() == [0.1, 0.1, 0.1] and t.hard
    s = Scenario("x", 5, checkpoints=[Checkpoint(5, velocity=Target(np.ones(3), weight=1))])
    assert s.initial.velocity.dtype == np.float64
    with pytest.raises(ScenarioError, match=r"checkpoints\[0\].knot: .*got 6"):
        Scenario("x", 5, checkpoints=[Checkpoint(6, velocity=Target(np.ones(3), weight=1))])


def test_optimiser_helpers():
    s = get_scenario("slalom")
    assert s.segments() == [(0, 30), (30, 60), (60, 90)]
    g = s.guess_positions()
    assert g.shape == (91, 3) and g.dtype == np.float64
    np.testing.assert_allclose(
        g[[0, 15, 30, 60, 90]], [[0, 0, 0], [10, 3, 0], [20, 6, 0], [40, -6, 0], [60, 0, 0]]
    )
    # A checkpoint without a position target is interpolated over.
    t = Scenario(
        "x",
        10,
        checkpoints=[
            Checkpoint(4, velocity=Target([1, 0, 0], weight=1)),
            Checkpoint(10, position=Target([10, 0, 0], tolerance=1)),
        ],
    )
    np.testing.assert_allclose(t.guess_positions()[4], [4, 0, 0])
