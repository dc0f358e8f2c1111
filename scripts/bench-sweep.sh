#!/usr/bin/env bash
# Tile (aircraft per workgroup) × workgroup size sweep of the WGSL engine on one Mesa backend,
# printing the median latency per batch size and the fastest setting per batch size.
#
#   scripts/bench-sweep.sh                            # lavapipe, tiles 1-4, workgroups 64/128/256
#   BACKEND=gl BATCH=1,32 scripts/bench-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BACKEND=${BACKEND:-vulkan}
BATCH=${BATCH:-1,32,256}
TILES=${TILES:-1 2 3 4}
WGS=${WGS:-64 128 256}
OUT=runs/bench/sweep-$BACKEND
mkdir -p "$OUT"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
cargo build --release --quiet
for t in $TILES; do
  for wg in $WGS; do
    WGPU_BACKEND=$BACKEND target/release/ascent bench --backend gpu --batch "$BATCH" --tile "$t" \
      --workgroup-size "$wg" --reps "${REPS:-5}" --warmup "${WARMUP:-1}" \
      --min-time-s "${MIN_TIME_S:-0.5}" --max-time-s "${MAX_TIME_S:-10}" --json >"$OUT/t$t-wg$wg.json"
  done
done
python3 - "$OUT" <<'PY'
import glob, json, os, sys
runs = {}
for p in sorted(glob.glob(os.path.join(sys.argv[1], "t*-wg*.json"))):
    r = json.load(open(p))
    runs[os.path.basename(p)[:-5]] = (r["detail"].split(",")[0], {x["batch"]: x["median_ms"] for x in r["results"]})
batches = sorted({b for _, m in runs.values() for b in m})
print("| tile, workgroup | path | " + " | ".join(f"B={b} ms" for b in batches) + " |")
print("|---|---|" + "---|" * len(batches))
for k, (path, m) in runs.items():
    print(f"| {k} | {path} | " + " | ".join(f"{m[b]:.3f}" for b in batches) + " |")
for b in batches:
    best = min(runs, key=lambda k: runs[k][1][b])
    print(f"fastest at B={b}: {best} ({runs[best][1][b]:.3f} ms)")
PY
