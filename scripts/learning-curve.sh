#!/usr/bin/env bash
# The learning curve of a field's own recording (docs/EVAL.md, "Learning curve"): minFDE_5 over
# constant velocity's on a later day, against how many hours of the field's own traffic the
# delivered model of scripts/new-airport.sh saw (from the embedded generalist). SIMULATED: a
# made-up field (`ascent simulate --fields 1 --seed FIELD_SEED`, not one the generalist trained
# on), DAYS days of DAY_HOURS hours, each day its own seed (so its own wind, and with it the runway
# in use) and its own traffic (the most aircraft at once drawn per day); the last day scores, the
# budgets are the hours just before it.
#
#   bash scripts/learning-curve.sh OUT
#
# OUT gets the days, each budget's model and curve.tsv (budget, hours, windows, model and CV
# minFDE, their ratio); the table goes to standard output. Environment: ASCENT_BIN [target/release/
# ascent], PYTHON [training/.venv/bin/python], FIELD_SEED [41], DAYS [8], DAY_HOURS [10],
# BUDGETS [1 4 10 30 70] (hours; at most (DAYS - 1) · DAY_HOURS), FINETUNE_EPOCHS [6], PATIENCE
# [2], THREADS [all cores]. Fine-tuning strides grow with the budget (1 up to a day, 2 to three, 4
# beyond) so a week costs what a day does. About 25 minutes on 2 cores with the defaults (23
# measured, beside other builds). The PNG: cargo run --example plot_curve -- OUT/curve.tsv F.png
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: learning-curve.sh OUT}
mkdir -p "$out"
out=$(cd "$out" && pwd)
ASCENT_BIN=${ASCENT_BIN:-$ROOT/target/release/ascent}
[ -x "$ASCENT_BIN" ] || (cd "$ROOT" && cargo build --release --quiet)
PYTHON=${PYTHON:-$ROOT/training/.venv/bin/python}
FIELD_SEED=${FIELD_SEED:-41}
DAYS=${DAYS:-8}
DAY_HOURS=${DAY_HOURS:-10}
read -r -a BUDGETS <<< "${BUDGETS:-1 4 10 30 70}"
export ASCENT_BIN PYTHON
export FINETUNE_EPOCHS=${FINETUNE_EPOCHS:-6} PATIENCE=${PATIENCE:-2} THREADS=${THREADS:-$(nproc)}

# The field, and its days as SBS-1 logs dated one day apart (the simulator starts every log on
# 2026-06-01 12:00 UTC).
rm -rf "$out/field"
"$ASCENT_BIN" simulate --fields 1 --out "$out/field" --hours 0.1 --test-hours 0.1 --seed "$FIELD_SEED" >/dev/null 2>&1
scene=$(ls -d "$out"/field/SYN-*/scene.json)
busy=(6 12 9 4 12 8 10 7 11 5 9 12 6 8)
for ((d = 1; d <= DAYS; d++)); do
  log=$out/day$d.sbs
  [ -s "$log" ] && continue
  date=$("$PYTHON" -c "import datetime as t; print((t.date(2026, 6, 1) + t.timedelta(days=$d - 1)).strftime('%Y/%m/%d'))")
  "$ASCENT_BIN" simulate --sbs "$log.tmp" --scene "$scene" --hours "$DAY_HOURS" \
    --max-aircraft "${busy[$(( (d - 1) % ${#busy[@]} ))]}" --seed $((FIELD_SEED * 100 + d)) >/dev/null 2>&1
  sed "s#2026/06/01#$date#g" "$log.tmp" >"$log" && rm "$log.tmp"
done
rm -rf "$out/later" && mkdir -p "$out/later"
"$ASCENT_BIN" convert "$out/day$DAYS.sbs" --scene "$scene" --out "$out/later/tracks.txt" >/dev/null 2>&1

# The last HOURS hours before the later day: whole days, and the end of the day before them.
recording() {
  local hours=$1 file=$2 full part d
  full=$((hours / DAY_HOURS))
  part=$((hours % DAY_HOURS))
  : >"$file"
  if [ "$part" -gt 0 ]; then
    d=$((DAYS - 1 - full))
    "$PYTHON" - "$out/day$d.sbs" "$part" "$DAY_HOURS" >>"$file" <<'EOF'
import sys
# The last PART hours of a day that starts at 12:00:00 and lasts DAY hours.
path, part, day = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
start = 12 * 3600 + (day - part) * 3600
for line in open(path):
    f = line.split(",")
    try:
        h, m, s = f[7].split(":")
        t = int(h) * 3600 + int(m) * 60 + float(s)
    except (IndexError, ValueError):
        continue  # the simulator's deliberately malformed lines: nothing to date them by
    if t >= start:
        sys.stdout.write(line)
EOF
  fi
  for ((d = DAYS - full; d < DAYS; d++)); do cat "$out/day$d.sbs" >>"$file"; done
}

score() { "$ASCENT_BIN" eval --json --backend cpu "$@" "$out/later" 2>/dev/null; }
cv=$(score --baseline cv --hist-len 11 --hist-step 1 --fut-len 12 --fut-step 10)
printf 'budget\thours\twindows\tmodel_min_fde_km\tcv_min_fde_km\tratio\tseconds\n' >"$out/curve.tsv"
row() { # NAME HOURS WEIGHTS-FLAGS... : one row of the curve
  local name=$1 hours=$2 r
  shift 2
  r=$(score "$@")
  "$PYTHON" - "$name" "$hours" "$r" "$cv" "$SECONDS_TAKEN" >>"$out/curve.tsv" <<'EOF'
import json, sys
name, hours, r, cv, secs = sys.argv[1], sys.argv[2], json.loads(sys.argv[3]), json.loads(sys.argv[4]), sys.argv[5]
print(f"{name}\t{hours}\t{r['aircraft']}\t{r['min_fde_km']:.4f}\t{cv['min_fde_km']:.4f}\t{r['min_fde_km'] / cv['min_fde_km']:.3f}\t{secs}")
EOF
}
SECONDS_TAKEN=0 row "the generalist, as it is" 0 --model h11-k5
for h in "${BUDGETS[@]}"; do
  [ "$h" -le $(( (DAYS - 1) * DAY_HOURS )) ] || { echo "error: BUDGETS: $h h is more than the $(( (DAYS - 1) * DAY_HOURS )) h before the later day" >&2; exit 2; }
  stride=1
  [ "$h" -gt "$DAY_HOURS" ] && stride=2
  [ "$h" -gt $((3 * DAY_HOURS)) ] && stride=4
  recording "$h" "$out/rec-$h.sbs"
  t0=$(date +%s)
  WORK=$out/work-$h TEST_FRACTION=0 DELIVER=whole FINETUNE_STRIDE=$stride \
    bash "$ROOT/scripts/new-airport.sh" "$scene" "$out/rec-$h.sbs" "$out/model-$h.safetensors" \
    >"$out/work-$h.log" 2>&1 || { echo "error: the $h h fine-tuning failed: $out/work-$h.log" >&2; tail -n 20 "$out/work-$h.log" >&2; exit 1; }
  SECONDS_TAKEN=$(( $(date +%s) - t0 )) row "${h} h of the field's own recording" "$h" --weights "$out/model-$h.safetensors"
done
column -t -s $'\t' "$out/curve.tsv"
