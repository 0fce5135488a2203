"""Benchmark: one evaluation of the optimiser's per-knot function, its sparse Jacobian and its
Lagrangian Hessian, for each joint count and the fixed wing (bix3): medians of 21 runs of 100
calls, timed in C++, at a fixed random point of a fixed design; the last column is the sum of the
three times 91 (the knots of the paper's slalom). No options.

    python bench/bench_knot.py
"""

from __future__ import annotations

import argparse

import numpy as np
from morphdrone import _core
from morphdrone.design import Design, JointSpec, WingGeometry
from morphdrone.model import Model
from morphdrone.model.knot import knot_variable_sizes, output_sizes, previous_variable_sizes

CHAINS = {0: (), 1: ("twist",), 2: ("sweep", "twist"), 3: ("dihedral", "sweep", "twist")}


def point(nj: int, rng):
    parts = {n: rng.normal(scale=0.1, size=s) for n, s in knot_variable_sizes(nj)}
    parts["v"] = np.array([10.0, 0.2, -0.1])
    parts["q"] = np.array([1.0, 0.0, 0.02, 0.0]) / np.linalg.norm([1.0, 0.0, 0.02, 0.0])
    parts["air_velocity"] = np.tile([11.0, 0.2, 0.5], 3)
    parts["u"] = np.array([1.5])
    x = np.concatenate([parts[n] for n, _ in knot_variable_sizes(nj)])
    xp = np.concatenate([parts[n] for n, _ in previous_variable_sizes(nj)])
    return x, xp


def knot_timings(n: int, rng) -> dict:
    """Seconds per call of the n-joint knot function, its Jacobian and its Hessian, at a random
    point of a fixed design."""
    design = Design(
        wing=WingGeometry(chord=0.2, aspect_ratio=4.5, x=-0.3),
        joints=tuple(JointSpec(k, "XC330-M181-T") for k in CHAINS[n]),
        propulsion_unit="T-LF40 2450kv T-5150R propeller",
    )
    model = Model(design)
    x, xp = point(2 * n, rng)
    lam = rng.normal(size=sum(s for _, s in output_sizes(2 * n)))
    return _core.benchmark_knot(n, x, xp, 0.05, model.parameters, lam)


def hessian_gauge(rng=None) -> float:
    """Median time [us] of the three-joint knot Hessian: a fixed workload that tells how fast
    this machine runs at the moment (its speed drifts by up to 2x from one hour to the next)."""
    return knot_timings(3, rng or np.random.default_rng(0))["hessian"] * 1e6


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    rng = np.random.default_rng(0)
    print("joints/wing | value [us] | Jacobian [us] | Hessian [us] | sum x 91 knots [ms]")
    for n in CHAINS:
        t = knot_timings(n, rng)
        total = (t["value"] + t["jacobian"] + t["hessian"]) * 91 * 1e3
        print(f"{n:11d} | {t['value'] * 1e6:10.2f} | {t['jacobian'] * 1e6:13.2f} | "
              f"{t['hessian'] * 1e6:12.2f} | {total:.2f}")  # fmt: skip
    from morphdrone.design import load_builtin

    model = Model(load_builtin("bix3"))  # three control joints
    x, xp = point(3, rng)
    lam = rng.normal(size=sum(s for _, s in output_sizes(3)))
    t = _core.benchmark_knot("fw", x, xp, 0.05, model.parameters, lam)
    total = (t["value"] + t["jacobian"] + t["hessian"]) * 91 * 1e3
    print(f"{'fixed wing':>11} | {t['value'] * 1e6:10.2f} | {t['jacobian'] * 1e6:13.2f} | "
          f"{t['hessian'] * 1e6:12.2f} | {total:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
