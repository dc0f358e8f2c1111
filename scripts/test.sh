#!/usr/bin/env bash
# The project's whole test suite: lint, every Rust test (the GPU tests on lavapipe through
# Vulkan), the GPU tests again on llvmpipe through GL, the GPU tests in the GPU kernel family
# on both and with subgroup reductions on lavapipe, every shader module and pipeline compiled
# by Chromium's WebGPU (a second WGSL compiler; needs chromium, node and npm), the web page's
# forecast in Chromium against the native CPU backend (builds for wasm32), and the Python
# trainer's quick tests when present. ASCENT_REQUIRE_GPU=1 turns a missing GPU adapter into a test failure (CI sets it);
# without it, GPU tests print SKIPPED and pass. ASCENT_REQUIRE_DUMP1090=1 does the same for the
# live-feed test's decoder (`apt-get install dump1090-mutability`).
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"  # Mesa's EGL warns on every adapter probe without it

cargo fmt --check
cargo clippy --all-targets -- -D warnings
echo "== all tests, GPU tests on WGPU_BACKEND=vulkan (lavapipe)"
WGPU_BACKEND=vulkan cargo test
echo "== GPU tests on WGPU_BACKEND=gl (llvmpipe)"
gpu_tests=()
for f in tests/gpu*.rs tests/golden.rs; do
  [ -f "$f" ] && gpu_tests+=(--test "$(basename "$f" .rs)")
done
WGPU_BACKEND=gl cargo test "${gpu_tests[@]}"
# The GPU-shaped kernel family (src/gpu/kernels.rs) forced onto the CPU adapters: the same
# parity matrix against the f64 reference, on both drivers; on lavapipe with the 8-row register
# blocks GPUs get (CPU adapters default to 4-row ones, which the llvmpipe run takes).
echo "== GPU tests with ASCENT_KERNELS=gpu on WGPU_BACKEND=vulkan (lavapipe, ASCENT_BLOCK_ROWS=8) and gl (llvmpipe)"
ASCENT_KERNELS=gpu ASCENT_BLOCK_ROWS=8 WGPU_BACKEND=vulkan cargo test "${gpu_tests[@]}"
ASCENT_KERNELS=gpu WGPU_BACKEND=gl cargo test "${gpu_tests[@]}"
# Subgroup reductions (src/gpu/variant.rs) in both families, on lavapipe: llvmpipe's GL has no
# subgroups (tests/gpu_subgroup.rs checks the refusal there).
echo "== GPU tests with ASCENT_REDUCTIONS=subgroup, both kernel families, on WGPU_BACKEND=vulkan (lavapipe)"
ASCENT_REDUCTIONS=subgroup WGPU_BACKEND=vulkan cargo test "${gpu_tests[@]}"
ASCENT_REDUCTIONS=subgroup ASCENT_KERNELS=gpu WGPU_BACKEND=vulkan cargo test "${gpu_tests[@]}"
echo "== every WGSL module and pipeline on Chromium's WebGPU (Dawn/Tint)"
bash scripts/check-wgsl-chromium.sh
echo "== the web page (WebAssembly + the browser's WebGPU) against the native CPU backend"
bash scripts/check-web.sh
if [ -x scripts/ci-python.sh ]; then
  echo "== the trainer's quick tests (Python), compared with this build's CLI"
  ASCENT_BIN="$PWD/target/debug/ascent" bash scripts/ci-python.sh
fi
