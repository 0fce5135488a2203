"""Trajectory optimisation of one design through one scenario (paper section V; docs/optimiser.md).

``solve(design, scenario, options) -> Trajectory`` builds the design's model, turns the scenario and
the design's limits into the C++ problem, and runs Ipopt there with exact sparse derivatives. The
GIL is released during the solve, so several threads can solve at once.

Attitudes are roll, pitch, yaw (Z-Y-X) of the base frame (x forward, y left, z up) in the world
frame (z up), in degrees, as in ROS REP-103: positive pitch is nose DOWN.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from .model import Model, as_description, variant_of
from .model.description import ModelDescription
from .model.parameters import Environment as ModelEnvironment

TRAJECTORY_FORMAT = "morphdrone-trajectory/1"


_AUTO_WARNED = False


def _warn_if_auto_is_mumps() -> None:
    """`linear_solver = 'auto'` on a build without our LDL^T runs on MUMPS, about 3 times
    slower: said loudly, once per process (`morphdrone doctor` names the build's solvers)."""
    global _AUTO_WARNED
    from . import _core

    if _AUTO_WARNED or _core.ldl_solver_available():
        return
    _AUTO_WARNED = True
    warnings.warn(
        "morphdrone: this build has no LDL^T linear solver, so linear_solver 'auto' runs every "
        "solve on Ipopt's MUMPS (about 3 times slower); rebuild with Ipopt's source package "
        "present (docs/install.md) or pass linear_solver='mumps' to choose it explicitly",
        RuntimeWarning,
        stacklevel=3,
    )


@dataclass
class SolveOptions:
    """Options of one solve. `controller_weight` None takes the design's psi."""

    controller_weight: float | None = None
    tolerance: float = 1e-6
    acceptable_tolerance: float = 1e-4
    max_iterations: int = 500
    max_cpu_time: float = 60.0
    # "auto": our LDL^T ("ldl") when the build has it, else Ipopt's MUMPS
    linear_solver: str = "auto"
    print_level: int = 0
    retry: bool = True
    # stop an attempt after this many iterations in a row in Ipopt's restoration phase (0: none)
    max_restoration_iterations: int = 0
    # Ipopt's Solved_To_Acceptable_Level counts as a success (criteria: acceptable_tolerance and
    # Ipopt's acceptable_* options in `ipopt`); the presets of the co-design use it
    acceptable_is_success: bool = False
    # adds joint_acceleration_weight * (s_ddot / s_ddot_max)^2 per knot and joint to the cost
    # (0: the paper's cost); see docs/optimiser.md, "Joint accelerations"
    joint_acceleration_weight: float = 0.0
    speed_limit: float | None = None  # None: the description's (25 m/s)
    angular_rate_limit: float | None = None  # 1 rad/s
    angular_acceleration_limit: float | None = None  # 10 rad/s^2
    time_step_min: float = 1e-3
    time_step_max: float = 0.1
    ipopt: dict = field(default_factory=dict)  # any other Ipopt option by name
    # Diagnostics and LDL^T tuning for developers (the defaults change nothing; the C++ fields of
    # the same names in problem.hpp say more). derivative_test: "none", or Ipopt's derivative
    # checker at the start ("first-order", "second-order", "only-second-order"), which then ends
    # the solve after 0 iterations.
    derivative_test: str = "none"
    log_blocking_bounds: bool = False  # print, per iterate, the bounds that cut the step short
    ldl_factorization: str = "supernodal"  # or "simplicial" (Eigen's), for comparisons
    ldl_relaxation: tuple[float, ...] | None = None  # six supernode amalgamation bounds
    ldl_dump_kkt: str = ""  # path prefix: the solve's first KKT matrix to PREFIX.mtx

    def to_dict(self) -> dict:
        """The fields as a dict, for keying stored results. Fields added since stores exist
        appear only when they differ from their default, so older stores keep their keys."""
        d = dataclasses.asdict(self)
        if not d["acceptable_is_success"]:
            del d["acceptable_is_success"]
        if not d["joint_acceleration_weight"]:
            del d["joint_acceleration_weight"]
        for name, default in _DIAGNOSTIC_DEFAULTS.items():
            if d[name] == default:
                del d[name]
        return d

    def validate(self) -> None:
        def positive(name):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"SolveOptions.{name} must be a finite number > 0, got {v!r}")

        for name in ("tolerance", "acceptable_tolerance", "max_cpu_time", "time_step_min",
                     "time_step_max", "speed_limit", "angular_rate_limit",
                     "angular_acceleration_limit", "controller_weight"):  # fmt: skip
            positive(name)
        if not (isinstance(self.max_iterations, int) and self.max_iterations > 0):
            raise ValueError(
                f"SolveOptions.max_iterations must be an int > 0, got {self.max_iterations!r}"
            )
        w = self.joint_acceleration_weight
        number = isinstance(w, (int, float)) and not isinstance(w, bool)
        if not (number and np.isfinite(w) and w >= 0):
            raise ValueError(
                f"SolveOptions.joint_acceleration_weight must be a finite number >= 0, got {w!r}"
            )
        m = self.max_restoration_iterations
        if isinstance(m, bool) or not isinstance(m, int) or m < 0:
            raise ValueError(
                f"SolveOptions.max_restoration_iterations must be an int >= 0, got {m!r}"
            )
        for name in ("retry", "acceptable_is_success"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(
                    f"SolveOptions.{name} must be true or false, got {getattr(self, name)!r}"
                )
        if self.time_step_min >= self.time_step_max:
            raise ValueError("SolveOptions.time_step_min must be below time_step_max")
        solvers = ("auto", "ldl", "mumps", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso")
        if self.linear_solver not in solvers:
            raise ValueError(
                f"SolveOptions.linear_solver = {self.linear_solver!r}: allowed are auto, ldl "
                "(ours), mumps (Debian's Ipopt) or an HSL/Pardiso solver your Ipopt was built with"
            )
        self._validate_diagnostics()
        if self.ipopt:  # the compiled core only when there is something to check
            from . import _core

            _core.check_ipopt_options({str(k): str(v) for k, v in self.ipopt.items()})
        if self.linear_solver == "auto":
            _warn_if_auto_is_mumps()
        if self.linear_solver == "ldl":
            from . import _core

            if not _core.ldl_solver_available():
                raise ValueError(
                    "SolveOptions.linear_solver = 'ldl': this build has no LDL^T solver (Ipopt's "
                    "plug-in headers were missing at build time); use 'auto' or 'mumps'"
                )

    def _validate_diagnostics(self) -> None:
        tests = ("none", "first-order", "second-order", "only-second-order")
        if self.derivative_test not in tests:
            raise ValueError(
                f"SolveOptions.derivative_test = {self.derivative_test!r}: allowed are "
                + ", ".join(tests)
            )
        if not isinstance(self.log_blocking_bounds, bool):
            raise ValueError(
                "SolveOptions.log_blocking_bounds must be true or false, got "
                f"{self.log_blocking_bounds!r}"
            )
        if self.ldl_factorization not in ("supernodal", "simplicial"):
            raise ValueError(
                f"SolveOptions.ldl_factorization = {self.ldl_factorization!r}: allowed are "
                "supernodal, simplicial"
            )
        if not isinstance(self.ldl_dump_kkt, str):
            raise ValueError(
                f"SolveOptions.ldl_dump_kkt must be a path prefix (text), got {self.ldl_dump_kkt!r}"
            )
        r = self.ldl_relaxation
        if r is None:
            return
        ok = isinstance(r, (list, tuple)) and len(r) == 6
        for i, v in enumerate(r if ok else ()):
            number = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            count = i in (0, 1, 3)  # column counts; the others are fractions
            ok = ok and number and v >= 0 and (float(v).is_integer() if count else v <= 1)
        if not ok:
            raise ValueError(
                f"SolveOptions.ldl_relaxation = {r!r}: expected None or six numbers (always-merge "
                "columns, small columns, small zero fraction, medium columns, medium zero "
                "fraction, large zero fraction): column counts whole numbers >= 0, fractions in "
                "[0, 1]; the built-in bounds are 1, 4, 0.5, 16, 0.1, 0.05"
            )


# Fields left out of SolveOptions.to_dict at these values: results stored before the fields
# existed keep their keys.
_DIAGNOSTIC_DEFAULTS = {
    "derivative_test": "none",
    "log_blocking_bounds": False,
    "ldl_factorization": "supernodal",
    "ldl_relaxation": None,
    "ldl_dump_kkt": "",
}

_ARRAYS = (
    "time", "time_steps", "joint_positions", "joint_velocities", "joint_accelerations",
    "joint_torques", "joint_torque_rates", "position", "velocity", "acceleration", "quaternion",
    "angular_velocity", "angular_acceleration", "thrust", "thrust_rate", "aero_angles",
    "air_velocity", "aero_coefficients", "power", "joint_energy", "variables",
    "constraint_multipliers", "bound_multipliers_lower", "bound_multipliers_upper",
)  # fmt: skip
_SCALARS = (
    "success", "status", "status_text", "iterations", "attempts", "attempt", "solve_time",
    "function_time",
    "linear_solver_time", "factorizations", "perturbed_pivots", "mumps_fallbacks", "objective",
    "mission_time", "energy", "propeller_energy", "max_violation",
)  # fmt: skip

_SCALAR_DEFAULTS = {
    "linear_solver_time": 0.0, "factorizations": 0, "perturbed_pivots": 0, "mumps_fallbacks": 0,
}  # fmt: skip


@dataclass
class Trajectory:
    """The result of one solve: success, Ipopt's status, figures, every state and control per knot
    (columns are knots 0..N). Saved as a compressed npz (`save`, `load`)."""

    success: bool
    status: int
    status_text: str
    iterations: int
    attempts: int  # Ipopt runs: 1, or 2 with SolveOptions.retry after a failure
    # which attempt (1-based) this is: the best, feasibility first, then the objective (0: none ran)
    attempt: int
    solve_time: float
    function_time: float
    linear_solver_time: float  # in our LDL^T (0 with Ipopt's own linear solvers)
    factorizations: int  # of the KKT matrix by our LDL^T, inertia corrections included
    perturbed_pivots: int  # pivots our LDL^T's dynamic regularisation replaced, all factorisations
    mumps_fallbacks: int  # attempts rerun with MUMPS after our LDL^T failed on them
    objective: float
    mission_time: float
    energy: float
    propeller_energy: float
    max_violation: float
    time: np.ndarray
    time_steps: np.ndarray
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    joint_accelerations: np.ndarray
    joint_torques: np.ndarray
    joint_torque_rates: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    quaternion: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    thrust: np.ndarray
    thrust_rate: np.ndarray
    aero_angles: np.ndarray
    air_velocity: np.ndarray
    aero_coefficients: np.ndarray
    power: np.ndarray
    joint_energy: np.ndarray
    variables: np.ndarray
    constraint_multipliers: np.ndarray
    bound_multipliers_lower: np.ndarray
    bound_multipliers_upper: np.ndarray
    meta: dict = field(default_factory=dict)
    # why a failed solve probably failed, when the solver can tell (else empty)
    diagnosis: str = ""

    @classmethod
    def _from_core(cls, t, meta: dict) -> Trajectory:
        kw = {n: getattr(t, n) for n in _SCALARS}
        kw.update({n: np.array(getattr(t, n)) for n in _ARRAYS})
        return cls(**kw, meta=meta, diagnosis=t.diagnosis)

    def _to_core(self):
        from . import _core

        t = _core.Trajectory()
        for n in _SCALARS:
            setattr(t, n, getattr(self, n))
        for n in _ARRAYS:
            setattr(t, n, np.asarray(getattr(self, n)))
        return t

    def summary(self) -> dict:
        return {
            "success": bool(self.success),
            "status": self.status_text,
            "iterations": int(self.iterations),
            "solve_time": float(self.solve_time),
            "mission_time": float(self.mission_time),
            "energy": float(self.energy),
            "objective": float(self.objective),
            "max_violation": float(self.max_violation),
            **({"diagnosis": self.diagnosis} if self.diagnosis else {}),
            # a degraded solve says so: our LDL^T failed and MUMPS redid an attempt
            **({"mumps_fallbacks": int(self.mumps_fallbacks)} if self.mumps_fallbacks else {}),
        }

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        data = {n: np.asarray(getattr(self, n)) for n in _ARRAYS}
        data.update({n: np.asarray(getattr(self, n)) for n in _SCALARS})
        import json

        data["format"] = np.asarray(TRAJECTORY_FORMAT)
        data["meta"] = np.asarray(json.dumps(self.meta))
        data["diagnosis"] = np.asarray(self.diagnosis)
        np.savez_compressed(path, **data)
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        import json

        with np.load(path, allow_pickle=False) as f:
            if "format" not in f or str(f["format"]) != TRAJECTORY_FORMAT:
                raise ValueError(f"{path}: not a morphdrone trajectory file ({TRAJECTORY_FORMAT})")
            kw = {n: f[n] for n in _ARRAYS}
            for n in _SCALARS:
                # older trajectory files lack the linear solver's figures
                kw[n] = f[n].item() if n in f else _SCALAR_DEFAULTS.get(n)
            if "attempt" not in f:  # older files: the last attempt was returned
                kw["attempt"] = kw["attempts"]
            meta = json.loads(str(f["meta"]))
            diagnosis = str(f["diagnosis"]) if "diagnosis" in f else ""  # older files: none
        return cls(**kw, meta=meta, diagnosis=diagnosis)


def rpy_to_quaternion(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll), angles in radians."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])  # fmt: skip


def limits_of(desc: ModelDescription, options: SolveOptions):
    from . import _core

    lim = _core.Limits()
    joints = desc.joints
    lim.joint_position_lower = np.array([j.position_limits[0] for j in joints])
    lim.joint_position_upper = np.array([j.position_limits[1] for j in joints])
    lim.joint_velocity = np.array([j.servomotor.speed_limit for j in joints])
    lim.joint_acceleration = np.array([j.acceleration_limit for j in joints])
    lim.joint_torque = np.array([j.servomotor.torque_limit for j in joints])
    lim.joint_torque_rate = np.array(
        [j.torque_rate_limit or 2.0 * j.servomotor.torque_limit for j in joints]
    )
    lim.thrust = desc.propulsion.thrust_limit
    lim.thrust_rate = desc.propulsion.thrust_rate_limit or 2.0 * desc.propulsion.thrust_limit
    lim.alpha = np.radians([b.alpha_limits for b in desc.aero_bodies])
    lim.beta = np.radians([b.beta_limits for b in desc.aero_bodies])
    lim.speed = options.speed_limit or desc.speed_limit
    lim.angular_rate = options.angular_rate_limit or desc.angular_rate_limit
    lim.angular_acceleration = options.angular_acceleration_limit or desc.angular_acceleration_limit
    lim.time_step_min = options.time_step_min
    lim.time_step_max = options.time_step_max
    return lim


def _target(t, scale: float = 1.0):
    from . import _core

    out = _core.Target()
    out.value = np.asarray(t.value, dtype=float) * scale
    if t.tolerance is not None:
        out.hard = True
        out.tolerance = np.asarray(t.tolerance, dtype=float) * scale
    else:
        out.hard = False
        out.weight = float(t.weight)
    return out


def core_scenario(scenario):
    """The C++ problem's scenario from a `morphdrone.scenarios.Scenario`."""
    from . import _core
    from .scenarios import Cylinder, HalfSpace, Sphere

    scenario.validate()
    s = _core.Scenario()
    s.name = scenario.name
    s.knots = int(scenario.knots)
    init = _core.InitialState()
    init.position = np.asarray(scenario.initial.position, dtype=float)
    init.quaternion = rpy_to_quaternion(*np.radians(scenario.initial.attitude_deg))
    init.velocity = np.asarray(scenario.initial.velocity, dtype=float)
    init.angular_velocity = np.asarray(scenario.initial.angular_velocity, dtype=float)
    if scenario.initial.joint_positions is not None:
        init.joint_positions = np.asarray(scenario.initial.joint_positions, dtype=float)
    s.initial = init
    cps = []
    for c in scenario.checkpoints:
        cp = _core.Checkpoint()
        cp.knot = int(c.knot)
        if c.position is not None:
            cp.position = _target(c.position)
        if c.velocity is not None:
            cp.velocity = _target(c.velocity)
            cp.velocity_in_body = c.velocity_frame == "body"
        if c.orientation is not None:
            cp.orientation = _target(c.orientation, np.pi / 180)
        if c.angular_velocity is not None:
            cp.angular_velocity = _target(c.angular_velocity)
        cps.append(cp)
    s.checkpoints = cps
    obs = []
    for o in scenario.obstacles:
        ob = _core.Obstacle()
        if isinstance(o, Sphere):
            ob.kind = _core.Obstacle.Kind.Sphere
            ob.center = np.asarray(o.center, dtype=float)
            ob.radius = float(o.radius)
        elif isinstance(o, Cylinder):
            ob.kind = _core.Obstacle.Kind.Cylinder
            ob.center = np.array([o.center[0], o.center[1], 0.0])
            ob.radius = float(o.radius)
        elif isinstance(o, HalfSpace):
            ob.kind = _core.Obstacle.Kind.HalfSpace
            ob.normal = np.asarray(o.normal, dtype=float)
            ob.offset = float(o.offset)
        else:
            raise TypeError(f"unknown obstacle type {type(o).__name__}")
        obs.append(ob)
    s.obstacles = obs
    env = _core.Environment()
    env.gravity = float(scenario.environment.gravity)
    env.wind = np.asarray(scenario.environment.wind, dtype=float)
    env.air_density = float(scenario.environment.air_density)
    env.air_viscosity = float(scenario.environment.air_viscosity)
    s.environment = env
    return s


def model_environment(scenario) -> ModelEnvironment:
    """The model's environment (gravity, wind, air) of a scenario."""
    e = scenario.environment
    return ModelEnvironment(e.gravity, tuple(e.wind), e.air_density, e.air_viscosity)


def initial_state_infeasibility(
    design, scenario, options: SolveOptions | None = None, model: Model | None = None
) -> str:
    """Why `design` cannot hold the initial state of `scenario`, or "" when it can: with the joint
    accelerations zero at the start (the initial conditions), the dynamics at knot 0 need joint
    torques within the servos' limits for some thrust. When they cannot, no solver can fly the
    mission; `solve` then returns at once with the status text "Initial_State_Infeasible" and
    this as the trajectory's `diagnosis`. Bad input raises ValueError as in `solve`."""
    from . import _core

    options, scenario, model = _prepare(design, scenario, options, model)
    lim = limits_of(model.description, options)
    return _core.initial_state_infeasibility(model.core, core_scenario(scenario), lim)


def _prepare(design, scenario, options: SolveOptions | None, model: Model | None):
    """The checked options, the Scenario (built-in names loaded) and the design's Model."""
    from .scenarios import load_scenario

    options = options or SolveOptions()
    options.validate()
    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    if model is None:
        model = Model(design, model_environment(scenario))
    return options, scenario, model


def solve(
    design,
    scenario,
    options: SolveOptions | None = None,
    warm_start: Trajectory | None = None,
    model: Model | None = None,
) -> Trajectory:
    """Fly `design` (a Design or a ModelDescription) through `scenario` (a Scenario or a built-in
    name). A solver failure is a result with success False, never an exception; bad input raises
    ValueError naming the field."""
    from . import _core

    options, scenario, model = _prepare(design, scenario, options, model)
    desc = model.description
    psi = options.controller_weight or desc.controller_weight
    opts = _core_options(options, psi)
    core_sc = core_scenario(scenario)
    lim = limits_of(desc, options)
    ws = warm_start._to_core() if warm_start is not None else None
    result = _core.solve(model.core, core_sc, lim, opts, ws)
    return Trajectory._from_core(result, _meta(model, scenario, psi))


def _core_options(options: SolveOptions, psi: float):
    """The C++ SolveOptions of `options`, with the controller weight psi."""
    from . import _core

    opts = _core.SolveOptions()
    opts.controller_weight = float(psi)
    opts.tolerance = options.tolerance
    opts.acceptable_tolerance = options.acceptable_tolerance
    opts.max_iterations = options.max_iterations
    opts.max_cpu_time = options.max_cpu_time
    opts.linear_solver = options.linear_solver
    opts.print_level = options.print_level
    opts.retry = options.retry
    opts.max_restoration_iterations = options.max_restoration_iterations
    opts.acceptable_is_success = bool(options.acceptable_is_success)
    opts.joint_acceleration_weight = float(options.joint_acceleration_weight)
    opts.ipopt = {str(k): str(v) for k, v in options.ipopt.items()}
    opts.derivative_test = options.derivative_test
    opts.log_blocking_bounds = bool(options.log_blocking_bounds)
    opts.ldl_factorization = options.ldl_factorization
    opts.ldl_relaxation = [float(v) for v in options.ldl_relaxation or ()]
    opts.ldl_dump_kkt = str(options.ldl_dump_kkt)
    return opts


def _meta(model: Model, scenario, psi: float) -> dict:
    variant = model.variant
    return {"design": model.description.name, "scenario": scenario.name,
            "controller_weight": psi, "joints_per_wing": variant.joints_per_wing,
            "kind": variant.family, "variant": variant.key}  # fmt: skip


def structure_key(scenario) -> tuple:
    """What a `Solver` is built for besides the design: the knots, each checkpoint's knot and
    quantities (hard or soft, velocity axes) and each obstacle's shape. Scenarios with the same
    key differ only in numbers, which `Solver.set_scenario` takes without rebuilding."""

    def kind(t) -> str:
        return "none" if t is None else ("hard" if t.tolerance is not None else "soft")

    checkpoints = tuple(
        (
            int(c.knot),
            kind(c.position),
            kind(c.velocity),
            c.velocity_frame if c.velocity is not None else "",
            kind(c.orientation),
            kind(c.angular_velocity),
        )
        for c in scenario.checkpoints
    )
    return (int(scenario.knots), checkpoints, tuple(type(o).__name__ for o in scenario.obstacles))


WarmStart = Literal["previous", "guess"] | Trajectory


class Solver:
    """A persistent solver: built once for a design and a scenario's structure, then re-solved
    with a new initial state, another design of the same variant, a scenario of the same
    structure (`structure_key`) or a warm start, without rebuilding the C++ transcription or
    the Ipopt application (C++ morphdrone::Solver, cpp/include/morphdrone/solver.hpp).

        solver = Solver(design, "slalom")
        first = solver.solve()                  # from the initial guess
        solver.set_initial_state(next_state)    # morphdrone.scenarios.InitialState
        second = solver.solve()                 # from the previous solution

    `solve(warm_start)`: "previous" (the default) starts from the last solution, with its
    multipliers (the guess when there is none yet, or after `reset()`); "guess" from the
    scenario's initial guess, as `solve()` without a warm start (the same result); a Trajectory
    of this problem's shape from that trajectory. Not thread safe: one Solver per thread (the
    GIL is released during a solve, so Solvers on different threads run in parallel). Bad input
    raises ValueError naming what is wrong, as `solve` does."""

    def __init__(self, design_or_description, scenario, options: SolveOptions | None = None,
                 model: Model | None = None) -> None:  # fmt: skip
        from . import _core

        options, scenario, model = _prepare(design_or_description, scenario, options, model)
        self._options = options
        self._scenario = scenario
        self._model = model
        self._psi = options.controller_weight or model.description.controller_weight
        self._core = _core.Solver(model.core, core_scenario(scenario),
                                  limits_of(model.description, options),
                                  _core_options(options, self._psi))  # fmt: skip
        self._last: Trajectory | None = None

    @property
    def scenario(self):
        return self._scenario

    @property
    def model(self) -> Model:
        return self._model

    @property
    def options(self) -> SolveOptions:
        return self._options

    @property
    def last(self) -> Trajectory | None:
        """The last solve's result, None before the first solve and after `reset()`."""
        return self._last

    def set_initial_state(self, initial) -> None:
        """A new initial state (a morphdrone.scenarios.InitialState), validated as in `solve`."""
        scenario = dataclasses.replace(self._scenario, initial=initial)
        self._core.set_initial_state(core_scenario(scenario).initial)
        self._scenario = scenario

    def set_scenario(self, scenario) -> None:
        """A scenario (or built-in name) of the same `structure_key`; ValueError naming the first
        difference otherwise (build a new Solver for it)."""
        from .scenarios import load_scenario

        if isinstance(scenario, str):
            scenario = load_scenario(scenario)
        self._core.set_scenario(core_scenario(scenario))
        self._scenario = scenario

    def set_design(self, design_or_description) -> None:
        """Another design of the same model variant: its parameters are packed again and its
        limits replace the old ones. ValueError for another variant (another parameter layout
        and generated model: build a new Solver) or, when the options leave the controller
        weight to the design, another controller weight."""
        desc = as_description(design_or_description)
        variant = variant_of(desc)
        if variant.key != self._model.variant.key:
            raise ValueError(
                f"Solver.set_design: {desc.name!r} is variant {variant.key!r}, this Solver was "
                f"built for variant {self._model.variant.key!r} (another parameter layout and "
                "generated model): build a new Solver for it"
            )
        psi = self._options.controller_weight or desc.controller_weight
        if psi != self._psi:
            raise ValueError(
                f"Solver.set_design: {desc.name!r} has controller weight {psi}, this Solver "
                f"solves with {self._psi}: build a new Solver, or set "
                "SolveOptions.controller_weight to fly both designs with one weight"
            )
        model = Model(desc, self._model.environment)
        self._core.set_limits(limits_of(desc, self._options))
        self._core.set_parameters(model.core.parameters)
        self._model = model

    def solve(self, warm_start: WarmStart = "previous") -> Trajectory:
        """One solve (never raises for a solver failure: the result says so)."""
        from . import _core

        if isinstance(warm_start, Trajectory):
            result = self._core.solve(warm_start._to_core())
        elif warm_start in ("previous", "guess"):
            result = self._core.solve(getattr(_core.Solver.Start, warm_start))
        else:
            raise ValueError(
                f"Solver.solve: warm_start {warm_start!r}: must be 'previous', 'guess' or a "
                "Trajectory"
            )
        self._last = Trajectory._from_core(result, _meta(self._model, self._scenario, self._psi))
        return self._last

    def reset(self) -> None:
        """Forget the last solution: the next solve("previous") starts from the guess."""
        self._core.reset()
        self._last = None
