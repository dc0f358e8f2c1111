#!/usr/bin/env python3
"""Writes examples/kbtp-sample.txt: a few hand-specified aircraft near KBTP (TrajAir frame, km,
1 Hz), with a short track and a gapped track so `ascent predict` shows its skip reasons.
Hand-made, not recorded: the numbers are simple kinematics with a little deterministic noise."""
import math
import random

random.seed(8)
FIELD_KM = 1248 * 0.0003048  # field elevation, km MSL
PATTERN_KM = FIELD_KM + 1000 * 0.0003048
KT = 0.000514444  # km/s per knot
rows = []


def fly(ident, frames, x, y, z, heading_deg, speed_kt, turn_deg_s=0.0, climb_fpm=0.0, drop=()):
    h = math.radians(heading_deg)
    for f in frames:
        if f not in drop:
            rows.append((f, ident, x + random.gauss(0, 0.008), y + random.gauss(0, 0.008),
                         round(z / 0.00762) * 0.00762))
        x += speed_kt * KT * math.cos(h)
        y += speed_kt * KT * math.sin(h)
        z += climb_fpm / 60 * 0.0003048
        h += math.radians(turn_deg_s)


fly(1, range(0, 40), 3.2, 1.1, PATTERN_KM, 180, 90)  # downwind for 08, left traffic, heading -x
fly(2, range(0, 40), 1.6, 0.05, FIELD_KM + 0.15, 0, 75, climb_fpm=700)  # departure climbing out 08
fly(3, range(5, 40), -1.9, 1.3, PATTERN_KM - 0.1, 180, 80, turn_deg_s=3.0, climb_fpm=-500)  # base turn
fly(4, range(0, 40), -4.0, -3.0, 1.2, 40, 110)  # transient
fly(5, range(33, 40), 4.5, -2.0, 0.9, 200, 95)  # just appeared: history too short
fly(6, range(0, 40), -3.0, 3.5, 0.8, 300, 100, drop={35})  # dropout inside the history
rows.sort()
with open("examples/kbtp-sample.txt", "w") as f:
    for fr, i, x, y, z in rows:
        f.write(f"{fr} {i} {x:.6f} {y:.6f} {z:.6f} 2.5 -1.0\n")
