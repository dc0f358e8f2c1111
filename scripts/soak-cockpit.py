#!/usr/bin/env python3
"""An hour of replay into every output of `ascent watch` at once (issue 22's soak): simulated
pattern traffic with a head-on encounter with ownship and a parallel pair every 5 minutes
(scripts/encounter-replay.py), served as a live SBS-1 receiver would (re-stamped to the wall
clock) with garbage lines mixed in and the receiver restarting every --restart-s; watch sends
GDL90 to a UDP listener, serves FLARM to three TCP clients and the live map to an event-stream
client and to headless Chromium (tests/browser/live-map.mjs --hold-s). Checked: watch never
dies; every GDL90 datagram is framed, unstuffs, has a valid CRC and a known message of its
length; every FLARM sentence parses with pynmea2 with its checksum checked; ownship is never
traffic; every event is JSON; the page stays live; memory in the second half is no higher
than in the first. All input simulated.

Usage (the trainer's venv has pynmea2; a release build):
  training/.venv/bin/python scripts/soak-cockpit.py --minutes 60 [--bin target/release/ascent]
"""
import argparse
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from proc_stats import pct, rss_kb  # noqa: E402
from sbs_lines import msg3  # noqa: E402

import pynmea2  # noqa: E402

OWNSHIP = "A0B001"
GDL90_LENGTHS = {0x00: 7, 0x0A: 28, 0x0B: 5, 0x14: 28, 0x65: 39}


def crc_table():
    t = []
    for i in range(256):
        c = i << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021 if c & 0x8000 else c << 1) & 0xFFFF
        t.append(c)
    return t


CRC = crc_table()


def gdl90_crc(msg):
    c = 0
    for b in msg:
        c = (CRC[c >> 8] ^ (c << 8) ^ b) & 0xFFFF
    return c


def gdl90_messages(datagram):
    """The messages of a datagram, unstuffed, CRC checked; raises ValueError on any fault."""
    out = []
    i = 0
    while i < len(datagram):
        if datagram[i] != 0x7E:
            raise ValueError(f"byte {i} is {datagram[i]:#x}, not a flag")
        j = datagram.index(0x7E, i + 1)
        raw, k, msg = datagram[i + 1:j], 0, bytearray()
        while k < len(raw):
            if raw[k] == 0x7D:
                msg.append(raw[k + 1] ^ 0x20)
                k += 2
            else:
                msg.append(raw[k])
                k += 1
        if len(msg) < 3:
            raise ValueError("a message under 3 bytes")
        body, crc = bytes(msg[:-2]), msg[-2] | (msg[-1] << 8)
        if gdl90_crc(body) != crc:
            raise ValueError(f"CRC {crc:#06x}, computed {gdl90_crc(body):#06x}")
        want = GDL90_LENGTHS.get(body[0])
        if want is None or len(body) != want:
            raise ValueError(f"message {body[0]:#x} of {len(body)} bytes")
        out.append(body)
        i = j + 1
    return out


# The ICD's own Heartbeat example must pass, or the checker is wrong.
assert gdl90_messages(bytes.fromhex("7E0081 41DBD00802B38B7E".replace(" ", "")))


class Receiver:
    """A receiver's SBS-1 port: the replay re-stamped to the wall clock, garbage mixed in, and
    every connection dropped (the port closed for 5 s) every `restart_s`."""

    def __init__(self, replay, restart_s):
        self.events = replay  # [(t_rel, hex, lat, lon, alt)]
        self.restart_s = restart_s
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(4)
        self.port = self.sock.getsockname()[1]
        self.start = time.time()
        self.stop = False
        self.connections = 0
        self.restarts = 0
        self.garbage_lines = 0
        self.rng = random.Random(5)

    def down(self):
        """Whether the receiver is restarting now (the 5 s after each restart_s)."""
        return (time.time() - self.start) % self.restart_s < 5 and time.time() - self.start > 5

    def serve(self):
        self.sock.settimeout(0.5)
        while not self.stop:
            try:
                conn, _ = self.sock.accept()
            except socket.timeout:
                continue
            if self.down():
                conn.close()
                continue
            self.connections += 1
            threading.Thread(target=self.handle, args=(conn,), daemon=True).start()

    def garbage(self, now):
        self.garbage_lines += 3
        return [
            bytes(self.rng.randrange(256) for _ in range(self.rng.randrange(1, 120))) + b"\n",
            b"MSG,3,1,1,A1FFFF,1,2026/13/45,25:61:00.000,,,,abc,,,91.0,181.0,,,0,0,0,0\n",
            msg3("A1FFFE", now, 40.7, -79.9, 3000).encode()[:30] + b"\n",
        ]

    def handle(self, conn):
        conn.settimeout(5)
        i = 0
        try:
            while not self.stop:
                now = time.time()
                if self.down():
                    self.restarts += 1
                    return
                rel = now - self.start
                lines = []
                n = len(self.events)
                while i < n and self.events[i][0] <= rel:
                    # Skip what was missed while down: a receiver sends only what it hears now.
                    t, hexid, lat, lon, alt = self.events[i]
                    if rel - t < 2:
                        lines.append(msg3(hexid, self.start + t, lat, lon, alt).encode())
                    i += 1
                if self.rng.random() < 0.5:
                    lines += self.garbage(now)
                conn.sendall(b"".join(lines))
                time.sleep(0.25)
        except OSError:
            pass
        finally:
            conn.close()


def read_replay(path):
    import datetime

    out = []
    for line in open(path):
        f = line.rstrip("\n").split(",")
        if len(f) < 16 or f[1] != "3" or not f[14]:
            continue
        d = datetime.datetime.strptime(f"{f[6]} {f[7]}", "%Y/%m/%d %H:%M:%S.%f")
        t = d.replace(tzinfo=datetime.timezone.utc).timestamp()
        out.append((t, f[4], float(f[14]), float(f[15]), float(f[11])))
    out.sort()
    t0 = out[0][0]
    return [(t - t0, h, la, lo, al) for t, h, la, lo, al in out]


class Counts:
    def __init__(self):
        self.lock = threading.Lock()
        self.c = {}
        self.faults = []

    def add(self, k, n=1):
        with self.lock:
            self.c[k] = self.c.get(k, 0) + n

    def fault(self, what):
        with self.lock:
            self.add("faults")
            if len(self.faults) < 20:
                self.faults.append(what)


def gdl90_listener(sock, counts, done):
    sock.settimeout(0.5)
    own = bytes.fromhex(OWNSHIP)
    while not done.is_set():
        try:
            d = sock.recv(4096)
        except socket.timeout:
            continue
        counts.add("gdl90_datagrams")
        if len(d) >= 1500:
            counts.fault(f"a datagram of {len(d)} bytes")
        try:
            for m in gdl90_messages(d):
                counts.add(f"gdl90_{m[0]:02x}")
                if m[0] == 0x14:
                    if m[2:5] == own:
                        counts.fault("ownship sent as traffic")
                    if m[1] >> 4 == 1:
                        counts.add("gdl90_alerts")
        except ValueError as e:
            counts.fault(f"GDL90: {e}: {d.hex()[:80]}")


def flarm_client(port, name, counts, done):
    while not done.is_set():
        try:
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
        except OSError:
            time.sleep(1)
            continue
        counts.add(f"{name}_connects")
        buf = b""
        try:
            while not done.is_set():
                try:
                    chunk = s.recv(65536)
                except socket.timeout:
                    continue
                except OSError:
                    break  # reset: dropped by watch, or watch stopped; connect again
                if not chunk:
                    break
                buf += chunk
                *lines, buf = buf.split(b"\n")
                for raw in lines:
                    line = raw.decode("ascii", "replace").rstrip("\r")
                    try:
                        msg = pynmea2.parse(line, check=True)
                    except Exception as e:  # pynmea2 raises several types
                        counts.fault(f"FLARM {line!r}: {e}")
                        continue
                    counts.add("flarm_sentences")
                    kind = line[1:6]
                    counts.add(f"flarm_{kind}")
                    if kind == "PFLAA":
                        f = line.split("*")[0].split(",")
                        if f[6].upper() == OWNSHIP:
                            counts.fault("ownship sent as a FLARM target")
                        if not (f[2] and f[3] and f[4]):
                            counts.fault(f"PFLAA without north, east or vertical: {line}")
                    if kind == "PFLAU" and line.split(",")[5] in ("2", "3"):
                        counts.add("flarm_alarms")
        finally:
            s.close()


def sse_client(url, counts, done):
    import urllib.request

    while not done.is_set():
        try:
            with urllib.request.urlopen(url + "events", timeout=15) as r:
                counts.add("sse_connects")
                for raw in r:
                    if done.is_set():
                        return
                    line = raw.decode()
                    if line.startswith("data: "):
                        try:
                            v = json.loads(line[6:])
                            counts.add("sse_events")
                            if not all(0 <= al["probability"] <= 1 for al in v["alerts"]):
                                counts.fault(f"an alert's probability outside [0, 1]: {line}")
                        except (ValueError, KeyError) as e:
                            counts.fault(f"event not JSON: {e}")
        except OSError:
            time.sleep(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--minutes", type=float, default=60)
    ap.add_argument("--restart-s", type=float, default=300)
    ap.add_argument("--bin", default="target/release/ascent")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    a = ap.parse_args()
    if not (1 <= a.minutes <= 24 * 60 and 30 <= a.restart_s <= 86_400):
        sys.exit("--minutes 1 to 1440, --restart-s 30 to 86400")
    work = tempfile.mkdtemp(prefix="ascent-soak-cockpit-")
    hours = a.minutes / 60 + 0.05
    subprocess.run([a.bin, "simulate", "--sbs", f"{work}/sim.sbs", "--hours", f"{hours:.3f}",
                    "--max-aircraft", "10", "--seed", "11"], check=True, stderr=subprocess.DEVNULL)
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run([sys.executable, f"{here}/encounter-replay.py", f"{work}/sim.sbs",
                    f"{work}/replay.sbs", "--every-s", "300", "--ownship-first"], check=True)
    rx = Receiver(read_replay(f"{work}/replay.sbs"), a.restart_s)
    threading.Thread(target=rx.serve, daemon=True).start()
    gdl = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    gdl.bind(("127.0.0.1", 0))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        flarm_port = s.getsockname()[1]
    err = open(f"{work}/watch.err", "w+")
    p = subprocess.Popen(
        [a.bin, "watch", "--sbs", f"127.0.0.1:{rx.port}", "--backend", "cpu",
         "--ownship", OWNSHIP.lower(), "--gdl90", f"127.0.0.1:{gdl.getsockname()[1]}",
         "--flarm-listen", f"127.0.0.1:{flarm_port}", "--http", "127.0.0.1:0",
         "--out-jsonl", "-"],
        stdout=subprocess.PIPE, stderr=err)
    url = None
    for _ in range(200):
        err.seek(0)
        for line in err:
            if "the live map is on " in line:
                url = line.split("the live map is on ")[1].strip()
        if url:
            break
        time.sleep(0.1)
    if not url:
        p.kill()
        sys.exit(f"watch --http did not start; stderr in {err.name}")
    counts, done = Counts(), threading.Event()
    threads = [threading.Thread(target=gdl90_listener, args=(gdl, counts, done), daemon=True)]
    threads += [threading.Thread(target=flarm_client, args=(flarm_port, f"flarm{k}", counts, done),
                                 daemon=True) for k in range(3)]
    threads.append(threading.Thread(target=sse_client, args=(url, counts, done), daemon=True))
    for t in threads:
        t.start()
    node = subprocess.Popen(
        ["node", os.path.join(here, "..", "tests", "browser", "live-map.mjs"), "--url", url,
         "--chromium", a.chromium, "--min-aircraft", "1", "--samples", "3",
         "--hold-s", str(int(a.minutes * 60 - 90)), "--timeout-s", str(int(a.minutes * 60 + 60))],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    samples, lags, lat = [], [], []
    start = time.time()

    def sample():
        while not done.is_set():
            r = rss_kb(p.pid)
            if r:
                samples.append((time.time() - start, r))
            time.sleep(5)
    threading.Thread(target=sample, daemon=True).start()
    updates, max_alerts, tiers = 0, 0, {}
    for line in p.stdout:
        got = time.time()
        rec = json.loads(line)
        updates += 1
        lags.append(got - rec["time_s"])
        lat.append(rec["status"]["latency_ms"]["update"])
        max_alerts = max(max_alerts, len(rec["alerts"]))
        for al in rec["alerts"]:
            tiers[al.get("tier")] = tiers.get(al.get("tier"), 0) + 1
        if got - start > a.minutes * 60:
            break
    died = p.poll()
    page_out, page_err = node.communicate(timeout=180)
    p.terminate()
    try:
        p.wait(10)
    except subprocess.TimeoutExpired:
        p.kill()
    done.set()
    rx.stop = True
    c = counts.c
    half = a.minutes * 30
    first = max((r for t, r in samples if t < half), default=0)
    second = max((r for t, r in samples if t >= half), default=0)
    try:
        page = json.loads(page_out.strip().splitlines()[-1])
    except (ValueError, IndexError):
        page = None
    print(f"soak-cockpit: {a.minutes:g} min, {updates} updates, receiver: {rx.connections} "
          f"connections, {rx.restarts} restarts seen by a connection, {rx.garbage_lines} garbage "
          f"lines; SIMULATED input")
    print(f"  GDL90: {c.get('gdl90_datagrams', 0)} datagrams, {c.get('gdl90_14', 0)} traffic "
          f"reports, {c.get('gdl90_0a', 0)} ownship, {c.get('gdl90_alerts', 0)} with the alert bit")
    print(f"  FLARM: {c.get('flarm_sentences', 0)} sentences to 3 clients "
          f"({c.get('flarm_PFLAA', 0)} PFLAA, {c.get('flarm_PFLAU', 0)} PFLAU, "
          f"{c.get('flarm_alarms', 0)} PFLAU alarms at level 2-3), connects "
          f"{[c.get(f'flarm{k}_connects', 0) for k in range(3)]}")
    print(f"  map: {c.get('sse_events', 0)} events to the stream client "
          f"({c.get('sse_connects', 0)} connects); page: "
          f"{json.dumps(page['hold']) if page else 'no result: ' + page_err[-500:]}")
    print(f"  alerts: at most {max_alerts} at once; tiers over updates {tiers}")
    print(f"  update ms p50 / p99 / max: {pct(lat, 0.5):.1f} / {pct(lat, 0.99):.1f} / "
          f"{max(lat or [float('nan')]):.1f}; lag behind the wall clock max {max(lags or [0]):.1f} s")
    print(f"  peak RSS first half {first / 1024:.0f} MB, second half {second / 1024:.0f} MB")
    marks = [samples[int(i * (len(samples) - 1) / 6)] for i in range(7)] if samples else []
    print("  RSS over time: " + ", ".join(f"{t / 60:.0f} min {r / 1024:.0f} MB" for t, r in marks))
    bad = list(counts.faults)
    if died is not None:
        bad.append(f"watch exited early with {died}; stderr in {err.name}")
    if second > first * 1.10 + 10 * 1024:
        bad.append("memory grew in the second half")
    if not c.get("gdl90_datagrams") or not c.get("flarm_sentences") or not c.get("sse_events"):
        bad.append("an output sent nothing")
    if not c.get("gdl90_alerts") or not c.get("flarm_alarms"):
        bad.append("no encounter alerted on GDL90 and FLARM")
    if page is None or page["hold"]["live"] < 0.9 * page["hold"]["reads"]:
        bad.append("the page was not live nine reads in ten")
    if bad:
        print("soak-cockpit FAILED: " + "; ".join(bad[:10]))
        sys.exit(1)
    print("soak-cockpit passed")


if __name__ == "__main__":
    main()
