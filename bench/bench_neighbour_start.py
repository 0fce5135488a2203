"""Does a start whose dynamics hold save iterations? The paper's slalom (pitch 0, 10 m/s) solved
cold, and from the converged trajectory of a neighbouring mission of the same design (the slalom
at pitch +5 deg, and at 12 m/s), given as a primal start (multipliers removed) and as a
primal-dual one. Prints the iterations, success and energy of each.

    PYTHONPATH=python python bench/bench_neighbour_start.py [--designs opt2 opt4 ...] \
        [--options '{"solve.joint_acceleration_weight": 0.01}']
"""

from __future__ import annotations

import argparse
import copy

import numpy as np
from bench_slalom import designs
from run_folder import option_set

TARGET = "slalom:v=10,pitch=0"
NEIGHBOURS = ("slalom:v=10,pitch=5", "slalom:v=12,pitch=0")


def main() -> None:
    from morphdrone.solver import SolveOptions, solve

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--designs", nargs="*",
                    default=["opt2", "opt4", "sweep_twist", "dihedral_sweep_twist"])  # fmt: skip
    ap.add_argument("--options", default='{"solve.joint_acceleration_weight": 0.01}',
                    help="JSON: solve.NAME sets a SolveOptions field, others Ipopt")  # fmt: skip
    args = ap.parse_args()
    fields, ipopt = option_set(args.options)
    options = SolveOptions(**fields, ipopt=ipopt)
    head = ["design", "cold"] + [f"from {n.split(':')[1]}: {k}" for n in NEIGHBOURS
                                 for k in ("primal", "primal-dual")]  # fmt: skip
    print(" | ".join(head))
    print("|".join(["---"] * len(head)))
    for name, design in designs(args.designs):
        cold = solve(design, TARGET, options)
        cells = [name, f"{cold.iterations} ({cold.energy:.1f} J)"]
        for neighbour in NEIGHBOURS:
            source = solve(design, neighbour, options)
            if not source.success:  # no converged trajectory to start from
                cells += [f"- ({source.status_text} there)"] * 2
                continue
            primal = copy.copy(source)
            primal.constraint_multipliers = np.zeros(0)  # sizes that do not fit: primal only
            primal.bound_multipliers_lower = primal.bound_multipliers_upper = np.zeros(0)
            for start in (primal, source):
                t = solve(design, TARGET, options, warm_start=start)
                ok = "" if t.success else f", {t.status_text}"
                cells.append(f"{t.iterations} ({t.energy:.1f} J{ok})")
        print(" | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
