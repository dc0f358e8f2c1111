#!/usr/bin/env bash
# The project's whole test suite, stage by stage, each stage's wall time in a table at the end
# (printed on failure too). Every test is built once (one profile, `cargo test --no-run`) and
# each piece of coverage is paid for once:
#
# - lint, then every Rust test, the GPU tests on lavapipe through Vulkan in the default variant
#   (the CPU kernel family on a CPU adapter, f32 weights, workgroup reductions): the full parity
#   matrix, stage by stage;
# - every other variant that runs here (driver: llvmpipe through GL; kernel family: the GPU one,
#   8-row blocks on lavapipe, 4-row on llvmpipe; reductions: subgroups in both families on
#   lavapipe) on what differs: every op against its CPU twin (tests/gpu_ops.rs) and one forward
#   per shape class, stage by stage (tests/gpu_forward.rs, `shape_class_*`); on GL also the f16
#   weights, the subgroup refusal and the golden fixtures;
# - every shader module, and per module the pipelines whose code differs, compiled by Chromium's
#   WebGPU (a second WGSL compiler; needs chromium, node and npm);
# - the web page's forecast in Chromium against the native CPU backend (builds for wasm32);
# - the live map of `watch --http` in Chromium on a replay, its counts against the JSONL;
# - aarch64: the cross build, the numerical tests under qemu-aarch64 and its forecasts against
#   the x86-64 build's (scripts/check-aarch64.sh); the Debian packages built, linted, installed,
#   verified and purged (scripts/check-deb.sh);
# - the Python trainer's quick tests when present (its packages download while Rust compiles);
# - the Python bindings: `pip install bindings/python` (dev profile, sharing the test build's
#   artifacts), then their pytest suite against the CLI;
# - the C ABI (capi/): the header's staleness, its tests, `install-c.sh`, the C and C++ examples
#   built with pkg-config against the CLI's outputs and under Valgrind (scripts/ci-c.sh).
#
# ASCENT_REQUIRE_GPU=1 turns a missing GPU adapter into a test failure (CI sets it); without it,
# GPU tests print SKIPPED and pass. ASCENT_REQUIRE_DUMP1090=1 does the same for the live-feed
# test's decoder (`apt-get install dump1090-mutability`).
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"  # Mesa's EGL warns on every adapter probe without it

# The stage table: one "seconds|status|name" row per stage, printed however the script ends.
rows=()
start=$SECONDS
setup_s=0
if [ -n "${ASCENT_SETUP_S:-}" ]; then  # .ci/run's installs, before this script
  setup_s=$ASCENT_SETUP_S
  rows+=("$setup_s|ok|install (.ci/run: apt-get update, Mesa, Chromium, dump1090)")
fi
# Free disk, in GB, where the build writes: printed at the start and in the table, since a full
# disk fails a stage with an error that names only the file being written.
free_gb() { df -Pk . | awk 'NR == 2 { printf "%.1f", $4 / 1048576 }'; }
free_at_start=$(free_gb)
echo "== disk: ${free_at_start} GB free at the start (a clean run needs about 9 GB)"
if awk -v f="$free_at_start" 'BEGIN { exit !(f < 10) }'; then
  echo "warning: less than 10 GB free; a clean run may fail with 'No space left on device'" >&2
fi
print_table() {
  local rc=$? row secs status name
  # A download still running after a failure is not left behind.
  if [ -n "${python_install:-}" ]; then kill "$python_install" 2>/dev/null || true; fi
  if [ -n "${bindings_install:-}" ]; then kill "$bindings_install" 2>/dev/null || true; fi
  rm -f "${python_log:-}" "${bindings_log:-}"  # printed above where a stage needed them
  echo
  echo "== stage wall times (scripts/test.sh; $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'); disk free: ${free_at_start} GB at the start, $(free_gb) GB now)"
  printf '%8s  %-6s  %s\n' seconds status stage
  for row in "${rows[@]}"; do
    IFS='|' read -r secs status name <<<"$row"
    printf '%8s  %-6s  %s\n' "$secs" "$status" "$name"
  done
  printf '%8s  %-6s  %s\n' "$((SECONDS - start + setup_s))" "$([ "$rc" = 0 ] && echo ok || echo FAILED)" "total"
}
trap print_table EXIT

# stage NAME COMMAND...: runs COMMAND as one stage; a failure ends the suite (after the table).
stage() {
  local name=$1 t0=$SECONDS rc=0
  shift
  echo "== $name"
  "$@" || rc=$?
  rows+=("$((SECONDS - t0))|$([ "$rc" = 0 ] && echo ok || echo FAILED)|$name")
  return "$rc"
}

# The trainer's pinned packages (a few GB with torch's CUDA libraries) download in the
# background while Rust compiles: the network and the CPUs are not the bottleneck of each other.
python_log="$(mktemp "${TMPDIR:-/tmp}/ascent-pip.XXXXXX")"
python_install=""
if [ -x scripts/ci-python.sh ]; then
  bash scripts/ci-python.sh --install-only >"$python_log" 2>&1 &
  python_install=$!
fi

# The Python bindings' build tools (maturin, numpy, pandas, pytest), also in the background.
bindings_log="$(mktemp "${TMPDIR:-/tmp}/ascent-bindings-pip.XXXXXX")"
bash scripts/ci-python-bindings.sh --install-only >"$bindings_log" 2>&1 &
bindings_install=$!

# with VAR=VALUE... COMMAND...: COMMAND (a function too) with those variables, in a subshell.
with() {
  local vars=()
  while [[ "$1" == *=* ]]; do
    vars+=("$1")
    shift
  done
  (export "${vars[@]}" && "$@")
}

# Variant runs: every op against its CPU twin, and one forward per shape class stage by stage.
# (Stages run under `||`, where `set -e` is off: every step is chained with `&&`.)
variant_tests() {
  cargo test --test gpu_ops && cargo test --test gpu_forward shape_class
}

# On GL, what else depends on the driver: the f16 weights' forward, the refusal of subgroups
# (llvmpipe's GL has none) and the golden fixtures of the real weights.
gl_tests() {
  variant_tests && cargo test --test gpu_f16 --test gpu_subgroup --test golden
}

# Builds everything the stages run, once: the tests, the examples and the binaries (the scripts
# later run `cargo run --example`, `cargo build --bin`, target/debug/ascent). A plain build right
# after must compile nothing: if a dev-dependency turned on a feature the normal build lacks, it
# would build wgpu and naga a second time (Cargo.toml pins those features).
build_all() {
  cargo test --no-run || return
  local out
  out="$(cargo build --bins 2>&1)" || { echo "$out" >&2; return 1; }
  if grep -q "Compiling" <<<"$out"; then
    echo "$out" >&2
    echo "cargo build recompiled crates after cargo test --no-run: the normal and the test build resolve different features (compare cargo tree -e no-dev -f '{p} {f}' with cargo tree -f '{p} {f}')" >&2
    return 1
  fi
}

python_tests() {
  local rc=0
  wait "$python_install" || rc=$?
  if [ "$rc" != 0 ]; then
    cat "$python_log" >&2
    echo "the trainer's packages did not install (exit $rc)" >&2
    return "$rc"
  fi
  ASCENT_BIN="$PWD/target/debug/ascent" bash scripts/ci-python.sh
}

python_bindings() {
  local rc=0
  wait "$bindings_install" || rc=$?
  bindings_install=""
  if [ "$rc" != 0 ]; then
    cat "$bindings_log" >&2
    echo "the bindings' packages did not install (exit $rc)" >&2
    return "$rc"
  fi
  ASCENT_BIN="$PWD/target/debug/ascent" bash scripts/ci-python-bindings.sh
}

stage "format (cargo fmt --all --check)" cargo fmt --all --check
stage "lint (cargo clippy --all-targets; the bindings' crates and the aarch64 target too)" \
  bash -c 'cargo clippy --all-targets -- -D warnings && cargo clippy -p ascent-python --all-targets -- -D warnings && cargo clippy -p ascent-capi --all-targets -- -D warnings && cargo clippy --target aarch64-unknown-linux-gnu --all-targets -- -D warnings'
stage "build every test, example and binary (one profile)" build_all
stage "all tests, GPU tests on lavapipe (Vulkan): the default variant, full matrix" \
  with WGPU_BACKEND=vulkan cargo test
stage "variant: llvmpipe (GL), cpu kernels" with WGPU_BACKEND=gl gl_tests
stage "variant: lavapipe, gpu kernels, 8-row blocks" \
  with ASCENT_KERNELS=gpu ASCENT_BLOCK_ROWS=8 WGPU_BACKEND=vulkan variant_tests
stage "variant: llvmpipe (GL), gpu kernels, 4-row blocks" \
  with ASCENT_KERNELS=gpu WGPU_BACKEND=gl variant_tests
stage "variant: lavapipe, cpu kernels, subgroup reductions" \
  with ASCENT_REDUCTIONS=subgroup WGPU_BACKEND=vulkan variant_tests
stage "variant: lavapipe, gpu kernels, subgroup reductions" \
  with ASCENT_REDUCTIONS=subgroup ASCENT_KERNELS=gpu WGPU_BACKEND=vulkan variant_tests
stage "every WGSL module on Chromium's WebGPU (Dawn/Tint)" bash scripts/check-wgsl-chromium.sh
stage "the web page (WebAssembly + WebGPU) against the native CPU backend" bash scripts/check-web.sh
stage "the live map of watch --http in Chromium, against the JSONL of the same updates" \
  bash scripts/check-live-map.sh
stage "aarch64: cross build, numerical tests and forecasts under qemu-aarch64 against x86-64" \
  bash scripts/check-aarch64.sh
stage "the Debian packages (amd64, arm64): build, lintian, install, verify, purge" \
  with PROFILE=dev bash scripts/check-deb.sh
if [ -n "$python_install" ]; then
  stage "the trainer's quick tests (Python), against this build's CLI" python_tests
fi
stage "the Python bindings: pip install bindings/python, pytest against the CLI" python_bindings
stage "the C ABI: header staleness, capi tests, install-c.sh, C/C++ examples against the CLI and under Valgrind" \
  with ASCENT_BIN="$PWD/target/debug/ascent" bash scripts/ci-c.sh
