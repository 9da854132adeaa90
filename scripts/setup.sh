#!/usr/bin/env bash
# Install what calib needs on a fresh Debian machine: LIGGGHTS (Debian's package, with
# Open MPI), Chromium for the report test, and calib itself with its test tools.
# Usage: scripts/setup.sh [--editable]
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
if ! command -v liggghts >/dev/null || ! command -v chromium >/dev/null; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends liggghts chromium >/dev/null
fi
if [ "${1:-}" = "--editable" ]; then
  python3 -m pip install -q -e ".[dev,dask]"
else
  # a real (non-editable) install: templates and cases must ship inside the package
  python3 -m pip install -q ".[dev,dask]"
fi
