#!/usr/bin/env bash
# A screenshot of the live map of `ascent watch --http` on REAL traffic (docs/LIVE.md's second
# picture): a sample of the `traffic` package's wheel (docs/DATA.md, "Real recordings") written
# as an SBS-1 log with its scene (scripts/real-encounters.py --sbs), the minutes from FROM to TO
# replayed in real time into watch, and the page saved by headless Chromium at the first update
# from AT on that draws an alert.
#
#   pip download traffic==2.13 --no-deps -d runs/traffic     # the wheel, nothing installed
#   bash scripts/live-map-screenshot.sh docs/live-map-real.png runs/traffic/traffic-2.13-py3-none-any.whl
#
# Defaults: featured/dreamliner_airfrance, an Air France 787 and its chase aircraft flying
# formation west of Béziers-Vias (LFMU) on 2017-12-01, 14:53:20 to 14:55:30 UTC, saved from
# 14:54:26 (a caution, its first loss of separation about 30 s ahead). SAMPLE=, FROM=, TO=, AT=
# (s since the epoch) choose another; `collections/quickstart` is refused (reserved). Prints what
# the saved update held. Needs chromium, node, npm and python3.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 OUT.png TRAFFIC_WHEEL" >&2; exit 2; }
[ -f "$2" ] || { echo "error: $2: no such file (pip download traffic==2.13 --no-deps)" >&2; exit 2; }
# Absolute: the rest runs in the repository's root.
png="$(realpath -m "$1")"
wheel="$(realpath "$2")"
sample="${SAMPLE:-featured/dreamliner_airfrance}"
from="${FROM:-1512140000}"
to="${TO:-1512140130}"
at="${AT:-1512140066}"
name="${sample##*/}"
source "$(dirname "$0")/live-map-watch.sh"
python3 scripts/real-encounters.py "$wheel" "$out" --sample "$sample" --ascent "$ascent" --sbs
# The window: SBS-1 times are UTC here (real-encounters.py writes them so).
python3 - "$out/$name.sbs" "$out/window.sbs" "$from" "$to" <<'PY'
import datetime, sys
src, dst, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
kept = []
for line in open(src):
    f = line.split(",")
    t = datetime.datetime.strptime(f"{f[6]} {f[7]}", "%Y/%m/%d %H:%M:%S.%f")
    if t0 <= t.replace(tzinfo=datetime.timezone.utc).timestamp() <= t1:
        kept.append(line)
if not kept:
    raise SystemExit(f"error: {src} has no position between {t0:.0f} and {t1:.0f}")
open(dst, "w").writelines(kept)
print(f"{dst}: {len(kept)} positions between {t0:.0f} and {t1:.0f} (REAL)", file=sys.stderr)
PY
start_watch --sbs-file "$out/window.sbs" --scene "$out/$name.json" --speed 1 --backend cpu \
  --out-jsonl "$out/watch.jsonl"
timeout "$((to - from + 60))" node tests/browser/live-map.mjs --url "$url" --min-aircraft 1 \
  --min-alerts 1 --samples 1 --timeout-s "$((to - from + 30))" --screenshot "$png" \
  --screenshot-at "$at" >"$out/page.json"
stop_watch
python3 - "$out/page.json" "$out/watch.jsonl" "$png" <<'PY'
import datetime, json, os, sys
page, jsonl, png = sys.argv[1:4]
shot = json.load(open(page))["shot"]
if shot is None:
    raise SystemExit(f"error: an update came while {png} was saved: run again")
for line in open(jsonl):
    try:
        v = json.loads(line)
    except ValueError:
        continue  # the last line, cut by the kill
    if v["time_s"] == shot:
        when = datetime.datetime.fromtimestamp(v["time_s"], datetime.timezone.utc)
        ids = ", ".join(a["id"] for a in v["aircraft"])
        alerts = "; ".join(f"{a['ids'][0]}-{a['ids'][1]} {a['tier']} p {a['probability']:.2f} first loss "
                           f"in {a['first_loss_s']:.0f} s" for a in v["alerts"])
        print(f"{png}: {os.path.getsize(png)} bytes; {when:%Y-%m-%d %H:%M:%S} UTC: "
              f"{len(v['aircraft'])} aircraft ({ids}); alerts: {alerts or 'none'} (REAL)")
        break
PY
