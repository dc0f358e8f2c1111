#!/usr/bin/env bash
# The live map of `ascent watch --http` in headless Chromium, on a replay of simulated pattern
# traffic with scripted encounters 25 km out and four aircraft orbiting 18-30 km out
# (scripts/encounter-replay.py), as gliders and holds are, well beyond the pattern: the page goes
# live, draws the aircraft and the alerts, and the counts it drew at five updates are those of
# the same updates in `--out-jsonl`; at each of them every aircraft is inside the view with its
# label whole; at one more, a pair inside the separation volume is said to be on the map and in
# the alert list ("inside the volume now") as in the JSONL (`inside_now`); dragged away, the page marks at the edge what left the view (the alerted pair as
# one mark); an alert clicked in the list shows its pair; "fit" brings everything back
# (tests/browser/live-map.mjs --check-view). Also checks the server's other routes.
# SCREENSHOT=PATH saves the page with an alert drawn (docs/LIVE.md's picture); SHOTS=DIR saves
# the page at each step of the view's check. Needs chromium, node, npm and python3.
set -euo pipefail
source "$(dirname "$0")/live-map-watch.sh"
"$ascent" simulate --sbs "$out/sim.sbs" --hours 0.25 --max-aircraft 8 --seed 7 2>/dev/null
python3 scripts/encounter-replay.py "$out/sim.sbs" "$out/replay.sbs" --every-s 120 \
  --south-km 25 --distant 4
start_watch --sbs-file "$out/replay.sbs" --speed 3 --backend cpu --out-jsonl "$out/watch.jsonl"
shot=()
if [ -n "${SCREENSHOT:-}" ]; then shot=(--screenshot "$SCREENSHOT"); fi
if [ -n "${SHOTS:-}" ]; then mkdir -p "$SHOTS"; shot+=(--shots "$SHOTS"); fi
timeout 200 node tests/browser/live-map.mjs --url "$url" --min-aircraft 3 --min-alerts 1 \
  --samples 5 --min-inside 1 --timeout-s 180 --check-view "${shot[@]}" >"$out/page.json"
# The other routes, as a poller or another map sees them (python3: curl is not on every machine).
python3 - "$url" "$out" <<'PY'
import sys, urllib.error, urllib.request
url, out = sys.argv[1], sys.argv[2]
for path in ["aircraft.json", "forecast.geojson"]:
    with urllib.request.urlopen(url + path, timeout=10) as r, open(f"{out}/{path}", "wb") as f:
        f.write(r.read())
try:
    urllib.request.urlopen(url + "no-such-page", timeout=10)
    raise SystemExit("FAIL: /no-such-page was served")
except urllib.error.HTTPError as e:
    assert e.code == 404, f"FAIL: /no-such-page answered {e.code}, not 404"
PY
stop_watch
python3 - "$out/page.json" "$out/watch.jsonl" <<'PY'
import json, math, sys
page = json.load(open(sys.argv[1]))
lines = {}
for l in open(sys.argv[2]):
    try:
        v = json.loads(l)
    except ValueError:
        continue  # the last line, cut by the kill
    lines[v["time_s"]] = v
samples = page["samples"]
assert len(samples) >= 6, f"the page drew {len(samples)} updates, not 5 and one with a pair inside: {samples}"
assert samples[-1]["insideNow"] >= 1, f"no update drawn with a pair inside the volume: {samples[-1]}"
for s in samples:
    v = lines.get(s["time"])
    assert v is not None, f"the page drew an update at {s['time']} that the JSONL does not have"
    want = (len(v["aircraft"]), len(v["alerts"]))
    assert (s["aircraft"], s["alerts"]) == want, f"at {s['time']}: page drew {s}, JSONL has {want}"
    # A pair inside the volume now is said to be, on the map as in the JSONL.
    inside = sum(1 for al in v["alerts"] if al["inside_now"])
    assert s["insideNow"] == inside and s["insideListed"] == min(inside, 50), \
        f"at {s['time']}: {inside} alerts inside the volume in the JSONL, the page says {s}"
    # The view follows the traffic: every aircraft of the update inside it, its label whole.
    assert s["autoFit"] == "on" and s["inView"] == s["aircraft"] and s["labelsCut"] == 0, \
        f"at {s['time']}: not every aircraft in view with its label whole: {s}"
far = max((math.hypot(*a["position"][:2]) for v in lines.values() for a in v["aircraft"]), default=0)
assert far > 20, f"the replay forecast no aircraft beyond 20 km (at most {far:.1f} km)"
print(f"live map: {len(samples)} updates drawn as the JSONL has them, every aircraft in view "
      f"({', '.join(str(s['aircraft']) + ' aircraft/' + str(s['alerts']) + ' alerts' for s in samples)}); "
      f"{page['drawn']} pixels drawn")
v = page["view"]
print(f"live map view: dragged away, {v['panned']['aircraft'] - v['panned']['inView']} of "
      f"{v['panned']['aircraft']} aircraft out of view, marked: {' '.join(v['panned']['edge'])}; "
      f"alert {v['shown']['pair'] or '(none listed)'} clicked: shown; 'fit': {v['fitted']['inView']} of "
      f"{v['fitted']['aircraft']} in view, rings every {v['fitted']['ringsNm']} NM")
PY
python3 - "$out/aircraft.json" "$out/forecast.geojson" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
assert "now" in doc and isinstance(doc["aircraft"], list), doc
for a in doc["aircraft"]:
    assert len(a["hex"]) == 6, a
    if "forecast" in a:
        assert all(0 <= m["probability"] <= 1 for m in a["forecast"]["modes"]), a
        assert len(a["forecast"]["t_s"]) == len(a["forecast"]["modes"][0]["path"]), a
geo = json.load(open(sys.argv[2]))
assert geo["type"] == "FeatureCollection", geo
print(f"aircraft.json: {len(doc['aircraft'])} aircraft; forecast.geojson: {len(geo['features'])} features")
PY
