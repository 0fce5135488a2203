"""The trajectory optimiser: bad input is refused before any solve, simple missions solve, and
the solution satisfies what it claims (bounds, checkpoints, discretised dynamics, energy)."""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone.design import load_example
from morphdrone.scenarios import Checkpoint, InitialState, Scenario, Sphere, Target
from morphdrone.solver import (
    SolveOptions,
    Trajectory,
    core_scenario,
    initial_state_infeasibility,
    solve,
)

DESIGN = "twist"
MISSION = "validation:d=30,gamma=10,r=0,v=10,pitch=0"


@pytest.fixture(scope="module")
def solved():
    design = load_example(DESIGN)
    return design, solve(design, MISSION, SolveOptions(max_cpu_time=60))


def test_mission_solves_to_tolerance(solved):
    _, tr = solved
    assert tr.success, tr.status_text
    assert tr.status_text == "Solve_Succeeded"  # Ipopt's tolerance, not the acceptable level
    assert tr.max_violation < 1e-6


def test_checkpoints_and_bounds_hold(solved):
    design, tr = solved
    N = tr.position.shape[1] - 1
    apex = np.array([30 * np.cos(np.radians(10)), 30 * np.sin(np.radians(10)), 0.0])
    assert np.all(np.abs(tr.position[:, N // 2] - apex) <= 0.1 + 1e-6)
    assert np.all(np.abs(tr.position[:, N] - [60 * np.cos(np.radians(10)), 0, 0]) <= 0.1 + 1e-6)
    desc = design.to_description()
    for j, joint in enumerate(desc.joints):
        assert np.all(np.abs(tr.joint_positions[j]) <= joint.position_limits[1] + 1e-6)
        assert np.all(np.abs(tr.joint_torques[j]) <= joint.servomotor.torque_limit + 1e-6)
    assert np.all(tr.thrust >= -1e-6) and np.all(tr.thrust <= desc.propulsion.thrust_limit + 1e-6)
    assert np.all(np.linalg.norm(tr.angular_velocity, axis=0) <= 1.0 + 1e-6)
    assert np.all(np.abs(np.degrees(tr.aero_angles[0::2, 1:])) <= 12 + 1e-4)


def test_discretised_dynamics_and_energy(solved):
    _, tr = solved
    dt = tr.time_steps[1:]
    # backward Euler on positions and velocities
    np.testing.assert_allclose(tr.position[:, 1:], tr.position[:, :-1] + dt * tr.velocity[:, 1:],
                               atol=1e-6)  # fmt: skip
    np.testing.assert_allclose(
        tr.velocity[:, 1:], tr.velocity[:, :-1] + dt * tr.acceleration[:, 1:], atol=1e-6
    )
    # unit quaternions are kept by the exponential map
    np.testing.assert_allclose(np.linalg.norm(tr.quaternion, axis=0), 1.0, atol=1e-6)
    # energy recomputed from the power samples equals the reported energy
    energy = np.sum(tr.power[:, 1:] * dt)
    assert energy == pytest.approx(tr.energy, rel=1e-9)
    assert tr.mission_time == pytest.approx(np.sum(dt), rel=1e-12)


def test_trajectory_file_round_trip(solved, tmp_path):
    _, tr = solved
    path = tr.save(tmp_path / "t.npz")
    back = Trajectory.load(path)
    assert back.summary() == tr.summary()
    np.testing.assert_array_equal(back.variables, tr.variables)
    linear = ("factorizations", "linear_solver_time", "perturbed_pivots", "mumps_fallbacks")
    assert [getattr(back, n) for n in linear] == [getattr(tr, n) for n in linear]
    # files written before the linear solver's figures were kept still load
    with np.load(path) as f:
        older = {k: f[k] for k in f.files if k not in linear}
    np.savez_compressed(tmp_path / "older.npz", **older)
    old = Trajectory.load(tmp_path / "older.npz")
    assert (old.factorizations, old.perturbed_pivots, old.mumps_fallbacks) == (0, 0, 0)
    (tmp_path / "bad.npz").write_bytes(b"not a trajectory")
    with pytest.raises((ValueError, OSError)):
        Trajectory.load(tmp_path / "bad.npz")


def test_warm_start_from_own_solution_converges_fast(solved):
    design, tr = solved
    again = solve(design, MISSION, SolveOptions(max_cpu_time=60), warm_start=tr)
    assert again.success
    assert again.iterations <= tr.iterations


def straight(knots=20, end=10.0, tolerance=1.0, obstacles=(), **initial):
    """Straight ahead from 10 m/s to a checkpoint `end` metres down the x axis at the last knot."""
    return Scenario(
        name="straight",
        knots=knots,
        initial=InitialState(velocity=np.array([10.0, 0, 0]), **initial),
        checkpoints=(
            Checkpoint(knot=knots, position=Target(np.array([end, 0, 0]), tolerance=tolerance)),
        ),
        obstacles=obstacles,
    )


def test_bad_inputs_are_refused_before_solving():
    from morphdrone import _core

    design = load_example(DESIGN)
    with pytest.raises(ValueError, match="max_iterations"):
        solve(design, straight(), SolveOptions(max_iterations=0))
    with pytest.raises(ValueError, match="linear_solver"):
        solve(design, straight(), SolveOptions(linear_solver="magic"))
    # an obstacle around the start point: the C++ check names the obstacle
    sc = core_scenario(straight())
    ob = _core.Obstacle()
    ob.kind = _core.Obstacle.Kind.Sphere
    ob.center = np.zeros(3)
    ob.radius = 1.0
    sc.obstacles = [ob]
    from morphdrone.model import Model
    from morphdrone.solver import limits_of

    model = Model(design)
    lim = limits_of(model.description, SolveOptions())
    with pytest.raises(ValueError, match=r"obstacles\[0\].*initial position"):
        _core.validate(model.core, sc, lim)
    sc = core_scenario(straight())
    sc.initial.velocity = np.array([np.nan, 0, 0])
    with pytest.raises(ValueError, match="initial.velocity"):
        _core.validate(model.core, sc, lim)
    sc = core_scenario(straight())
    cp = sc.checkpoints[0]
    cp.knot = 99
    sc.checkpoints = [cp]
    with pytest.raises(ValueError, match=r"checkpoints\[0\].knot"):
        _core.validate(model.core, sc, lim)
    with pytest.raises(ValueError):
        Scenario(name="x", knots=10, checkpoints=())  # empty scenario


def test_ipopt_options_are_set_by_their_type_and_bad_ones_refused():
    design = load_example(DESIGN)
    one = {"max_iterations": 1, "retry": False}
    # "3" is a number for a real option and an integer for an integer one
    tr = solve(
        design, straight(), SolveOptions(**one, ipopt={"perturb_inc_fact": "3", "max_soc": "2"})
    )
    assert tr.status_text == "Maximum_Iterations_Exceeded"
    for ipopt, message in [
        ({"no_such_option": "1"}, "unknown Ipopt option 'no_such_option'"),
        ({"max_soc": "2.5"}, "'max_soc' takes an integer"),
        ({"perturb_inc_fact": "fast"}, "'perturb_inc_fact' takes a number"),
        ({"perturb_inc_fact": "0.5"}, "refused perturb_inc_fact"),  # must be > 1
        ({"mu_strategy": "fastest"}, "refused mu_strategy"),
    ]:
        with pytest.raises(ValueError, match=message):
            solve(design, straight(), SolveOptions(**one, ipopt=ipopt))
        with pytest.raises(ValueError, match=message):  # before any solve
            SolveOptions(ipopt=ipopt).validate()


def test_acceptable_level_counts_as_success_only_when_asked():
    design = load_example(DESIGN)
    # criteria loose enough to stop at the second iteration
    loose = {"acceptable_iter": "1", "acceptable_constr_viol_tol": "1e3",
             "acceptable_compl_inf_tol": "1e3", "acceptable_dual_inf_tol": "1e10"}  # fmt: skip
    base = {"retry": False, "acceptable_tolerance": 1e6, "ipopt": loose}
    strict = solve(design, straight(), SolveOptions(**base))
    assert strict.status_text == "Solved_To_Acceptable_Level" and not strict.success
    counted = solve(design, straight(), SolveOptions(**base, acceptable_is_success=True))
    assert counted.status_text == "Solved_To_Acceptable_Level" and counted.success
    assert counted.iterations == strict.iterations < 5


def test_joint_acceleration_weight_adds_its_cost_and_nothing_else():
    from morphdrone.model import Model
    from morphdrone.solver import limits_of, model_environment

    design = load_example(DESIGN)
    w, psi = 0.01, 20.0
    plain = solve(design, straight(), SolveOptions(controller_weight=psi))
    tr = solve(design, straight(), SolveOptions(controller_weight=psi, joint_acceleration_weight=w))
    assert plain.success and tr.success and tr.status_text == "Solve_Succeeded"
    limits = limits_of(Model(design, model_environment(straight())).description, SolveOptions())
    scaled = tr.joint_accelerations / limits.joint_acceleration[:, None]
    # the same knots as the energy: knot 0 is the fixed start, it counts too but is zero here
    added = w * float(np.sum(scaled**2))
    assert added > 1e-5
    # to the solution's accuracy (the energy is recomputed from the stored knots)
    assert tr.objective == pytest.approx(psi * tr.mission_time + tr.energy + added, abs=1e-6)
    assert plain.objective == pytest.approx(psi * plain.mission_time + plain.energy, abs=1e-6)
    assert abs(tr.objective - psi * tr.mission_time - tr.energy - added) < 0.01 * added
    assert SolveOptions(joint_acceleration_weight=w).to_dict()["joint_acceleration_weight"] == w
    assert "joint_acceleration_weight" not in SolveOptions().to_dict()  # old stores keep keys
    for bad in (-1.0, float("nan"), float("inf"), True, "0.1"):
        with pytest.raises(ValueError, match="joint_acceleration_weight"):
            SolveOptions(joint_acceleration_weight=bad).validate()


def test_start_inside_sphere_is_refused_by_the_scenario():
    with pytest.raises(ValueError, match="obstacle"):
        straight(knots=10, obstacles=(Sphere(np.zeros(3), 2.0),))


def test_solver_failure_is_a_result_not_a_crash():
    design = load_example(DESIGN)
    # one iteration cannot converge: the result says so
    tr = solve(design, straight(), SolveOptions(max_iterations=1, retry=False))
    assert not tr.success
    assert tr.status_text == "Maximum_Iterations_Exceeded"
    assert tr.position.shape == (3, 21)


def test_cpu_limit_status_and_its_name_agree():
    design = load_example(DESIGN)
    tr = solve(design, straight(), SolveOptions(max_cpu_time=1e-3, retry=False))
    assert not tr.success
    assert (tr.status, tr.status_text) == (-4, "Maximum_CpuTime_Exceeded")  # Ipopt's code, name
    assert (tr.attempts, tr.attempt) == (1, 1)


def test_the_retry_returns_the_better_attempt_and_says_which():
    design = load_example(DESIGN)
    short = {"max_iterations": 2}
    first = solve(design, straight(), SolveOptions(**short, retry=False))
    best = solve(design, straight(), SolveOptions(**short, retry=True))
    assert not first.success and not best.success and best.attempts == 2
    assert best.attempt in (1, 2)
    # the first attempt is what retry=False returns: the retry can only lower the violation
    assert best.max_violation <= first.max_violation
    if best.attempt == 1:
        np.testing.assert_array_equal(best.variables, first.variables)
    assert best.iterations == 4  # both attempts count


def test_limits_out_of_order_or_not_positive_are_refused_by_name():
    from morphdrone import _core
    from morphdrone.model import Model
    from morphdrone.solver import limits_of

    design = load_example(DESIGN)
    model = Model(design)
    sc = core_scenario(straight())
    for field, value, message in [
        ("joint_position_lower", np.array([0.6, 0.6]), r"joint_position_lower\[0\] = 0.6: must be"),
        ("joint_torque", np.array([0.0, 1.0]), r"limits.joint_torque\[0\] = 0: must be > 0"),
        ("thrust_rate", -1.0, r"limits.thrust_rate = -1: must be a finite number > 0"),
        ("speed", 0.0, r"limits.speed = 0"),
        ("time_step_max", 1e-4, r"time_step_min = 0.001: must be below time_step_max"),
    ]:
        lim = limits_of(model.description, SolveOptions())
        setattr(lim, field, value)
        with pytest.raises(ValueError, match=message):
            _core.validate(model.core, sc, lim)


def test_restoration_limit_ends_an_impossible_mission_early():
    design = load_example(DESIGN)
    # 200 m in 20 knots of at most 0.1 s at most 25 m/s: out of reach, Ipopt restores in vain
    far = straight(knots=20, end=200.0)
    tr = solve(design, far, SolveOptions(max_iterations=300, retry=False,
                                         max_restoration_iterations=10))  # fmt: skip
    assert not tr.success
    assert tr.status_text.startswith("Restoration_Stalled"), tr.status_text
    assert tr.iterations < 300
    # the likely cause is named: every step at its upper bound cannot span 200 m
    assert "time steps at their upper bound" in tr.diagnosis, tr.diagnosis
    assert tr.summary()["diagnosis"] == tr.diagnosis
    with pytest.raises(ValueError, match="max_restoration_iterations"):
        solve(design, far, SolveOptions(max_restoration_iterations=-1))


def test_a_start_whose_servos_cannot_hold_the_wings_ends_at_once_and_says_why():
    # sweep_twist at 18 m/s with the nose 10 deg up: its sweep servo cannot hold the wing with
    # the joint accelerations zero at the start, so knot 0's dynamics cannot hold
    design = load_example("sweep_twist")
    fast = "validation:d=30,gamma=0,r=0,v=18,pitch=-10"
    why = initial_state_infeasibility(design, fast)
    assert "right wing's joint 1 of 2 needs" in why, why
    assert initial_state_infeasibility(design, "validation:d=30,gamma=0,r=0,v=10,pitch=0") == ""
    tr = solve(design, fast, SolveOptions(time_step_max=0.15))
    assert not tr.success and tr.iterations == 0
    assert tr.status_text == "Initial_State_Infeasible"
    assert tr.diagnosis == why and tr.summary()["diagnosis"] == why
    assert tr.position.shape == (3, 91)
    with pytest.raises(ValueError, match="tolerance"):
        initial_state_infeasibility(design, fast, SolveOptions(tolerance=-1.0))


def test_initial_path_goes_over_a_sphere_on_the_straight_line():
    """A sphere centred on the straight line between start and checkpoint: the start path (after
    one iteration) already passes it, not through it."""
    design = load_example(DESIGN)
    sc = straight(
        knots=40, end=40.0, tolerance=0.5, obstacles=(Sphere(np.array([20.0, 0, 0]), 3.0),)
    )
    tr = solve(design, sc, SolveOptions(max_iterations=1, retry=False))
    distance = np.linalg.norm(tr.position - np.array([[20.0], [0], [0]]), axis=0)
    assert distance.min() > 3.0, distance.min()
    # over it (a winged drone climbs by pitching; going round needs a bank in and out), and in
    # the retry under it; the better of the two attempts is returned
    k = int(np.argmin(np.abs(tr.position[0] - 20.0)))
    assert tr.position[2, k] > 3.0 and abs(tr.position[1, k]) < 0.5, tr.position[:, k]
    retried = solve(design, sc, SolveOptions(max_iterations=1, retry=True))
    assert retried.attempts == 2 and retried.max_violation <= tr.max_violation
    if retried.attempt == 2:
        assert retried.position[2, k] < -3.0 and abs(retried.position[1, k]) < 0.5
    else:
        np.testing.assert_array_equal(retried.position, tr.position)


def test_published_opt1_flies_the_slalom_around_its_obstacles(reference_dir):
    """The paper's slalom (d = 20, r = 4, 10 m/s) for the published opt1, rebuilt from its URDF:
    solved to tolerance, every collision point outside both cylinders and above the ground, and
    mission time near the published code's 6.36 s (METHOD.md section 7)."""
    from morphdrone.design import Design
    from morphdrone.model import Model
    from morphdrone.scenarios import get_scenario

    urdf = reference_dir / "designs" / "opt1.urdf"
    design = Design.from_urdf(urdf, urdf.with_suffix(".toml"))
    scenario = get_scenario("slalom:v=10,pitch=0")
    tr = solve(design, scenario, SolveOptions())
    assert tr.success and tr.status_text == "Solve_Succeeded"
    assert tr.mission_time == pytest.approx(6.36, rel=0.10)
    model = Model(design)
    for k in range(1, tr.position.shape[1]):
        qpos = np.concatenate([tr.position[:, k], tr.quaternion[:, k], tr.joint_positions[:, k]])
        points = model.kinematics(qpos).collision_points
        for x_c in (20.0, 40.0):
            assert np.all(np.hypot(points[0] - x_c, points[1]) >= 4.0 - 1e-6)
        assert np.all(points[2] >= -2.0 - 1e-6)
    # checkpoints: through the first gate's box, and the final velocity target
    assert np.all(np.abs(tr.position[:, 30] - [20, 6, 0]) <= 4 + 1e-6)
    assert np.all(np.abs(tr.velocity[:, 90] - [10, 0, 0]) <= 0.1 + 1e-6)


@pytest.mark.parametrize("linear_solver", ["ldl", "mumps"])
def test_linear_solvers_agree(solved, linear_solver):
    """Our LDL^T and Ipopt's MUMPS reach the same optimum (the default, auto, is ldl)."""
    from morphdrone import _core

    if linear_solver == "ldl" and not _core.ldl_solver_available():
        pytest.skip("this build has no LDL^T solver (Ipopt's plug-in headers were missing)")
    design, reference = solved
    tr = solve(design, MISSION, SolveOptions(linear_solver=linear_solver, max_cpu_time=60))
    assert tr.status_text == "Solve_Succeeded"
    assert tr.mission_time == pytest.approx(reference.mission_time, rel=1e-4)
    assert tr.energy == pytest.approx(reference.energy, rel=1e-4)
    # where the time went: our LDL^T reports its share, Ipopt's MUMPS none
    if linear_solver == "ldl":
        assert tr.factorizations >= tr.iterations
        assert 0.0 < tr.linear_solver_time < tr.solve_time - tr.function_time
        assert tr.mumps_fallbacks == 0  # this mission needs no rerun with MUMPS
    else:
        assert tr.factorizations == 0 and tr.linear_solver_time == 0.0
        assert tr.perturbed_pivots == 0 and tr.mumps_fallbacks == 0


def test_default_linear_solver_is_ours_when_built():
    from morphdrone import _core

    assert SolveOptions().linear_solver == "auto"
    assert _core.SolveOptions().linear_solver == "auto"
    # the build scripts fetch Ipopt's plug-in headers, so a normal install has the LDL^T solver
    assert _core.ldl_solver_available()


def test_auto_linear_solver_without_ldl_warns_once(monkeypatch):
    import warnings

    from morphdrone import _core
    from morphdrone import solver as solver_module

    monkeypatch.setattr(_core, "ldl_solver_available", lambda: False)
    monkeypatch.setattr(solver_module, "_AUTO_WARNED", False)
    with pytest.warns(RuntimeWarning, match="no LDL\\^T linear solver"):
        SolveOptions().validate()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # once per process: the second check is silent
        SolveOptions().validate()
    SolveOptions(linear_solver="mumps").validate()  # an explicit choice is not warned about


# -- the persistent Solver -------------------------------------------------------------------------


def _same(a: Trajectory, b: Trajectory) -> None:
    assert (a.success, a.status_text, a.iterations, a.attempts) == (
        b.success,
        b.status_text,
        b.iterations,
        b.attempts,
    )
    assert a.objective == pytest.approx(b.objective, rel=1e-9)
    np.testing.assert_allclose(a.variables, b.variables, rtol=0, atol=1e-8)


def _heavier(design):
    """The same variant with a 5 % heavier base and a 10 % weaker propeller."""
    import dataclasses

    desc = design.to_description()
    base = dataclasses.replace(desc.base_inertia, mass=desc.base_inertia.mass * 1.05)
    prop = dataclasses.replace(desc.propulsion, thrust_limit=desc.propulsion.thrust_limit * 0.9)
    return dataclasses.replace(desc, name="heavier", base_inertia=base, propulsion=prop)


def test_persistent_solver_resolves_new_numbers_as_a_fresh_solve_does():
    import dataclasses

    from morphdrone import Solver

    design = load_example(DESIGN)
    sc = straight(end=20.0)
    solver = Solver(design, sc)
    _same(solver.solve("guess"), solve(design, sc))

    initial = InitialState(velocity=np.array([11.0, 0.0, 0.5]))
    solver.set_initial_state(initial)
    sc = dataclasses.replace(sc, initial=initial)
    _same(solver.solve("guess"), solve(design, sc))

    moved = dataclasses.replace(straight(end=22.0), initial=initial)
    solver.set_scenario(moved)
    assert solver.scenario is moved
    _same(solver.solve("guess"), solve(design, moved))

    heavier = _heavier(design)
    solver.set_design(heavier)
    _same(solver.solve("guess"), solve(heavier, moved))
    assert solver.last.meta["design"] == "heavier"


def test_persistent_solver_refuses_another_variant_structure_or_parameter_layout():
    from morphdrone import Solver

    design = load_example(DESIGN)
    solver = Solver(design, straight())
    with pytest.raises(ValueError, match=r"variant 'n2', this Solver was built for variant 'n1'"):
        solver.set_design(load_example("sweep_twist"))
    with pytest.raises(ValueError, match=r"structure differs \(knots: built for 20, given 21\)"):
        solver.set_scenario(straight(knots=21))
    with pytest.raises(ValueError, match=r"obstacle count: built for 0, given 1"):
        solver.set_scenario(straight(obstacles=(Sphere(np.array([5.0, 0, 3]), 1.0),)))
    n = solver.model.core.parameters.size
    with pytest.raises(ValueError, match=rf"expected {n} parameters .* got 10"):
        solver._core.set_parameters(np.zeros(10))
    with pytest.raises(ValueError, match="must be 'previous', 'guess' or a Trajectory"):
        solver.solve("warm")
    assert solver.scenario.knots == 20  # nothing refused changed it


def test_persistent_solver_warm_starts_from_its_previous_solution():
    from morphdrone import Solver

    design = load_example(DESIGN)
    solver = Solver(design, straight(end=20.0))
    assert solver.last is None
    cold = solver.solve()  # no previous solution yet: the guess
    assert cold.success, cold.status_text
    again = solver.solve("previous")
    assert again.success, again.status_text
    assert again.iterations < cold.iterations
    assert solver.last is again
    given = solver.solve(cold)
    assert given.success and given.iterations < cold.iterations
    solver.reset()
    assert solver.last is None
    _same(solver.solve(), cold)  # after reset: from the guess again
