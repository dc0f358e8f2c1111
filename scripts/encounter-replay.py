#!/usr/bin/env python3
"""Adds scripted encounters to a simulated SBS-1 log (`ascent simulate --sbs`), for the live
map's checks (scripts/check-live-map.sh, scripts/soak-cockpit.py): every --every-s seconds a
head-on pair at the same altitude from 8 km, closing at 200 m/s (first loss of 1500 ft
separation about 37 s later), and a pair flying parallel 5 km apart (never a conflict). All
simulated; the output is sorted by time, as a receiver's log is.

Usage: encounter-replay.py IN.sbs OUT.sbs [--every-s 300] [--ownship-first] [--south-km 4]
                           [--distant N]
With --ownship-first the first head-on pair's westbound aircraft is A0B001 (the --ownship of
the cockpit checks) in every encounter; otherwise each encounter has fresh addresses.
--south-km puts the encounters that far south of the field (4 km: in the pattern's view).
--distant N adds N aircraft orbiting 2 km circles 18-30 km out for the whole log, as gliders and
holds far from the field are (the live map must open on them, not on the pattern).
"""
import argparse
import datetime
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sbs_lines import LAT0, LON0, msg3  # noqa: E402

M_PER_DEG_LAT = 111_132.0


def parse_time(line):
    f = line.split(",")
    if len(f) < 8 or not f[0].startswith("MSG"):
        return None
    try:
        d = datetime.datetime.strptime(f"{f[6]} {f[7]}", "%Y/%m/%d %H:%M:%S.%f")
    except ValueError:
        return None
    return d.replace(tzinfo=datetime.timezone.utc).timestamp()


def encounter(n, t0, ownship_first, south_km):
    """Lines of encounter `n` starting at t0: 70 s of one position a second per aircraft."""
    m_per_deg_lon = M_PER_DEG_LAT * math.cos(math.radians(LAT0))
    south = LAT0 - south_km * 1000 / M_PER_DEG_LAT
    base = 0xA0C000 + 16 * (n % 4096)
    ids = {
        "west": "A0B001" if ownship_first else f"{base:06X}",
        "east": f"{base + 1:06X}",
        "par1": f"{base + 2:06X}",
        "par2": f"{base + 3:06X}",
    }
    out = []
    for k in range(70):
        t = t0 + k + 0.3
        dx = 100.0 * k  # each aircraft at 100 m/s
        for key, east_m, north_m, alt in [
            ("west", 4000 - dx, 0.0, 2500),  # head-on pair on one line, same altitude
            ("east", -4000 + dx, 0.0, 2500),
            ("par1", -6000 + dx, -3000.0, 3500),  # parallel pair 5 km apart
            ("par2", -6000 + dx, 2000.0, 3500),
        ]:
            lat = south + north_m / M_PER_DEG_LAT
            lon = LON0 + east_m / m_per_deg_lon
            out.append((t, msg3(ids[key], t, lat, lon, alt).rstrip("\n")))
    return out


def distant(n, start, end):
    """Lines of distant aircraft `n`: one position a second from start to end, orbiting a 2 km
    circle at 60 m/s, its centre 18-30 km from the field on a bearing of its own."""
    m_per_deg_lon = M_PER_DEG_LAT * math.cos(math.radians(LAT0))
    bearing = math.radians(40 + 97 * n)  # spread round the field, never two alike
    dist_m = 18000 + (n * 4000) % 12000
    cn, ce = dist_m * math.cos(bearing), dist_m * math.sin(bearing)
    hexid = f"{0xA0D000 + n:06X}"
    out, t, k = [], start + 0.6, 0
    while t <= end:
        a = (60.0 / 2000.0) * k + n  # angular speed v/r, rad/s; a phase of its own
        lat = LAT0 + (cn + 2000 * math.cos(a)) / M_PER_DEG_LAT
        lon = LON0 + (ce + 2000 * math.sin(a)) / m_per_deg_lon
        out.append((t, msg3(hexid, t, lat, lon, 4500 + 500 * n).rstrip("\n")))
        t += 1.0
        k += 1
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--every-s", type=float, default=300.0)
    ap.add_argument("--ownship-first", action="store_true")
    ap.add_argument("--south-km", type=float, default=4.0)
    ap.add_argument("--distant", type=int, default=0)
    a = ap.parse_args()
    lines = []
    with open(a.input) as f:
        for line in f:
            line = line.rstrip("\n")
            t = parse_time(line)
            if t is not None:
                lines.append((t, line))
    if not lines:
        raise SystemExit(f"{a.input}: no SBS-1 messages")
    start, end = lines[0][0], lines[-1][0]
    t, n = start + 20.0, 0
    while t + 70 <= end:
        lines += encounter(n, t, a.ownship_first, a.south_km)
        t += a.every_s
        n += 1
    for k in range(a.distant):
        lines += distant(k, start, end)
    lines.sort(key=lambda x: x[0])
    tmp = a.output + ".part"
    with open(tmp, "w") as f:
        f.writelines(line + "\n" for _, line in lines)
    os.replace(tmp, a.output)
    print(f"{a.output}: {len(lines)} lines, {n} encounters {a.south_km:g} km south, "
          f"{a.distant} distant aircraft (simulated)")


if __name__ == "__main__":
    main()
