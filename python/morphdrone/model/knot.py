"""Everything one knot of the trajectory optimisation needs, as one CasADi function.

The optimiser (C++) calls, per knot k, ``knot(x_k, x_{k-1}, dt_k, params) -> y_k`` together with
its sparse Jacobian and the Hessian of ``lambda . y_k``; all constraints and the running cost are
entries of y_k or simple functions of them, so one generated function shares every common
subexpression.
The layouts below are mirrored in cpp/include/morphdrone/layout.hpp (a test checks the sizes).

Knot variables x_k: s, s_dot, s_ddot, tau, tau_dot (n_joints each), p, v, v_dot (3 each, world),
q (4, w x y z, base to world), omega, omega_dot (3 each, world), u, u_dot (thrust), and the lifted
air velocity of each aerodynamic frame (3 x 3, FRD). Lifting it makes the expensive coefficient
functions depend on three variables each, which keeps the Hessian of a knot small. The coefficients
themselves are not lifted: 18 more variables and rows per knot made each Ipopt iteration (the sparse
factorisation) about a third slower for no fewer iterations (docs/optimiser.md).
Previous knot x_{k-1}: s, s_dot, tau, u, p, v, q, omega (the integrated states).
"""

from __future__ import annotations

import casadi as ca

from .symbolic import TreeModel, quat_exp, quat_multiply, quat_to_rotation

SX = ca.SX


def knot_variable_sizes(nj: int) -> list[tuple[str, int]]:
    return [
        ("s", nj), ("s_dot", nj), ("s_ddot", nj), ("tau", nj), ("tau_dot", nj),
        ("p", 3), ("v", 3), ("v_dot", 3), ("q", 4), ("omega", 3), ("omega_dot", 3),
        ("u", 1), ("u_dot", 1), ("air_velocity", 9),
    ]  # fmt: skip


def previous_variable_sizes(nj: int) -> list[tuple[str, int]]:
    return [("s", nj), ("s_dot", nj), ("tau", nj), ("u", 1), ("p", 3), ("v", 3), ("q", 4),
            ("omega", 3)]  # fmt: skip


def output_sizes(nj: int) -> list[tuple[str, int]]:
    return [
        ("dynamics", 6 + nj),
        ("air_velocity", 9),  # lifted air velocity minus its kinematic value
        ("aero_coefficients", 18),  # the six coefficients of each body (values, not constraints)
        ("int_s", nj), ("int_s_dot", nj), ("int_tau", nj), ("int_u", 1),
        ("int_p", 3), ("int_v", 3), ("int_omega", 3), ("int_q", 4),
        ("aero_angles", 6),  # (alpha, beta) of fuselage, right wing, left wing [rad]
        ("norms", 3),  # |v|^2, |omega|^2, |omega_dot|^2
        ("collision_points", 18),  # world positions, 6 points
        ("checkpoint_quantities", 15),  # p, v, R^T v, roll pitch yaw (ZYX) [rad], omega
        ("power", 1),  # total electrical power [W]
        ("energy", 1),  # dt * power [J]
    ]  # fmt: skip


def split(vector, sizes):
    out, k = {}, 0
    for name, n in sizes:
        out[name] = vector[k : k + n]
        k += n
    return out


def knot_function(model: TreeModel) -> ca.Function:
    nj = model.nj
    nx = sum(n for _, n in knot_variable_sizes(nj))
    nxp = sum(n for _, n in previous_variable_sizes(nj))
    x = SX.sym("x", nx)
    xp = SX.sym("x_prev", nxp)
    dt = SX.sym("dt")
    X = split(x, knot_variable_sizes(nj))
    Xp = split(xp, previous_variable_sizes(nj))
    q = X["q"]
    R = quat_to_rotation(q)
    g = model.P("gravity")
    # mixed (world) velocities of the optimiser -> base coordinates for the Newton-Euler pass
    v_b = R.T @ X["v"]
    w_b = R.T @ X["omega"]
    a_b = R.T @ (X["v_dot"] + ca.vertcat(0, 0, g))  # classical acceleration minus gravity
    alpha_b = R.T @ X["omega_dot"]
    s, s_dot = X["s"], X["s_dot"]

    Rs, ps = model.forward_kinematics(R, X["p"], s)
    vs, ws, _ = model.link_velocities(s, v_b, w_b, s_dot)
    va_kin = model.aero_relative_velocities(Rs, vs, ws)
    va = [X["air_velocity"][3 * b : 3 * b + 3] for b in range(3)]
    coef = [model.aero_coefficients(b, va[b], s) for b in range(3)]
    external: dict = {}
    for b in range(3):
        model.add_external(external, model.aero_links[b], model.aero_wrench(b, va[b], coef[b]))
    model.add_external(external, 0, model.propeller_wrench(X["u"]))
    tau_id = model.rnea(s, v_b, w_b, s_dot, a_b, alpha_b, X["s_ddot"], external)
    motor = ca.vertcat(SX.zeros(6), X["tau"] - model.friction(s_dot)) if nj else SX.zeros(6)
    dynamics = tau_id - motor

    q_next = quat_multiply(quat_exp(X["omega"] * dt), Xp["q"])
    power = model.propeller_power(X["u"][0])
    for pj in model.joint_power(s_dot, X["tau"]):
        power = power + pj
    roll = ca.atan2(R[2, 1], R[2, 2])
    pitch = ca.asin(ca.fmin(ca.fmax(-R[2, 0], -1), 1))
    yaw = ca.atan2(R[1, 0], R[0, 0])
    angles = [model.aero_angles(va[b]) for b in range(3)]
    y = ca.vertcat(
        dynamics,
        *[va[b] - va_kin[b] for b in range(3)],
        *coef,
        s - Xp["s"] - dt * s_dot,
        s_dot - Xp["s_dot"] - dt * X["s_ddot"],
        X["tau"] - Xp["tau"] - dt * X["tau_dot"],
        X["u"] - Xp["u"] - dt * X["u_dot"],
        X["p"] - Xp["p"] - dt * X["v"],
        X["v"] - Xp["v"] - dt * X["v_dot"],
        X["omega"] - Xp["omega"] - dt * X["omega_dot"],
        q - q_next,
        *[a for pair in angles for a in pair],
        ca.dot(X["v"], X["v"]),
        ca.dot(X["omega"], X["omega"]),
        ca.dot(X["omega_dot"], X["omega_dot"]),
        *model.collision_points(Rs, ps),
        X["p"],
        X["v"],
        v_b,
        roll,
        pitch,
        yaw,
        X["omega"],
        power,
        dt * power,
    )
    ny = sum(n for _, n in output_sizes(nj))
    assert y.shape[0] == ny, (y.shape, ny)
    return ca.Function(
        f"md_knot_{model.key}",
        [x, xp, dt, model.params],
        [y],
        ["x", "x_prev", "dt", "params"],
        ["y"],
    )


def knot_derivatives(model: TreeModel) -> tuple[ca.Function, ca.Function, ca.Function]:
    """The knot function, its Jacobian wrt z = [x, x_prev, dt] (sparse), and the lower triangle of
    the Hessian of lambda . y wrt z.

    Outputs that are values for the result, not constraints (the aerodynamic coefficients), are
    left out of the Lagrangian, so their multipliers are ignored."""
    f = knot_function(model)
    x, xp, dt, params = (f.sx_in(i) for i in range(4))
    y = f(x, xp, dt, params)
    z = ca.vertcat(x, xp, dt)
    lam = SX.sym("lambda", y.shape[0])
    nj = model.nj
    offsets, k = {}, 0
    for name, n in output_sizes(nj):
        offsets[name] = (k, n)
        k += n
    c0, cn = offsets["aero_coefficients"]
    mask = [1.0] * y.shape[0]
    for i in range(c0, c0 + cn):
        mask[i] = 0.0
    lagrangian = ca.dot(lam * ca.DM(mask), y)
    jac = ca.jacobian(y, z)
    # the Jacobian of the gradient, not ca.hessian: the same entries in 12-22 % fewer
    # instructions (three joints per wing: 82526 against 106402)
    hess = ca.tril(ca.jacobian(ca.gradient(lagrangian, z), z))
    name = f.name()
    f_jac = ca.Function(name + "_jac", [x, xp, dt, params], [jac], ["x", "x_prev", "dt", "params"],
                        ["jac"])  # fmt: skip
    f_hess = ca.Function(name + "_hess", [x, xp, dt, params, lam], [hess],
                         ["x", "x_prev", "dt", "params", "lambda"], ["hess"])  # fmt: skip
    return f, f_jac, f_hess
