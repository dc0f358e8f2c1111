#!/usr/bin/env python3
"""A spoofed, densest-case SBS-1 log: N addresses packed into 2 km x 0.5 km over KBTP at about
2,900 ft, one position a second each, drifting slowly, for S seconds. SIMULATED hostile input
for measuring `ascent watch` at the tracker's capacity (BENCHMARKS.md, "The densest layout"):

    python3 scripts/dense-feed.py 5000 14 > /tmp/dense.sbs
    /usr/bin/time -v ascent watch --sbs-file /tmp/dense.sbs --speed max --backend cpu --out-jsonl /tmp/dense.jsonl
"""
import datetime
import random
import sys

n, secs = int(sys.argv[1]), int(sys.argv[2])
if not (1 <= n <= 100_000 and 1 <= secs <= 3600):
    sys.exit("usage: dense-feed.py N (1 to 100000) SECONDS (1 to 3600)")
random.seed(1)
lat0, lon0 = 40.774548, -79.959237
t0 = datetime.datetime(2026, 12, 15, 18, 0, 0)
# 0.0045 deg of latitude is 0.5 km; 0.01187 deg of longitude is 1 km at KBTP's latitude.
ac = [(random.uniform(-0.00225, 0.00225), random.uniform(-0.01187, 0.01187), random.uniform(2800, 3000),
       random.uniform(-2e-5, 2e-5), random.uniform(-2e-5, 2e-5)) for _ in range(n)]
out = sys.stdout
for s in range(secs):
    for i, (dlat, dlon, alt, vlat, vlon) in enumerate(ac):
        t = t0 + datetime.timedelta(seconds=s, milliseconds=(i * 997) % 1000)
        d, h = t.strftime('%Y/%m/%d'), t.strftime('%H:%M:%S.%f')[:12]
        out.write(f"MSG,3,1,1,{0xA00000 + i:06X},1,{d},{h},{d},{h},,{alt:.0f},,,"
                  f"{lat0 + dlat + vlat * s:.6f},{lon0 + dlon + vlon * s:.6f},,,0,0,0,0\n")
