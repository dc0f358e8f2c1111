#!/usr/bin/env bash
# Builds the web page's WebAssembly module: the crate for wasm32-unknown-unknown (wgpu's WebGPU
# backend), then wasm-bindgen's JavaScript glue into web/pkg/ (git-ignored). Serve the repository
# root with any static server and open /web/index.html, e.g.
#
#   scripts/build-web.sh && python3 -m http.server -b 127.0.0.1 8000   # http://127.0.0.1:8000/web/
#
# Installs what it lacks: the rustup target, and the wasm-bindgen CLI at the version Cargo.lock
# pins for the wasm-bindgen crate (they must match).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
want=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p')
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  echo "installing wasm-bindgen-cli $want (Cargo.lock's wasm-bindgen; found: ${have:-none})"
  cargo install wasm-bindgen-cli --version "$want"
fi
cargo build --lib --release --target wasm32-unknown-unknown
rm -rf web/pkg.tmp
wasm-bindgen --target web --no-typescript --out-dir web/pkg.tmp \
  target/wasm32-unknown-unknown/release/ascent.wasm
rm -rf web/pkg
mv web/pkg.tmp web/pkg
echo "built web/pkg ($(du -sh web/pkg | cut -f1)); serve the repository root and open /web/index.html"
