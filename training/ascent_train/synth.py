"""A simple stand-in traffic generator for KBTP-like scene files (tests, and the fallback training set
when `ascent simulate` is not available). NOT real traffic and not the project simulator: aircraft
fly piecewise-constant manoeuvres (straight, standard-rate turns, climbs, descents) at 60-120 kt,
in left-hand patterns around runway 08/26, departures, arrivals and transients, sampled at 1 Hz
with a little position noise and occasional dropouts.

    python -m ascent_train.synth --out data/standin --hours 200 --seed 1
writes OUT/train/*.txt and OUT/test/*.txt (one file per hour, 90 % / 10 %)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

KT = 0.000514444  # km/s per knot
FT = 0.0003048  # km per foot
FIELD_KM = 1248 * FT  # KBTP field elevation, km MSL
PATTERN_KM = FIELD_KM + 1000 * FT
RUNWAY_KM = 1.46  # 08 threshold at x = 0, 26 threshold at x = 1.46


def _fly(rng, x, y, z, hdg, speed_kt, legs):
    """Integrates legs of (seconds, turn deg/s, climb ft/min, target speed kt) at 1 Hz."""
    pts = []
    v = speed_kt
    for dur, turn, climb, v_target in legs:
        for _ in range(int(max(1, dur))):
            pts.append((x, y, z))
            v += np.clip(v_target - v, -1.0, 1.0)
            x += v * KT * math.cos(hdg)
            y += v * KT * math.sin(hdg)
            z += climb / 60 * FT
            hdg += math.radians(turn)
    return np.array(pts)


def _pattern(rng):
    """One or more left-hand circuits on runway 08 (heading +x) or 26 (heading −x)."""
    rw08 = rng.random() < 0.6
    d = 1.0 if rw08 else -1.0
    v = rng.uniform(65, 100)
    turn = d * rng.uniform(2.5, 3.5)  # left turns: counter-clockwise is +yaw when heading +x
    x0 = 0.2 if rw08 else RUNWAY_KM - 0.2
    legs = []
    for _ in range(int(rng.integers(1, 4))):
        legs += [
            (rng.uniform(35, 60), 0, 700, v),  # climb-out on upwind
            (90 / abs(turn), turn, 500, v),  # crosswind turn
            (rng.uniform(20, 40), 0, 300, v),
            (90 / abs(turn), turn, 0, v),  # onto downwind
            (rng.uniform(50, 90), 0, 0, v),
            (90 / abs(turn), turn, -400, v * 0.9),  # base
            (rng.uniform(15, 35), 0, -500, v * 0.85),
            (90 / abs(turn), turn, -500, v * 0.8),  # final
            (rng.uniform(30, 50), 0, -500, v * 0.75),
        ]
    hdg = 0.0 if rw08 else math.pi
    return _fly(rng, x0, 0.0, FIELD_KM + 0.02, hdg, v * 0.8, legs)


def _transient(rng):
    hdg = rng.uniform(0, 2 * math.pi)
    r = rng.uniform(6, 9)
    x, y = -r * math.cos(hdg) + rng.normal(0, 2), -r * math.sin(hdg) + rng.normal(0, 2)
    z = FIELD_KM + rng.uniform(1500, 4500) * FT
    v = rng.uniform(90, 120)
    legs = []
    for _ in range(int(rng.integers(2, 6))):
        legs.append((rng.uniform(30, 150), rng.choice([0, 0, rng.uniform(-3, 3)]),
                     rng.choice([0, 0, rng.uniform(-800, 800)]), v + rng.uniform(-10, 10)))
    return _fly(rng, x, y, z, hdg, v, legs)


def _arrival(rng):
    """Straight-in or entering the downwind at 45°, descending to land."""
    rw08 = rng.random() < 0.6
    d = 1.0 if rw08 else -1.0
    x = -d * rng.uniform(6, 9) + (0 if rw08 else RUNWAY_KM)
    y = rng.normal(0, 0.5)
    z = FIELD_KM + rng.uniform(1500, 2500) * FT
    v = rng.uniform(80, 110)
    hdg = 0.0 if rw08 else math.pi
    dist = abs(x - (0 if rw08 else RUNWAY_KM))
    t = dist / (v * 0.85 * KT)
    legs = [(t, 0, -(z - FIELD_KM) / FT / t * 60, v * 0.7), (20, 0, -100, 50)]
    return _fly(rng, x, y, z, hdg, v, legs)


def _departure(rng):
    rw08 = rng.random() < 0.6
    hdg = 0.0 if rw08 else math.pi
    v = rng.uniform(65, 85)
    turn = rng.uniform(-3, 3)
    legs = [(rng.uniform(40, 80), 0, rng.uniform(500, 900), v + 10),
            (rng.uniform(10, 40), turn, rng.uniform(300, 800), v + 20),
            (rng.uniform(100, 250), 0, rng.uniform(0, 700), v + 30)]
    return _fly(rng, 0.1 if rw08 else RUNWAY_KM - 0.1, 0.0, FIELD_KM + 0.01, hdg, v, legs)


KINDS = [(_pattern, 0.4), (_transient, 0.3), (_arrival, 0.15), (_departure, 0.15)]


def scene(rng, seconds: int, rate_per_h: float = 12.0) -> list[tuple[int, str, float, float, float]]:
    """Rows (frame, id, x, y, z) of one scene of `seconds` frames."""
    rows = []
    n = rng.poisson(rate_per_h * seconds / 3600)
    kinds, p = zip(*KINDS)
    for a in range(n):
        track = kinds[rng.choice(len(kinds), p=np.array(p) / sum(p))](rng)
        t0 = int(rng.integers(-len(track) // 2, seconds))
        noise = rng.normal(0, 0.004, track.shape)
        noise[:, 2] = 0
        track = track + noise
        track[:, 2] = np.round(track[:, 2] / (25 * FT)) * (25 * FT)  # ADS-B 25 ft altitude steps
        keep = rng.random(len(track)) > 0.002  # rare dropouts
        if rng.random() < 0.1:  # some aircraft report the same position twice (stale fix)
            i = int(rng.integers(1, len(track)))
            track[i] = track[i - 1]
        ident = f"{int(rng.integers(1, 10**6)):06d}"
        for i, (x, y, z) in enumerate(track):
            f = t0 + i
            if 0 <= f < seconds and keep[i] and math.hypot(x, y) < 12:
                rows.append((f, ident, x, y, z))
    rows.sort(key=lambda r: (r[0], r[1]))
    return rows


def write_scene(path: Path, rows, wind=(2.5, -1.0)) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        f.write("Frame ID x y z Headwind Crosswind\n")
        for fr, i, x, y, z in rows:
            f.write(f"{fr} {i} {x:.5f} {y:.5f} {z:.5f} {wind[0]} {wind[1]}\n")


def generate(out: str | Path, hours: float, seed: int, file_s: int = 3600, test_frac: float = 0.1,
             rate_per_h: float = 12.0) -> None:
    rng = np.random.default_rng(seed)
    n_files = max(2, int(round(hours * 3600 / file_s)))
    n_test = max(1, int(round(n_files * test_frac)))
    for k in range(n_files):
        split = "test" if k >= n_files - n_test else "train"
        write_scene(Path(out) / split / f"scene-{k:04d}.txt", scene(rng, file_s, rate_per_h))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m ascent_train.synth", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--hours", type=float, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--file-seconds", type=int, default=3600)
    ap.add_argument("--rate", type=float, default=12.0, help="aircraft per hour")
    a = ap.parse_args(argv)
    generate(a.out, a.hours, a.seed, a.file_seconds, rate_per_h=a.rate)


if __name__ == "__main__":
    main()
