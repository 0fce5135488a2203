#!/usr/bin/env bash
# The whole test suite from a fresh machine: install with the test extras, build and run the C++
# unit tests with ctest, then the Python tests with pytest against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh ".[test]"
# headless Chromium for the HTML report test (it takes a screenshot of the page)
SUDO=""; if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium \
  >/dev/null
cmake -S . -B build/ctest -DMORPHDRONE_BUILD_TESTS=ON -DMORPHDRONE_BUILD_PYTHON=OFF \
  -DPython_EXECUTABLE="$(command -v python3)" >/dev/null
cmake --build build/ctest -j"$(nproc)"
ctest --test-dir build/ctest --output-on-failure
# run from the tests folder so `import morphdrone` takes the installed package, not the sources
cd tests/python && python3 -m pytest -q -p no:cacheprovider .
