#!/usr/bin/env bash
# include/ascent.h, the C ABI's header, generated from capi/src by cbindgen (capi/cbindgen.toml)
# and checked in. `scripts/c-header.sh` writes it; `scripts/c-header.sh --check` fails, with the
# difference, when the checked-in one is not what the sources make (CI runs that).
#
# The header depends on cbindgen's version, so one is pinned: CBINDGEN (default: the one in
# CBINDGEN_ROOT/bin, else on PATH) must be it. `--install` installs it first when missing
# (`cargo install cbindgen --locked` into CBINDGEN_ROOT, default target/tools); `--install-only`
# does only that (scripts/test.sh can run it in the background while Rust compiles).
set -euo pipefail
cd "$(dirname "$0")/.."

CBINDGEN_VERSION=0.29.4
root=$(realpath -m "${CBINDGEN_ROOT:-${CARGO_TARGET_DIR:-target}/tools}")
check=0
install=0
only=0
for a in "$@"; do
    case "$a" in
        --check) check=1 ;;
        --install) install=1 ;;
        --install-only) install=1; only=1 ;;
        *) echo "usage: scripts/c-header.sh [--check] [--install | --install-only]" >&2; exit 2 ;;
    esac
done

cbindgen=${CBINDGEN:-}
if [ -z "$cbindgen" ]; then
    if [ -x "$root/bin/cbindgen" ]; then
        cbindgen="$root/bin/cbindgen"
    else
        cbindgen=$(command -v cbindgen || true)
    fi
fi
have=""
if [ -n "$cbindgen" ]; then
    have=$("$cbindgen" --version | awk '{print $2}')
fi
if [ "$have" != "$CBINDGEN_VERSION" ]; then
    if [ "$install" = 1 ]; then
        cargo install --quiet cbindgen --locked --version "$CBINDGEN_VERSION" --root "$root"
        cbindgen="$root/bin/cbindgen"
    else
        echo "c-header: needs cbindgen $CBINDGEN_VERSION (found: ${have:-none}); run scripts/c-header.sh --install, or:" >&2
        echo "  cargo install cbindgen --locked --version $CBINDGEN_VERSION --root $root" >&2
        exit 1
    fi
fi

if [ "$only" = 1 ]; then
    echo "c-header: cbindgen $CBINDGEN_VERSION at $cbindgen"
    exit 0
fi

out=$(mktemp "${TMPDIR:-/tmp}/ascent-h.XXXXXX")
trap 'rm -f "$out"' EXIT
"$cbindgen" --quiet --config capi/cbindgen.toml --crate ascent-capi --output "$out" capi

if [ "$check" = 1 ]; then
    if ! diff -u include/ascent.h "$out"; then
        echo "include/ascent.h is stale: run scripts/c-header.sh and commit it" >&2
        exit 1
    fi
    echo "c-header: include/ascent.h is what capi/src makes (cbindgen $CBINDGEN_VERSION)"
else
    cp "$out" include/ascent.h
    echo "c-header: wrote include/ascent.h (cbindgen $CBINDGEN_VERSION)"
fi
