#!/usr/bin/env bash
# aarch64 (Raspberry Pi 4/5 and other 64-bit ARM boards), cross-built here and run under qemu:
#   1. `cargo build --target aarch64-unknown-linux-gnu` (dev profile) with Debian's cross linker;
#   2. the numerical tests on the aarch64 build: the native CPU backend's kernels against their
#      f64 twins on every SIMD path and its results bit-identical across thread counts
#      (tests/native.rs: NEON and portable on aarch64), the reference's hand-worked cases
#      (tests/cpu_reference.rs) and the PyTorch golden outputs through the reference and the
#      native backend (tests/golden.rs). Left out, for time (under qemu they take 36, 34 and
#      190 s; x86 runs them): tests/native.rs's end-to-end batches against the reference and the
#      thread counts at 333 aircraft. No GPU test (qemu has no adapter);
#   3. `ascent predict --backend cpu examples/kbtp-sample.txt`, aarch64 against x86-64: every
#      position within 1e-4 km and every probability within 1e-5 (docs/MODEL.md's tolerances), and
#      the aarch64 stderr names the NEON path;
#   4. a `watch --sbs-file` replay of SIMULATED traffic (--backend cpu, --speed max), its JSONL
#      forecasts aarch64 against x86-64 with the same tolerances, update by update.
# Needs gcc-aarch64-linux-gnu, libc6-dev-arm64-cross, qemu-user and `rustup target add
# aarch64-unknown-linux-gnu`. WORK=DIR keeps the outputs there (else a temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu
sysroot=/usr/aarch64-linux-gnu
for tool in aarch64-linux-gnu-gcc qemu-aarch64 python3; do
  command -v "$tool" >/dev/null || {
    echo "check-aarch64: no $tool (apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user python3)" >&2
    exit 2
  }
done
rustup target list --installed 2>/dev/null | grep -qx "$target" || {
  echo "check-aarch64: no Rust standard library for $target (rustup target add $target)" >&2
  exit 2
}
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L $sysroot"
# qemu's default CPU model (`max`) has NEON, as every aarch64 board does.
target_dir=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
work=${WORK:-$(mktemp -d "${TMPDIR:-/tmp}/ascent-aarch64.XXXXXX")}
mkdir -p "$work"
[ -n "${WORK:-}" ] || trap 'rm -rf "$work"' EXIT
start=$SECONDS
say() { echo "== $* ($((SECONDS - start)) s)"; }

say "1/4 cross build ($target, dev profile: the binary and the test binaries) and the host binary"
tests=(--test native --test cpu_reference --test golden)
# One build: `cargo test --no-run` builds the binary beside the tests that run it.
cargo test --quiet --no-run --target "$target" "${tests[@]}"
cargo build --quiet --bin ascent
arm="qemu-aarch64 -L $sysroot $target_dir/$target/debug/ascent"
x86="$target_dir/debug/ascent"

say "2/4 numerical tests under qemu-aarch64 (native vs reference, reference, golden; GPU tests skipped)"
cargo test --quiet --target "$target" "${tests[@]}" -- --skip gpu \
  --skip default_config_for_batches --skip short_and_long_histories \
  --skip same_results_whatever_the_thread_count_at_333

say "3/4 predict examples/kbtp-sample.txt, aarch64 vs x86-64"
$arm predict --backend cpu examples/kbtp-sample.txt >"$work/predict-arm.json" 2>"$work/predict-arm.err"
"$x86" predict --backend cpu examples/kbtp-sample.txt >"$work/predict-x86.json" 2>"$work/predict-x86.err"
grep -q "native f32, .* Neon" "$work/predict-arm.err" || {
  echo "FAIL: the aarch64 build did not run its NEON path:" >&2
  cat "$work/predict-arm.err" >&2
  exit 1
}
grep -m1 '^backend:' "$work/predict-arm.err"

say "4/4 watch --sbs-file replay (SIMULATED, --backend cpu, --speed max), aarch64 vs x86-64"
"$x86" simulate --sbs "$work/replay.sbs" --hours 0.05 --max-aircraft 6 --seed 7 2>/dev/null
$arm watch --sbs-file "$work/replay.sbs" --speed max --backend cpu --out-jsonl "$work/watch-arm.jsonl" 2>"$work/watch-arm.err"
"$x86" watch --sbs-file "$work/replay.sbs" --speed max --backend cpu --out-jsonl "$work/watch-x86.jsonl" 2>"$work/watch-x86.err"

python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
KM, PROB = 1e-4, 1e-5  # docs/MODEL.md: positions within 1e-4 km, probabilities within 1e-5

def aircraft(doc):
    """{id: [(mode, probability, [[t, x, y, z], ...]), ...]} of one predict output or JSONL line."""
    return {a["id"]: [(m["mode"], m["probability"], m["points"]) for m in a["modes"]]
            for a in doc["aircraft"]}

def compare(what, arm, x86, worst):
    if arm.keys() != x86.keys():
        raise SystemExit(f"FAIL: {what}: aarch64 forecast {sorted(arm)}, x86-64 {sorted(x86)}")
    for i in arm:
        if len(arm[i]) != len(x86[i]):
            raise SystemExit(f"FAIL: {what}: aircraft {i} has {len(arm[i])} modes on aarch64, {len(x86[i])} on x86-64")
        for (ma, pa, pts_a), (mx, px, pts_x) in zip(arm[i], x86[i]):
            if ma != mx:
                raise SystemExit(f"FAIL: {what}: aircraft {i}: mode {ma} on aarch64 where x86-64 has {mx}")
            worst[1] = max(worst[1], abs(pa - px))
            for a, x in zip(pts_a, pts_x):
                if a[0] != x[0]:
                    raise SystemExit(f"FAIL: {what}: aircraft {i} mode {ma}: step at {a[0]} s vs {x[0]} s")
                worst[0] = max(worst[0], max(abs(u - v) for u, v in zip(a[1:], x[1:])))
            if worst[0] > KM or worst[1] > PROB:
                raise SystemExit(f"FAIL: {what}: aircraft {i} mode {ma}: worst so far {worst[0]:.2e} km, {worst[1]:.2e} in probability")

worst = [0.0, 0.0]
compare("predict", aircraft(json.load(open(f"{work}/predict-arm.json"))),
        aircraft(json.load(open(f"{work}/predict-x86.json"))), worst)
print(f"predict: {len(aircraft(json.load(open(f'{work}/predict-x86.json'))))} aircraft, "
      f"max difference {worst[0]:.2e} km, {worst[1]:.2e} in probability")

arm = [json.loads(l) for l in open(f"{work}/watch-arm.jsonl")]
x86 = [json.loads(l) for l in open(f"{work}/watch-x86.jsonl")]
if len(arm) != len(x86) or not x86:
    raise SystemExit(f"FAIL: watch: {len(arm)} updates on aarch64, {len(x86)} on x86-64")
worst, forecasts = [0.0, 0.0], 0
for a, x in zip(arm, x86):
    if a["time_s"] != x["time_s"]:
        raise SystemExit(f"FAIL: watch: update at {a['time_s']} on aarch64 where x86-64 has {x['time_s']}")
    compare(f"watch update at {x['time_s']}", aircraft(a), aircraft(x), worst)
    forecasts += len(x["aircraft"])
if forecasts == 0:
    raise SystemExit("FAIL: watch: the replay forecast no aircraft")
if "Neon" not in arm[-1]["status"]["backend"]:
    raise SystemExit(f"FAIL: watch's status.backend on aarch64 is {arm[-1]['status']['backend']!r}")
print(f"watch: {len(x86)} updates, {forecasts} forecasts, max difference {worst[0]:.2e} km, "
      f"{worst[1]:.2e} in probability; status.backend {arm[-1]['status']['backend']!r}")
PY
say "ok"
