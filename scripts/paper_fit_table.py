"""R^2 of our identification on the paper's tables (../shared/reference/aero), as a Markdown
table (docs/aerodynamics.md).  python scripts/paper_fit_table.py"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from morphdrone.aero import fit_database
from morphdrone.aero.conventions import from_paper

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "aero"
COEFFICIENTS = ("CD", "CL", "CY", "Cl", "Cm", "Cn")

print("| table | " + " | ".join(COEFFICIENTS) + " |")
print("|---|" + "---|" * len(COEFFICIENTS))
for csv in sorted(REFERENCE.glob("*.csv")):
    if csv.name.startswith("fixed_wing"):
        continue
    model = fit_database(from_paper(pd.read_csv(csv)))
    r2 = [f"{model.fit_metrics[k]['r2']:.6f}" for k in COEFFICIENTS]
    print(f"| {csv.stem} | " + " | ".join(r2) + " |")
