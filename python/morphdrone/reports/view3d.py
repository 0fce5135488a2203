"""Interactive 3D view of one mission (plotly): the path coloured by speed, obstacles, checkpoint
boxes, and the drone (fuselage and both wings, from the model's kinematics) at some knots.

    fig = figure_3d(trajectory, scenario, design, drone_every=10, drone_scale=3)
    fig.write_html("view.html", include_plotlyjs=True)   # or reports.html for a whole report

A 1.5 m drone on a 100 m path is a speck, so the drone is drawn `drone_scale` times its size about
its base position (the legend says so); the path and obstacles are to scale.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .plots import CHECKPOINT_COLOR, OBSTACLE_COLOR, START_COLOR, _description, wing_outlines


def _require_plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise ImportError("the 3D view needs plotly: pip install plotly") from None
    return go


def _box_mesh(go: Any, lo: np.ndarray, hi: np.ndarray, name: str, show: bool) -> Any:
    x = [lo[0], hi[0], hi[0], lo[0], lo[0], hi[0], hi[0], lo[0]]
    y = [lo[1], lo[1], hi[1], hi[1], lo[1], lo[1], hi[1], hi[1]]
    z = [lo[2], lo[2], lo[2], lo[2], hi[2], hi[2], hi[2], hi[2]]
    # The 12 triangles of a cube with vertices ordered bottom face then top face.
    i = [0, 0, 4, 4, 0, 0, 1, 1, 2, 2, 3, 3]
    j = [1, 2, 5, 6, 1, 5, 2, 6, 3, 7, 0, 4]
    k = [2, 3, 6, 7, 5, 4, 6, 5, 7, 6, 4, 7]
    return go.Mesh3d(x=x, y=y, z=z, i=i, j=j, k=k, color=CHECKPOINT_COLOR, opacity=0.5,
                     name=name, legendgroup="checkpoints", showlegend=show,
                     hoverinfo="name")  # fmt: skip


def _surface(go: Any, x: np.ndarray, y: np.ndarray, z: np.ndarray, name: str, show: bool,
             color: str = OBSTACLE_COLOR, opacity: float = 0.4) -> Any:  # fmt: skip
    return go.Surface(x=x, y=y, z=z, colorscale=[[0, color], [1, color]], showscale=False,
                      opacity=opacity, name=name, legendgroup=name, showlegend=show,
                      hoverinfo="name")  # fmt: skip


def _obstacle_traces(go: Any, scenario: Any, extent: np.ndarray) -> list[Any]:
    from ..scenarios import Cylinder, HalfSpace, Sphere

    traces = []
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 36), np.linspace(0, np.pi, 18))
    first = True
    for o in scenario.obstacles:
        if isinstance(o, Sphere):
            c, r = np.asarray(o.center), o.radius
            traces.append(_surface(go, c[0] + r * np.cos(u) * np.sin(v),
                                   c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                                   "obstacles", first))  # fmt: skip
        elif isinstance(o, Cylinder):
            c, r = np.asarray(o.center), o.radius
            th, zz = np.meshgrid(np.linspace(0, 2 * np.pi, 36), extent[:, 2])
            traces.append(_surface(go, c[0] + r * np.cos(th), c[1] + r * np.sin(th), zz,
                                   "obstacles", first))  # fmt: skip
        elif isinstance(o, HalfSpace):
            n = np.asarray(o.normal)
            if abs(n[2]) < 0.2:
                continue  # a steep wall: not drawn (rare; the top view names it)
            xx, yy = np.meshgrid(extent[:, 0], extent[:, 1])
            zz = (o.offset - n[0] * xx - n[1] * yy) / n[2]
            traces.append(_surface(go, xx, yy, zz, "ground", True, color="#8c564b", opacity=0.15))
            continue
        else:
            continue
        first = False
    return traces


def _checkpoint_traces(go: Any, scenario: Any) -> list[Any]:
    traces, first = [], True
    for c in scenario.checkpoints:
        if c.position is None:
            continue
        v = np.asarray(c.position.value)
        name = f"checkpoint (knot {c.knot})"
        if c.position.tolerance is not None:
            tol = np.broadcast_to(np.asarray(c.position.tolerance, dtype=float), (3,))
            half = np.maximum(tol, 0.25)  # a +-0.1 m box would be invisible at mission scale
            traces.append(_box_mesh(go, v - half, v + half, name, first))
        else:
            traces.append(go.Scatter3d(x=[v[0]], y=[v[1]], z=[v[2]], mode="markers", name=name,
                                       marker={"symbol": "x", "color": CHECKPOINT_COLOR},
                                       legendgroup="checkpoints", showlegend=first))  # fmt: skip
        first = False
    return traces


def _drone_traces(go: Any, model: Any, traj: Any, knots: list[int], scale: float) -> list[Any]:
    drones = wing_outlines(model, traj, knots)
    fus: list[float | None] = [[], [], []]  # type: ignore[assignment]
    traces = []
    for side, color in (("right", "#1f77b4"), ("left", "#ff7f0e")):
        xyz, tri = [], []
        for n, (k, drone) in enumerate(zip(knots, drones, strict=True)):
            base = np.asarray(traj.position[:, k])
            quad = base + scale * (drone[side] - base)
            xyz.append(quad)
            o = 4 * n
            tri += [(o, o + 1, o + 2), (o, o + 2, o + 3)]
        pts, t = np.vstack(xyz), np.array(tri)
        traces.append(go.Mesh3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], i=t[:, 0], j=t[:, 1],
                                k=t[:, 2], color=color, opacity=0.9, flatshading=True,
                                name=f"{side} wing (x{scale:g})", hoverinfo="name",
                                showlegend=True))  # fmt: skip
    for k, drone in zip(knots, drones, strict=True):
        base = np.asarray(traj.position[:, k])
        f = base + scale * (drone["fuselage"] - base)
        for a in range(3):
            fus[a] += [f[0, a], f[1, a], None]  # type: ignore[index, operator]
    traces.append(go.Scatter3d(x=fus[0], y=fus[1], z=fus[2], mode="lines", name="fuselage",
                               line={"color": "black", "width": 5}, hoverinfo="skip"))  # fmt: skip
    return traces


def figure_3d(traj: Any, scenario: Any, design: Any, drone_every: int = 10,
              drone_scale: float = 3.0, title: str | None = None) -> Any:  # fmt: skip
    """The plotly Figure of one mission (see the module docstring)."""
    go = _require_plotly()
    from ..model import Model

    desc = _description(design)
    p, v = np.asarray(traj.position), np.asarray(traj.velocity)
    speed = np.linalg.norm(v, axis=0)
    t = np.asarray(traj.time)
    margin = 3.0
    extent = np.array([p.min(axis=1) - margin, p.max(axis=1) + margin])
    for c in scenario.checkpoints:  # keep the targets inside the drawn box too
        if c.position is not None:
            extent[0] = np.minimum(extent[0], np.asarray(c.position.value) - margin)
            extent[1] = np.maximum(extent[1], np.asarray(c.position.value) + margin)
    hover = [f"knot {k}<br>t = {t[k]:.2f} s<br>|v| = {speed[k]:.2f} m/s" for k in range(t.size)]
    traces = [
        # A colour array on a line breaks plotly.js's legend swatch (a console warning), so the
        # path has no legend entry of its own: an empty trace of one colour stands in for it.
        go.Scatter3d(x=p[0], y=p[1], z=p[2], mode="lines", name="path", showlegend=False,
                     line={"color": speed.tolist(), "colorscale": "Viridis", "width": 6,
                           "colorbar": {"title": {"text": "m/s"}, "len": 0.5, "x": 0.0,
                                        "xanchor": "left", "y": 0.5}},
                     text=hover, hoverinfo="text"),
        go.Scatter3d(x=[None], y=[None], z=[None], mode="lines", name="path (colour: speed)",
                     line={"color": "#21918c", "width": 6}, hoverinfo="skip"),
        go.Scatter3d(x=[p[0, 0]], y=[p[1, 0]], z=[p[2, 0]], mode="markers", name="start",
                     marker={"color": START_COLOR, "size": 6}),
    ]  # fmt: skip
    traces += _obstacle_traces(go, scenario, extent)
    traces += _checkpoint_traces(go, scenario)
    if drone_every > 0:
        knots = sorted(set(range(0, p.shape[1], drone_every)) | {p.shape[1] - 1})
        traces += _drone_traces(go, Model(desc), traj, knots, drone_scale)
    fig = go.Figure(traces)
    fig.update_layout(
        title={"text": title or f"{desc.name} in {scenario.name}", "font": {"size": 14}},
        scene={"aspectmode": "data", "xaxis_title": "x [m]", "yaxis_title": "y [m]",
               "zaxis_title": "z [m] (up)", "camera": {"eye": {"x": -0.45, "y": -2.3, "z": 1.3}}},
        legend={"itemsizing": "constant", "x": 1.0, "xanchor": "right", "y": 1.0},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        height=640,
    )  # fmt: skip
    return fig
