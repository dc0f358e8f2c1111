#!/usr/bin/env python3
"""Writes the multi-aircraft recordings among the `traffic` package's samples (real ADS-B) as
geodetic track CSVs (`time_s,id,lat,lon,alt_ft`) with a scene file for each, to score conflict
alerts on with `ascent eval --alerts`.

    pip download traffic==2.13 --no-deps -d runs/traffic     # the wheel, nothing installed
    python3 scripts/real-encounters.py runs/traffic/traffic-2.13-py3-none-any.whl runs/real \
        [--sample featured/dreamliner_airfrance ...] [--ascent target/release/ascent]
    ascent eval --alerts runs/real/dreamliner_airfrance.csv \
        --scene runs/real/dreamliner_airfrance.json --backend cpu --json

Without --sample: DEFAULT_SAMPLES, those of traffic 2.13 with two aircraft airborne within 10 km
and 3,000 ft of each other at the same second (the others hold one aircraft, or several never up
at once). Per SAMPLE (NAME its last path part): OUT/NAME.json, `ascent scene --icao CODE` for the
field within 10 km of at least half the positions, or else (not at one field) the field nearest
the centroid of the co-airborne nearby pairs (of all positions where there are none); and
OUT/NAME.csv, the positions within --radius-km (default 50, what `eval --alerts` tracks) of the
scene origin: `time_s` since the sample's first kept row, `id` the ICAO address (with the
callsign when one address flies several). Rows without a position or an altitude, marked on the
ground or beyond the radius are dropped and counted on stderr, with the pairs and the losses of
separation (1,500 ft / 450 ft at the same second, each aircraft at 1 Hz, linear between fixes at
most 10 s apart): onsets after 1 s apart, and after 30 s apart as `eval --alerts` counts them.
Files are written whole or not at all. `collections/quickstart` is refused: it is kept aside for
an independent evaluation of this project and must not be used to train, tune or test.

With --sbs, also OUT/NAME.sbs: the same positions as an SBS-1 log (one MSG,3 per fix, at its
recorded UTC time) that `ascent watch --sbs-file` replays (scripts/live-map-screenshot.sh).
"""

from __future__ import annotations

import argparse
import csv
import gzip
import json
import math
import os
import subprocess
import sys
import zipfile
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sbs_lines import msg3  # noqa: E402

RESERVED = {"collections/quickstart"}
DEFAULT_SAMPLES = ("featured/dreamliner_airfrance", "collections/switzerland", "firefighting/calfire")
MAX_ROWS = 5_000_000
MAX_BYTES = 256 << 20
MAX_GAP_S, REARM_S = 10.0, 30  # interpolate across at most this gap, s; a loss re-arms after this long apart, s
NEAR_KM, NEAR_FT = 10.0, 3000.0
SEP_KM, SEP_FT = 1500 * 0.0003048, 450.0
HERE = os.path.dirname(os.path.abspath(__file__))


def dist_km(a, b):
    """Great-circle distance between (lat, lon, ...) tuples, km."""
    p1, p2 = math.radians(a[0]), math.radians(b[0])
    h = math.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(math.radians(b[1] - a[1]) / 2) ** 2
    return 2 * 6371.0088 * math.asin(min(1.0, math.sqrt(h)))


def load_fields(path):
    """Fields with an elevation, as a 1-degree grid of (code, name, lat, lon) at the mean runway midpoint."""
    runways = defaultdict(list)
    with open(path, encoding="utf-8") as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            if r["elevation_ft"]:
                mid = ((float(r["lat1"]) + float(r["lat2"])) / 2, (float(r["lon1"]) + float(r["lon2"])) / 2)
                runways[(r["code"], r["name"])].append(mid)
    grid = defaultdict(list)
    for (code, name), mids in runways.items():
        lat, lon = (sum(m[k] for m in mids) / len(mids) for k in (0, 1))
        grid[(math.floor(lat), math.floor(lon))].append((code, name, lat, lon))
    return grid


def nearest(grid, p):
    """(km, (code, name, lat, lon)) of the field nearest p, searched in growing rings of cells."""
    best, i0, j0 = None, math.floor(p[0]), math.floor(p[1])
    for r in range(0, 30):
        ring = [(i, j) for i in range(i0 - r, i0 + r + 1) for j in range(j0 - r, j0 + r + 1) if max(abs(i - i0), abs(j - j0)) == r]
        best = min(([best] if best else []) + [(dist_km(p, f[2:]), f) for c in ring for f in grid.get(c, ())], default=None)
        # Every cell outside ring r lies at least r degrees of latitude or (shrunk) longitude away.
        if best and best[0] <= r * 111.0 * max(0.05, math.cos(math.radians(min(89.0, abs(p[0]) + r)))):
            return best
    return best


def read_rows(wheel, sample):
    member = f"traffic/data/samples/{sample}.json.gz"
    with zipfile.ZipFile(wheel) as z:
        if member not in z.namelist():
            raise SystemExit(f"error: {wheel} has no {member}")
        # Read at most the limit of the unpacked JSON, so a hostile archive cannot exhaust memory.
        with z.open(member) as raw, gzip.GzipFile(fileobj=raw) as gz:
            text = gz.read(MAX_BYTES + 1)
    if len(text) > MAX_BYTES:
        raise SystemExit(f"error: {member} unpacks to more than {MAX_BYTES >> 20} MiB")
    data = json.loads(text)
    if isinstance(data, dict) and data and all(isinstance(v, dict) for v in data.values()):
        # Some samples are a pandas frame by column: {column: {row: value}}.
        keys = sorted({k for v in data.values() for k in v}, key=lambda k: int(k) if k.isdigit() else 0)
        if len(keys) > MAX_ROWS:
            raise SystemExit(f"error: {member} has more than {MAX_ROWS} rows")
        data = [{c: col.get(k) for c, col in data.items()} for k in keys]
    if not isinstance(data, list) or len(data) > MAX_ROWS or not all(isinstance(r, dict) for r in data):
        raise SystemExit(f"error: {member} is not a list of at most {MAX_ROWS} records")
    return member, data


def tracks(rows):
    """{id: [(time_s, lat, lon, alt_ft)] in time order}, the drop counts, repeated timestamps and
    the first kept row's time (s since the epoch: time_s is counted from it)."""
    dropped = {"no position or altitude": 0, "on the ground": 0}
    kept, callsigns = [], defaultdict(set)
    for r in rows:
        if not all(isinstance(r.get(k), (int, float)) for k in ("timestamp", "latitude", "longitude", "altitude")):
            dropped["no position or altitude"] += 1
        elif r.get("onground") is True:
            dropped["on the ground"] += 1
        else:
            callsigns[str(r.get("icao24"))].add(str(r.get("callsign") or ""))
            kept.append(r)
    if not kept:
        return {}, dropped, 0, 0.0  # Timestamps below are in milliseconds in these samples (seconds in some older ones).
    scale = 1e-3 if kept[0]["timestamp"] > 1e11 else 1.0
    kept.sort(key=lambda r: r["timestamp"])
    t0, out, repeated = kept[0]["timestamp"] * scale, defaultdict(list), 0
    for r in kept:
        icao = str(r.get("icao24"))
        ident = icao if len(callsigns[icao]) == 1 else f"{icao}-{(r.get('callsign') or 'none').strip()}"
        t = round(r["timestamp"] * scale - t0, 3)
        if out[ident] and out[ident][-1][0] == t:
            repeated += 1
            continue
        out[ident].append((t, r["latitude"], r["longitude"], float(r["altitude"])))
    return out, dropped, repeated, t0


def per_second(tr):
    """{whole second: [(id, (lat, lon, alt_ft))]}: each track at 1 Hz, interpolated across gaps of at most 10 s."""
    now = defaultdict(list)
    for ident, fixes in tr.items():
        seen = set()
        for a, b in zip(fixes, fixes[1:] + [None]):
            end = b[0] if b and b[0] - a[0] <= MAX_GAP_S else a[0]
            for k in range(math.ceil(a[0]), math.floor(end) + 1):
                if k not in seen:
                    w = (k - a[0]) / (end - a[0]) if end > a[0] else 0.0
                    seen.add(k)
                    now[k].append((ident, tuple(a[i] + w * (b[i] - a[i]) if w else a[i] for i in (1, 2, 3))))
    return now


def encounters(now):
    """Pair-seconds within 10 km / 3,000 ft with their centroid, and loss onsets (strict, re-armed after 30 s)."""
    near, lat_sum, lon_sum = 0, 0.0, 0.0
    strict = rearmed = 0
    inside_prev, present_prev, last_in = set(), set(), {}
    for t in sorted(now):
        cells = defaultdict(list)
        for ident, p in now[t]:
            cells[(math.floor(p[1] * 111.32 * math.cos(math.radians(p[0])) / NEAR_KM), math.floor(p[0] * 110.57 / NEAR_KM))].append((ident, p))
        inside, both_prev = set(), present_prev if t - 1 in now else set()
        for (cx, cy), here in cells.items():
            for other in (cells.get((cx + dx, cy + dy), ()) for dx in (-1, 0, 1) for dy in (-1, 0, 1)):
                for a, p in here:
                    for b, q in other:
                        if b <= a or abs(p[2] - q[2]) >= NEAR_FT or (d := dist_km(p, q)) >= NEAR_KM:
                            continue
                        near, lat_sum, lon_sum = near + 1, lat_sum + (p[0] + q[0]) / 2, lon_sum + (p[1] + q[1]) / 2
                        if d < SEP_KM and abs(p[2] - q[2]) < SEP_FT:
                            inside.add((a, b))
                            seen_apart = a in both_prev and b in both_prev
                            strict += seen_apart and (a, b) not in inside_prev
                            rearmed += seen_apart and ((a, b) not in last_in or t - last_in[(a, b)] > REARM_S)
                            last_in[(a, b)] = t
        inside_prev, present_prev = inside, {i for i, _ in now[t]}
    centroid = (lat_sum / near, lon_sum / near) if near else None
    return near, centroid, strict, rearmed


def choose_field(grid, now, centroid):
    """(code, why) of the scene's field."""
    counts, n, lat, lon = defaultdict(int), 0, 0.0, 0.0
    every = 60 if len(now) >= 600 else 1  # one position a minute per aircraft is plenty
    for t, here in now.items():
        if t % every == 0:
            for _, p in here:
                n, lat, lon = n + 1, lat + p[0], lon + p[1]
                d, fld = nearest(grid, p)
                counts[fld[:2]] += d < 10.0
    (code, name), share = max(counts.items(), key=lambda kv: kv[1], default=((None, None), 0))
    if n and share / n >= 0.5:
        return code, f"at one field: {share / n:.0%} of the positions within 10 km of {code} ({name})"
    where, what = (centroid, "the co-airborne nearby pairs") if centroid else ((lat / max(n, 1), lon / max(n, 1)), "all positions")
    d, fld = nearest(grid, where)
    top = f"{code} holds {share / n:.0%}" if n and code else "none"
    return fld[0], (f"not at one field ({top} of the positions within 10 km); {fld[0]} ({fld[1]}) is "
                    f"{d:.1f} km from the centroid of {what}, {where[0]:.3f},{where[1]:.3f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("wheel", help="traffic-*.whl (a zip file; nothing is installed or imported)")
    ap.add_argument("out", help="folder to write NAME.csv and NAME.json into")
    ap.add_argument("--sample", action="append", help="e.g. featured/dreamliner_airfrance (repeatable)")
    ap.add_argument("--ascent", default=os.environ.get("ASCENT", "ascent"), help="the ascent binary (ascent scene)")
    ap.add_argument("--radius-km", type=float, default=50.0, help="keep positions this close to the scene origin")
    ap.add_argument("--runways", default=os.path.join(HERE, "..", "scenes", "runways.csv"))
    ap.add_argument("--sbs", action="store_true", help="also write OUT/NAME.sbs, an SBS-1 log of the kept positions")
    a = ap.parse_args(argv)
    samples = [s.strip("/").removesuffix(".json.gz") for s in (a.sample or DEFAULT_SAMPLES)]
    if reserved := [s for s in samples if s in RESERVED]:
        print(f"error: `{reserved[0]}` is reserved for an independent evaluation: it is not to be used "
              "for training, tuning or testing", file=sys.stderr)
        return 2
    names = [s.rsplit("/", 1)[-1] for s in samples]
    if len(set(names)) != len(names):
        print("error: two samples share a name: " + ", ".join(samples), file=sys.stderr)
        return 2
    if not 1.0 <= a.radius_km <= 500.0:
        print("error: --radius-km must be between 1 and 500 (ascent refuses points beyond 500 km)", file=sys.stderr)
        return 2
    grid = load_fields(a.runways)
    os.makedirs(a.out, exist_ok=True)
    for sample, name in zip(samples, names):
        member, rows = read_rows(a.wheel, sample)
        tr, dropped, repeated, t0 = tracks(rows)
        if not tr:
            print(f"error: {member} has no airborne rows with a position and an altitude", file=sys.stderr)
            return 2
        now = per_second(tr)
        code, why = choose_field(grid, now, encounters(now)[1])
        csv_path, scene_path = os.path.join(a.out, name + ".csv"), os.path.join(a.out, name + ".json")
        done = subprocess.run([a.ascent, "scene", "--icao", code, "--out", scene_path + ".tmp"], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"error: ascent scene --icao {code}: {done.stderr.strip()}", file=sys.stderr)
            return 2
        with open(scene_path + ".tmp", encoding="utf-8") as f:
            scene = json.load(f)
        origin = (scene["origin_lat_deg"], scene["origin_lon_deg"])
        inside = {i: [f for f in fx if dist_km(f[1:], origin) <= a.radius_km] for i, fx in tr.items()}
        dropped[f"beyond {a.radius_km:g} km of {code}"] = sum(len(fx) for fx in tr.values()) - sum(len(fx) for fx in inside.values())
        tr = {i: fx for i, fx in inside.items() if fx}
        if not tr:
            os.remove(scene_path + ".tmp")
            print(f"error: {member} has no airborne row within {a.radius_km:g} km of {code}", file=sys.stderr)
            return 2
        near, _, strict, rearmed = encounters(per_second(tr))
        lines = ["time_s,id,lat,lon,alt_ft\n"] + [
            f"{t:.3f},{ident},{lat!r},{lon!r},{alt!r}\n"
            for t, ident, lat, lon, alt in sorted((f[0], i, *f[1:]) for i, fx in tr.items() for f in fx)]
        os.replace(scene_path + ".tmp", scene_path)
        with open(csv_path + ".tmp", "w", encoding="utf-8") as f:
            f.writelines(lines)
        os.replace(csv_path + ".tmp", csv_path)
        if a.sbs:
            # SBS-1 carries a 24-bit address: a split id (address-callsign) keeps its address.
            sbs_path = os.path.join(a.out, name + ".sbs")
            with open(sbs_path + ".tmp", "w", encoding="utf-8") as f:
                f.writelines(msg3(ident.split("-")[0].upper(), t0 + t, lat, lon, alt)
                             for t, ident, lat, lon, alt in sorted((f[0], i, *f[1:]) for i, fx in tr.items() for f in fx))
            os.replace(sbs_path + ".tmp", sbs_path)
        span = max(f[-1][0] for f in tr.values()) - min(f[0][0] for f in tr.values())
        print(f"{member}: {len(lines) - 1} rows of {len(tr)} aircraft over {span / 3600:.2f} h to {csv_path}; dropped: "
              + ", ".join(f"{n} {w}" for w, n in dropped.items()) + f", {repeated} repeated timestamps\n"
              f"  scene {scene_path}: {why}\n"
              f"  kept: {near} pair-seconds within {NEAR_KM:g} km and {NEAR_FT:,.0f} ft ({near / 3600:.3f} pair-h); "
              f"loss onsets: {strict} after 1 s apart, {rearmed} after {REARM_S} s apart", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
