#!/usr/bin/env bash
# Ours (the WGSL engine on lavapipe and on llvmpipe, and the f64 CPU reference) against the peers
# (PyTorch eager, ONNX Runtime; torch.compile with PEERS=eager,compile,onnxruntime) on the same
# weights and inputs, with the same warm-up and repetitions, then one table with ours/peer.
#
#   scripts/bench-compare.sh                 # B = 1,8,32,256,1024,4096
#   BATCH=1,32,1024 scripts/bench-compare.sh
#
# Weights are random (default config) unless WEIGHTS=FILE; inputs are simulated tracks. Results go
# to runs/bench/ (git-ignored). Needs python3 with torch, numpy, safetensors, onnx, onnxruntime.
set -euo pipefail
cd "$(dirname "$0")/.."

BATCH=${BATCH:-1,8,32,256,1024,4096}
CPU_BATCH=${CPU_BATCH:-$BATCH}
PEERS=${PEERS:-eager,onnxruntime}
REPS=${REPS:-10}
WARMUP=${WARMUP:-3}
MIN_TIME_S=${MIN_TIME_S:-1}
MAX_TIME_S=${MAX_TIME_S:-20}
OUT=runs/bench
mkdir -p "$OUT"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

cargo build --release --quiet
ascent=target/release/ascent
timing=(--reps "$REPS" --warmup "$WARMUP" --min-time-s "$MIN_TIME_S" --max-time-s "$MAX_TIME_S")
weights=(--save-weights "$OUT/weights.safetensors")
if [ -n "${WEIGHTS:-}" ]; then weights=(--weights "$WEIGHTS"); fi
W=${WEIGHTS:-$OUT/weights.safetensors}

echo "== I/O dump for the peers' check (B=256, lavapipe)"
WGPU_BACKEND=vulkan "$ascent" bench --backend gpu --batch 256 --reps 1 --warmup 0 --min-time-s 0 \
  --dump-io "$OUT/io.safetensors" "${weights[@]}" >/dev/null

for b in vulkan:lavapipe gl:llvmpipe; do
  echo "== ours on ${b#*:} (WGPU_BACKEND=${b%%:*})"
  WGPU_BACKEND=${b%%:*} "$ascent" bench --backend gpu --batch "$BATCH" --weights "$W" "${timing[@]}" \
    --json >"$OUT/${b#*:}.json"
done
echo "== ours: the f64 CPU reference"
"$ascent" bench --backend cpu --batch "$CPU_BATCH" --weights "$W" "${timing[@]}" --json >"$OUT/cpu.json"

echo "== peers: $PEERS"
python3 training/bench_peers.py --weights "$W" --io "$OUT/io.safetensors" --batch "$BATCH" \
  --peers "$PEERS" --reps "$REPS" --warmup "$WARMUP" --min-time-s "$MIN_TIME_S" \
  --max-time-s "$MAX_TIME_S" --onnx-dir "$OUT" --json-out "$OUT/peers.json"

echo "== $(date -u +%FT%TZ), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for stat in median_ms min_ms; do
  python3 training/peers/compare.py --ours "$OUT/lavapipe.json" "$OUT/llvmpipe.json" "$OUT/cpu.json" \
    --peers "$OUT/peers.json" --stat "$stat"
done
