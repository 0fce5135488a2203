"""Run a module of morphdrone's sources at build time: `python run_python_module.py MODULE ARGS`.

The sources go first on sys.path and the rest of the environment is kept as it is: pip's
isolated build environment reaches its packages (CasADi among them) through PYTHONPATH, which a
`cmake -E env PYTHONPATH=...` would replace.
"""

import runpy
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
module = sys.argv.pop(1)
runpy.run_module(module, run_name="__main__", alter_sys=True)
