"""Fitted surfaces against database points, like the paper's Fig. 3 (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from morphdrone.aero.conventions import COEFFICIENTS
from morphdrone.aero.models import AeroModel


def plot_model(model: AeroModel, out: Path, data=None, reynolds: float | None = None) -> Path:
    """Six 3-D panels C(alpha, beta) at one Reynolds number (the data's closest one to the
    middle of the validity range), surfaces from the model, dots from `data` (a DataFrame)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    va, vb, vr = (model.validity.get(k) for k in ("alpha_deg", "beta_deg", "reynolds"))
    va, vb = va or [-10.0, 10.0], vb or [-30.0, 30.0]
    if reynolds is None:
        mid = np.sqrt(vr[0] * vr[1]) if vr else 2e5
        if data is not None:
            levels = np.unique(data["reynolds"])
            reynolds = float(levels[np.argmin(np.abs(levels - mid))])
        else:
            reynolds = float(mid)
    A, B = np.meshgrid(np.linspace(*va, 41), np.linspace(*vb, 61), indexing="ij")
    values = model.evaluate(A, B, reynolds)
    fig = plt.figure(figsize=(15, 9))
    for i, k in enumerate(COEFFICIENTS):
        ax = fig.add_subplot(2, 3, i + 1, projection="3d")
        ax.plot_surface(B, A, values[k], cmap="viridis", alpha=0.6, linewidth=0)
        if data is not None:
            sel = data[np.isclose(data["reynolds"], reynolds)]
            ax.scatter(sel["beta"], sel["alpha"], sel[k], s=3, c="tab:blue")
        r2 = model.fit_metrics.get(k, {}).get("r2")
        ax.set_title(f"{k}" + (f"  (R² {r2:.4f})" if r2 is not None else ""))
        ax.set_xlabel("beta [deg]")
        ax.set_ylabel("alpha [deg]")
    name = model.body + (f" AR {model.aspect_ratio:g}" if model.aspect_ratio else "")
    fig.suptitle(f"{name}, Re = {reynolds:.3g} (surfaces: fit; dots: data; morphdrone convention)")
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
