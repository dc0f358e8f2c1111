#!/usr/bin/env bash
# The project's whole test suite: Rust unit and integration tests on the CPU, the GPU tests once
# per Mesa backend, lint, and (when present) the Python trainer's quick tests.
# ASCENT_REQUIRE_GPU=1 turns a missing GPU adapter into a test failure (CI sets it).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --check
cargo clippy --all-targets -- -D warnings
cargo test
for backend in gl vulkan; do
  echo "== GPU tests on WGPU_BACKEND=$backend"
  WGPU_BACKEND=$backend cargo test --test 'gpu*'
done
if [ -x scripts/ci-python.sh ]; then
  bash scripts/ci-python.sh
fi
