"""`morphdrone aero` subcommands through cli.main: stdout results, exit code 2 on bad input."""

from __future__ import annotations

import numpy as np
import pandas as pd
from morphdrone.aero.cli import main
from morphdrone.aero.models import load_model


def _db(path):
    a, b, r = np.meshgrid([-6.0, -2.0, 2.0, 6.0], [-20.0, -10.0, 0.0, 10.0, 20.0], [1e5, 2e5])
    df = pd.DataFrame({"alpha": a.ravel(), "beta": b.ravel(), "reynolds": r.ravel()})
    ar, br = np.radians(df.alpha), np.radians(df.beta)
    df["CD"] = 0.01 + 0.3 * np.sin(ar) ** 2
    df["CL"] = 3.0 * np.sin(ar) * np.cos(br)
    df["CY"] = -0.2 * np.sin(br)
    df["Cl"] = -0.02 * np.sin(br)
    df["Cm"] = -0.3 * np.sin(ar)
    df["Cn"] = 0.05 * np.sin(br)
    df.to_csv(path, index=False)
    return df


def test_fit_and_plot(tmp_path, capsys):
    _db(tmp_path / "db.csv")
    assert main(["aero", "fit", str(tmp_path / "db.csv"), "-o", str(tmp_path / "m.yaml")]) == 0
    out = capsys.readouterr().out
    assert "R2" in out and "CL" in out
    assert load_model(tmp_path / "m.yaml").fit_metrics["CL"]["r2"] > 0.9999
    png = tmp_path / "fig.png"
    rc = main(
        [
            "aero",
            "plot",
            str(tmp_path / "m.yaml"),
            "--data",
            str(tmp_path / "db.csv"),
            "-o",
            str(png),
        ]
    )
    assert rc == 0 and png.stat().st_size > 10_000


def test_bad_input_exit_code_2(tmp_path, capsys):
    df = _db(tmp_path / "db.csv")
    df.loc[4, "CL"] = np.nan
    df.to_csv(tmp_path / "nan.csv", index=False)
    assert main(["aero", "fit", str(tmp_path / "nan.csv"), "-o", str(tmp_path / "m.yaml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "rows 6" in err[0]
    assert main(["aero", "plot", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "f.png")]) == 2
    assert main(["aero", "build", "--aspect-ratio", "7", "-o", str(tmp_path)]) == 2


def test_fit_the_papers_table_and_fly_with_it(tmp_path, reference_dir, capsys):
    """`aero fit --convention paper` reads a published table; `fly --wing-aero` uses the model."""
    import json

    from morphdrone.cli import main as morphdrone

    csv = reference_dir / "aero" / "wing_naca0009_ar4.5.csv"
    wing = tmp_path / "wing.yaml"
    assert main(["aero", "fit", str(csv), "--convention", "paper", "--body", "wing",
                 "--aspect-ratio", "4.5", "-o", str(wing)]) == 0  # fmt: skip
    assert load_model(wing).body == "wing"
    # our convention's reader refuses the paper's columns; the paper's reader ours
    assert main(["aero", "fit", str(csv), "-o", str(tmp_path / "x.yaml")]) == 2
    ours = tmp_path / "db.csv"
    pd.DataFrame({"alpha": [0.0], "beta": [0.0]}).to_csv(ours, index=False)
    assert main(["aero", "fit", str(ours), "--convention", "paper", "-o", str(wing)]) == 2
    assert "alpha_deg" in capsys.readouterr().err
    out = tmp_path / "fly"
    rc = morphdrone(["fly", "twist", "validation:d=30,gamma=10,r=0,v=10,pitch=0", "--no-plots",
                     "--wing-aero", str(wing), "--out", str(out)])  # fmt: skip
    assert rc == 0
    design = (out / "design.yaml").read_text()
    assert str(wing.resolve()) in design
    assert json.loads(capsys.readouterr().out)["success"]
    assert morphdrone(["fly", "twist", "slalom", "--wing-aero", str(tmp_path / "no.yaml")]) == 2
    assert morphdrone(["fly", "bix3", "slalom", "--wing-aero", str(wing)]) == 2
    assert "morphing-wing designs only" in capsys.readouterr().err


def test_fit_the_papers_table_with_its_moments_at_the_frame(tmp_path, reference_dir, capsys):
    """--moment-offset moves the paper's wing moments aft; it needs the aspect ratio and the
    paper's convention, and raises the wing's C_m slope by about offset x C_L_alpha."""
    from morphdrone.aero.compare_reference import figures

    csv = reference_dir / "aero" / "wing_naca0009_ar4.5.csv"
    args = ["aero", "fit", str(csv), "--convention", "paper", "--body", "wing"]
    assert main([*args, "--moment-offset", "0.085", "-o", str(tmp_path / "x.yaml")]) == 2
    assert "aspect ratio" in capsys.readouterr().err
    plain, moved = tmp_path / "plain.yaml", tmp_path / "moved.yaml"
    assert main([*args, "--aspect-ratio", "4.5", "-o", str(plain)]) == 0
    assert main([*args, "--aspect-ratio", "4.5", "--moment-offset", "0.085", "-o", str(moved)]) == 0
    f0, f1 = figures(load_model(plain), 2e5), figures(load_model(moved), 2e5)
    assert abs((f1.moment_slope - f0.moment_slope) - 0.085 * f0.lift_slope) < 0.02
    ours = tmp_path / "ours.csv"
    row = {"alpha": 0.0, "beta": 0.0, "reynolds": 2e5, "CD": 0.01}
    row.update({k: 0.0 for k in ("CL", "CY", "Cl", "Cm", "Cn")})
    pd.DataFrame([row]).to_csv(ours, index=False)
    assert (
        main(["aero", "fit", str(ours), "--moment-offset", "0.1", "-o", str(tmp_path / "o.yaml")])
        == 2
    )
