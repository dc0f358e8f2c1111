#!/usr/bin/env bash
# The scale table (BENCHMARKS.md, docs/SCALE.md): what one `ascent watch` update costs, stage by
# stage, on the native CPU backend, against the number of aircraft, over SIMULATED region
# traffic (`ascent simulate --region`: the fields of the runway database nearest NEAR, each
# with its pattern traffic, and local traffic between them), beside the forward pass of as many
# aircraft alone (`ascent bench --backend cpu`). Then, at the largest count, the same region
# replayed in real time (`--speed 1`), which shows whether an update keeps up with --every.
#
#   scripts/scale.sh [OUT]                 # OUT: runs/scale (logs are removed as they are read)
#
# Environment (defaults): COUNTS ("50 200 1000 5000 20000"), MINUTES (2: of log per count),
# EVERY (5 s), NEAR (EDDF), LIVE_MINUTES (3; 0: no real-time run), SOAK_MINUTES (0: none; 60
# for the memory over an hour, in real time at the largest count, at SOAK_EVERY (30; 5 for the
# targets of docs/SCALE.md) s between updates: the resident memory is sampled every minute),
# TABLE (1; 0: only the real-time runs), REPEAT (3: the watch and the forward pass alone in turn, a bench before the first watch and after each), ASCENT_BIN (target/release/ascent, built if missing). Fields per count: one per 40 aircraft,
# 1 to 500.
# The numbers are of this machine at this moment: run it on a quiet machine, and compare
# ratios of one run, not times of two.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="$(realpath -m "${1:-$ROOT/runs/scale}")"
COUNTS="${COUNTS:-50 200 1000 5000 20000}" MINUTES="${MINUTES:-2}" EVERY="${EVERY:-5}"
NEAR="${NEAR:-EDDF}" LIVE_MINUTES="${LIVE_MINUTES:-3}" SOAK_MINUTES="${SOAK_MINUTES:-0}" TABLE="${TABLE:-1}" SOAK_EVERY="${SOAK_EVERY:-30}" REPEAT="${REPEAT:-3}"
ASCENT_BIN="${ASCENT_BIN:-$ROOT/target/release/ascent}"
if [ ! -x "$ASCENT_BIN" ]; then
  (cd "$ROOT" && cargo build --release --quiet)
fi
command -v /usr/bin/time >/dev/null || { echo "error: /usr/bin/time (GNU time) is needed for the peak memory" >&2; exit 2; }
mkdir -p "$OUT"
summary="$OUT/summary.jsonl"
: > "$summary"
region() { # N DIR MINUTES: the region of N aircraft in DIR
  local n=$1 dir=$2 minutes=$3 fields=$(( $1 / 40 ))
  (( fields < 1 )) && fields=1
  (( fields > 500 )) && fields=500
  local local_n=$(( n > fields ? n - fields : 0 ))
  rm -rf "$dir" && mkdir -p "$dir"
  "$ASCENT_BIN" simulate --region "$fields" --near "$NEAR" --local-aircraft "$local_n" \
    --minutes "$minutes" --seed 1 --sbs "$dir/region.sbs" --fields-out "$dir/fields" 2>&1 | tail -1 >&2
  echo "$fields"
}
# A line's status, cut from its end without parsing the rest (at 20,000 aircraft a line is
# about 47 MB: parsing it in Python would take a core from the watch).
statuses() {
  python3 -u -c 'import sys
for l in sys.stdin.buffer:
    at = l.rfind(b",\"status\":")
    sys.stdout.buffer.write(l[at + 10:-2] + b"\n"); sys.stdout.flush()'
}
for n in $COUNTS; do
  [ "$TABLE" = 0 ] && break
  dir="$OUT/n$n"
  fields=$(region "$n" "$dir" "$MINUTES")
  # The watch and the forward pass alone in turn, REPEAT times, each watch between two benches
  # (the first at the nominal count): on a shared machine the speed drifts, and alternating
  # keeps the drift out of their ratio.
  "$ASCENT_BIN" bench --backend cpu --model h11-k5 --batch "$n" --json > "$dir/bench.0.json" 2>/dev/null
  for ((r = 1; r <= REPEAT; r++)); do
    /usr/bin/time -f "%M" -o "$dir/rss_kb.$r" "$ASCENT_BIN" watch --sbs-file "$dir/region.sbs" --speed max \
      --every "$EVERY" --fields "$dir/fields" --backend cpu --out-jsonl "$dir/out.jsonl" \
      2> >(grep -v '^ALERT' > "$dir/watch.err")
    statuses < "$dir/out.jsonl" > "$dir/status.$r.jsonl"
    rm -f "$dir/out.jsonl"
    predicted=$(python3 - "$dir/status.$r.jsonl" <<'EOF'
import json, sys, statistics
lines = [json.loads(l) for l in open(sys.argv[1])]
print(round(statistics.median(s["predicted"] for s in lines[len(lines) // 2:])))
EOF
)
    "$ASCENT_BIN" bench --backend cpu --model h11-k5 --batch "$predicted" --json > "$dir/bench.$r.json" 2>/dev/null
  done
  rm -f "$dir/region.sbs"
  python3 - "$dir" "$n" "$fields" "$REPEAT" >> "$summary" <<'EOF'
import json, statistics, sys
d, n, fields, repeat = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
rows, total, benches, rss = [], [], [], []
for r in range(1, repeat + 1):
    st = [json.loads(l) for l in open(f"{d}/status.{r}.jsonl")]
    # From the update at which every history has filled (the predicted count stops growing).
    peak = max(s["predicted"] for s in st)
    first = next(i for i, s in enumerate(st) if s["predicted"] >= 0.95 * peak)
    run = st[first:]
    rows += run[1:]
    # An update in all: its stages and the writing of its own JSONL line (the next status says it).
    total += [s["latency_ms"]["update"] + nxt["latency_ms"]["previous_line"] for s, nxt in zip(run, run[1:])]
    benches.append(json.load(open(f"{d}/bench.{r}.json"))["results"][0]["median_ms"])
    rss.append(int(open(f"{d}/rss_kb.{r}").read()) / 1024)
benches.insert(0, json.load(open(f"{d}/bench.0.json"))["results"][0]["median_ms"])
med = lambda k: statistics.median(s["latency_ms"][k] for s in rows)
total.sort()
p99 = total[min(len(total) - 1, int(0.99 * len(total)))]
print(json.dumps({
    "aircraft": n, "fields": fields, "repeat": repeat, "updates": len(total), "predicted": statistics.median(s["predicted"] for s in rows),
    "alerts": statistics.median(s["alerts"] for s in rows),
    "ingest_ms": med("ingest"), "track_ms": med("track"), "histories_ms": med("histories"),
    "forward_ms": med("forward"), "probe_ms": med("probe"), "write_ms": med("write"),
    "line_ms": med("previous_line"),
    "update_median_ms": statistics.median(total), "update_p99_ms": p99, "bench_forward_ms": statistics.median(benches),
    "bench_runs_ms": benches, "rss_mb": max(rss),
}))
EOF
done
if [ "$LIVE_MINUTES" != 0 ]; then
  n=${COUNTS##* }
  dir="$OUT/live"
  fields=$(region "$n" "$dir" "$LIVE_MINUTES")
  /usr/bin/time -f "%M" -o "$dir/rss_kb" "$ASCENT_BIN" watch --sbs-file "$dir/region.sbs" --speed 1 \
    --every "$EVERY" --fields "$dir/fields" --backend cpu --out-jsonl "$dir/out.jsonl" \
    2> >(grep -v '^ALERT' > "$dir/watch.err")
  rm -f "$dir/region.sbs"
  python3 - "$dir" "$n" "$fields" >> "$summary" <<'EOF'
import json, statistics, sys
d, n, fields = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
st = [json.loads(l)["status"] for l in open(f"{d}/out.jsonl")]
print(json.dumps({"live": True, "aircraft": n, "fields": fields, "updates": len(st),
    "late_ms_median": statistics.median(s["late_ms"] for s in st), "late_ms_max": max(s["late_ms"] for s in st),
    "updates_skipped": st[-1]["updates_skipped"],
    "update_median_ms": statistics.median(s["latency_ms"]["update"] for s in st),
    "rss_mb": int(open(f"{d}/rss_kb").read()) / 1024}))
EOF
  rm -f "$dir/out.jsonl"
fi
if [ "$SOAK_MINUTES" != 0 ]; then
  n=${COUNTS##* }
  dir="$OUT/soak"
  fields=$(region "$n" "$dir" "$((SOAK_MINUTES + 2))")
  /usr/bin/time -f "%M" -o "$dir/rss_kb" "$ASCENT_BIN" watch --sbs-file "$dir/region.sbs" --speed 1 \
    --every "$SOAK_EVERY" --fields "$dir/fields" \
    --backend cpu --out-jsonl - 2> >(grep -v '^ALERT' > "$dir/watch.err") \
    | statuses > "$dir/status.jsonl" &
  sleep 1
  pid=$(pgrep -n -f -- "--fields $dir/fields")
  : > "$dir/rss.tsv"
  for ((m = 0; m <= SOAK_MINUTES; m++)); do
    echo -e "$m\t$(awk '/VmRSS/ {print $2}' "/proc/$pid/status")" >> "$dir/rss.tsv"
    sleep 60
  done
  kill "$pid" 2>/dev/null || true
  wait || true
  rm -f "$dir/region.sbs"
  python3 - "$dir" "$n" "$fields" >> "$summary" <<'EOF'
import json, statistics, sys
d, n, fields = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rss = [int(l.split()[1]) / 1024 for l in open(f"{d}/rss.tsv") if len(l.split()) == 2]
# The watch is stopped by a signal, mid-line perhaps: its last line may be torn (only that one).
lines = open(f"{d}/status.jsonl").read().splitlines()
st = [json.loads(l) for l in lines[:-1]]
try:
    st.append(json.loads(lines[-1]))
except ValueError:
    pass
print(json.dumps({"soak": True, "aircraft": n, "fields": fields, "minutes": len(rss) - 1, "updates": len(st),
    "rss_mb": rss, "predicted_median": statistics.median(s["predicted"] for s in st),
    "updates_skipped": st[-1]["updates_skipped"], "late_ms_max": max(s["late_ms"] for s in st),
    "late_ms_median": statistics.median(s["late_ms"] for s in st),
    "update_median_ms": statistics.median(s["latency_ms"]["update"] for s in st),
    "peak_rss_mb": int(open(f"{d}/rss_kb").read().split()[-1]) / 1024}))
EOF
fi
python3 - "$summary" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print("| aircraft (forecast) | fields | track ms | histories ms | forward ms | probe ms | write + JSONL ms | update median / p99 ms | forward alone ms | median / p99 ÷ forward alone | probe ÷ forward | peak RSS |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for r in rows:
    if r.get("live") or r.get("soak"):
        continue
    b = r["bench_forward_ms"]
    print(f"| {r['predicted']:.0f} | {r['fields']} | {r['track_ms']:.1f} | {r['histories_ms']:.1f} | {r['forward_ms']:.1f} | {r['probe_ms']:.1f} "
          f"| {r['write_ms'] + r['line_ms']:.1f} | {r['update_median_ms']:.1f} / {r['update_p99_ms']:.1f} | {b:.1f} "
          f"| {r['update_median_ms'] / b:.2f} / {r['update_p99_ms'] / b:.2f} | {r['probe_ms'] / r['forward_ms']:.3f} | {r['rss_mb']:.0f} MB |")
for r in rows:
    if r.get("live"):
        print(f"\nreal time (--speed 1, --every), {r['aircraft']} aircraft over {r['fields']} fields, {r['updates']} updates: "
              f"late by {r['late_ms_median']:.0f} ms (median), {r['late_ms_max']:.0f} ms at most; {r['updates_skipped']} updates skipped; "
              f"update {r['update_median_ms']:.0f} ms (median); peak RSS {r['rss_mb']:.0f} MB")
    if r.get("soak"):
        m = r["rss_mb"]
        print(f"\nover {r['minutes']} minutes in real time, {r['aircraft']} aircraft over {r['fields']} fields ({r['predicted_median']:.0f} forecast), "
              f"{r['updates']} updates: resident memory {m[1]:.0f} MB after a minute, {m[-1]:.0f} MB at the end, {max(m):.0f} MB at most; "
              f"{r['updates_skipped']} updates skipped, late by {r['late_ms_median']:.0f} ms (median), {r['late_ms_max']:.0f} ms at most; "
              f"update {r['update_median_ms']:.0f} ms (median); peak RSS {r['peak_rss_mb']:.0f} MB")
EOF
