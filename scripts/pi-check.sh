#!/usr/bin/env bash
# The one check to run on a real aarch64 board (a Raspberry Pi 4 or 5), as scripts/device-check.sh
# is for a GPU: what docs/SCALE.md's Pi rows estimate on paper, measured. Needs a release `ascent`
# for aarch64 (the Debian package's /usr/bin/ascent, or ASCENT_BIN=PATH), python3, and neither a
# Rust toolchain nor the network. In order:
#   1. the board: model, cores, clocks, the kernel's CPU features, memory, the temperature and
#      throttling state (a Pi that throttles measures its heat sink, not the code);
#   2. the native CPU backend's forward pass (`ascent bench --backend cpu`) at B = 1, 8, 32, 128
#      and 512 on every core and on one, with the NEON and the portable kernels: latency,
#      aircraft per second and GFLOP/s, against the ceiling of the matrix products' crate;
#   3. the instructions and cycles of one B = 32 run when `perf` is there (the counts the
#      qemu-aarch64 of Debian cannot give: it ships no instruction-counting plugin);
#   4. `watch` on replays of SIMULATED traffic: one field (at most AIRCRAFT at once, default 24)
#      at `--speed max`, every update's latency (p50, p99, max) from its status, and in real time
#      (`--speed 1`) for a minute, whether each update keeps up with the one-second cadence (the
#      late and skipped counts); and a region of REGION aircraft (default 1000, a field per 40,
#      near NEAR, default EDDF, as scripts/scale.sh makes it) at `--every 5`;
#   5. `--backend auto` on the board (whether it finds the V3D through Mesa and which it keeps).
# Writes pi-check.json and pi-check.log under OUT (default runs/pi). The whole run stays under
# 10 minutes on a Pi 4.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-runs/pi}
mkdir -p "$out"
log="$out/pi-check.log"
exec > >(tee "$log") 2>&1
bin=${ASCENT_BIN:-$(command -v ascent || echo target/release/ascent)}
[ -x "$bin" ] || { echo "no ascent binary: install the package or set ASCENT_BIN" >&2; exit 2; }
aircraft=${AIRCRAFT:-24}
region=${REGION:-1000}
start=$(date +%s)
say() { echo "== $* ($(( $(date +%s) - start )) s)"; }
work=$(mktemp -d "${TMPDIR:-/tmp}/ascent-pi.XXXXXX")
trap 'rm -rf "$work"' EXIT

say "1/5 the board"
tr -d '\0' </proc/device-tree/model 2>/dev/null && echo
uname -m
lscpu | grep -E '^(Model name|CPU\(s\)|CPU max MHz|CPU min MHz|Flags)' || true
grep -m1 -E '^Features' /proc/cpuinfo || true
grep -E '^(MemTotal|MemAvailable)' /proc/meminfo
command -v vcgencmd >/dev/null && { vcgencmd measure_temp; vcgencmd get_throttled; vcgencmd measure_clock arm; }
"$bin" --version
"$bin" predict --backend cpu examples/kbtp-sample.txt 2>&1 >/dev/null | grep '^backend:'

say "2/5 the forward pass: ascent bench --backend cpu"
batches=${BATCHES:-1,8,32,128,512}
timeout 180 "$bin" bench --backend cpu --batch "$batches" --ceiling-s 2 --json >"$out/bench-all-cores.json"
timeout 120 "$bin" bench --backend cpu --batch "$batches" --threads 1 --ceiling-s 0 --json >"$out/bench-one-core.json"
timeout 120 "$bin" bench --backend cpu --batch 32,512 --isa portable --ceiling-s 0 --json >"$out/bench-portable.json"

say "3/5 instructions and cycles of B = 32 (perf)"
if command -v perf >/dev/null; then
  timeout 60 perf stat -x, -e instructions,cycles -o "$out/perf-b32.csv" \
    "$bin" bench --backend cpu --batch 32 --reps 100 --warmup 5 --min-time-s 0 --ceiling-s 0 >/dev/null 2>&1
  cat "$out/perf-b32.csv"
else
  echo "(no perf: apt install linux-perf for the counts)"
fi

say "4/5 watch: the field ($aircraft aircraft at once at most) at --speed max and --speed 1, a region of $region aircraft"
"$bin" simulate --sbs "$work/field.sbs" --hours 0.25 --max-aircraft "$aircraft" --seed 11 2>/dev/null
timeout 240 "$bin" watch --sbs-file "$work/field.sbs" --speed max --backend cpu \
  --out-jsonl "$work/field-max.jsonl" 2>"$work/field-max.err" || echo "watch failed: $(tail -3 "$work/field-max.err")"
timeout 75 "$bin" watch --sbs-file "$work/field.sbs" --speed 1 --updates 60 --backend cpu \
  --out-jsonl "$work/field-real-time.jsonl" 2>"$work/field-real-time.err" || true
# A region as scripts/scale.sh makes one: a field per 40 aircraft near NEAR, an update every 5 s.
fields=$(( region / 40 )); [ "$fields" -ge 1 ] || fields=1
"$bin" simulate --region "$fields" --near "${NEAR:-EDDF}" --local-aircraft $(( region - fields )) \
  --minutes 2 --seed 1 --sbs "$work/region.sbs" --fields-out "$work/fields" >/dev/null 2>&1
timeout 240 "$bin" watch --sbs-file "$work/region.sbs" --speed max --every 5 --fields "$work/fields" \
  --backend cpu --out-jsonl "$work/region-max.jsonl" 2>"$work/region-max.err" || echo "region watch failed: $(tail -3 "$work/region-max.err")"

say "5/5 --backend auto"
timeout 60 "$bin" predict --backend auto examples/kbtp-sample.txt 2>&1 >/dev/null | grep '^backend' | tee "$out/auto.txt"

python3 - "$out" "$work" "$aircraft" <<'PY'
import json, sys
out, work, aircraft = sys.argv[1], sys.argv[2], int(sys.argv[3])
def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))] if v else None
report = {"bench": {}, "watch": {}}
for name in ["all-cores", "one-core", "portable"]:
    try:
        b = json.load(open(f"{out}/bench-{name}.json"))
    except Exception as e:
        print(f"bench {name}: {e}")
        continue
    report["bench"][name] = b
    print(f"bench {name}: {b['detail']}; ceiling {b.get('ceiling_gflops')} GFLOP/s")
    for r in b["results"]:
        print(f"  B={r['batch']:4}: median {r['median_ms']:8.3f} ms, {r['aircraft_per_s']:9.0f} aircraft/s, {r['gflops']:6.1f} GFLOP/s")
for key in ["field-max", "field-real-time", "region-max"]:
    try:
        lines = [json.loads(l) for l in open(f"{work}/{key}.jsonl")]
    except Exception as e:
        print(f"watch {key}: {e}")
        continue
    upd = [l["status"]["latency_ms"]["update"] for l in lines]
    fwd = [l["status"]["latency_ms"]["forward"] for l in lines]
    pred = [l["status"]["predicted"] for l in lines]
    w = {"updates": len(lines), "predicted_max": max(pred, default=0),
         "update_ms": {"p50": pct(upd, .5), "p99": pct(upd, .99), "max": max(upd, default=None)},
         "forward_ms": {"p50": pct(fwd, .5), "p99": pct(fwd, .99)},
         "late_ms_max": max((l["status"]["late_ms"] for l in lines), default=None),
         "updates_skipped": lines[-1]["status"]["updates_skipped"] if lines else None}
    report["watch"][key] = w
    print(f"watch {key}: {w['updates']} updates, up to {w['predicted_max']} aircraft forecast; update p50 {w['update_ms']['p50']:.2f} ms, "
          f"p99 {w['update_ms']['p99']:.2f} ms, max {w['update_ms']['max']:.2f} ms; forward p50 {w['forward_ms']['p50']:.2f} ms; "
          f"late at most {w['late_ms_max']} ms, {w['updates_skipped']} updates skipped")
json.dump(report, open(f"{out}/pi-check.json", "w"), indent=1)
PY
say "done: $out/pi-check.json, $log"
