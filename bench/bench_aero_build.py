"""Benchmark of `morphdrone aero build` for all bodies (the fuselage and the 9 wings, on the
build's own grids of angles and Reynolds numbers).

    PYTHONPATH=python python bench/bench_aero_build.py [--repeat 3]

After one warm-up build (imports, NeuralFoil's weights, airfoil coordinates), prints the median
over --repeat builds [3] of the whole build's wall time and of each phase (VLM quadratic forms,
grid evaluation with NeuralFoil, CSV writing), into a temporary folder."""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

import numpy as np  # noqa: E402
from morphdrone.aero import build  # noqa: E402
from morphdrone.aero.database import write_database  # noqa: E402


def one_build(out: Path) -> dict[str, float]:
    t = {"vlm": 0.0, "grid": 0.0, "csv": 0.0}
    rows = 0
    start = time.perf_counter()
    for geo in build.body_list():
        grid = build.FUSELAGE_GRID if geo.body == "fuselage" else build.WING_GRID
        t0 = time.perf_counter()
        Q = build.vlm_quadratic_forms(geo)
        t1 = time.perf_counter()
        A, B, R = np.meshgrid(grid.alpha_deg, grid.beta_deg, grid.reynolds, indexing="ij")
        df = build.coefficients(geo, Q, A.ravel(), B.ravel(), R.ravel())
        t2 = time.perf_counter()
        write_database(df, out / build.database_name(geo))
        t3 = time.perf_counter()
        t["vlm"] += t1 - t0
        t["grid"] += t2 - t1
        t["csv"] += t3 - t2
        rows += len(df)
    t["total"] = time.perf_counter() - start
    t["rows"] = rows
    return t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed builds (default: 3)")
    args = ap.parse_args()
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        one_build(Path(tmp))  # warm-up: imports, NeuralFoil weights, airfoil coordinates
        for _ in range(args.repeat):
            runs.append(one_build(Path(tmp)))
    med = {k: statistics.median(r[k] for r in runs) for k in ("vlm", "grid", "csv", "total")}
    print(f"aero build, all 10 bodies, {int(runs[0]['rows'])} rows, median of {args.repeat}:")
    for k, label in (
        ("vlm", "VLM quadratic forms"),
        ("grid", "grid + NeuralFoil"),
        ("csv", "CSV writing"),
        ("total", "total"),
    ):
        print(f"  {label:<22} {med[k]:7.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
