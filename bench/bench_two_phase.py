"""Benchmark: the paper's exact cost reached in two phases. The slalom is solved first with the
small joint-acceleration cost (SolveOptions.joint_acceleration_weight, which stops the joint
accelerations riding their bounds and cuts the iterations of three-joint designs), then with the
paper's cost warm-started from that solution (primal and dual). Printed beside a cold solve of
the paper's cost: iterations, median solve time of each phase and of both, objective and energy.

    python bench/bench_two_phase.py [--repeats 5] [--weight 0.01] [--designs opt4 opt3 ...]
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np
from bench_slalom import designs


def at_bounds(trajectory, limits) -> float:
    """Share of (joint, knot) pairs whose acceleration is within 1 % of its bound."""
    a = np.abs(np.asarray(trajectory.joint_accelerations))
    return float((a >= 0.99 * np.asarray(limits.joint_acceleration)[:, None]).mean())


def main() -> None:
    from morphdrone.model import Model
    from morphdrone.solver import SolveOptions, limits_of, solve

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--weight", type=float, default=0.01)
    default_designs = ["opt1", "opt2", "opt4", "opt3", "dihedral_sweep_twist"]
    parser.add_argument("--designs", nargs="*", default=default_designs)
    parser.add_argument("--scenario", default="slalom:v=10,pitch=0")
    args = parser.parse_args()
    print(f"scenario {args.scenario}, weight {args.weight}, {args.repeats} runs each, medians")
    print("design | cold: iterations, wall [s], objective, energy [J] | phase 1: iterations, "
          "wall [s] | phase 2: iterations, wall [s], status | both [s] | phase 2 objective, "
          "energy [J] | at the s_ddot bounds: cold, phase 1, phase 2")  # fmt: skip
    print("---|" * 7)
    for name, design in designs(args.designs):
        limits = limits_of(Model(design).description, SolveOptions())
        cold, first, second = [], [], []
        for _ in range(args.repeats):
            cold.append(solve(design, args.scenario, SolveOptions()))
            a = solve(design, args.scenario, SolveOptions(joint_acceleration_weight=args.weight))
            first.append(a)
            second.append(solve(design, args.scenario, SolveOptions(), warm_start=a))
        c, a, b = cold[-1], first[-1], second[-1]
        wall_cold = statistics.median(t.solve_time for t in cold)
        wall_a = statistics.median(t.solve_time for t in first)
        wall_b = statistics.median(t.solve_time for t in second)
        pairs = zip(first, second, strict=True)
        both = statistics.median(x.solve_time + y.solve_time for x, y in pairs)
        print(f"{name} | {c.iterations}, {wall_cold:.3f}, {c.objective:.3f}, {c.energy:.2f} | "
              f"{a.iterations}, {wall_a:.3f} | {b.iterations}, {wall_b:.3f}, {b.status_text} | "
              f"{both:.3f} | {b.objective:.3f}, {b.energy:.2f} | "
              f"{at_bounds(c, limits):.2f}, {at_bounds(a, limits):.2f}, "
              f"{at_bounds(b, limits):.2f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
