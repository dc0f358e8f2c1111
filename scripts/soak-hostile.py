#!/usr/bin/env python3
"""An hour (by default) of hostile SBS-1 feed against `ascent watch --sbs`, at flat memory and
bounded latency. SIMULATED input, served on 127.0.0.1 from a free port:

    python3 scripts/soak-hostile.py [--minutes 60] [--phase-s 60] [--bin target/release/ascent]

The feed cycles through phases of --phase-s seconds each:
  normal   40 aircraft circling KBTP, one position a second each, dated now
  garbage  the same plus random bytes, invalid UTF-8, 2 KB lines, 100 KB without a newline,
           NaN/1e308/91-degree fields, 2026/02/31, and 50,000 fresh addresses out of range
  clock    the same aircraft dated 3 years ahead, 2 h ahead (a receiver on local time), 2199,
           an hour behind, and a few on time
  dense    5,000 spoofed addresses in 2 km x 0.5 km (the tracker's capacity, densest layout)
  flood    the normal lines repeated as fast as the socket takes them
  storm    the connection reset every 100 ms, mid-line
`watch` runs with the CPU backend and `--out-jsonl -` (read here, every update parsed) and
`--out-geojson` in a temporary folder. Every 2 s its resident memory is sampled. At the end:
a table per phase (updates, the largest resident memory, update latency p50/p99/max, the lag
of an update behind the wall clock, JSONL line size, stderr lines), and a verdict: exit 1 if
watch died, if the resident memory in the second half of the run exceeds the first half's peak
by more than 10 % + 20 MB, or exceeds 500 MB, or if an update came more than 15 s late.
"""
import argparse
import datetime
import json
import math
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time

PHASES = ["normal", "garbage", "clock", "dense", "flood", "storm"]
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from proc_stats import pct, rss_kb  # noqa: E402
from sbs_lines import LAT0, LON0, msg3, stamp  # noqa: E402


def circling(t):
    """40 aircraft on circles of 2 to 8 km around the origin, at 1,500 to 3,000 ft."""
    out = []
    for i in range(40):
        r_km = 2.0 + 6.0 * (i / 39)
        w = (0.6 + 0.02 * i) / r_km / 10  # rad/s: about 60 m/s
        a = w * t + i
        lat = LAT0 + r_km * math.cos(a) / 111.2
        lon = LON0 + r_km * math.sin(a) / (111.2 * math.cos(math.radians(LAT0)))
        out.append(msg3(f"A1{i:04X}", t, lat, lon, 1500 + 40 * i))
    return out


def garbage(rng, t):
    g = [
        bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300))) + b"\n",
        b"\xff\xfe MSG,3,1,1,ABCDEF\n",
        b"MSG,3," + b"9" * 2000 + b"\n",
        b"x" * 100_000,  # no newline: the next line is cut into it
        b"\n",
        f"MSG,3,1,1,A1FFFF,1,{stamp(t)[0]},{stamp(t)[1]},,,,nan,,,91.0,181.0,,,0,0,0,0\n".encode(),
        f"MSG,3,1,1,A1FFFE,1,2026/02/31,12:00:00.000,,,,1e308,,,1e308,-1e308,,,0,0,0,0\n".encode(),
        b"MSG,3,1,1,ZZZZZZ,1,,,,,,,,,,,,,0,0,0,0\n",
    ]
    # 500 fresh addresses per call, 100 km away: counted out of radius, never tracked.
    base = rng.randrange(0x100000, 0xF00000)
    g += [msg3(f"{base + k:06X}", t, LAT0 + 0.9, LON0, 3000).encode() for k in range(500)]
    return g


def clocked(t):
    out = []
    for k, line in enumerate(circling(t)):
        hexid = line.split(",")[4]
        lat, lon, alt = (float(x) for x in (line.split(",")[14], line.split(",")[15], line.split(",")[11]))
        shift = [3 * 365 * 86400, 7200, 5_000_000_000 - t, -3600, 0][k % 5]
        out.append(msg3(hexid, t + shift, lat, lon, alt))
    return out


def dense_lines(rng, n=5000):
    ac = [(rng.uniform(-0.00225, 0.00225), rng.uniform(-0.01187, 0.01187), rng.uniform(2800, 3000))
          for _ in range(n)]

    def at(t):
        return [msg3(f"{0xD00000 + i:06X}", t, LAT0 + a, LON0 + b + 1e-6 * (t % 100), c)
                for i, (a, b, c) in enumerate(ac)]
    return at


class Server:
    def __init__(self, phase_s):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.phase_s = phase_s
        self.start = time.time()
        self.stop = False
        self.connections = 0
        self.rng = random.Random(7)
        self.dense = dense_lines(random.Random(1))

    def phase(self, t=None):
        k = int(((t or time.time()) - self.start) // self.phase_s)
        return PHASES[k % len(PHASES)], k

    def serve(self):
        self.sock.settimeout(0.5)
        while not self.stop:
            try:
                conn, _ = self.sock.accept()
            except socket.timeout:
                continue
            self.connections += 1
            threading.Thread(target=self.handle, args=(conn,), daemon=True).start()

    def handle(self, conn):
        conn.settimeout(5)
        opened = time.time()
        _, k0 = self.phase()
        try:
            while not self.stop:
                name, k = self.phase()
                if k != k0 and name == "storm":
                    return  # a storm starts with every connection dropped
                now = time.time()
                if name == "storm":
                    if now - opened > 0.1:
                        conn.sendall(b"MSG,3,1,1,A10001,1,2026/12")  # cut mid-line
                        return
                    conn.sendall("".join(circling(now)[:5]).encode())
                    time.sleep(0.02)
                    continue
                if name == "flood":
                    chunk = "".join(circling(now)).encode() * 50
                    conn.sendall(chunk)
                    continue
                if name == "normal":
                    data = "".join(circling(now)).encode()
                elif name == "garbage":
                    data = "".join(circling(now)).encode() + b"".join(garbage(self.rng, now))
                elif name == "clock":
                    data = "".join(clocked(now)).encode()
                else:
                    data = "".join(self.dense(now)).encode()
                conn.sendall(data)
                time.sleep(max(0.0, 1.0 - (time.time() - now)))
        except OSError:
            pass
        finally:
            conn.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=60)
    ap.add_argument("--phase-s", type=float, default=60)
    ap.add_argument("--bin", default="target/release/ascent")
    a = ap.parse_args()
    if not (0.5 <= a.minutes <= 24 * 60 and 5 <= a.phase_s <= 3600):
        sys.exit("--minutes 0.5 to 1440, --phase-s 5 to 3600")
    srv = Server(a.phase_s)
    threading.Thread(target=srv.serve, daemon=True).start()
    work = tempfile.mkdtemp(prefix="ascent-soak-")
    err = open(os.path.join(work, "watch.err"), "w+")
    p = subprocess.Popen(
        [a.bin, "watch", "--sbs", f"127.0.0.1:{srv.port}", "--backend", "cpu", "--out-jsonl", "-",
         "--out-geojson", os.path.join(work, "map.geojson")],
        stdout=subprocess.PIPE, stderr=err)
    stats = {n: {"updates": 0, "rss": 0, "lat": [], "lag": [], "bytes": 0, "tracked": 0,
                 "predicted": 0, "alerts": 0} for n in PHASES}
    samples = []  # (seconds since start, rss kB)
    done = threading.Event()

    def sample():
        while not done.is_set():
            r = rss_kb(p.pid)
            if r:
                samples.append((time.time() - srv.start, r))
                name, _ = srv.phase()
                stats[name]["rss"] = max(stats[name]["rss"], r)
            time.sleep(2)
    threading.Thread(target=sample, daemon=True).start()
    end = srv.start + a.minutes * 60
    last_time = None
    for line in p.stdout:
        got = time.time()
        rec = json.loads(line)
        name, _ = srv.phase(got)
        s = stats[name]
        st = rec["status"]
        s["updates"] += 1
        s["lat"].append(st["latency_ms"]["update"])
        s["lag"].append(got - rec["time_s"])
        s["bytes"] = max(s["bytes"], len(line))
        s["tracked"] = max(s["tracked"], st["tracked"])
        s["predicted"] = max(s["predicted"], st["predicted"])
        s["alerts"] = max(s["alerts"], st["alerts"])
        last_time = rec["time_s"]
        if got > end:
            break
    died = p.poll()
    p.terminate()
    try:
        p.wait(10)
    except subprocess.TimeoutExpired:
        p.kill()
    done.set()
    srv.stop = True
    err.seek(0)
    err_lines = sum(1 for _ in err)
    total = sum(s["updates"] for s in stats.values())
    print(f"soak: {a.minutes:g} min of hostile feed, phases of {a.phase_s:g} s, {total} updates, "
          f"{srv.connections} connections accepted, {err_lines} stderr lines "
          f"({err_lines / max(total, 1):.2f} per update); SIMULATED input")
    print("| phase | updates | max tracked | max predicted | max alerts | peak RSS MB | "
          "update ms p50 / p99 / max | lag s max | JSONL line max MB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |")
    for n in PHASES:
        s = stats[n]
        print(f"| {n} | {s['updates']} | {s['tracked']} | {s['predicted']} | {s['alerts']} | "
              f"{s['rss'] / 1024:.0f} | {pct(s['lat'], 0.5):.0f} / {pct(s['lat'], 0.99):.0f} / "
              f"{max(s['lat'] or [float('nan')]):.0f} | {max(s['lag'] or [float('nan')]):.1f} | "
              f"{s['bytes'] / 1e6:.2f} |")
    half = a.minutes * 30
    first = max((r for t, r in samples if t < half), default=0)
    second = max((r for t, r in samples if t >= half), default=0)
    print(f"soak: peak RSS first half {first / 1024:.0f} MB, second half {second / 1024:.0f} MB; "
          f"samples every 2 s: {len(samples)}")
    marks = [samples[int(i * (len(samples) - 1) / 10)] for i in range(11)] if samples else []
    print("soak: RSS over time: " + ", ".join(f"{t / 60:.0f} min {r / 1024:.0f} MB" for t, r in marks))
    bad = []
    if died is not None:
        bad.append(f"watch exited early with {died}; stderr in {err.name}")
    if second > first * 1.10 + 20 * 1024:
        bad.append("memory grew in the second half")
    if max(first, second) > 500 * 1024:
        bad.append("over 500 MB resident")
    lag = max((max(s["lag"]) for s in stats.values() if s["lag"]), default=float("inf"))
    if lag > 15:
        bad.append(f"an update came {lag:.1f} s late")
    if last_time is None:
        bad.append("no update")
    if bad:
        print("soak FAILED: " + "; ".join(bad))
        sys.exit(1)
    print("soak passed")


if __name__ == "__main__":
    main()
