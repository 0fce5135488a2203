"""Two designs mission by mission: how much less energy and time one needs than the other on the
validation missions both solved (the paper's comparison of co-designed drones with bix3).

    python -m morphdrone.reports.paired RUN_A RUN_B     # run folders (or stores) of `validate`

Each run must hold one design; missions are matched by scenario name. Prints, for A against B,
the median and quartiles of E_A / E_B - 1 and t_A / t_B - 1 and how often A needs less.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..store import ResultStore


@dataclass(frozen=True)
class PairedComparison:
    design_a: str
    design_b: str
    missions: int  # solved by both
    only_a: int  # solved by A only
    only_b: int
    energy_ratio: np.ndarray  # E_A / E_B - 1 per common mission
    time_ratio: np.ndarray

    def text(self) -> str:
        def q(v: np.ndarray) -> str:
            p25, p50, p75 = np.percentile(v, [25, 50, 75]) * 100
            return f"median {p50:+.1f}% (quartiles {p25:+.1f}% .. {p75:+.1f}%)"

        return (
            f"{self.design_a} against {self.design_b} on the {self.missions} missions both solved "
            f"({self.only_a} solved by {self.design_a} only, {self.only_b} by "
            f"{self.design_b} only):\n"
            f"  energy {q(self.energy_ratio)}; less in "
            f"{np.mean(self.energy_ratio < 0) * 100:.0f}% of the missions\n"
            f"  time   {q(self.time_ratio)}; less in {np.mean(self.time_ratio < 0) * 100:.0f}%"
        )


def _solved(store: ResultStore) -> tuple[str, dict[str, tuple[float, float]]]:
    """The run's design name and (energy, mission time) of each mission it solved."""
    rows = store.results()
    designs = {r["design_id"] for r in rows}
    if len(designs) != 1:
        raise ValueError(f"{store.path}: holds {len(designs)} designs; a paired comparison "
                         "needs one design per run")  # fmt: skip
    (design_id,) = designs
    names = [r.get("extra", {}).get("design_name") for r in rows]
    name = next((n for n in names if n), design_id)
    solved = {r["scenario_name"]: (r["energy"], r["mission_time"]) for r in rows if r["success"]}
    return name, solved


def compare(store_a: ResultStore, store_b: ResultStore) -> PairedComparison:
    name_a, a = _solved(store_a)
    name_b, b = _solved(store_b)
    common = sorted(set(a) & set(b))
    if not common:
        raise ValueError("no mission was solved by both designs")
    e = np.array([a[k][0] / b[k][0] - 1.0 for k in common])
    t = np.array([a[k][1] / b[k][1] - 1.0 for k in common])
    return PairedComparison(name_a, name_b, len(common), len(set(a) - set(b)),
                            len(set(b) - set(a)), e, t)  # fmt: skip


def _store(path: str) -> ResultStore:
    from ..validate import STORE_NAME

    p = Path(path)
    if p.is_dir():
        p = p / STORE_NAME
    if not p.is_file():
        raise ValueError(f"{path}: no result store (a folder written by morphdrone validate)")
    return ResultStore(p)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a", help="validate run folder (or its results.sqlite) of design A")
    ap.add_argument("run_b", help="the same for design B, the baseline")
    args = ap.parse_args(argv)
    try:
        print(compare(_store(args.run_a), _store(args.run_b)).text())
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
