#!/usr/bin/env bash
# Debian 12 packages the build needs: a compiler, CMake and Ninja; Eigen, Ipopt (with MUMPS) and
# the LAPACK/BLAS its link line needs; GoogleTest for the C++ unit tests; the Python headers
# (pybind11) and venv module for Debian's own python3; dpkg-dev for `apt-get source` (Ipopt's
# plug-in headers, scripts/ipopt_source.sh). OpenBLAS (serial: one core per solve) replaces the
# reference BLAS that MUMPS would otherwise use: 1.6x faster solves.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  g++ make cmake ninja-build pkg-config dpkg-dev \
  libeigen3-dev coinor-libipopt-dev liblapack-dev libblas-dev libgtest-dev libopenblas0-serial \
  python3 python3-dev python3-venv \
  >/dev/null
