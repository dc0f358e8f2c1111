#!/usr/bin/env bash
# Compiles every WGSL module, and per module the pipelines whose code differs, with Chromium's
# WebGPU (Dawn/Tint on SwiftShader), the second WGSL compiler next to naga: dumps them with
# `cargo run --example dump_wgsl` (tests/browser/README.md says which pipelines), installs the
# browser driver (tests/browser, `npm ci`) and runs the check, first on tests/browser/known-bad
# (a module) and known-bad-pipeline (a pipeline), which must fail, so a check that cannot fail
# fails. Any compiler error or warning fails. Needs Debian's `chromium` and Node.js with npm
# (.ci/run installs them); CHROMIUM=path picks another Chromium; ALL=1 compiles all 112.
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
all=()
if [ "${ALL:-0}" = 1 ]; then all=(--all); fi
cargo run --quiet --example dump_wgsl -- "$dump" "${all[@]}"
(cd tests/browser && npm ci --silent --no-audit --no-fund)
echo "-- the check on a known-bad shader must fail (it proves the check can)"
timeout 200 node tests/browser/check.mjs tests/browser/known-bad --chromium "$chromium" \
  --timeout-s 150 --expect-fail "must only be called from uniform control flow"
echo "-- a pipeline past a device limit must fail too (pipeline errors are caught, not only modules')"
timeout 200 node tests/browser/check.mjs tests/browser/known-bad-pipeline --chromium "$chromium" \
  --timeout-s 150 --expect-fail "FAIL pipeline too-wide/main WG=4096:"
echo "-- the engine's shader modules and pipelines"
timeout 900 node tests/browser/check.mjs "$dump" --chromium "$chromium" --timeout-s 840
