"""Static figures (matplotlib, PNG) of one mission and of a validation sweep.

Mission figures (paper Fig. 5 and 6 and the limits the optimiser had to respect):

    paths = write_mission_plots(trajectory, scenario, design, "results/fly")

Validation figure (paper Fig. 9): `plot_validation_boxes(groups, path)` with energy/d and time/d
per design.

Every function takes the trajectory's own arrays (columns are knots 0..N) and draws limits from the
design's ModelDescription, so a figure shows what the solver was actually bound by.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: figures go to files, never to a window

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from ..model.variants import as_description, variant_of  # noqa: E402

# Colours of the paper's figures: red obstacles, green checkpoints, blue start.
OBSTACLE_COLOR = "#d62728"
CHECKPOINT_COLOR = "#2ca02c"
START_COLOR = "#1f77b4"
BODY_NAMES = ("fuselage", "right wing", "left wing")
BODY_COLORS = ("#7f7f7f", "#1f77b4", "#ff7f0e")

MISSION_PLOTS = ("top_view", "speed", "joint_angles", "joint_torques", "thrust", "aero_angles")


def _description(design: Any) -> Any:
    """The model description of a design or a description (or None)."""
    return None if design is None else as_description(design)


def _checkpoint_times(traj: Any, scenario: Any) -> list[float]:
    time = np.asarray(traj.time)
    return [float(time[c.knot]) for c in scenario.checkpoints if c.knot < time.size]


def _mark_checkpoints(ax: Axes, traj: Any, scenario: Any) -> None:
    for t in _checkpoint_times(traj, scenario):
        ax.axvline(t, color=CHECKPOINT_COLOR, lw=0.8, ls=":", zorder=0)


def _limit_lines(ax: Axes, lo: float | None, hi: float | None, color: str = "k") -> None:
    for v in (lo, hi):
        if v is not None and np.isfinite(v):
            ax.axhline(v, color=color, lw=0.9, ls="--", alpha=0.7)


# -- top view (Fig. 5) ---------------------------------------------------------------------------


def wing_outlines(model: Any, traj: Any, knots: Sequence[int]) -> list[dict[str, np.ndarray]]:
    """World-frame outlines of the drone at `knots`: per knot a dict with `fuselage` (2x3: nose,
    tail) and `right`/`left` (4x3 quads: tip leading edge, tip trailing edge, root trailing edge,
    root leading edge).

    The kinematics give the tips (collision points 2-5) and the aero frames; the root is the tip
    moved back along the wing link's spanwise axis to the link origin (the joint, or the base for a
    rigid wing), which is where the wing meets the fuselage.
    """
    desc = model.description
    fixed_wing = not variant_of(desc).morphing_wings
    out = []
    for k in knots:
        q = np.concatenate([traj.position[:, k], traj.quaternion[:, k], traj.joint_positions[:, k]])
        kin = model.kinematics(q)
        cps = np.asarray(kin.collision_points)  # 3 x 6
        rots = np.asarray(kin.frame_rotations)
        drone = {"fuselage": cps[:, :2].T.copy()}
        for side, body, cols in (("right", 1, (2, 3)), ("left", 2, (4, 5))):
            # World rotation of the wing link = aero frame rotation * (frame in link)^T.
            if fixed_wing:  # the wings are part of the base; their tips are in base coordinates
                r_link = rots[0] @ np.asarray(desc.aero_bodies[0].frame.rotation).T
                local = np.asarray(desc.collision_points)[list(cols)]
            else:
                r_link = rots[body] @ np.asarray(desc.aero_bodies[body].frame.rotation).T
                local = np.asarray(desc.wings[body - 1].collision_points)  # in the link frame
            tips = cps[:, cols].T
            # (A rigid wing's link is the base: its root then lands on the fuselage axis.)
            roots = [tips[i] - r_link[:, 1] * local[i, 1] for i in range(2)]
            drone[side] = np.array([tips[0], tips[1], roots[1], roots[0]])
        out.append(drone)
    return out


def _draw_obstacles_xy(ax: Axes, scenario: Any) -> list[str]:
    from ..scenarios import Cylinder, HalfSpace, Sphere

    notes = []
    for o in scenario.obstacles:
        if isinstance(o, (Sphere, Cylinder)):
            c = np.asarray(o.center)
            ax.add_patch(Circle((c[0], c[1]), o.radius, color=OBSTACLE_COLOR, alpha=0.45, lw=0))
        elif isinstance(o, HalfSpace):
            n = np.asarray(o.normal)
            if abs(n[2]) > 0.999:  # the ground: invisible from above, say so in the title
                notes.append(f"z >= {o.offset / n[2]:.3g} m" if n[2] > 0 else "ceiling")
            else:
                notes.append("half-space (not drawn)")
    return notes


def _draw_checkpoints_xy(ax: Axes, scenario: Any) -> None:
    for c in scenario.checkpoints:
        if c.position is None:
            continue
        v = np.asarray(c.position.value)
        if c.position.tolerance is not None:
            tol = np.broadcast_to(np.asarray(c.position.tolerance, dtype=float), (3,))
            # At least 0.5 m wide so a +-0.1 m box is still visible at mission scale.
            w, h = max(2 * tol[0], 0.5), max(2 * tol[1], 0.5)
            ax.add_patch(Rectangle((v[0] - w / 2, v[1] - h / 2), w, h, color=CHECKPOINT_COLOR,
                                   alpha=0.6, lw=0))  # fmt: skip
        else:
            ax.plot(v[0], v[1], "x", color=CHECKPOINT_COLOR, ms=8, mew=2)


def plot_top_view(traj: Any, scenario: Any, model: Any = None, ax: Axes | None = None,
                  label: str | None = None, drone_every: int = 10) -> Axes:  # fmt: skip
    """Path in the x-y plane with obstacles (red), checkpoints (green, their tolerance boxes) and
    the start (blue); with a `model`, the wings drawn every `drone_every` knots."""
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4.5))
    notes = _draw_obstacles_xy(ax, scenario)
    _draw_checkpoints_xy(ax, scenario)
    p = np.asarray(traj.position)
    ax.plot(p[0], p[1], "-", lw=1.6, label=label or "path")
    p0 = np.asarray(scenario.initial.position)
    ax.plot(p0[0], p0[1], "o", color=START_COLOR, ms=8, label="start")
    if model is not None and drone_every > 0:
        knots = list(range(0, p.shape[1], drone_every))
        for drone in wing_outlines(model, traj, knots):
            for side in ("right", "left"):
                quad = np.vstack([drone[side], drone[side][:1]])
                ax.fill(quad[:, 0], quad[:, 1], color="k", alpha=0.35, lw=0.5)
            f = drone["fuselage"]
            ax.plot(f[:, 0], f[:, 1], "k-", lw=1)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = f"{scenario.name}: top view"
    if notes:
        title += f" ({', '.join(notes)})"
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return ax


# -- time series ---------------------------------------------------------------------------------


def plot_speed(traj: Any, scenario: Any, ax: Axes | None = None, label: str | None = None) -> Axes:
    """Speed |v| and forward speed v_x (world) against time (paper Fig. 6); checkpoints dotted."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5))
    t, v = np.asarray(traj.time), np.asarray(traj.velocity)
    line = ax.plot(t, np.linalg.norm(v, axis=0), lw=1.6, label=f"{label or ''} |v|".strip())[0]
    ax.plot(t, v[0], lw=1.0, ls="--", color=line.get_color(), label=f"{label or ''} v_x".strip())
    _mark_checkpoints(ax, traj, scenario)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title(f"{scenario.name}: speed (checkpoints dotted)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def _is_fixed_wing(desc: Any) -> bool:
    return not variant_of(desc).morphing_wings


def _panel_joints(desc: Any) -> int:
    """Panels of the joint plots: the right wing's joints (the left mirror joint shares each
    panel), or every control surface of a fixed wing."""
    v = variant_of(desc)
    return v.joints_per_wing if v.morphing_wings else v.n_joints


def _joint_grid(desc: Any, title: str) -> tuple[Figure, list[Axes]]:
    # One panel per joint of the right wing; the left wing's mirror joint shares it.
    n = max(_panel_joints(desc), 1)
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.4 * n + 0.6), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    return fig, list(axes[:, 0])


def _per_joint(traj: Any, scenario: Any, desc: Any, values: np.ndarray, limits: list[tuple],
               ylabel: str, title: str) -> Figure:  # fmt: skip
    fig, axes = _joint_grid(desc, title)
    t = np.asarray(traj.time)
    m = _panel_joints(desc)
    if m == 0:
        axes[0].text(0.5, 0.5, "no joints (rigid wings)", ha="center", va="center",
                     transform=axes[0].transAxes)  # fmt: skip
        axes[0].set_axis_off()
        return fig
    for i, ax in enumerate(axes):
        pairs = (
            ((desc.joints[i].kind, i),) if _is_fixed_wing(desc) else (("right", i), ("left", m + i))
        )
        for side, j in pairs:
            name = desc.joints[j].name
            ax.plot(t, values[j], lw=1.4, label=f"{side} ({name})")
        lo, hi = limits[i]
        _limit_lines(ax, lo, hi)
        _mark_checkpoints(ax, traj, scenario)
        ax.set_ylabel(f"{desc.joints[i].kind}\n{ylabel}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s] (dashed: limits)")
    return fig


def plot_joint_angles(traj: Any, scenario: Any, design: Any) -> Figure:
    desc = _description(design)
    lim = [tuple(np.degrees(j.position_limits)) for j in desc.joints[: _panel_joints(desc)]]
    vals = np.degrees(np.asarray(traj.joint_positions))
    return _per_joint(traj, scenario, desc, vals, lim, "angle [deg]", "joint angles")


def plot_joint_torques(traj: Any, scenario: Any, design: Any) -> Figure:
    desc = _description(design)
    lim = [(-j.servomotor.torque_limit, j.servomotor.torque_limit)
           for j in desc.joints[: _panel_joints(desc)]]  # fmt: skip
    vals = np.asarray(traj.joint_torques)
    return _per_joint(traj, scenario, desc, vals, lim, "torque [N m]", "joint torques")


def plot_thrust(traj: Any, scenario: Any, design: Any) -> Figure:
    desc = _description(design)
    fig, ax = plt.subplots(figsize=(8, 3.2))
    t = np.asarray(traj.time)
    ax.plot(t, np.asarray(traj.thrust), lw=1.5, label="thrust u")
    _limit_lines(ax, 0.0, desc.propulsion.thrust_limit)
    _mark_checkpoints(ax, traj, scenario)
    ax.set_xlabel("time [s] (dashed: 0 and u_max)")
    ax.set_ylabel("thrust [N]")
    ax.set_title(f"propeller thrust (u_max = {desc.propulsion.thrust_limit:.3g} N)", fontsize=10)
    ax.grid(alpha=0.3)
    return fig


def plot_aero_angles(traj: Any, scenario: Any, design: Any) -> Figure:
    """Angle of attack and sideslip of the fuselage and each wing, with each body's bounds."""
    desc = _description(design)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    t = np.asarray(traj.time)
    ang = np.degrees(np.asarray(traj.aero_angles))  # rows: alpha, beta per body
    for b, (name, color) in enumerate(zip(BODY_NAMES, BODY_COLORS, strict=True)):
        body = desc.aero_bodies[b]
        if _is_fixed_wing(desc):
            name = body.name.replace("_", " ")
        for row, (ax, lim, sym) in enumerate(
            zip(axes, (body.alpha_limits, body.beta_limits), ("alpha", "beta"), strict=True)
        ):
            ax.plot(t, ang[2 * b + row], lw=1.3, color=color, label=name)
            _limit_lines(ax, lim[0], lim[1], color=color)
            ax.set_ylabel(f"{sym} [deg]")
    for ax in axes:
        _mark_checkpoints(ax, traj, scenario)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    # Show the trajectory, not the +-120 deg sideslip bound, unless the angles come close to it.
    beta = ang[1::2]
    span = max(np.nanmax(np.abs(beta)) * 1.3, 5.0) if beta.size else 5.0
    axes[1].set_ylim(-span, span)
    axes[0].set_title("aerodynamic angles (dashed: each body's bounds)", fontsize=10)
    axes[1].set_xlabel("time [s]")
    return fig


def _save(fig: Figure, path: Path, dpi: int) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def write_mission_plots(traj: Any, scenario: Any, design: Any, out_dir: str | Path,
                        dpi: int = 110, prefix: str = "") -> dict[str, Path]:  # fmt: skip
    """Write the six mission figures as PNG into out_dir; returns {name: path} (MISSION_PLOTS)."""
    from ..model import Model

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    desc = _description(design)
    paths: dict[str, Path] = {}
    fig, ax = plt.subplots(figsize=(9, 4.8))
    plot_top_view(traj, scenario, Model(desc), ax=ax, label=desc.name)
    paths["top_view"] = _save(fig, out / f"{prefix}top_view.png", dpi)
    fig, ax = plt.subplots(figsize=(8, 3.5))
    plot_speed(traj, scenario, ax=ax, label=desc.name)
    paths["speed"] = _save(fig, out / f"{prefix}speed.png", dpi)
    for name, fn in (("joint_angles", plot_joint_angles), ("joint_torques", plot_joint_torques),
                     ("thrust", plot_thrust), ("aero_angles", plot_aero_angles)):  # fmt: skip
        paths[name] = _save(fn(traj, scenario, desc), out / f"{prefix}{name}.png", dpi)
    return paths


# -- validation (Fig. 9) -------------------------------------------------------------------------


def plot_validation_boxes(groups: Mapping[str, Mapping[str, Sequence[float]]],
                          path: str | Path, dpi: int = 110) -> Path:  # fmt: skip
    """Box plots of energy/d [J/m] and time/d [s/m] per design (paper Fig. 9).

    groups: {design label: {"energy_per_d": [...], "time_per_d": [...], "n": total tasks}}, the
    values of the successful solves only (the figure's x labels say how many of how many).
    """
    labels = list(groups)
    fig, axes = plt.subplots(1, 2, figsize=(max(6.0, 1.6 * len(labels) + 3), 4.2))
    for ax, key, ylabel in ((axes[0], "energy_per_d", "energy / d [J/m]"),
                            (axes[1], "time_per_d", "time / d [s/m]")):  # fmt: skip
        data = [np.asarray(groups[k][key], dtype=float) for k in labels]
        ticks = [
            f"{k}\n{len(v)}/{groups[k].get('n', len(v))}" for k, v in zip(labels, data, strict=True)
        ]
        # Empty groups (no success) still get their tick, so designs line up between panels.
        ax.boxplot([v if v.size else [np.nan] for v in data], showfliers=True)
        ax.set_xticks(range(1, len(labels) + 1), ticks, fontsize=8)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_title("energy normalised by d", fontsize=10)
    axes[1].set_title("time normalised by d", fontsize=10)
    fig.suptitle("validation: successful solves / scenarios per design", fontsize=9)
    return _save(fig, Path(path), dpi)


BASELINE_COLOR = "#7f7f7f"
DESIGN_COLOR = "#1f77b4"


def plot_paired_boxes(pairs: Sequence[Mapping[str, Any]], path: str | Path,
                      dpi: int = 110) -> Path:  # fmt: skip
    """Box plots of energy/d [J/m] and time/d [s/m], each design beside the baseline on the
    missions both solved (the paper's Fig. 9 as `morphdrone compare` draws it).

    pairs: one mapping per design with `label`, `baseline` (the baseline's label) and the lists
    `energy_per_d`, `baseline_energy_per_d`, `time_per_d`, `baseline_time_per_d` (equal lengths,
    one entry per paired mission). A design with no paired mission keeps its place, empty.
    """
    n = len(pairs)
    fig, axes = plt.subplots(1, 2, figsize=(max(6.5, 1.9 * n + 3), 4.4))
    for ax, key, ylabel in ((axes[0], "energy_per_d", "energy / d [J/m]"),
                            (axes[1], "time_per_d", "time / d [s/m]")):  # fmt: skip
        data, positions, colors = [], [], []
        for i, p in enumerate(pairs):
            for off, k, color in ((-0.2, key, DESIGN_COLOR),
                                  (0.2, f"baseline_{key}", BASELINE_COLOR)):  # fmt: skip
                v = np.asarray(p[k], dtype=float)
                data.append(v if v.size else [np.nan])
                positions.append(i + 1 + off)
                colors.append(color)
        parts = ax.boxplot(data, positions=positions, widths=0.34, patch_artist=True,
                           showfliers=True, flierprops={"markersize": 2})  # fmt: skip
        for box, color in zip(parts["boxes"], colors, strict=True):
            box.set_facecolor(color)
            box.set_alpha(0.6)
        ticks = [f"{p['label']}\nvs {p['baseline']}\n{len(p[key])} missions" for p in pairs]
        ax.set_xticks(range(1, n + 1), ticks, fontsize=8)
        ax.set_xlim(0.4, n + 0.6)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, axis="y")
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=DESIGN_COLOR, alpha=0.6, label="design"),
               Patch(facecolor=BASELINE_COLOR, alpha=0.6, label="baseline")]  # fmt: skip
    fig.legend(handles=handles, fontsize=8, loc="upper right", ncol=2, frameon=False)
    axes[0].set_title("energy normalised by d", fontsize=10)
    axes[1].set_title("time normalised by d", fontsize=10)
    fig.suptitle("each design beside the baseline on the missions both solved", fontsize=9)
    return _save(fig, Path(path), dpi)
