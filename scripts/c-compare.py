#!/usr/bin/env python3
"""The C ABI's examples against the CLI (scripts/ci-c.sh): what a C program printed and what
`ascent predict` or `ascent watch` printed for the same input, number by number.

  c-compare.py predict C.json CLI.json        examples/c/predict.c against `predict --format json`
  c-compare.py rows ROWS.txt CLI.json          docs/C.md's worked example (`ID MODE P T X Y Z` rows)
  c-compare.py alerts C.jsonl WATCH.jsonl [TOL]  examples/cpp/session.cpp against `watch --out-jsonl`

Forecasts must agree within 1e-5 (km, and the probabilities), compared as the f32s both sides
printed; alerts within 1e-9 (both sides run the library's own session on the same backend, so
they are the same numbers; TOL for a run whose kernels differ, such as one under Valgrind,
which has no AVX-512). Prints the
largest difference; exits 1 on the first disagreement, naming it.
"""
import json
import struct
import sys

FORECAST_TOL = 1e-5
ALERT_TOL = 1e-9


def fail(msg):
    print(f"c-compare: {msg}", file=sys.stderr)
    sys.exit(1)


def f32(v):
    """v as the f32 it was printed from (the CLI prints an f32's shortest form, C its %.9g)."""
    return struct.unpack("f", struct.pack("f", float(v)))[0]


class Worst:
    def __init__(self, tol, single=False):
        self.tol, self.max, self.n, self.single = tol, 0.0, 0, single

    def check(self, a, b, where):
        a, b = (f32(a), f32(b)) if self.single else (float(a), float(b))
        d = abs(a - b)
        self.n += 1
        self.max = max(self.max, d)
        if not d <= self.tol:
            fail(f"{where}: {a} against {b} (|d| = {d:g} > {self.tol:g})")


def cli_forecasts(path):
    """{id: [(mode, probability, [[t, x, y, z], ...]), ...]} in the CLI's mode order."""
    doc = json.load(open(path))
    return {a["id"]: a for a in doc["aircraft"]}


def predict(c_path, cli_path):
    c, cli = json.load(open(c_path)), json.load(open(cli_path))
    if c["frame"] != cli["frame"]:
        fail(f"frame {c['frame']} against {cli['frame']}")
    ids = [a["id"] for a in c["aircraft"]]
    want = [a["id"] for a in cli["aircraft"]]
    if ids != want:
        fail(f"aircraft {ids} against {want}")
    w = Worst(FORECAST_TOL, single=True)
    for a, b in zip(c["aircraft"], cli["aircraft"]):
        for i, (x, y) in enumerate(zip(a["position"], b["position"])):
            w.check(x, y, f"aircraft {a['id']} position[{i}]")
        if [m["mode"] for m in a["modes"]] != [m["mode"] for m in b["modes"]]:
            fail(f"aircraft {a['id']}: modes in the order {[m['mode'] for m in a['modes']]}")
        for m, n in zip(a["modes"], b["modes"]):
            where = f"aircraft {a['id']} mode {m['mode']}"
            w.check(m["probability"], n["probability"], f"{where} probability")
            if len(m["points"]) != len(n["points"]):
                fail(f"{where}: {len(m['points'])} points against {len(n['points'])}")
            for j, (p, q) in enumerate(zip(m["points"], n["points"])):
                for d in range(4):
                    w.check(p[d], q[d], f"{where} point {j}[{d}]")
    print(f"c-compare: {len(ids)} aircraft, {w.n} numbers, largest |difference| {w.max:.3g} (within {FORECAST_TOL:g})")


def rows(rows_path, cli_path):
    cli = cli_forecasts(cli_path)
    got = {}
    for n, line in enumerate(open(rows_path), 1):
        f = line.split()
        if len(f) != 7:
            fail(f"{rows_path}:{n}: not `ID MODE P T X Y Z`")
        got.setdefault(f[0], {}).setdefault(int(f[1]), []).append([float(v) for v in f[2:]])
    if sorted(got) != sorted(cli):
        fail(f"aircraft {sorted(got)} against {sorted(cli)}")
    w = Worst(FORECAST_TOL, single=True)
    for id_, a in cli.items():
        for m in a["modes"]:
            mine = got[id_].get(m["mode"])
            if mine is None or len(mine) != len(m["points"]):
                fail(f"aircraft {id_} mode {m['mode']}: {0 if mine is None else len(mine)} rows")
            for j, (r, q) in enumerate(zip(mine, m["points"])):
                w.check(r[0], m["probability"], f"aircraft {id_} mode {m['mode']} probability")
                for d in range(4):
                    w.check(r[1 + d], q[d], f"aircraft {id_} mode {m['mode']} point {j}[{d}]")
    print(f"c-compare: {len(cli)} aircraft, {w.n} numbers, largest |difference| {w.max:.3g} (within {FORECAST_TOL:g})")


def alert_key(time_s, a):
    return (time_s, tuple(a["ids"]))


def alerts(c_path, watch_path, tol=ALERT_TOL):
    mine = [json.loads(l) for l in open(c_path) if l.strip()]
    want = []
    for line in open(watch_path):
        u = json.loads(line)
        for a in u["alerts"]:
            want.append(dict(a, time_s=u["time_s"]))
    if len(mine) != len(want):
        fail(f"{len(mine)} alerts against watch's {len(want)}")
    w = Worst(tol)
    tiers = {}
    for a, b in zip(mine, want):
        where = f"t={b['time_s']} {b['ids']}"
        for k in ("time_s", "ids", "callsigns", "tier", "modes"):
            if a[k] != b[k]:
                fail(f"{where}: {k} {a[k]} against {b[k]}")
        for k in ("probability", "first_loss_s", "earliest_loss_s", "modes_probability"):
            w.check(a[k], b[k], f"{where} {k}")
        for k in ("lat", "lon", "alt_m"):
            w.check(a["place"][k], b["place"][k], f"{where} place.{k}")
        tiers[b["tier"]] = tiers.get(b["tier"], 0) + 1
    if not want:
        fail("no alert on either side: the replay tests nothing")
    print(f"c-compare: {len(want)} alerts equal to watch's ({', '.join(f'{n} {t}' for t, n in sorted(tiers.items()))}), largest |difference| {w.max:.3g}")


if __name__ == "__main__":
    n = len(sys.argv)
    if n < 4 or sys.argv[1] not in ("predict", "rows", "alerts") or n > (5 if sys.argv[1] == "alerts" else 4):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    if sys.argv[1] == "alerts":
        alerts(sys.argv[2], sys.argv[3], *(float(t) for t in sys.argv[4:]))
    else:
        {"predict": predict, "rows": rows}[sys.argv[1]](sys.argv[2], sys.argv[3])
