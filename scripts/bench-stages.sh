#!/usr/bin/env bash
# Per-stage cost of the fused forward pass: the fastest call (least disturbed on a shared machine) of the plan truncated to its first
# N entries, N = 0 (an empty dispatch: upload, dispatch, readback overhead) .. all, and each
# entry's increment. Profiling only (truncated plans compute nothing useful).
#
#   scripts/bench-stages.sh                  # lavapipe, B=1, default tile and workgroup size
#   BACKEND=gl BATCH=32 scripts/bench-stages.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BACKEND=${BACKEND:-vulkan}
BATCH=${BATCH:-1}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
cargo build --release --quiet
n=$(WGPU_BACKEND=$BACKEND target/release/ascent bench --backend gpu --batch 1 --reps 1 --warmup 0 \
  --min-time-s 0 --json | python3 -c 'import json,sys,re; print(re.search(r"(\d+) plan entries", json.load(sys.stdin)["detail"]).group(1))')
prev=0
printf "%8s %12s %12s\n" stages min_ms increment
for s in $(seq 0 "$n"); do
  ms=$(WGPU_BACKEND=$BACKEND target/release/ascent bench --backend gpu --batch "$BATCH" --stages "$s" \
    --reps "${REPS:-10}" --warmup 2 --min-time-s "${MIN_TIME_S:-0.3}" --json \
    | python3 -c 'import json,sys; print(json.load(sys.stdin)["results"][0]["min_ms"])')
  python3 -c "print(f'{$s:>8} {$ms:>12.3f} {$ms - $prev:>12.3f}')"
  prev=$ms
done
