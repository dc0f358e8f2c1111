#!/usr/bin/env bash
# Ours against the peers (PyTorch eager and ONNX Runtime, both running the trainer's model; add
# torch.compile with PEERS=eager,compile,onnxruntime) in one run, on the same weights and inputs,
# with the same warm-up and repetitions, then one table with ours/peer and the GFLOP/s.
#
#   scripts/bench-compare.sh                          # ours: the native CPU backend
#   OURS=cpu,reference,lavapipe,llvmpipe BATCH=1,32 scripts/bench-compare.sh
#
# Ours: `cpu` (native f32), `reference` (f64), `lavapipe` / `llvmpipe` (the WGSL engine on Mesa's
# CPU drivers, slow: use small BATCH), `gpu` (the WGSL engine on the default adapter). The peers
# are checked against the native CPU backend's outputs first (1e-4 km) and refuse to be timed
# otherwise. Weights are random (default config) unless WEIGHTS=FILE; inputs are simulated tracks.
# Results go to runs/bench/ (git-ignored). Needs python3 with torch, numpy, safetensors, onnx,
# onnxruntime (training/requirements-bench.txt; training/.venv is used when it exists).
set -euo pipefail
cd "$(dirname "$0")/.."

BATCH=${BATCH:-1,8,32,256,1024,4096}
OURS=${OURS:-cpu}
PEERS=${PEERS:-eager,onnxruntime}
REPS=${REPS:-10}
WARMUP=${WARMUP:-3}
MIN_TIME_S=${MIN_TIME_S:-1}
MAX_TIME_S=${MAX_TIME_S:-20}
PY=${PYTHON:-python3}
[ -z "${PYTHON:-}" ] && [ -x training/.venv/bin/python ] && PY=training/.venv/bin/python
OUT=runs/bench
mkdir -p "$OUT"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

cargo build --release --quiet
ascent=target/release/ascent
timing=(--reps "$REPS" --warmup "$WARMUP" --min-time-s "$MIN_TIME_S" --max-time-s "$MAX_TIME_S")
weights=(--save-weights "$OUT/weights.safetensors")
if [ -n "${WEIGHTS:-}" ]; then weights=(--weights "$WEIGHTS"); fi
W=${WEIGHTS:-$OUT/weights.safetensors}

echo "== I/O dump for the peers' check (B=256, native CPU backend)"
"$ascent" bench --backend cpu --batch 256 --reps 1 --warmup 0 --min-time-s 0 \
  --dump-io "$OUT/io.safetensors" "${weights[@]}" >/dev/null

files=()
IFS=, read -ra ours <<<"$OURS"
for o in "${ours[@]}"; do
  case "$o" in
    cpu | reference | gpu) env=() backend=$o ;;
    lavapipe) env=(WGPU_BACKEND=vulkan) backend=gpu ;;
    llvmpipe) env=(WGPU_BACKEND=gl) backend=gpu ;;
    *) echo "bench-compare: unknown OURS entry '$o' (cpu, reference, gpu, lavapipe, llvmpipe)" >&2; exit 2 ;;
  esac
  echo "== ours: $o"
  env "${env[@]}" "$ascent" bench --backend "$backend" --batch "$BATCH" --weights "$W" "${timing[@]}" \
    --json >"$OUT/$o.json"
  files+=("$OUT/$o.json")
done

echo "== peers: $PEERS"
"$PY" training/bench_peers.py --weights "$W" --io "$OUT/io.safetensors" --batch "$BATCH" \
  --peers "$PEERS" --reps "$REPS" --warmup "$WARMUP" --min-time-s "$MIN_TIME_S" \
  --max-time-s "$MAX_TIME_S" --onnx-dir "$OUT" --json-out "$OUT/peers.json"

echo "== $(date -u +%FT%TZ), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for stat in median_ms min_ms; do
  "$PY" training/peers/compare.py --ours "${files[@]}" --peers "$OUT/peers.json" --stat "$stat"
done
