#!/usr/bin/env bash
# Builds the web page's WebAssembly module: the crate for wasm32-unknown-unknown (wgpu's WebGPU
# backend), then wasm-bindgen's JavaScript glue into web/pkg/ (git-ignored). Serve the repository
# root with any static server and open /web/index.html, e.g.
#
#   scripts/build-web.sh && python3 -m http.server -b 127.0.0.1 8000   # http://127.0.0.1:8000/web/
#
# WEB_PROFILE=dev builds it in the dev profile (CI's check). Installs what it lacks: the rustup
# target, and the wasm-bindgen CLI at the version Cargo.lock pins for the wasm-bindgen crate
# (they must match).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
want=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p')
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  echo "installing wasm-bindgen-cli $want (Cargo.lock's wasm-bindgen; found: ${have:-none})"
  # Only the `wasm-bindgen` binary, without the TLS stack its test runner downloads drivers with
  # (aws-lc's C build was half of this install's minutes).
  # --debug: it compiles in half the time and still binds the module in about a second.
  cargo install wasm-bindgen-cli --version "$want" --no-default-features --bin wasm-bindgen --debug
fi
# WEB_PROFILE=dev (scripts/check-web.sh) builds the test profile's way: its proc macros are the
# ones the native build already compiled. The default, release, is the page to serve.
profile="${WEB_PROFILE:-release}"
case "$profile" in
  release) dir=release ;;
  dev) dir=debug ;;
  *) echo "WEB_PROFILE=$profile: release or dev" >&2; exit 1 ;;
esac
cargo build --lib --profile "$profile" --target wasm32-unknown-unknown
rm -rf web/pkg.tmp
wasm-bindgen --target web --no-typescript --out-dir web/pkg.tmp \
  "target/wasm32-unknown-unknown/$dir/ascent.wasm"
rm -rf web/pkg
mv web/pkg.tmp web/pkg
echo "built web/pkg ($(du -sh web/pkg | cut -f1)); serve the repository root and open /web/index.html"
