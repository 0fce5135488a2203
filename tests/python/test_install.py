"""The install and build steps: a configure without our LDL^T solver says so loudly, the
installed CMake package passes no -march=native to its users, `morphdrone doctor` names the
linear solver, and scripts/python_env.sh installs into a virtual environment exactly when
python3 is a system Python (PEP 668's marker)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CMAKE = shutil.which("cmake")
needs_cmake = pytest.mark.skipif(
    CMAKE is None or not (REPO / "CMakeLists.txt").exists(),
    reason="needs cmake and the source tree (CMakeLists.txt) beside the tests",
)


def _configure(build: Path, *defines: str) -> subprocess.CompletedProcess[str]:
    # configure only (2-3 s): no model generation, no compilation
    return subprocess.run(
        [CMAKE, "-S", str(REPO), "-B", str(build), "-DMORPHDRONE_BUILD_PYTHON=OFF",
         f"-DPython_EXECUTABLE={sys.executable}", *defines],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip


@pytest.fixture(scope="module")
def configured_without_ldl(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess[str]]:
    build = tmp_path_factory.mktemp("ldl_off")
    return build, _configure(build, "-DMORPHDRONE_LDL=OFF", "-DMORPHDRONE_NATIVE=ON")


@needs_cmake
def test_a_configure_without_the_ldl_solver_warns(configured_without_ldl):
    _, r = configured_without_ldl
    assert r.returncode == 0, r.stderr
    assert "CMake Warning" in r.stderr
    assert "WITHOUT the LDL^T linear solver (MORPHDRONE_LDL=OFF)" in " ".join(r.stderr.split())


@needs_cmake
def test_a_wrong_ipopt_archive_is_refused_loudly(tmp_path):
    fake = tmp_path / "coinor-ipopt.orig.tar.gz"
    fake.write_bytes(b"not an archive")
    r = _configure(tmp_path / "auto", f"-DMORPHDRONE_IPOPT_SOURCE={fake}")
    assert r.returncode == 0, r.stderr
    text = " ".join(r.stderr.split())
    if "WITHOUT the LDL^T" not in text:
        pytest.skip("this Ipopt installs its plug-in headers: the archive is not read")
    assert "is not Ipopt" in text and "source archive" in text
    r = _configure(tmp_path / "on", f"-DMORPHDRONE_IPOPT_SOURCE={fake}", "-DMORPHDRONE_LDL=ON")
    assert r.returncode != 0
    assert "MORPHDRONE_LDL=ON but the LDL^T solver cannot be built" in " ".join(r.stderr.split())


@needs_cmake
def test_the_cmake_package_passes_no_arch_flags_to_its_users(configured_without_ldl):
    build, r = configured_without_ldl
    assert r.returncode == 0, r.stderr
    targets = (build / "morphdroneTargets.cmake").read_text()
    assert "INTERFACE_LINK_LIBRARIES" in targets  # the exported targets are there
    assert "-march" not in targets
    config = (build / "morphdroneConfig.cmake").read_text()
    # the flags are offered as an opt-in variable and target instead
    assert 'set(MORPHDRONE_ARCH_FLAGS "' in config
    assert "morphdrone::arch_flags" in config


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "morphdrone.cli", *args], capture_output=True,
                          text=True, timeout=120)  # fmt: skip


def test_doctor_names_the_linear_solver_blas_and_native_setting():
    from morphdrone import _core

    r = _cli("doctor")
    assert r.returncode == 0, r.stderr
    assert "linear solvers" in r.stdout and "mumps" in r.stdout
    assert "BLAS" in r.stdout and "native code" in r.stdout
    info = json.loads(_cli("doctor", "--json").stdout)
    ldl = _core.ldl_solver_available()
    assert info["build"]["ldl"] == ldl
    assert info["linear_solvers"] == (["ldl", "mumps"] if ldl else ["mumps"])
    assert info["build"]["native"] == bool(info["build"]["arch_flags"])
    assert info["build"]["ipopt_version"]
    if not ldl:
        assert any("no LDL^T linear solver" in w for w in info["warnings"])
        assert "warning: no LDL^T linear solver" in r.stdout
    version = _cli("--version")
    assert version.returncode == 0
    assert version.stdout.startswith("morphdrone ") and "linear solvers" in version.stdout


SYSTEM_PYTHON = Path("/usr/bin/python3")


def _system_python_has_marker() -> bool:
    if not SYSTEM_PYTHON.exists():
        return False
    code = "import sysconfig; print(sysconfig.get_path('stdlib'))"
    stdlib = subprocess.run([str(SYSTEM_PYTHON), "-c", code], capture_output=True, text=True)
    return (Path(stdlib.stdout.strip()) / "EXTERNALLY-MANAGED").exists()


def _python_env(python3: Path, tmp_path: Path, **env: str) -> tuple[str, str]:
    """MORPHDRONE_PY and MORPHDRONE_VENV_DIR as scripts/python_env.sh sets them with `python3`
    the given interpreter (nothing is created)."""
    bindir = python3.parent
    if python3.name != "python3":  # a link named python3 (not for a virtual environment's python)
        bindir = tmp_path / "bin"
        bindir.mkdir(exist_ok=True)
        (bindir / "python3").unlink(missing_ok=True)
        (bindir / "python3").symlink_to(python3)
    script = f'. "{REPO}/scripts/python_env.sh" && morphdrone_python_env && ' + (
        'echo "$MORPHDRONE_PY"; echo "$MORPHDRONE_VENV_DIR"'
    )
    base = {k: v for k, v in os.environ.items() if k not in ("MORPHDRONE_VENV", "VIRTUAL_ENV")}
    r = subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=True,
                       env={**base, "PATH": f"{bindir}:/usr/bin:/bin", **env})  # fmt: skip
    py, venv = (r.stdout.splitlines() + ["", ""])[:2]
    return py, venv


@pytest.mark.skipif(not _system_python_has_marker(), reason="needs a system python3 with PEP 668")
def test_a_system_python_installs_into_a_virtual_environment(tmp_path):
    py, venv = _python_env(SYSTEM_PYTHON, tmp_path)
    assert venv == str(REPO / ".venv") and py == str(REPO / ".venv" / "bin" / "python")
    py, venv = _python_env(SYSTEM_PYTHON, tmp_path, MORPHDRONE_VENV=str(tmp_path / "env"))
    assert venv == str(tmp_path / "env")
    # a virtual environment made from that system Python is a private interpreter
    env_dir = tmp_path / "active"
    subprocess.run([str(SYSTEM_PYTHON), "-m", "venv", "--without-pip", str(env_dir)], check=True)
    py, venv = _python_env(env_dir / "bin" / "python3", tmp_path)
    assert venv == "" and Path(py).parent == env_dir / "bin"


def test_a_private_python_installs_into_itself(tmp_path):
    marker = Path(sysconfig.get_path("stdlib")) / "EXTERNALLY-MANAGED"
    if sys.prefix == sys.base_prefix and marker.exists():
        pytest.skip("the tests run on a system Python")
    python3 = Path(sys.executable).with_name("python3")
    py, venv = _python_env(python3 if python3.exists() else Path(sys.executable), tmp_path)
    assert venv == ""
    assert Path(py).resolve() == Path(sys.executable).resolve()
