#!/usr/bin/env bash
# The web page in headless Chromium's WebGPU (SwiftShader): builds it (scripts/build-web.sh),
# serves the repository root on 127.0.0.1, and checks the page's forecast of the example scene
# against `ascent predict --backend cpu` (1e-4 km) and that it drew something
# (tests/browser/web.mjs). SCREENSHOT=PATH also saves a screenshot. Needs chromium, node and npm.
set -euo pipefail
cd "$(dirname "$0")/.."
# The dev profile: the page's numbers do not depend on it, and its build shares the proc macros
# the native build compiled (so does clippy's check below).
WEB_PROFILE=dev bash scripts/build-web.sh
cargo clippy --quiet --lib --target wasm32-unknown-unknown -- -D warnings
cargo build --quiet --bin ascent
out="$(mktemp -d "${TMPDIR:-/tmp}/ascent-web.XXXXXX")"
trap 'rm -rf "$out"' EXIT
target/debug/ascent predict --backend cpu examples/kbtp-sample.txt --out "$out/expected.json"
target/debug/ascent predict --backend cpu --frame 40 examples/kbtp-sample.txt --out "$out/frame40.json"
(cd tests/browser && npm ci --silent --no-audit --no-fund)
shot=()
if [ -n "${SCREENSHOT:-}" ]; then shot=(--screenshot "$SCREENSHOT"); fi
timeout 400 node tests/browser/web.mjs --expected "$out/expected.json" \
  --frame-case 40 "$out/frame40.json" --timeout-s 360 "${shot[@]}"
