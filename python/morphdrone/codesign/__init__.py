"""Co-design: NSGA-II over morphing-wing designs and controller weights (paper IV, VI.A).

    from morphdrone.codesign import load_preset, run_codesign
    result = run_codesign(load_preset("quick"), "runs/quick", workers=2, pick="knee")
    result.front  # non-dominated individuals; result.extra is the summary (summary.json)

The command line is `morphdrone codesign` (docs/codesign.md).
"""

from __future__ import annotations

from .config import EVALUATORS, RunConfig, load_preset, preset_names
from .evaluate import Candidate, evaluate, solve_candidate, surrogate
from .front import PICKS, hypervolume, knee_index, nondominated, pick_index
from .nsga import (
    CodesignRun,
    Fitness,
    GenerationRecord,
    Individual,
    RunResult,
    pareto_individuals,
    prepare_run_dir,
    run_codesign,
)
from .space import (
    JOINT_KIND_CHOICES,
    PAPER_GRID,
    WING_GENES,
    CodesignError,
    DesignSpace,
    Gene,
)

__all__ = [
    "EVALUATORS",
    "JOINT_KIND_CHOICES",
    "PAPER_GRID",
    "PICKS",
    "WING_GENES",
    "Candidate",
    "CodesignError",
    "CodesignRun",
    "DesignSpace",
    "Fitness",
    "Gene",
    "GenerationRecord",
    "Individual",
    "RunConfig",
    "RunResult",
    "evaluate",
    "hypervolume",
    "knee_index",
    "load_preset",
    "nondominated",
    "pareto_individuals",
    "pick_index",
    "prepare_run_dir",
    "preset_names",
    "run_codesign",
    "solve_candidate",
    "surrogate",
]
