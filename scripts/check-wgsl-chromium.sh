#!/usr/bin/env bash
# Compiles every WGSL module and compute pipeline the engine can build with Chromium's WebGPU
# (Dawn/Tint on SwiftShader), the second WGSL compiler next to naga: dumps them with
# `cargo run --example dump_wgsl`, installs the browser driver (tests/browser, `npm ci`) and runs
# the check, first on tests/browser/known-bad (which must fail, so a check that cannot fail
# fails). Any compiler error or warning fails. Needs Debian's `chromium` and Node.js with npm
# (.ci/run installs them); CHROMIUM=path picks another Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."

chromium="${CHROMIUM:-/usr/bin/chromium}"
for tool in node npm "$chromium"; do
  if ! command -v "$tool" >/dev/null; then
    echo "check-wgsl-chromium: $tool not found; install it (apt-get install chromium nodejs npm)" >&2
    exit 1
  fi
done

dump="$(mktemp -d "${TMPDIR:-/tmp}/ascent-wgsl.XXXXXX")"
trap 'rm -rf "$dump"' EXIT
cargo run --quiet --example dump_wgsl -- "$dump"
(cd tests/browser && npm ci --silent --no-audit --no-fund)
echo "-- the check on a known-bad shader must fail (it proves the check can)"
timeout 200 node tests/browser/check.mjs tests/browser/known-bad --chromium "$chromium" \
  --timeout-s 150 --expect-fail "must only be called from uniform control flow"
echo "-- the engine's shader modules and pipelines"
timeout 900 node tests/browser/check.mjs "$dump" --chromium "$chromium" --timeout-s 840
