"""The build's Python steps (cmake/run_python_module.py): they must import morphdrone from the
sources and keep PYTHONPATH, through which pip's isolated build environment supplies CasADi. A
step that replaced PYTHONPATH failed `pip install .` on a machine without CasADi installed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_a_build_step_sees_the_sources_and_the_packages_on_pythonpath(tmp_path):
    (tmp_path / "probe_build_env.py").write_text(
        "import sys\nimport morphdrone\nprint(morphdrone.__file__)\nprint(' '.join(sys.argv[1:]))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    out = subprocess.run(
        [sys.executable, str(REPO / "cmake" / "run_python_module.py"), "probe_build_env",
         "--out", "DIR"],
        capture_output=True, text=True, env=env, cwd=tmp_path, check=True,
    ).stdout.splitlines()  # fmt: skip
    assert Path(out[0]).resolve().is_relative_to(REPO / "python" / "morphdrone")
    assert out[1] == "--out DIR"
