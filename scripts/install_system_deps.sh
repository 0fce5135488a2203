#!/usr/bin/env bash
# Debian 12 packages the C++ core builds against: Eigen, Ipopt (with MUMPS), the LAPACK/BLAS its
# link line needs, GoogleTest for the C++ unit tests, and a compiler. OpenBLAS (serial: one core
# per solve) replaces the reference BLAS that MUMPS would otherwise use: 1.6x faster solves here.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  g++ make pkg-config libeigen3-dev coinor-libipopt-dev liblapack-dev libblas-dev libgtest-dev \
  libopenblas0-serial \
  >/dev/null
