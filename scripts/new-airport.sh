#!/usr/bin/env bash
# A model for a new field in one command: start from the generalist (the embedded default, trained
# on simulated traffic at many fields and on real recordings; or PRETRAINED), or simulate the
# field's pattern traffic and pretrain on it (PRETRAINED=none), convert the recorded tracks onto the
# field's frame, hold out the last part of the recording (TEST_FRACTION, a third) untouched,
# fine-tune on the rest with a validation split by time from its end, print minADE/minFDE beside
# constant velocity's twice: on the validation windows (which chose the epoch and the temperature)
# and on the held-out part (which chose nothing); then train the delivered model on the whole
# recording with the recipe that run chose (its number of epochs, its temperature), so the model a
# field runs has seen all of its own traffic (docs/TRAINING.md, "A model for another field").
#
# Usage: scripts/new-airport.sh SCENE.json TRACKS.csv OUT.safetensors
#   SCENE.json  a scene with its runway and elevation (scenes/*.json, `ascent scene`)
#   TRACKS.csv  recorded geodetic tracks: time_s,id,lat,lon,alt_ft (scripts/traffic-sample.py
#               writes one from the `traffic` package's samples), or any track file `ascent
#               convert` reads (an SBS-1 log, for one)
#
# Environment (defaults in brackets):
#   ASCENT_BIN        the ascent binary [target/release/ascent, built when missing]
#   PYTHON            Python with the trainer's requirements [training/.venv/bin/python]
#   WORK              folder for the simulated data, the split and the logs [runs/new-airport/NAME]
#   CONFIG            the model shape [training/configs/kbtp-h11-k5.json]; its scene is replaced
#   PRETRAINED        weights to fine-tune from, skipping steps 1-2 [the shape's generalist:
#                     weights/ascent-general-h11-k5.safetensors, ascent-general-h16-0.2hz-k5,
#                     ascent-general-h40-k20; none for others];
#                     none: simulate the field and pretrain on it (about 20-30 min on 2 cores)
#   SIM_HOURS         simulated hours for pretraining [60] (+ a tenth for its validation)
#   PRETRAIN_EPOCHS   [8]     PRETRAIN_STRIDE [2]     PRETRAIN_INIT  weights to start from [none]
#   FINETUNE_EPOCHS   [30]    FINETUNE_LR [0.0003]    PATIENCE [4]
#   FINETUNE_STRIDE   every n-th window of the recording fine-tunes and validates (long recordings) [1]
#   TEST_FRACTION     the share of TRACKS' time span (the latest) held out for the final score:
#                     no epoch, temperature or setting is chosen on it [0.33]; 0 for none
#   VAL_FRACTION      the share of the rest's windows (the latest ones) that validate [0.25]
#   EXTRA_DATA        more recorded tracks for fine-tuning only, as folders of scene files already on
#                     runway frames of their own (scripts/ils-scenes.py writes one), separated by ':'
#                     [none]; they never validate. EXTRA_STRIDE [2]
#   DELIVER           whole: OUT is trained again on all of TRACKS with the scored run's recipe, the
#                     scored model kept as WORK/scored.safetensors; scored: OUT is the scored model
#                     itself [whole]
#   SEED [1]  THREADS [all cores]  BATCH [64]
# A quick try: FINETUNE_EPOCHS=2 scripts/new-airport.sh ... (from the generalist: a few minutes)
set -euo pipefail
if [ $# -ne 3 ]; then
  sed -n '2,41p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
abs() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
SCENE=$(abs "$1")
TRACKS=$(abs "$2")
OUT=$(abs "$3")
for f in "$SCENE" "$TRACKS"; do
  [ -f "$f" ] || { echo "error: $f: no such file" >&2; exit 2; }
done
case "$OUT" in *.safetensors) ;; *) echo "error: $OUT: the weights file must end in .safetensors" >&2; exit 2 ;; esac

PYTHON=${PYTHON:-$ROOT/training/.venv/bin/python}
CONFIG=$(abs "${CONFIG:-$ROOT/training/configs/kbtp-h11-k5.json}")
SIM_HOURS=${SIM_HOURS:-60}
PRETRAIN_EPOCHS=${PRETRAIN_EPOCHS:-8}
PRETRAIN_STRIDE=${PRETRAIN_STRIDE:-2}
FINETUNE_EPOCHS=${FINETUNE_EPOCHS:-30}
FINETUNE_LR=${FINETUNE_LR:-0.0003}
FINETUNE_STRIDE=${FINETUNE_STRIDE:-1}
PATIENCE=${PATIENCE:-4}
VAL_FRACTION=${VAL_FRACTION:-0.25}
TEST_FRACTION=${TEST_FRACTION:-0.33}
SEED=${SEED:-1}
BATCH=${BATCH:-64}
EXTRA_STRIDE=${EXTRA_STRIDE:-2}
DELIVER=${DELIVER:-whole}
case "$DELIVER" in whole | scored) ;; *) echo "error: DELIVER=$DELIVER: give whole or scored" >&2; exit 2 ;; esac
extra=()
if [ -n "${EXTRA_DATA:-}" ]; then
  IFS=: read -r -a dirs <<< "$EXTRA_DATA"
  for d in "${dirs[@]}"; do
    [ -d "$d" ] || { echo "error: EXTRA_DATA: $d: no such folder" >&2; exit 2; }
    extra+=(--extra-data "$(abs "$d")")
  done
  extra+=(--extra-stride "$EXTRA_STRIDE")
fi
THREADS=${THREADS:-$(nproc)}
if [ -z "${ASCENT_BIN:-}" ]; then
  ASCENT_BIN=$ROOT/target/release/ascent
  if [ ! -x "$ASCENT_BIN" ]; then
    echo "== building ascent (cargo build --release)" >&2
    (cd "$ROOT" && cargo build --release --quiet)
  fi
fi
[ -x "$PYTHON" ] || { echo "error: no Python at $PYTHON (see docs/TRAINING.md, Setup; or set PYTHON)" >&2; exit 2; }
# The shape of CONFIG: the embedded model of the same windows, and whether the generalist fits it.
read -r HL HS FL FS K < <("$PYTHON" -c 'import json,sys; c=json.load(open(sys.argv[1]))
print(c["hist_len"], round(c["hist_dt_s"]), c["fut_len"], round(c["fut_dt_s"]), c["modes"])' "$CONFIG") \
  || { echo "error: CONFIG: $CONFIG: not a model config" >&2; exit 2; }
case "$HL $HS $FL $FS $K" in
  "11 1 12 10 5") shipped=kbtp-h11-k5 generalist=$ROOT/weights/ascent-general-h11-k5.safetensors ;;
  "4 5 24 5 5") shipped=kbtp-h16-k5 generalist=$ROOT/weights/ascent-general-h16-0.2hz-k5.safetensors ;;
  "40 1 12 10 20") shipped=kbtp-h40-k20 generalist=$ROOT/weights/ascent-general-h40-k20.safetensors ;;
  *) shipped= generalist= ;;
esac
PRETRAINED=${PRETRAINED:-${generalist:-none}}
if [ "$PRETRAINED" != none ]; then
  PRETRAINED=$(abs "$PRETRAINED")
  [ -f "$PRETRAINED" ] || { echo "error: PRETRAINED: $PRETRAINED: no such file" >&2; exit 2; }
fi
NAME=$("$PYTHON" -c 'import json,sys; print(json.load(open(sys.argv[1]))["name"])' "$SCENE")
WORK=$(abs "${WORK:-$ROOT/runs/new-airport/$NAME}")
mkdir -p "$WORK"
START=$(date +%s)
step() { echo "== [$1/6] $2 ($(( $(date +%s) - START )) s so far)" >&2; }
export OMP_WAIT_POLICY=PASSIVE  # idle trainer threads sleep instead of spinning

if [ "$PRETRAINED" != none ]; then
  step 1 "no simulation: fine-tuning starts from PRETRAINED=$PRETRAINED"
  step 2 "no pretraining (PRETRAINED=none simulates $NAME and pretrains on it)"
  START_WEIGHTS=$PRETRAINED START_NAME="the starting model, as it is"
else
  step 1 "simulating $SIM_HOURS h of $NAME pattern traffic (SIMULATED data) into $WORK/sim"
  TEST_HOURS=$("$PYTHON" -c "import sys; print(max(1.0, float(sys.argv[1]) / 10))" "$SIM_HOURS")
  rm -rf "$WORK/sim"
  "$ASCENT_BIN" simulate --scene "$SCENE" --out "$WORK/sim" --hours "$SIM_HOURS" \
    --test-hours "$TEST_HOURS" --seed "$SEED"

  step 2 "pretraining on the simulated traffic ($PRETRAIN_EPOCHS epochs)"
  init=()
  if [ -n "${PRETRAIN_INIT:-}" ]; then init=(--init "$(abs "$PRETRAIN_INIT")"); fi
  (cd "$ROOT/training" && "$PYTHON" -m ascent_train --data "$WORK/sim" --config "$CONFIG" \
    "${init[@]}" --scene "$SCENE" --out "$WORK/pretrained.safetensors" \
    --epochs "$PRETRAIN_EPOCHS" --batch "$BATCH" --stride "$PRETRAIN_STRIDE" --val-stride "$PRETRAIN_STRIDE" \
    --threads "$THREADS" --seed "$SEED" \
    --note "pretrained on SIMULATED $NAME traffic (ascent simulate --scene, $SIM_HOURS h, seed $SEED)")
  START_WEIGHTS=$WORK/pretrained.safetensors START_NAME="pretrained on simulation only"
fi

step 3 "converting $TRACKS onto the $NAME frame; its last $TEST_FRACTION in time held out"
rm -rf "$WORK/tracks" "$WORK/split" "$WORK/all" "$WORK/test"
mkdir -p "$WORK/tracks" "$WORK/all" "$WORK/test"
"$ASCENT_BIN" convert "$TRACKS" --scene "$SCENE" --out "$WORK/all/tracks.txt"
# A cut in time, with a gap of one window (history and future) after it, so that no window of the
# held-out part shares a second with training or validation.
"$PYTHON" - "$WORK/all/tracks.txt" "$WORK/tracks/tracks.txt" "$WORK/test/tracks.txt" "$TEST_FRACTION" "$CONFIG" <<'EOF'
import json, sys
src, train, test, frac, config = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5]
if not 0 <= frac < 1:
    sys.exit(f"error: TEST_FRACTION {frac}: it must be at least 0 and below 1")
c = json.load(open(config))
gap = round(c["hist_len"] * c["hist_dt_s"] + c["fut_len"] * c["fut_dt_s"])
rows = [(int(line.split(None, 1)[0]), line) for line in open(src) if line.strip()]
if not rows:
    sys.exit(f"error: {src}: no tracks")
lo, hi = min(f for f, _ in rows), max(f for f, _ in rows)
cut = hi + 1 if frac == 0 else lo + round((1 - frac) * (hi - lo))
with open(train, "w") as a, open(test, "w") as b:
    for f, line in rows:
        if f < cut:
            a.write(line)
        elif f >= cut + gap:
            b.write(line)
n_test = sum(1 for f, _ in rows if f >= cut + gap)
print(f"held out for the final score: frames {cut + gap} to {hi} ({n_test} rows; the {gap} s after the cut dropped), "
      f"training and validation: frames {lo} to {cut - 1}", file=sys.stderr)
EOF

step 4 "fine-tuning on the recorded tracks before the held-out part${EXTRA_DATA:+ and EXTRA_DATA} (their last $VAL_FRACTION in time validate; then a temperature for the probabilities)"
# --config: a PRETRAINED of another shape than CONFIG is refused before any data is read.
(cd "$ROOT/training" && "$PYTHON" -m ascent_train --data "$WORK/tracks" --config "$CONFIG" \
  --init "$START_WEIGHTS" --scene "$SCENE" --field "$SCENE" --out "$OUT" \
  --epochs "$FINETUNE_EPOCHS" --lr "$FINETUNE_LR" --patience "$PATIENCE" --batch "$BATCH" --stride "$FINETUNE_STRIDE" \
  --val-split-time "$VAL_FRACTION" --write-split "$WORK/split" --calibrate --threads "$THREADS" --seed "$SEED" \
  "${extra[@]}" \
  --note "fine-tuned on $(basename "$TRACKS") (recorded)${EXTRA_DATA:+ and $EXTRA_DATA} from $(if [ "$PRETRAINED" = none ]; then echo "$NAME pretraining on SIMULATED traffic"; else echo "$(basename "$PRETRAINED")"; fi)")

step 5 "scoring with ascent eval: on the validation windows ($WORK/split/val) and on the held-out part ($WORK/test)"
# The JSON on stdout; its stderr (the backend line) only when it fails, as the reason.
score() {
  local err rc=0
  err=$(mktemp)
  "$ASCENT_BIN" eval --json --backend cpu "$@" 2>"$err" || rc=$?
  [ "$rc" = 0 ] || { echo "error: ascent eval $*:" >&2; grep -v '^backend:' "$err" >&2; }
  rm -f "$err"
  return "$rc"
}
report() {
  "$PYTHON" - "$@" <<'EOF'
import json, sys
title = sys.argv[1]
rows = [(sys.argv[i], json.loads(sys.argv[i + 1])) for i in range(2, len(sys.argv), 2)]
cv = rows[-1][1]
print(title)
print(f"{'':38s} {'K':>3s} {'minADE (km)':>12s} {'minFDE (km)':>12s} {'FDE / CV':>9s}  samples")
for name, r in rows:
    print(f"{name:38s} {r['k']:3d} {r['min_ade_km']:12.4f} {r['min_fde_km']:12.4f} {r['min_fde_km'] / cv['min_fde_km']:9.3f}  {r['aircraft']}")
EOF
}
calibration() {
  "$PYTHON" - "$1" "$2" <<'EOF'
import json, sys
c = json.loads(sys.argv[2])["calibration"]
print(f"mode probabilities of OUT on {sys.argv[1]}: NLL of the "
      f"closest mode {c['as_given']['nll']:.3f} (ln K = {c['nll_uniform']:.3f}), ECE {c['as_given']['ece']:.3f}")
EOF
}
# Constant velocity on the model's windows, and the embedded KBTP-only model of the same windows.
table() { # table TITLE DIR WHERE: the rows on the windows of DIR, then the calibration there
  local tuned rows
  tuned=$(score --weights "$OUT" --calibration "$2")
  rows=("fine-tuned (OUT)" "$tuned"
    "$START_NAME" "$(score --weights "$START_WEIGHTS" "$2")")
  # A K = 20 model also on its 5 most probable modes: minFDE_5, comparable with a K = 5 model's.
  if [ "$K" -gt 5 ]; then
    rows+=("fine-tuned (OUT), 5 most probable" "$(score --weights "$OUT" --top-k 5 "$2")")
  fi
  if [ -n "$shipped" ]; then
    rows+=("KBTP-only $shipped, as it is" "$(score --model "$shipped" "$2")")
  fi
  rows+=("constant velocity (K = 1)" "$(score --baseline cv --hist-len "$HL" --hist-step "$HS" \
    --fut-len "$FL" --fut-step "$FS" "$2")")
  report "$1" "${rows[@]}"
  calibration "$3" "$tuned"
}
table "VALIDATION: the last $VAL_FRACTION of the training part's windows; they chose the epoch and the temperature, so this flatters OUT" \
  "$WORK/split/val" "the validation windows (its temperature was fitted there)" | tee "$WORK/report.txt"
if [ -s "$WORK/test/tracks.txt" ]; then
  table "HELD OUT: the last $TEST_FRACTION of TRACKS in time, which chose nothing (no epoch, temperature or setting): the score to quote" \
    "$WORK/test" "the held-out part" | tee -a "$WORK/report.txt"
else
  echo "HELD OUT: none (TEST_FRACTION=$TEST_FRACTION, or nothing after the cut): only the validation figure, which flatters OUT" | tee -a "$WORK/report.txt"
fi
if [ "$DELIVER" = scored ]; then
  step 6 "DELIVER=scored: OUT is the model scored above"
  echo "DELIVERED: OUT is the model both tables score (DELIVER=scored; it never saw the held-out part)" | tee -a "$WORK/report.txt"
else
  # The recipe the scored run chose: its epoch (early stopping) and its temperature.
  read -r BEST TEMP < <("$PYTHON" - "$OUT" <<'EOF'
import json, struct, sys
with open(sys.argv[1], "rb") as f:
    meta = json.loads(f.read(struct.unpack("<Q", f.read(8))[0])).get("__metadata__", {})
print(meta.get("ascent.training.best_epoch", meta.get("ascent.training.epochs", "0")),
      meta.get("ascent.calibration.temperature", "1"))
EOF
  )
  step 6 "the delivered model: the same recipe ($BEST of the $FINETUNE_EPOCHS epochs' schedule, T = $TEMP) on all of TRACKS${EXTRA_DATA:+ and EXTRA_DATA}"
  mv "$OUT" "$WORK/scored.safetensors"
  [ ! -f "${OUT%.safetensors}.log.jsonl" ] || mv "${OUT%.safetensors}.log.jsonl" "$WORK/scored.log.jsonl"
  # The validation windows are in the training data now: they only report, choosing nothing.
  (cd "$ROOT/training" && "$PYTHON" -m ascent_train --data "$WORK/all" --val-data "$WORK/split/val" \
    --config "$CONFIG" --init "$START_WEIGHTS" --scene "$SCENE" --field "$SCENE" --out "$OUT" \
    --epochs "$FINETUNE_EPOCHS" --stop-after-epoch "$BEST" --temperature "$TEMP" --lr "$FINETUNE_LR" \
    --batch "$BATCH" --stride "$FINETUNE_STRIDE" --val-stride 1 --threads "$THREADS" --seed "$SEED" "${extra[@]}" \
    --note "fine-tuned on all of $(basename "$TRACKS") (recorded)${EXTRA_DATA:+ and $EXTRA_DATA} from $(if [ "$PRETRAINED" = none ]; then echo "$NAME pretraining on SIMULATED traffic"; else echo "$(basename "$PRETRAINED")"; fi), with the recipe of $WORK/scored.safetensors (epoch $BEST, T = $TEMP)")
  echo "DELIVERED: OUT is trained on all of TRACKS with the recipe the tables chose (epoch $BEST of $FINETUNE_EPOCHS, T = $TEMP carried over); the tables score the model that recipe gave without the held-out part, $WORK/scored.safetensors: what OUT does on later traffic is measured by them, not by a figure of its own" | tee -a "$WORK/report.txt"
fi
echo "wrote $OUT; the split, logs and report.txt are in $WORK ($(( $(date +%s) - START )) s in all)" >&2
