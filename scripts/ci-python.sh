#!/usr/bin/env bash
# Installs the trainer's pinned requirements and runs its quick test suite (< 60 s after install).
# Usage: scripts/ci-python.sh   (from anywhere; CI runs it as root on a clean machine)
# Env: PYTHON (default python3); ASCENT_BIN, the Rust binary for the CLI comparison (default
# target/release/ascent when built; without one that test skips); PIP_INDEX_URL / PIP_EXTRA_INDEX_URL
# as usual for pip.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
VENV=training/.venv
# A venv keeps the pins away from the system packages (and from PEP 668 refusals).
if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --upgrade pip
"$VENV/bin/python" -m pip install --quiet -r training/requirements.txt
if [ -z "${ASCENT_BIN:-}" ] && [ -x target/release/ascent ]; then
  export ASCENT_BIN="$PWD/target/release/ascent"
fi
echo "ASCENT_BIN=${ASCENT_BIN:-<unset: the Rust CLI comparison will skip>}"
cd training
exec ../$VENV/bin/python -m pytest -q tests
