#!/usr/bin/env bash
# One night of a field that keeps learning (docs/TRAINING.md, "A field that keeps learning"): from
# the days `ascent watch --record BASE.csv` wrote (BASE-YYYY-MM-DD.csv, one file per UTC day, and
# its .1.csv, .2.csv parts), fine-tune a candidate from the model in use on the DAYS days before
# the newest complete day, score the candidate and the model in use on that newest day (which
# neither trained on), and replace the model in use only when the candidate's minFDE there is
# lower. The replacement is an atomic rename, so a `watch --weights MODEL` running beside it picks
# the new model up between two updates (docs/LIVE.md, "New weights, live"). Each night appends
# one JSON line with both figures and the decision to the log.
#
# Usage: scripts/keep-learning.sh BASE.csv SCENE.json MODEL.safetensors
#   BASE.csv           the --record base of the field's watch (its day files sit beside it)
#   SCENE.json         the field's scene (its runway and elevation), as new-airport.sh takes it
#   MODEL.safetensors  the model in use (what `watch --weights` runs); replaced when beaten
#
# Environment (defaults in brackets):
#   DAYS        days of recording before the newest that fine-tune the candidate [7]
#   NEWEST      the day that scores, YYYY-MM-DD [the latest day file before today, UTC: today's
#               is still being written]
#   CANDIDATE   score this weights file as the candidate instead of fine-tuning one [none]
#   LOG         where the nightly JSON lines go [BASE's folder/keep-learning.log.jsonl]
#   WORK        scratch folder [runs/keep-learning/NAME/NEWEST]
#   ASCENT_BIN, PYTHON, FINETUNE_EPOCHS, FINETUNE_LR, PATIENCE, VAL_FRACTION, THREADS, BATCH, SEED:
#               as scripts/new-airport.sh takes them (the candidate is its DELIVER=whole model,
#               fine-tuned from MODEL with nothing held out of the training days)
set -euo pipefail
if [ $# -ne 3 ]; then
  sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
abs() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
BASE=$(abs "$1")
SCENE=$(abs "$2")
MODEL=$(abs "$3")
for f in "$SCENE" "$MODEL"; do
  [ -f "$f" ] || { echo "error: $f: no such file" >&2; exit 2; }
done
case "$BASE" in *.csv) ;; *) echo "error: $BASE: the --record base ends in .csv" >&2; exit 2 ;; esac
DAYS=${DAYS:-7}
case "$DAYS" in '' | *[!0-9]*) echo "error: DAYS=$DAYS: a whole number of days, 1 to 366" >&2; exit 2 ;; esac
[ "$DAYS" -ge 1 ] && [ "$DAYS" -le 366 ] || { echo "error: DAYS=$DAYS: 1 to 366" >&2; exit 2; }
PYTHON=${PYTHON:-$ROOT/training/.venv/bin/python}
[ -x "$PYTHON" ] || { echo "error: no Python at $PYTHON (see docs/TRAINING.md, Setup; or set PYTHON)" >&2; exit 2; }
if [ -z "${ASCENT_BIN:-}" ]; then
  ASCENT_BIN=$ROOT/target/release/ascent
  [ -x "$ASCENT_BIN" ] || (cd "$ROOT" && cargo build --release --quiet)
fi
LOG=$(abs "${LOG:-$(dirname "$BASE")/keep-learning.log.jsonl}")

# The day files, the newest complete day and the training days before it: one line each of
# "newest DATE", "train FILE", "score FILE".
plan=$("$PYTHON" - "$BASE" "$DAYS" "${NEWEST:-}" <<'EOF'
import datetime as dt, pathlib, re, sys
base, days, newest = pathlib.Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
stem = re.escape(base.name[:-len(".csv")])
pat = re.compile(rf"^{stem}-(\d{{4}}-\d{{2}}-\d{{2}})(\.\d+)?\.csv$")
by_day = {}
for p in sorted(base.parent.glob("*.csv")):
    m = pat.match(p.name)
    if m:
        by_day.setdefault(m.group(1), []).append(p)
if not by_day:
    sys.exit(f"error: no day files {base.name[:-4]}-YYYY-MM-DD.csv beside {base} (ascent watch --record {base})")
today = dt.datetime.now(dt.timezone.utc).date().isoformat()
if newest:
    try:
        dt.date.fromisoformat(newest)
    except ValueError:
        sys.exit(f"error: NEWEST={newest}: a date, YYYY-MM-DD")
    if newest not in by_day:
        sys.exit(f"error: NEWEST={newest}: no day file for it (days: {', '.join(sorted(by_day))})")
else:
    done = [d for d in sorted(by_day) if d < today]
    if not done:
        sys.exit(f"error: no complete day yet (only today's, {today}, which is still being written)")
    newest = done[-1]
first = (dt.date.fromisoformat(newest) - dt.timedelta(days=days)).isoformat()
train = [d for d in sorted(by_day) if first <= d < newest]
if not train:
    sys.exit(f"error: no day of recording in the {days} days before {newest} to fine-tune on")
print("newest", newest)
for d in train:
    for p in by_day[d]:
        print("train", p)
for p in by_day[newest]:
    print("score", p)
EOF
)
NEWEST=$(sed -n 's/^newest //p' <<<"$plan")
mapfile -t TRAIN < <(sed -n 's/^train //p' <<<"$plan")
mapfile -t SCORE < <(sed -n 's/^score //p' <<<"$plan")
NAME=$("$PYTHON" -c 'import json,sys; print(json.load(open(sys.argv[1]))["name"])' "$SCENE")
WORK=$(abs "${WORK:-$ROOT/runs/keep-learning/$NAME/$NEWEST}")
rm -rf "$WORK"
mkdir -p "$WORK/newest"
START=$(date +%s)
echo "== $NAME, newest day $NEWEST: ${#TRAIN[@]} files of the $DAYS days before fine-tune, ${#SCORE[@]} score" >&2

# One CSV of the training days (one header), and the newest day on the scene's frame.
cat_csv() { local out=$1; shift; head -n 1 "$1" >"$out"; for f in "$@"; do tail -n +2 "$f" >>"$out"; done; }
cat_csv "$WORK/train.csv" "${TRAIN[@]}"
cat_csv "$WORK/newest.csv" "${SCORE[@]}"
"$ASCENT_BIN" convert "$WORK/newest.csv" --scene "$SCENE" --out "$WORK/newest/tracks.txt" 2>/dev/null

if [ -n "${CANDIDATE:-}" ]; then
  CANDIDATE=$(abs "$CANDIDATE")
  [ -f "$CANDIDATE" ] || { echo "error: CANDIDATE: $CANDIDATE: no such file" >&2; exit 2; }
  echo "== the candidate: CANDIDATE=$CANDIDATE, not fine-tuned here" >&2
else
  # The model in use's own shape, so that any shipped or fine-tuned model can be the start.
  "$PYTHON" - "$MODEL" "$WORK/config.json" <<'EOF'
import json, struct, sys
with open(sys.argv[1], "rb") as f:
    meta = json.loads(f.read(struct.unpack("<Q", f.read(8))[0])).get("__metadata__", {})
if "ascent.config" not in meta:
    sys.exit(f"error: {sys.argv[1]}: no ascent.config in its metadata: not an ascent model")
open(sys.argv[2], "w").write(meta["ascent.config"])
EOF
  CANDIDATE=$WORK/candidate.safetensors
  echo "== fine-tuning the candidate from $MODEL (scripts/new-airport.sh, nothing held out of the training days)" >&2
  config=$WORK/config.json
  WORK=$WORK/fine-tune PRETRAINED=$MODEL CONFIG=$config TEST_FRACTION=0 DELIVER=whole \
    ASCENT_BIN=$ASCENT_BIN PYTHON=$PYTHON \
    bash "$ROOT/scripts/new-airport.sh" "$SCENE" "$WORK/train.csv" "$CANDIDATE" >"$WORK/fine-tune.log" 2>&1 \
    || { echo "error: fine-tuning failed; the model in use is unchanged (log: $WORK/fine-tune.log)" >&2; tail -n 20 "$WORK/fine-tune.log" >&2; exit 1; }
fi

echo "== scoring the candidate and the model in use on $NEWEST, which neither trained on" >&2
score() { "$ASCENT_BIN" eval --json --backend cpu "$@" "$WORK/newest" 2>/dev/null; }
in_use=$(score --weights "$MODEL")
cand=$(score --weights "$CANDIDATE")
cfg=$(cat "$WORK/config.json" 2>/dev/null || "$PYTHON" - "$MODEL" <<'EOF'
import json, struct, sys
with open(sys.argv[1], "rb") as f:
    print(json.loads(f.read(struct.unpack("<Q", f.read(8))[0]))["__metadata__"]["ascent.config"])
EOF
)
read -r HL HS FL FS < <("$PYTHON" -c 'import json,sys; c=json.loads(sys.argv[1])
print(c["hist_len"], round(c["hist_dt_s"]), c["fut_len"], round(c["fut_dt_s"]))' "$cfg")
cv=$(score --baseline cv --hist-len "$HL" --hist-step "$HS" --fut-len "$FL" --fut-step "$FS")

# Decide, replace atomically (a copy beside MODEL, then a rename onto it), and log both figures.
"$PYTHON" - "$MODEL" "$CANDIDATE" "$LOG" "$NEWEST" "$in_use" "$cand" "$cv" "$(( $(date +%s) - START ))" "${#TRAIN[@]}" <<'EOF'
import datetime as dt, hashlib, json, os, shutil, sys
model, cand, log, newest, in_use, cand_r, cv, secs, n_train = sys.argv[1:10]
in_use, cand_r, cv = json.loads(in_use), json.loads(cand_r), json.loads(cv)
if not in_use["aircraft"]:
    sys.exit(f"error: {newest}: no complete window of the model's history and horizon to score on; the model in use is unchanged")
sha = lambda p: hashlib.sha256(open(p, "rb").read()).hexdigest()
before = sha(model)
taken = cand_r["min_fde_km"] < in_use["min_fde_km"]
if taken:
    tmp = f"{model}.incoming-{os.getpid()}"
    shutil.copyfile(cand, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, model)
line = {"time": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"), "newest_day": newest,
        "train_files": int(n_train), "windows": in_use["aircraft"],
        "in_use": {"sha256": before, "min_fde_km": in_use["min_fde_km"], "min_ade_km": in_use["min_ade_km"],
                   "fde_over_cv": in_use["min_fde_km"] / cv["min_fde_km"]},
        "candidate": {"path": cand, "sha256": sha(cand), "min_fde_km": cand_r["min_fde_km"],
                      "min_ade_km": cand_r["min_ade_km"], "fde_over_cv": cand_r["min_fde_km"] / cv["min_fde_km"]},
        "cv_min_fde_km": cv["min_fde_km"], "taken": taken, "model": model, "time_s": int(secs)}
with open(log, "a") as f:
    f.write(json.dumps(line) + "\n")
verdict = "taken: the model in use is replaced" if taken else "not taken: the model in use stays"
print(f"{newest}: candidate {cand_r['min_fde_km']:.4f} km ({line['candidate']['fde_over_cv']:.3f} x CV) against "
      f"the model in use {in_use['min_fde_km']:.4f} km ({line['in_use']['fde_over_cv']:.3f} x CV) on "
      f"{in_use['aircraft']} windows: {verdict} (logged to {log})")
EOF
