#!/usr/bin/env bash
# Install what calib needs on a fresh Debian machine: LIGGGHTS (Debian's package, with
# Open MPI), Chromium for the report test, and calib itself with its test tools.
# Usage: scripts/setup.sh [--editable]
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
if ! command -v liggghts >/dev/null || ! command -v chromium >/dev/null || ! python3 -m pip --version >/dev/null 2>&1; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends liggghts chromium python3-pip >/dev/null
fi
# Debian 12's own python3 is "externally managed" (PEP 668) and pip refuses to install into
# it; calib goes there anyway, as on any machine given over to it (a virtual environment
# would leave `calib` and `python3 -m pytest` off the PATH that make and the docs use)
export PIP_BREAK_SYSTEM_PACKAGES=1
# the distribution was called "calib" before (an unrelated project on PyPI has that name too):
# both would provide the `calib` import, so the old one goes
if python3 -m pip show calib >/dev/null 2>&1; then
  python3 -m pip uninstall -y -q calib
fi
if [ "${1:-}" = "--editable" ]; then
  python3 -m pip install -q -e ".[dev,dask]"
else
  # a real (non-editable) install: templates and cases must ship inside the package
  python3 -m pip install -q ".[dev,dask]"
fi
