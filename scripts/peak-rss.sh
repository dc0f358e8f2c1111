#!/usr/bin/env bash
# Peak resident memory of `ascent predict` on a scene of N aircraft (default 5000), per backend.
# The scene is SIMULATED: straight tracks at 60-120 kt in random directions within 10 km of KBTP,
# written to runs/rss/ (git-ignored) by a seeded generator, so every run reads the same file.
#
#   scripts/peak-rss.sh                 # N=5000, BACKENDS=cpu,reference
#   N=20000 BACKENDS=cpu scripts/peak-rss.sh
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-5000}
BACKENDS=${BACKENDS:-cpu,reference}
OUT=runs/rss
mkdir -p "$OUT"
scene="$OUT/scene-$N.txt"

cargo build --release --quiet
python3 - "$N" "$scene" <<'PY'
import math, random, sys
n, path = int(sys.argv[1]), sys.argv[2]
rng = random.Random(7)
rows = []
for a in range(n):
    x, y, z = rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0.4, 1.5)
    h = rng.uniform(0, 2 * math.pi)
    v = rng.uniform(0.031, 0.062)  # km/s: 60-120 kt
    for t in range(11):
        rows.append((t, a + 1, x + v * t * math.cos(h), y + v * t * math.sin(h), z))
rows.sort()
with open(path + ".tmp", "w") as f:
    for t, a, x, y, z in rows:
        f.write(f"{t} {a} {x:.4f} {y:.4f} {z:.4f}\n")
import os
os.replace(path + ".tmp", path)
PY
echo "scene: $scene ($N aircraft, 11 frames, SIMULATED)"
IFS=, read -ra bs <<<"$BACKENDS"
for b in "${bs[@]}"; do
  /usr/bin/time -f "%M KiB peak RSS, %e s wall" -o "$OUT/time-$b.txt" \
    target/release/ascent predict --backend "$b" --out "$OUT/forecast-$b.json" "$scene" 2>"$OUT/stderr-$b.txt"
  echo "backend $b: $(cat "$OUT/time-$b.txt") ($(tail -1 "$OUT/stderr-$b.txt"))"
done
