"""Figures and reports of missions and validation sweeps (docs/reports.md).

- `plots`: matplotlib PNG figures of one mission (top view, speed, joints, thrust, aerodynamic
  angles against their limits) and the validation box plots (paper Fig. 9).
- `view3d`: an interactive plotly 3D view of a trajectory with the wings drawn at some knots.
- `html`: a self-contained HTML report of a run folder (`morphdrone report RUN_DIR`).
"""

from __future__ import annotations

__all__ = ["plots", "view3d", "html"]
