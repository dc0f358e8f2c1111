#!/usr/bin/env bash
# A generalist model (weights/ascent-general-h11-k5.safetensors is the h11-k5 one) and its
# leave-one-field-out table (docs/EVAL.md, "Fields the model never saw"), from nothing:
#
#   1. SIMULATED pretraining data: FIELDS made-up fields of FIELD_HOURS h each (`ascent simulate
#      --fields`, recorded as a receiver hears them out to COVERAGE_KM with distant traffic in
#      it; ARCHIVE_SHARE of their aircraft kept as the archives of the real recordings keep them:
#      a report every 5 s, interpolated) and KBTP_HOURS h of KBTP (TrajAir's 5 km, every
#      aircraft every second); a second KBTP test set (seed 2) that nothing trains on;
#   2. pretraining on all of it from random weights (PRETRAIN_EPOCHS at PRETRAIN_STRIDE), validated on
#      the test hours of the first 8 fields and of KBTP (the last epoch is kept: nothing chosen),
#      then, with KBTP_EXTRA_HOURS, continued in two stages of CONTINUE_EPOCHS at CONTINUE_STRIDE:
#      that many more hours of KBTP (seed 13) beside the rest at lr 2.5e-4, then a second set as
#      large (seed 15) beside both at lr 1.25e-4; the fine-tuning mixes both sets in too;
#   3. the REAL recordings: the `traffic` package's calibration flights, each on a runway frame
#      of its own airport (`scripts/ils-scenes.py`; WHEEL is `pip download traffic==2.13 --no-deps`);
#   4. `scripts/lofo.py`: FOLDS folds by field, each fine-tuned without its fields (with the
#      simulated data mixed in at stride MIX_STRIDE) and scored on them, then the final model on
#      every field.
#
#   scripts/generalist.sh WHEEL [OUT]        # OUT: runs/generalist
#
# Environment (defaults): FIELDS (48), FIELD_HOURS (3), COVERAGE_KM (40; 5 is TrajAir's area),
# ARCHIVE_SHARE (0), KBTP_HOURS (40), KBTP_EXTRA_HOURS (0: no continuation), CONTINUE_EPOCHS (4),
# CONTINUE_STRIDE (4), PRETRAIN_EPOCHS (6), PRETRAIN_STRIDE (2), FINETUNE_EPOCHS (6),
# FINETUNE_LR (3e-4), FINETUNE_STRIDE (2: the real windows' training and validation stride),
# PATIENCE (2), FOLDS (4), ONLY_FOLD (empty: every fold; N: fold N alone, then the final model),
# MIX_STRIDE (4), TOP_K (empty; N: lofo.py --top-k N, the N most probable modes beside all K),
# THREADS (2), CONFIG (configs/kbtp-h11-k5.json, under
# training/: the shape; kbtp-h16-0.2hz-k5.json and kbtp-h40-k20.json are the other two), PRETRAINED
# (none: step 2 trains it; weights/ascent-sim-general-h11-k5.safetensors is what step 2 gives with
# KBTP_EXTRA_HOURS=160, and skips its 72 minutes; ascent-sim-general-h16-0.2hz-k5 the same for the h16-k5
# CONFIG, 28 minutes; ascent-sim-general-h40-k20 for the h40-k20 CONFIG with PRETRAIN_EPOCHS=4
# PRETRAIN_STRIDE=4, 19 minutes), ASCENT_BIN
# (target/release/ascent, built if missing), PYTHON (training/.venv/bin/python). The defaults took
# 80 minutes on the 2-core machine of docs/TRAINING.md. Everything it writes is SIMULATED except
# step 3's recordings; the models are written under OUT, never into weights/.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
WHEEL="${1:?usage: scripts/generalist.sh WHEEL [OUT] (WHEEL: pip download traffic==2.13 --no-deps)}"
OUT="$(realpath -m "${2:-$ROOT/runs/generalist}")"
FIELDS="${FIELDS:-48}" FIELD_HOURS="${FIELD_HOURS:-3}" KBTP_HOURS="${KBTP_HOURS:-40}"
KBTP_EXTRA_HOURS="${KBTP_EXTRA_HOURS:-0}" CONTINUE_EPOCHS="${CONTINUE_EPOCHS:-4}" CONTINUE_STRIDE="${CONTINUE_STRIDE:-4}"
COVERAGE_KM="${COVERAGE_KM:-40}" ARCHIVE_SHARE="${ARCHIVE_SHARE:-0}"
PRETRAIN_EPOCHS="${PRETRAIN_EPOCHS:-6}" PRETRAIN_STRIDE="${PRETRAIN_STRIDE:-2}" FINETUNE_STRIDE="${FINETUNE_STRIDE:-2}"
FINETUNE_EPOCHS="${FINETUNE_EPOCHS:-6}" PATIENCE="${PATIENCE:-2}"
FOLDS="${FOLDS:-4}" ONLY_FOLD="${ONLY_FOLD:-}" TOP_K="${TOP_K:-}" MIX_STRIDE="${MIX_STRIDE:-4}" THREADS="${THREADS:-2}" FINETUNE_LR="${FINETUNE_LR:-3e-4}"
CONFIG="${CONFIG:-configs/kbtp-h11-k5.json}"
ASCENT_BIN="${ASCENT_BIN:-$ROOT/target/release/ascent}"
PYTHON="${PYTHON:-$ROOT/training/.venv/bin/python}"
[ -f "$WHEEL" ] || { echo "error: $WHEEL: no such file (pip download traffic==2.13 --no-deps -d DIR)" >&2; exit 2; }
[ -x "$PYTHON" ] || { echo "error: $PYTHON: no Python with the trainer's packages (bash scripts/ci-python.sh --install-only)" >&2; exit 2; }
[ -f "$ROOT/training/$CONFIG" ] || { echo "error: CONFIG: training/$CONFIG: no such file" >&2; exit 2; }
[[ "$KBTP_EXTRA_HOURS" =~ ^[0-9]{1,4}$ ]] || { echo "error: KBTP_EXTRA_HOURS: $KBTP_EXTRA_HOURS: not a number of hours from 0 to 9999" >&2; exit 2; }
[[ "$CONTINUE_EPOCHS" =~ ^[1-9][0-9]?$ ]] || { echo "error: CONTINUE_EPOCHS: $CONTINUE_EPOCHS: not a number of epochs from 1 to 99" >&2; exit 2; }
for v in PRETRAIN_STRIDE FINETUNE_STRIDE MIX_STRIDE CONTINUE_STRIDE; do
  [[ "${!v}" =~ ^[1-9][0-9]?$ ]] || { echo "error: $v: ${!v}: not a stride from 1 to 99" >&2; exit 2; }
done
[ -z "$TOP_K" ] || [[ "$TOP_K" =~ ^[1-9][0-9]?$ ]] || { echo "error: TOP_K: $TOP_K: not a number of modes from 1 to 99" >&2; exit 2; }
[ -z "$ONLY_FOLD" ] || [[ "$ONLY_FOLD" =~ ^[0-9]+$ && "$ONLY_FOLD" -lt "$FOLDS" ]] || {
  echo "error: ONLY_FOLD: $ONLY_FOLD: not a fold number below FOLDS ($FOLDS)" >&2; exit 2; }
[ -z "${PRETRAINED:-}" ] || [ -f "$PRETRAINED" ] || { echo "error: PRETRAINED: $PRETRAINED: no such file" >&2; exit 2; }
if [ ! -x "$ASCENT_BIN" ]; then
  (cd "$ROOT" && cargo build --release --quiet)
fi
WHEEL="$(realpath "$WHEEL")"
mkdir -p "$OUT"
start=$SECONDS
step() { echo "== [$1/4] $2 ($((SECONDS - start)) s so far)" >&2; }

step 1 "simulating $FIELDS made-up fields x $FIELD_HOURS h and $KBTP_HOURS h of KBTP (SIMULATED)"
"$ASCENT_BIN" simulate --fields "$FIELDS" --hours "$FIELD_HOURS" --test-hours 1 --seed 11 \
  --coverage-km "$COVERAGE_KM" --archive-share "$ARCHIVE_SHARE" --out "$OUT/sim/fields"
"$ASCENT_BIN" simulate --out "$OUT/sim/kbtp" --hours "$KBTP_HOURS" --test-hours 4 --seed 12
"$ASCENT_BIN" simulate --out "$OUT/sim/kbtp-test" --hours 0 --test-hours 20 --seed 2
if [ "$KBTP_EXTRA_HOURS" -gt 0 ]; then
  "$ASCENT_BIN" simulate --out "$OUT/sim/kbtp-extra" --hours "$KBTP_EXTRA_HOURS" --test-hours 4 --seed 13
  "$ASCENT_BIN" simulate --out "$OUT/sim/kbtp-extra2" --hours "$KBTP_EXTRA_HOURS" --test-hours 4 --seed 15
fi
# Validation for pretraining: the test hours of the first fields (all four kinds) and KBTP's.
rm -rf "$OUT/sim/val" && mkdir -p "$OUT/sim/val"
for d in $(ls -d "$OUT"/sim/fields/SYN-* | head -8); do
  ln -s "$d/test/hour-0000.txt" "$OUT/sim/val/$(basename "$d").txt"
done
for f in "$OUT"/sim/kbtp/test/hour-000[01].txt; do ln -s "$f" "$OUT/sim/val/kbtp-$(basename "$f")"; done
extra=()
for d in "$OUT"/sim/fields/SYN-*; do extra+=(--extra-data "$d/train"); done

kbtp_extra=()
[ "$KBTP_EXTRA_HOURS" -eq 0 ] || kbtp_extra=(--extra-data "$OUT/sim/kbtp-extra/train" --extra-data "$OUT/sim/kbtp-extra2/train")
if [ -n "${PRETRAINED:-}" ]; then
  step 2 "pretraining skipped: PRETRAINED=$PRETRAINED"
  pretrained="$(realpath "$PRETRAINED")"
else
  step 2 "pretraining on the simulated fields ($PRETRAIN_EPOCHS epochs)"
  pretrained="$OUT/pretrain-$(basename "$CONFIG" .json).safetensors"
  (cd "$ROOT/training" && OMP_WAIT_POLICY=PASSIVE "$PYTHON" -m ascent_train --data "$OUT/sim/kbtp" \
    --val-data "$OUT/sim/val" --config "$CONFIG" "${extra[@]}" --out "$pretrained" \
    --epochs "$PRETRAIN_EPOCHS" --batch 64 --stride "$PRETRAIN_STRIDE" --extra-stride "$PRETRAIN_STRIDE" --val-stride 2 \
    --threads "$THREADS" --seed 1 --quiet \
    --note "SIMULATED: $KBTP_HOURS h KBTP + $FIELDS made-up fields x $FIELD_HOURS h (ascent simulate --fields, seed 11, coverage $COVERAGE_KM km, archive share $ARCHIVE_SHARE); generalist pretraining (scripts/generalist.sh)")
  if [ "$KBTP_EXTRA_HOURS" -gt 0 ]; then
    # KBTP's hours are about 5 % of the windows above (a 5 km area against a receiver's 40 km):
    # more of it, at a lower rate, for pattern traffic, in two stages (the second set joins in the
    # second, at half the rate; docs/TRAINING.md).
    first="$OUT/pretrain-$(basename "$CONFIG" .json)-first.safetensors"
    mv "$pretrained" "$first" && mv "${pretrained%.safetensors}.log.jsonl" "${first%.safetensors}.log.jsonl"
    from="$first"
    for stage in 1 2; do
      sets=("${kbtp_extra[@]:0:$((2 * stage))}")
      to="$OUT/pretrain-$(basename "$CONFIG" .json)-more-kbtp-$stage.safetensors"
      lr=$([ $stage = 1 ] && echo 2.5e-4 || echo 1.25e-4)
      (cd "$ROOT/training" && OMP_WAIT_POLICY=PASSIVE "$PYTHON" -m ascent_train --data "$OUT/sim/kbtp" \
        --val-data "$OUT/sim/val" --init "$from" "${sets[@]}" "${extra[@]}" --out "$to" \
        --epochs "$CONTINUE_EPOCHS" --batch 64 --lr "$lr" --stride "$CONTINUE_STRIDE" --extra-stride "$CONTINUE_STRIDE" --val-stride 2 \
        --threads "$THREADS" --seed "$stage" --quiet \
        --note "SIMULATED: the generalist pretraining continued (stage $stage of 2) with $((stage * KBTP_EXTRA_HOURS)) h more KBTP (ascent simulate --hours $KBTP_EXTRA_HOURS --test-hours 4, seeds 13 and 15) beside its $KBTP_HOURS h of KBTP and $FIELDS made-up fields (scripts/generalist.sh)")
      from="$to"
    done
    cp "$from" "$pretrained"
  fi
fi

step 3 "the real calibration flights onto their airports' runway frames"
python3 "$ROOT/scripts/ils-scenes.py" "$WHEEL" "$OUT/real" --ascent "$ASCENT_BIN"

step 4 "leave-one-field-out fine-tuning (${ONLY_FOLD:+fold $ONLY_FOLD of }$FOLDS folds) and the final model"
mix=(--extra-data "$OUT/sim/kbtp/train" "${kbtp_extra[@]}")
for d in "$OUT"/sim/fields/SYN-*; do mix+=(--extra-data "$d/train"); done
python3 "$ROOT/scripts/lofo.py" "$OUT/real" "$pretrained" "$OUT/lofo" --folds "$FOLDS" \
  --epochs "$FINETUNE_EPOCHS" --lr "$FINETUNE_LR" --stride "$FINETUNE_STRIDE" --patience "$PATIENCE" --threads "$THREADS" \
  "${mix[@]}" --extra-stride "$MIX_STRIDE" --sim-test "$OUT/sim/kbtp-test/test" --final \
  ${ONLY_FOLD:+--only-fold "$ONLY_FOLD"} ${TOP_K:+--top-k "$TOP_K"} --ascent "$ASCENT_BIN" --python "$PYTHON"
echo "done in $((SECONDS - start)) s: $OUT/lofo/report.md, the model $OUT/lofo/fold-all/model.safetensors" >&2
