"""Pareto front utilities and the outputs of a run (CSV, design YAML, URDF, plots, the pick).

Outputs in the run folder:
    front.csv                  the final front, sorted by energy (objectives + decoded genes)
    evaluated.csv              every design evaluated, with its objectives and generation
    front/<design_id>.yaml     each front design; front/<design_id>.urdf its URDF
    plots/fronts.png           the front of every generation (like the paper's Fig. 4)
    plots/hypervolume.png      hypervolume per generation (reference point in summary.json)
    plots/front_parameters.png design parameters along the final front
    picked.yaml                the design chosen by --pick (knee, min-energy or min-time)
    summary.json               what stdout shows
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

PICKS = ("knee", "min-energy", "min-time")


def nondominated(points: Sequence[Sequence[float]]) -> list[int]:
    """Indices of the points no other point dominates (minimisation), in input order."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    keep = []
    for i in range(len(p)):
        dominated = np.any(np.all(p <= p[i], axis=1) & np.any(p < p[i], axis=1))
        if not dominated:
            keep.append(i)
    return keep


def hypervolume(points: Sequence[Sequence[float]], reference: Sequence[float]) -> float:
    """Area dominated by the points and bounded by the reference point (2 objectives, minimised).
    Points not strictly better than the reference in both objectives add nothing."""
    ref = np.asarray(reference, dtype=float)
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    p = p[np.all(p < ref, axis=1)]
    if not len(p):
        return 0.0
    p = p[np.argsort(p[:, 0], kind="stable")]
    area, best_t = 0.0, float(ref[1])
    for e, t in p:  # by increasing energy: each faster point adds the strip below the last one
        if t < best_t:
            area += (ref[0] - e) * (best_t - t)
            best_t = float(t)
    return float(area)


def knee_index(points: Sequence[Sequence[float]]) -> int:
    """The knee of a front: on objectives scaled to [0, 1] over the front, the point farthest
    from the line through the two extremes (the closest to the ideal point when that is
    degenerate, i.e. one or two points or a flat front)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    lo, span = p.min(axis=0), np.ptp(p, axis=0)
    q = (p - lo) / np.where(span > 0, span, 1.0)
    a, b = q[np.argmin(q[:, 0])], q[np.argmin(q[:, 1])]
    d = b - a
    n = float(np.hypot(*d))
    if len(p) <= 2 or n == 0:
        return int(np.argmin(np.hypot(q[:, 0], q[:, 1])))
    dist = np.abs(d[0] * (q[:, 1] - a[1]) - d[1] * (q[:, 0] - a[0])) / n
    return int(np.argmax(dist))


def pick_index(points: Sequence[Sequence[float]], how: str) -> int:
    if how not in PICKS:
        raise ValueError(f"pick {how!r} is not one of {', '.join(PICKS)}")
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if how == "knee":
        return knee_index(p)
    col = 0 if how == "min-energy" else 1
    return int(np.lexsort((p[:, 1 - col], p[:, col]))[0])


def reference_point(history: Sequence[Any], config: Any) -> tuple[float, float] | None:
    """The configured reference, else 1.1 x the worst feasible front value over all generations
    (one reference for every generation, so the curve is comparable)."""
    if config.hypervolume_reference is not None:
        return tuple(config.hypervolume_reference)
    pts = [p[:2] for rec in history for p in rec.front if _feasible(p, config)]
    if not pts:
        return None
    a = np.asarray(pts, dtype=float)
    return (float(a[:, 0].max() * 1.1), float(a[:, 1].max() * 1.1))


def _feasible(p: Sequence[float], config: Any) -> bool:
    # a mean containing one failed scenario is at least failure_value / n_scenarios
    limit = config.failure_value / max(1, len(config.scenarios))
    return p[0] < limit and p[1] < limit


def export(result: Any, store: Any, pick: str | None = None) -> dict[str, Any]:
    """Write the outputs of a finished run; returns the summary (also in summary.json)."""
    out: Path = result.out_dir
    cfg = result.config
    space = cfg.design_space
    front = result.front
    ref = reference_point(result.history, cfg)
    hv = [
        hypervolume([p[:2] for p in rec.front if _feasible(p, cfg)], ref) if ref else 0.0
        for rec in result.history
    ]

    fdir = out / "front"
    fdir.mkdir(parents=True, exist_ok=True)
    for old in fdir.glob("*"):  # a resumed run rewrites the front from scratch
        old.unlink()
    rows = []
    for rank, ind in enumerate(sorted(front, key=lambda i: i.fitness.values)):
        design = space.decode(ind, ind.offgrid)
        yaml_path = fdir / f"{ind.design_id}.yaml"
        design.to_yaml(yaml_path)
        design.to_urdf(fdir / f"{ind.design_id}.urdf")
        e, t = ind.fitness.values
        rows.append(
            {
                "rank": rank,
                "design_id": ind.design_id,
                "energy": e,
                "mission_time": t,
                "failed_scenarios": ind.n_failed,
                **space.describe(ind, ind.offgrid),
                "refined_from": ind.refined_from,
                "off_grid": " ".join(f"{k}={v:.6g}" for k, v in sorted(ind.offgrid.items())),
                "chromosome": " ".join(map(str, ind)),
                "yaml": str(yaml_path),
            }
        )
    _write_csv(out / "front.csv", rows)
    _write_evaluated(out / "evaluated.csv", result.history)

    picked = None
    feasible = [r for r in rows if _feasible((r["energy"], r["mission_time"]), cfg)]
    if pick is not None:
        if feasible:
            k = pick_index([(r["energy"], r["mission_time"]) for r in feasible], pick)
            picked = dict(feasible[k])
            text = Path(picked["yaml"]).read_text()
            (out / "picked.yaml").write_text(f"# picked from the front by {pick}\n{text}")
            picked["picked_yaml"] = str(out / "picked.yaml")
            picked["pick"] = pick
        else:
            picked = {"pick": pick, "error": "no front design succeeded in every scenario"}

    plots = plot_run(result, hv, ref)
    n_results = store.count()
    summary = {
        "out": str(out),
        "name": cfg.name,
        "seed": cfg.seed,
        "population": cfg.population,
        "generations": cfg.generations,
        "scenarios": list(cfg.scenarios),
        "evaluated_designs": len({p[2] for rec in result.history for p in rec.evaluated}),
        "solves": sum(rec.solved for rec in result.history),
        "failed_solves": sum(rec.failed for rec in result.history),
        "skipped_by_screening": sum(getattr(rec, "skipped", 0) for rec in result.history),
        "failed_by_precheck": sum(getattr(rec, "prechecked", 0) for rec in result.history),
        "looked_up": sum(rec.looked_up for rec in result.history),
        "repeats": sum(rec.repeats for rec in result.history),
        "refinements": [o for rec in result.history for o in rec.refined],
        "refine_time": sum(rec.refine_time for rec in result.history),
        "front_refined": sum(bool(r["refined_from"]) for r in rows),
        "front_off_grid": sum(bool(r["off_grid"]) for r in rows),
        "stored_results": n_results,
        "resumed_from_generation": result.resumed_from,
        "wall_time": result.wall_time,
        "hypervolume_reference": ref,
        "hypervolume": hv,
        "front": [
            {
                k: r[k]
                for k in (
                    "design_id",
                    "energy",
                    "mission_time",
                    "failed_scenarios",
                    "joints",
                    "aspect_ratio",
                    "chord",
                    "max_thrust",
                    "controller_weight",
                    "mass",
                )
            }
            for r in rows
        ],
        "front_feasible": len(feasible),
        "picked": picked,
        "files": {"front_csv": str(out / "front.csv"), "front_dir": str(fdir), **plots},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_json))
    return summary


def _json(x: Any) -> Any:
    if hasattr(x, "tolist"):
        return x.tolist()
    return str(x)


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    cols = list(rows[0]) if rows else ["rank", "design_id", "energy", "mission_time"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)


def _write_evaluated(path: Path, history: Sequence[Any]) -> None:
    first: dict[str, dict[str, Any]] = {}
    for rec in history:
        for e, t, did, failed in rec.evaluated:
            first.setdefault(
                did,
                {
                    "design_id": did,
                    "first_generation": rec.generation,
                    "energy": e,
                    "mission_time": t,
                    "failed_scenarios": failed,
                },
            )
    _write_csv(path, list(first.values()))


def plot_run(result: Any, hv: list[float], ref: Any) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = result.config
    pdir = result.out_dir / "plots"
    pdir.mkdir(parents=True, exist_ok=True)
    files = {}

    fig, ax = plt.subplots(figsize=(7, 5))
    cmap = plt.get_cmap("viridis")
    n = max(1, len(result.history) - 1)
    for rec in result.history:
        pts = sorted(p[:2] for p in rec.front if _feasible(p, cfg))
        if pts:
            a = np.asarray(pts)
            last = rec is result.history[-1]
            ax.plot(
                a[:, 0],
                a[:, 1],
                "o-" if last else ".-",
                color=cmap(rec.generation / n),
                lw=2 if last else 0.8,
                ms=5 if last else 3,
                alpha=1 if last else 0.6,
            )
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, n))
    fig.colorbar(sm, ax=ax, label="generation")
    ax.set_xlabel("mean energy [J]")
    ax.set_ylabel("mean mission time [s]")
    ax.set_title(f"{cfg.name}: Pareto front per generation (feasible designs)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files["plot_fronts"] = str(pdir / "fronts.png")
    fig.savefig(files["plot_fronts"], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([r.generation for r in result.history], hv, "o-")
    ax.set_xlabel("generation")
    ax.set_ylabel("hypervolume [J s]")
    ref_txt = "none (no feasible design)" if ref is None else f"({ref[0]:.4g} J, {ref[1]:.4g} s)"
    ax.set_title(f"hypervolume, reference {ref_txt}", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files["plot_hypervolume"] = str(pdir / "hypervolume.png")
    fig.savefig(files["plot_hypervolume"], dpi=120)
    plt.close(fig)

    front = sorted(result.front, key=lambda i: i.fitness.values)
    front = [i for i in front if _feasible(i.fitness.values, cfg)]
    params = [
        "chord",
        "aspect_ratio",
        "x",
        "z",
        "roll",
        "pitch",
        "yaw",
        "n_joints",
        "max_thrust",
        "controller_weight",
        "mass",
    ]
    fig, axes = plt.subplots(3, 4, figsize=(12, 8), sharex=True)
    if front:
        desc = [cfg.design_space.describe(i) for i in front]
        energy = [i.fitness.values[0] for i in front]
        for ax, name in zip(axes.flat, params, strict=False):
            ax.plot(energy, [d[name] for d in desc], "o-")
            ax.set_title(name, fontsize=9)
            ax.grid(alpha=0.3)
        ax = axes.flat[len(params)]
        ax.plot(energy, [i.fitness.values[1] for i in front], "o-", color="C3")
        ax.set_title("mission time [s]", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("mean energy [J]")
    fig.suptitle("design parameters along the final front (sorted by energy)")
    fig.tight_layout()
    files["plot_front_parameters"] = str(pdir / "front_parameters.png")
    fig.savefig(files["plot_front_parameters"], dpi=110)
    plt.close(fig)
    return files
