# Sourced by install.sh and test.sh: chooses the Python that morphdrone is installed into, so that
# both scripts use the same one. Sets MORPHDRONE_PY (its interpreter) and MORPHDRONE_VENV_DIR (the
# virtual environment, or empty when installing into python3 itself).
#   - python3 is a system Python (PEP 668's EXTERNALLY-MANAGED marker, as Debian's /usr/bin/python3
#     has, and not a virtual environment): a virtual environment in .venv/ of the repository, made
#     from that python3;
#   - MORPHDRONE_VENV=DIR set: a virtual environment in DIR, whatever python3 is;
#   - otherwise (pyenv, conda, an active virtual environment): python3 itself.
# `morphdrone_python_env create` also makes the virtual environment when it is missing.
morphdrone_python_env() {
  local repo base
  repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  base="$(command -v python3 || true)"
  if [ -z "$base" ]; then
    echo "morphdrone: no python3 on PATH (Debian: apt-get install python3)" >&2
    return 1
  fi
  MORPHDRONE_VENV_DIR="${MORPHDRONE_VENV:-}"
  # the marker binds outside virtual environments only (as pip reads it): a virtual environment
  # made from Debian's python3 and active in this shell is a private interpreter
  if [ -z "$MORPHDRONE_VENV_DIR" ] && "$base" -c "import os, sys, sysconfig
marker = os.path.join(sysconfig.get_path('stdlib'), 'EXTERNALLY-MANAGED')
sys.exit(not (sys.prefix == sys.base_prefix and os.path.exists(marker)))"
  then
    MORPHDRONE_VENV_DIR="$repo/.venv"
  fi
  if [ -z "$MORPHDRONE_VENV_DIR" ]; then
    MORPHDRONE_PY="$("$base" -c 'import sys; print(sys.executable)')"
    return 0
  fi
  MORPHDRONE_PY="$MORPHDRONE_VENV_DIR/bin/python"
  if [ "${1:-}" = create ] && ! "$MORPHDRONE_PY" -c "import sys" >/dev/null 2>&1; then
    echo "morphdrone: $base is a system Python; making a virtual environment in" \
         "$MORPHDRONE_VENV_DIR" >&2
    "$base" -m venv --clear "$MORPHDRONE_VENV_DIR"
    # the pip that Debian's venv bundles (23.0) lacks -C for --config-settings
    "$MORPHDRONE_PY" -m pip install --quiet --upgrade pip
  fi
}
