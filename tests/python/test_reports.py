"""Figures and reports: `fly` writes the mission plots, the plots handle drones without joints, the
wing outlines are where the kinematics say, and bad input exits 2 with a one-line error."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import matplotlib.image as mpimg
import numpy as np
import pytest
from morphdrone.cli import main
from morphdrone.design import load_example
from morphdrone.model import Model
from morphdrone.reports.plots import MISSION_PLOTS, wing_outlines, write_mission_plots
from morphdrone.scenarios import load_scenario

MISSION = "validation:d=30,gamma=10,r=2,v=10,pitch=0"  # with the two spheres: obstacles drawn
DESIGN = "twist"  # the example the optimiser's own tests use (this mission: about 2 s)
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """`morphdrone fly DESIGN MISSION` once; its folder and JSON summary."""
    out = tmp_path_factory.mktemp("fly")
    rc = main(["fly", DESIGN, MISSION, "--out", str(out), "--max-cpu-time", "30"])
    summary = json.loads((out / "summary.json").read_text())
    return out, rc, summary


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG, f"{path} is not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_fly_writes_every_plot(flown):
    out, rc, summary = flown
    assert rc == 0, summary["status"]
    assert set(summary["plots"]) == set(MISSION_PLOTS)
    for name in MISSION_PLOTS:
        path = out / f"{name}.png"
        w, h = _png_size(path)
        assert w >= 600 and h >= 300, (name, w, h)
        assert path.stat().st_size > 10_000, name  # drawn, not an empty canvas
    # The inputs are kept beside the result, for `morphdrone report`.
    assert load_scenario(str(out / "scenario.yaml")).name == MISSION
    assert (out / "design.yaml").is_file() and (out / "trajectory.npz").is_file()


def test_fly_takes_the_joint_acceleration_weight(tmp_path, capsys):
    args = ["fly", DESIGN, MISSION, "--out", str(tmp_path), "--no-plots"]
    assert main([*args, "--joint-acceleration-weight", "0.01"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["success"]
    assert main([*args, "--joint-acceleration-weight", "-1"]) == 2
    assert "joint_acceleration_weight must be a finite number >= 0" in capsys.readouterr().err


def test_fly_passes_ipopt_options(tmp_path, capsys):
    args = ["fly", DESIGN, MISSION, "--out", str(tmp_path), "--no-plots"]
    # One iteration allowed: the solve must stop there, so the option reached Ipopt.
    assert main([*args, "--ipopt", "max_iter=1", "--ipopt", "mu_strategy=monotone"]) == 1
    summary = json.loads(capsys.readouterr().out)
    assert not summary["success"] and summary["iterations"] <= 2, summary
    assert main([*args, "--ipopt", "mu_strategy=sideways"]) == 2
    assert "mu_strategy" in capsys.readouterr().err


def test_fly_no_plots(tmp_path, capsys):
    assert main(["fly", DESIGN, MISSION, "--out", str(tmp_path), "--no-plots"]) == 0
    assert "plots" not in json.loads(capsys.readouterr().out)
    assert not list(tmp_path.glob("*.png"))


def _straight_flight(n_joints: int, knots: int = 20) -> SimpleNamespace:
    # A level, straight 10 m/s flight: enough for every plot, and exact wing positions.
    t = np.linspace(0.0, 2.0, knots + 1)
    pos = np.zeros((3, knots + 1))
    pos[0] = 10 * t
    quat = np.zeros((4, knots + 1))
    quat[0] = 1.0
    vel = np.zeros((3, knots + 1))
    vel[0] = 10.0
    return SimpleNamespace(
        time=t, position=pos, quaternion=quat, velocity=vel,
        joint_positions=np.zeros((n_joints, knots + 1)),
        joint_torques=np.zeros((n_joints, knots + 1)),
        thrust=np.full(knots + 1, 1.0), aero_angles=np.zeros((6, knots + 1)),
    )  # fmt: skip


def test_plots_of_a_rigid_wing(tmp_path):
    design = load_example("rigid_wing")
    desc = design.to_description()
    assert desc.joints_per_wing == 0
    scenario = load_scenario("validation:d=30,gamma=0,r=4,v=10,pitch=0")
    traj = _straight_flight(0, scenario.knots)
    paths = write_mission_plots(traj, scenario, design, tmp_path)
    for p in paths.values():
        _png_size(p)


def test_wing_outlines_follow_the_kinematics():
    design = load_example("sweep_twist")
    model = Model(design)
    traj = _straight_flight(model.n_joints)
    (drone,) = wing_outlines(model, traj, [5])
    q = np.concatenate([traj.position[:, 5], traj.quaternion[:, 5], traj.joint_positions[:, 5]])
    cps = np.asarray(model.kinematics(q).collision_points)
    np.testing.assert_allclose(drone["fuselage"], cps[:, :2].T)
    np.testing.assert_allclose(drone["right"][:2], cps[:, 2:4].T)  # the tips
    np.testing.assert_allclose(drone["left"][:2], cps[:, 4:6].T)
    # Roots are inboard of the tips, near the fuselage, and the wings mirror each other.
    for side, sign in (("right", -1), ("left", 1)):
        quad = drone[side]
        assert np.all(sign * quad[:2, 1] > 0.8) and np.all(np.abs(quad[2:, 1]) < 0.1)
    np.testing.assert_allclose(drone["left"][:, 1], -drone["right"][:, 1], atol=1e-9)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["fly", "no_such_design.yaml", MISSION], "no_such_design.yaml"),
        (["fly", DESIGN, "no_such_family:d=3"], "no_such_family"),
        (["report", "/nonexistent/run"], "/nonexistent/run"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, needle, tmp_path, capsys):
    argv = [*argv, "--out", str(tmp_path / "o")] if argv[0] == "fly" else argv
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0], err


# -- HTML report ---------------------------------------------------------------------------------

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)  # fmt: skip
CONSOLE_PROBLEM = re.compile(r"error|uncaught|warn", re.IGNORECASE)


@pytest.fixture(scope="module")
def report(flown):
    out, rc, _ = flown
    assert main(["report", str(out)]) == 0
    return out / "report.html"


def test_report_is_self_contained(report):
    text = report.read_text()
    # No fetch of anything: no external scripts, stylesheets or images.
    assert not re.search(r"<script[^>]+src=", text)
    assert "<link" not in text
    assert not re.search(r"<img[^>]+src=\"(?!data:image/png;base64,)", text)
    assert len(re.findall(r"<img[^>]+src=\"data:image/png;base64,", text)) == len(MISSION_PLOTS)
    assert "Plotly.newPlot" in text and 'id="view3d-data"' in text
    assert len(text) > 3_000_000  # the plotly.js bundle is inlined (about 4.5 MB)
    assert MISSION in text and DESIGN in text


def _chromium(args: list[str], tmp_path: Path) -> subprocess.CompletedProcess:
    # Own profile folder: other users of the machine may run Chromium at the same time.
    # SwiftShader gives the headless browser a software WebGL for the 3D view.
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-dev-shm-usage",
           f"--user-data-dir={tmp_path / 'profile'}", "--enable-unsafe-swiftshader",
           "--use-angle=swiftshader", "--enable-logging=stderr", "--v=0",
           "--virtual-time-budget=20000", *args]  # fmt: skip
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium not installed (Debian: apt-get install -y "
    "chromium); the headless browser check of the HTML report is skipped",
)
def test_report_opens_in_headless_chromium_with_3d_view(report, tmp_path):
    url = report.resolve().as_uri()
    dom = _chromium(["--dump-dom", url], tmp_path)
    assert dom.returncode == 0, dom.stderr[-2000:]
    console = [ln for ln in dom.stderr.splitlines() if ":CONSOLE" in ln]
    assert not [ln for ln in console if CONSOLE_PROBLEM.search(ln)], console
    head = dom.stdout[:500]
    assert 'data-errors="0"' in head, head  # the page's own error hook saw nothing
    assert 'data-view3d="ready"' in head, head  # plotly drew the 3D scene (a WebGL canvas)
    assert 'class="gl-container"' in dom.stdout or "<canvas" in dom.stdout

    shot = tmp_path / "report.png"
    run = _chromium(["--hide-scrollbars", "--window-size=1280,1000", f"--screenshot={shot}",
                     url], tmp_path)  # fmt: skip
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    img = mpimg.imread(shot)[:, :, :3]
    # The top 1000 px hold the mission table and the 3D view; the left wings are drawn in orange
    # (#ff7f0e): many orange pixels mean the scene, not just its legend swatch, was rendered.
    orange = np.all(np.abs(img - np.array([1.0, 0.498, 0.055])) < 0.12, axis=-1)
    assert orange.sum() > 1500, orange.sum()
