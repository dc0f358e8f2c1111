#!/usr/bin/env bash
# The Python bindings stage of scripts/test.sh (issue 23): a virtual environment with maturin,
# numpy, pandas and pytest; `pip install bindings/python` (the wheel built from source by
# maturin, abi3 for CPython >= 3.9); then the pytest suite, which compares the bindings with the
# `ascent` binary on the same tracks.
#
# The extension is built with the dev profile into the same target folder as the test build,
# so the `ascent` crate and the dependencies whose features agree are not compiled again.
# `--install-only` makes the environment and stops (scripts/test.sh can run that in the
# background while Rust compiles). Environment: PYTHON (default python3, >= 3.9), ASCENT_PY_VENV
# (default target/python-venv), CARGO_TARGET_DIR (default target/), ASCENT_BIN (the binary to
# compare against; default the dev build's).
set -euo pipefail
cd "$(dirname "$0")/.."

py=${PYTHON:-python3}
venv=$(realpath -m "${ASCENT_PY_VENV:-target/python-venv}")
"$py" -c 'import sys; assert sys.version_info >= (3, 9), "the bindings need CPython 3.9 or later"'

start=$(date +%s)
if [ ! -x "$venv/bin/python" ]; then
    "$py" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    'maturin>=1.5,<2' 'numpy>=1.21' 'pandas>=1.5' 'pytest>=7'
echo "python bindings: venv ready in $(( $(date +%s) - start )) s"
if [ "${1:-}" = "--install-only" ]; then
    exit 0
fi

# The binary the tests compare against (already built by the test stage: then a no-op).
if [ -z "${ASCENT_BIN:-}" ]; then
    cargo build --quiet --bin ascent
    ASCENT_BIN="$(realpath -m "${CARGO_TARGET_DIR:-target}")/debug/ascent"
fi
export ASCENT_BIN

# `pip install bindings/python`, as a user runs it, in the dev profile (see above) and without
# build isolation (maturin is in the venv: nothing to fetch).
build=$(date +%s)
PATH="$venv/bin:$PATH" MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/python" -m pip install --quiet \
    --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps bindings/python
echo "python bindings: wheel built and installed in $(( $(date +%s) - build )) s"
"$venv/bin/python" - <<'PY'
import pathlib, ascent, ascent._ascent as ext
so = pathlib.Path(ext.__file__).name
assert ".abi3." in so, f"the extension {so} is not an abi3 module"
print(f"python bindings: {so}, {ascent.Predictor(backend='cpu').describe()}")
PY

# Run from outside the source tree, so that the installed package is what is imported.
cd bindings/python/tests
"$venv/bin/python" -m pytest -q -p no:cacheprovider .
echo "python bindings: $(( $(date +%s) - start )) s in all"
