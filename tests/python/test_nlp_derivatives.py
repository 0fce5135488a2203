"""The NLP that `solve` hands to Ipopt, against central differences: its objective gradient, its
constraint Jacobian and the Hessian of its Lagrangian, with their sparsity structures.

One small mission holds every constraint kind the transcription assembles: a sphere, a cylinder and
a half-space obstacle (distance rows over the six collision points of every knot), hard and soft
targets of each checkpoint quantity (soft ones are cost terms; a hard orientation or body-frame
velocity is a constraint row, the other hard targets are bounds), three time-step segments (the
equal-step links within each) and the joint-acceleration cost. It is flown by a shipped example of
every model variant with its shipped aerodynamic models, and by the published opt1 when its files
are present. The point is the solver's initial guess, perturbed.

The Jacobian is checked against differences of the constraints, the gradient against differences of
the objective, and the Hessian against differences of the analytic Lagrangian gradient
sigma * grad f + J^T lambda, at sigma = 0.7 and random multipliers. Every entry is checked: its
error must stay below 1e-6 (Hessian: 3e-5) of the largest entry of its row, plus 1e-5 of itself. A
wrong sign or a dropped chain-rule term in the assembly (an obstacle's distance gradient or
curvature, a soft target's curvature, a time-step link, the objective factor, the cost of the joint
accelerations, the cross terms with a time step) exceeds that by orders of magnitude. Every entry
the differences find must lie in the structure.
"""

from __future__ import annotations

import numpy as np
import pytest
from morphdrone import _core
from morphdrone.design import Design
from morphdrone.model import Model
from morphdrone.scenarios import (
    Checkpoint,
    Cylinder,
    HalfSpace,
    InitialState,
    Scenario,
    Sphere,
    Target,
)
from morphdrone.solver import SolveOptions, core_scenario, limits_of, model_environment
from variant_examples import KEYS, design_of

# a shipped example of each variant (the morphing ones with their shipped aerodynamic models)
STEP = 1e-5  # of the differences, relative to |x_i|: near the cube root of the machine epsilon
# The error bound of an entry: ATOL of the largest entry of its row, plus RTOL of itself. At STEP,
# the differences' own errors reach 1e-10 (gradient), 5e-8 (Jacobian) and 3e-6 (Hessian, from
# differences of gradients) of the row's largest entry on these missions.
ATOL, ATOL_HESSIAN, RTOL = 1e-6, 3e-5, 1e-5


def mission() -> Scenario:
    """Ten knots, three segments, every obstacle shape and every kind of checkpoint target."""
    soft = Checkpoint(
        knot=3,
        position=Target([3.0, 0.2, 0.1], weight=0.5),
        velocity=Target([10.0, 0.0, 0.0], weight=0.2),
        velocity_frame="body",
        orientation=Target([2.0, -1.0, 3.0], weight=0.01),
        angular_velocity=Target([0.0, 0.0, 0.1], weight=1.0),
    )
    hard = Checkpoint(
        knot=7,
        position=Target([7.0, 0.0, 0.0], tolerance=1.0),
        velocity=Target([10.0, 0.0, 0.0], tolerance=[3.0, 2.0, 2.0]),
        velocity_frame="body",
        orientation=Target([0.0, 0.0, 0.0], tolerance=[30.0, 20.0, 30.0]),
    )
    end = Checkpoint(
        knot=10,
        position=Target([10.0, 0.0, 0.0], tolerance=1.0),
        velocity=Target([10.0, 0.0, 0.0], weight=0.1),
        angular_velocity=Target([0.0, 0.0, 0.0], tolerance=0.5),
    )
    return Scenario(
        name="every-constraint-kind",
        knots=10,
        initial=InitialState(velocity=[10.0, 0.0, 0.0]),
        checkpoints=(soft, hard, end),
        obstacles=(
            Sphere(center=[5.0, 2.5, 0.3], radius=1.0),
            Cylinder(center=[8.0, -3.0], radius=1.5),
            HalfSpace(normal=[0.0, 0.2, 1.0], offset=-4.0),
        ),
    )


def transcription(design, scenario: Scenario) -> _core.Transcription:
    """The NLP of solve(design, scenario) with a joint-acceleration cost added."""
    model = Model(design, model_environment(scenario))
    options = _core.SolveOptions()
    options.controller_weight = float(model.description.controller_weight)
    options.joint_acceleration_weight = 0.3
    limits = limits_of(model.description, SolveOptions())
    return _core.Transcription(model.core, core_scenario(scenario), limits, options)


def dense(structure, values, shape, symmetric: bool = False) -> np.ndarray:
    rows, cols = structure
    out = np.zeros(shape)
    np.add.at(out, (rows, cols), values)
    if symmetric:
        off = rows != cols
        np.add.at(out, (cols[off], rows[off]), values[off])
    return out


def central_differences(f, x: np.ndarray) -> np.ndarray:
    """Columns d f / d x_i, steps relative to |x_i|."""
    columns = []
    for i in range(x.size):
        h = STEP * max(1.0, abs(x[i]))
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        columns.append((np.asarray(f(xp)) - np.asarray(f(xm))) / (2 * h))
    return np.array(columns).T


def assert_close(
    analytic: np.ndarray, reference: np.ndarray, what: str, describe=str, atol: float = ATOL
) -> None:
    analytic, reference = np.atleast_2d(analytic), np.atleast_2d(reference)
    scale = np.maximum(np.abs(analytic).max(axis=1), np.abs(reference).max(axis=1))
    bound = atol * np.maximum(scale, 1e-12)[:, None] + RTOL * np.abs(reference)
    error = np.abs(analytic - reference)
    bad = np.argwhere(error > bound)
    if bad.size:
        worst = tuple(bad[np.argmax((error / bound)[tuple(bad.T)])])
        pytest.fail(
            f"{what}: {len(bad)} entries beyond the bound; worst at {worst} "
            f"({describe(worst[0])}): {analytic[worst]!r} against {reference[worst]!r} "
            f"(row scale {scale[worst[0]]:.3g})"
        )


def variable_name(t: _core.Transcription, i: int) -> str:
    first_step = (t.knots + 1) * t.nx
    if i >= first_step:
        return f"time step of knot {i - first_step + 1}"
    return f"knot {i // t.nx} variable {i % t.nx}"


def perturbed_start(t: _core.Transcription, rng) -> np.ndarray:
    x0 = t.initial_guess()
    assert np.all(np.isfinite(x0))
    return x0 + rng.normal(size=x0.size) * (0.01 * np.abs(x0) + 0.005)


def check_derivatives(design, seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = transcription(design, mission())
    n, m = t.n_variables, t.n_constraints
    x = perturbed_start(t, rng)
    # every kind of constraint row is there
    kinds = {t.describe_constraint(i).split(" ", 2)[2].split(" ")[0] for i in range(m)}
    assert kinds == {"output", "obstacle", "time"}, kinds

    gradient = t.objective_gradient(x)
    assert_close(gradient, central_differences(t.objective, x).ravel(), "objective gradient")

    jac_structure = t.jacobian_structure()
    J = dense(jac_structure, t.jacobian(x), (m, n))
    J_fd = central_differences(t.constraints, x)
    assert_close(J, J_fd, "constraint Jacobian", t.describe_constraint)
    outside = np.ones((m, n), dtype=bool)
    outside[jac_structure] = False
    missing = outside & (np.abs(J_fd) > ATOL * np.abs(J_fd).max(axis=1, keepdims=True))
    assert not missing.any(), f"Jacobian entries outside the structure: {np.argwhere(missing)[:5]}"

    sigma = 0.7
    lam = rng.normal(size=m)
    hess_structure = t.hessian_structure()
    assert np.all(hess_structure[0] >= hess_structure[1]), "the Hessian is its lower triangle"
    H = dense(hess_structure, t.hessian(x, sigma, lam), (n, n), symmetric=True)
    rows, cols = jac_structure

    def lagrangian_gradient(xx):
        return sigma * t.objective_gradient(xx) + np.bincount(
            cols, weights=t.jacobian(xx) * lam[rows], minlength=n
        )

    H_fd = central_differences(lagrangian_gradient, x)
    H_fd = 0.5 * (H_fd + H_fd.T)
    assert_close(H, H_fd, "Lagrangian Hessian", lambda i: variable_name(t, i), ATOL_HESSIAN)
    outside = np.ones((n, n), dtype=bool)
    outside[hess_structure] = outside[hess_structure[::-1]] = False
    missing = outside & (np.abs(H_fd) > ATOL_HESSIAN * np.abs(H_fd).max(axis=1, keepdims=True))
    assert not missing.any(), f"Hessian entries outside the structure: {np.argwhere(missing)[:5]}"


@pytest.mark.parametrize("key", KEYS)
def test_nlp_derivatives_match_finite_differences(key):
    check_derivatives(design_of(key), seed=KEYS.index(key))


def test_nlp_derivatives_of_opt1(reference_dir):
    urdf = reference_dir / "designs" / "opt1.urdf"
    if not urdf.is_file():
        pytest.skip(f"opt1's published URDF not found at {urdf}")
    check_derivatives(Design.from_urdf(urdf, urdf.with_suffix(".toml")), seed=1)


def test_transcription_refuses_points_of_the_wrong_size():
    t = transcription(design_of("n1"), mission())
    with pytest.raises(ValueError, match=f"x must have n_variables = {t.n_variables} entries"):
        t.objective(np.zeros(3))
    with pytest.raises(ValueError, match=f"lambda must have n_constraints = {t.n_constraints}"):
        t.hessian(np.zeros(t.n_variables), 1.0, np.zeros(2))
