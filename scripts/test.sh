#!/usr/bin/env bash
# The whole test suite from a fresh machine: install with the test extras (scripts/install.sh,
# into the same Python environment that it chooses), build and run the C++ unit tests with ctest,
# then the Python tests with pytest against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh ".[test]"
# shellcheck source=python_env.sh
. scripts/python_env.sh
morphdrone_python_env
# headless Chromium for the HTML report test (it takes a screenshot of the page)
SUDO=""; if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium \
  >/dev/null
archive="$(bash scripts/ipopt_source.sh)"
cmake -S . -B build/ctest -DMORPHDRONE_BUILD_TESTS=ON -DMORPHDRONE_BUILD_PYTHON=OFF \
  -DPython_EXECUTABLE="$MORPHDRONE_PY" -DMORPHDRONE_IPOPT_SOURCE="$archive" >/dev/null
cmake --build build/ctest -j"$(nproc)"
ctest --test-dir build/ctest --output-on-failure
# run from the tests folder so `import morphdrone` takes the installed package, not the sources
cd tests/python && "$MORPHDRONE_PY" -m pytest -q -p no:cacheprovider .
