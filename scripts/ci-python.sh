#!/usr/bin/env bash
# Installs the trainer's pinned requirements and runs its quick test suite (< 60 s after install).
# Usage: scripts/ci-python.sh [--install-only]   (from anywhere; CI runs it as root on a clean
# machine; scripts/test.sh runs --install-only in the background while Rust compiles, then this)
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
# torch's wheel and its CUDA libraries are a few GB: a dropped connection is resumed many times
# over, and the whole install is tried again after a pause (a CI run once lost its download at
# 77 MB of 539 MB after pip's default five resumes).
pip_install() {
  local try resume=()
  # --resume-retries is new in pip 25.1: the venv's first pip (the system's) does not know it.
  if "$VENV/bin/python" -m pip install --help | grep -q -- --resume-retries; then
    resume=(--resume-retries 40)
  fi
  for try in 1 2 3 4; do
    if "$VENV/bin/python" -m pip install --quiet --retries 10 --timeout 60 "${resume[@]}" "$@"; then
      return 0
    fi
    echo "pip install $* failed (try $try of 4); again in $((try * 20)) s" >&2
    sleep $((try * 20))
  done
  return 1
}
pip_install --upgrade pip
pip_install -r training/requirements.txt
if [ "${1:-}" = "--install-only" ]; then
  exit 0
fi
if [ -z "${ASCENT_BIN:-}" ] && [ -x target/release/ascent ]; then
  export ASCENT_BIN="$PWD/target/release/ascent"
fi
echo "ASCENT_BIN=${ASCENT_BIN:-<unset: the Rust CLI comparison will skip>}"
cd training
exec ../$VENV/bin/python -m pytest -q --durations=8 tests
