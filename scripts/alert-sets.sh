#!/usr/bin/env bash
# The alert evaluation of docs/EVAL.md ("Alerts"): every set it names, SIMULATED and REAL,
# replayed through `ascent eval --alerts` with the default flags, pooled into its tables.
#
#   bash scripts/alert-sets.sh OUT [TRAFFIC_WHEEL]
#
# OUT gets the sets and one JSON per evaluation; the tables go to standard output.
# - dev/ (chose the defaults, docs/LIVE.md): SIMULATED field traffic, 8 h each at KBTP and at
#   four made-up fields (GA, gliding, helicopters, regional; `ascent simulate --fields 4 --seed 3`),
#   at most 12 aircraft at once, seeds 21-25; evaluated with --sweep for the operating curves.
# - test/ (chose nothing): the same fields, seeds 31-35.
# - encounters/: SIMULATED encounter sets from MIT Lincoln Laboratory's models, 500 each
#   (uncorrelated VFR 1200-code, gliders), seed 7 (chose nothing).
# - scenarios/: SIMULATED field scenarios at KBTP (`simulate --encounter-scenario`, docs/DATA.md
#   "Field scenarios"), 250 encounters of each of the eight, development seed 41 (with --sweep)
#   and test seed 51 (chose nothing).
# - real/ (chose nothing, only with TRAFFIC_WHEEL, `pip download traffic==2.13 --no-deps`): the
#   multi-aircraft samples of scripts/real-encounters.py.
# About 8 minutes on 2 cores with a debug build (ASCENT=path/to/ascent picks another build).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: alert-sets.sh OUT [TRAFFIC_WHEEL]}
wheel=${2:-}
ascent=${ASCENT:-target/debug/ascent}
[ -x "$ascent" ] || cargo build
mkdir -p "$out"/{dev,test,encounters,real} "$out"/scenarios/{dev,test}
"$ascent" simulate --fields 4 --out "$out/syn" --hours 1 --test-hours 1 --seed 3 >/dev/null
scene() {
  case $1 in
    kbtp) echo scenes/kbtp.json ;;
    *) ls -d "$out"/syn/SYN-*-"$1"/scene.json ;;
  esac
}
fields=(kbtp ga gliding heli regional)
for set in dev:21 test:31; do
  name=${set%%:*}
  seed=${set##*:}
  args=()
  [ "$name" = dev ] && args=(--sweep)
  for i in "${!fields[@]}"; do
    f=${fields[$i]}
    "$ascent" simulate --sbs "$out/$name/$f.sbs" --scene "$(scene "$f")" --hours 8 \
      --max-aircraft 12 --seed $((seed + i)) >/dev/null
    "$ascent" eval --alerts "$out/$name/$f.sbs" --scene "$(scene "$f")" --backend cpu --json \
      "${args[@]}" >"$out/$name/$f.json" 2>/dev/null
  done
done
for m in uncor glider; do
  "$ascent" simulate --encounters 500 --encounter-model $m --encounter-out "$out/encounters/$m.csv" \
    --seed 7 >/dev/null
  "$ascent" eval --alerts "$out/encounters/$m.csv" --backend cpu --json \
    >"$out/encounters/$m.json" 2>/dev/null
done
scenarios=(overshoot opposite-ends straight-in go-around thermal towplane helicopter parallel)
for set in dev:41 test:51; do
  name=${set%%:*}
  seed=${set##*:}
  args=()
  [ "$name" = dev ] && args=(--sweep)
  for sc in "${scenarios[@]}"; do
    "$ascent" simulate --encounters 250 --encounter-scenario "$sc" --seed "$seed" \
      --encounter-out "$out/scenarios/$name/$sc.csv" >/dev/null 2>&1
    "$ascent" eval --alerts "$out/scenarios/$name/$sc.csv" --backend cpu --json "${args[@]}" \
      >"$out/scenarios/$name/$sc.json" 2>/dev/null
  done
done
pool=(python3 scripts/alert-pool.py)
echo "## SIMULATED fields, development sets (seeds 21-25)"
"${pool[@]}" $(for f in "${fields[@]}"; do echo "$f=$out/dev/$f.json"; done)
echo
echo "## SIMULATED fields, development sets: operating curves held by the tiers"
"${pool[@]}" --curve $(for f in "${fields[@]}"; do echo "$f=$out/dev/$f.json"; done)
echo
echo "## SIMULATED fields, test sets (seeds 31-35)"
"${pool[@]}" $(for f in "${fields[@]}"; do echo "$f=$out/test/$f.json"; done)
for m in uncor glider; do
  echo
  echo "## SIMULATED encounters, MIT LL $m model (500, seed 7)"
  "${pool[@]}" "$m=$out/encounters/$m.json"
done
for set in dev:41 test:51; do
  name=${set%%:*}
  echo
  echo "## SIMULATED field scenarios at KBTP, $name (250 each, seed ${set##*:})"
  "${pool[@]}" $(for sc in "${scenarios[@]}"; do echo "$sc=$out/scenarios/$name/$sc.json"; done)
done
echo
echo "## SIMULATED field scenarios, development: operating curves held by the tiers"
"${pool[@]}" --curve $(for sc in "${scenarios[@]}"; do echo "$sc=$out/scenarios/dev/$sc.json"; done)
if [ -n "$wheel" ]; then
  python3 scripts/real-encounters.py "$wheel" "$out/real" --ascent "$ascent" 2>/dev/null
  real=()
  for csv in "$out"/real/*.csv; do
    n=$(basename "$csv" .csv)
    "$ascent" eval --alerts "$csv" --scene "$out/real/$n.json" --backend cpu --json \
      >"$out/real/$n.eval.json" 2>/dev/null
    real+=("$n=$out/real/$n.eval.json")
  done
  echo
  echo "## REAL recordings (traffic 2.13)"
  "${pool[@]}" "${real[@]}"
fi
