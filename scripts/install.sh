#!/usr/bin/env bash
# One command to a working install (Debian 12, as root or with sudo):
#   1. Debian packages the build needs (scripts/install_system_deps.sh);
#   2. Ipopt's source archive, for the plug-in headers of our LDL^T linear solver, with
#      `apt-get source` (scripts/ipopt_source.sh, into build/ipopt-source/);
#   3. morphdrone itself with pip, which compiles the C++ core (generating the model's C code with
#      CasADi on the way). Into python3 itself when it is a private interpreter (pyenv, conda, an
#      active virtual environment); into a virtual environment in .venv/ when python3 is a system
#      Python that refuses pip installs (PEP 668, Debian's /usr/bin/python3) or when
#      MORPHDRONE_VENV=DIR is set (scripts/python_env.sh);
#   4. `morphdrone` on PATH: a virtual environment's command is linked into /usr/local/bin (root)
#      or ~/.local/bin (other users);
#   5. `morphdrone doctor`: which linear solver, BLAS and native-code setting the core uses; a loud
#      warning when the build has no LDL^T solver.
# Arguments go to pip (default "."), e.g. ".[test]" or ". -Ccmake.define.MORPHDRONE_NATIVE=OFF".
# Messages go to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
warn() { printf '\ninstall.sh: WARNING: %s\n\n' "$*" >&2; }

bash scripts/install_system_deps.sh
pip_args=()
if archive="$(bash scripts/ipopt_source.sh)"; then
  pip_args+=("--config-settings=cmake.define.MORPHDRONE_IPOPT_SOURCE=$archive")
else
  warn "Ipopt's source archive could not be had (see above); the core is built without the" \
       "LDL^T linear solver"
fi

# shellcheck source=python_env.sh
. scripts/python_env.sh
morphdrone_python_env create
if [ $# -eq 0 ]; then set -- .; fi
echo "install.sh: pip install $* into $MORPHDRONE_PY (compiles the C++ core: 5-10 minutes" \
     "on 2 cores the first time)" >&2
"$MORPHDRONE_PY" -m pip install --quiet "${pip_args[@]}" "$@"

# `morphdrone` as the README writes it: the command of the environment just installed into
prefix="$("$MORPHDRONE_PY" -c 'import sys; print(sys.prefix)')"
ours="$("$MORPHDRONE_PY" -c 'import sysconfig; print(sysconfig.get_path("scripts"))')/morphdrone"
on_path_is_ours() {
  local exe found
  exe="$(command -v morphdrone)" || return 1
  [ "$(readlink -f "$exe")" = "$(readlink -f "$ours")" ] && return 0
  # a wrapper (a pyenv shim): ask it which environment it runs
  found="$("$exe" doctor --json 2>/dev/null |
           "$MORPHDRONE_PY" -c 'import json, sys; print(json.load(sys.stdin)["python"]["prefix"])' \
           2>/dev/null)" || return 1
  [ "$found" = "$prefix" ]
}
if [ "$(id -u)" -eq 0 ]; then bindir=/usr/local/bin; else bindir="$HOME/.local/bin"; fi
hash -r
if [ -n "$MORPHDRONE_VENV_DIR" ] || ! on_path_is_ours; then
  link="$bindir/morphdrone"
  if [ -e "$link" ] && [ ! -L "$link" ]; then
    warn "$link exists and is not a link; left as it is. This install's command is $ours"
  else
    mkdir -p "$bindir"
    ln -sfn "$ours" "$link"
    echo "install.sh: linked $link -> $ours" >&2
  fi
  case ":$PATH:" in
    *":$bindir:"*) ;;
    *) warn "$bindir is not on PATH: add it (export PATH=\"$bindir:\$PATH\") or run $ours" ;;
  esac
  hash -r
fi
if ! on_path_is_ours; then
  warn "the morphdrone found first on PATH ($(command -v morphdrone || echo none)) is not the one" \
       "just installed ($ours): put $bindir earlier on PATH or run $ours"
fi

"$MORPHDRONE_PY" -m morphdrone.cli doctor >&2
if ! "$MORPHDRONE_PY" -c 'import sys, morphdrone._core as c; sys.exit(not c.ldl_solver_available())'
then
  warn "this build has NO LDL^T linear solver: every trajectory optimisation runs on MUMPS," \
       "about 3 times slower. See 'LDL^T solver' above and docs/install.md (troubleshooting)."
fi
