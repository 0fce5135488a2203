#!/usr/bin/env bash
# One command to a working install: Debian packages, then morphdrone (pip builds the C++ core,
# generating the model's C code with CasADi on the way). Extra arguments go to pip, e.g. ".[test]".
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_system_deps.sh
target="${1:-.}"
python3 -m pip install --quiet "$target"
