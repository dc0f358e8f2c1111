"""The FLARM data-port sentences of `ascent::output::flarm` through a parser no one here wrote:
pynmea2, checksums checked. Also the field rules of a real consumer: XCSoar's FLARM parser drops
a PFLAA without its north, east or vertical, so none may be empty. Needs the example binary
`flarm_sentences` next to ASCENT_BIN (`cargo build --examples`)."""

import json
import os
import subprocess
from pathlib import Path

import pynmea2  # a requirement: CI fails, not skips, without it
import pytest


def sentences():
    binary = os.environ.get("ASCENT_BIN")
    if not binary:
        pytest.skip("ASCENT_BIN is not set: the check needs the Rust build")
    example = Path(binary).parent / "examples" / "flarm_sentences"
    assert example.exists(), f"{example}: build it with cargo build --examples"
    out = subprocess.run([str(example), "400"], check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def test_every_sentence_parses_with_its_checksum_and_its_fields():
    rows = sentences()
    assert len(rows) == 400
    for r in rows:
        rmc, gga, pflaa, pflau = r["sentences"]
        for s in r["sentences"]:
            assert s.endswith("\r\n")
            pynmea2.parse(s.strip(), check=True)  # raises on a bad checksum
        fix = r["fix"]
        m = pynmea2.parse(rmc.strip(), check=True)
        assert m.status == "A"
        assert abs(m.latitude - fix["lat"]) < 2e-6 and abs(m.longitude - fix["lon"]) < 2e-6, (rmc, fix)
        g = pynmea2.parse(gga.strip(), check=True)
        assert abs(g.latitude - fix["lat"]) < 2e-6 and abs(g.longitude - fix["lon"]) < 2e-6, (gga, fix)
        assert abs(float(g.altitude) - fix["alt_m"]) <= 0.05 + 1e-9, (gga, fix)
        a = pynmea2.parse(pflaa.strip(), check=True)
        assert a.manufacturer == "FLA" and a.data[0] == "A"
        fields = a.data[1:]
        assert len(fields) == 11, pflaa
        level, north, east, vertical, id_type, ident = fields[:6]
        assert int(level) == r["target"]["level"]
        assert north and east and vertical, f"XCSoar drops this PFLAA: {pflaa}"
        for v in (north, east, vertical):
            assert -32768 <= int(v) <= 32767
        assert id_type == "1" and ident == r["target"]["id"]
        u = pynmea2.parse(pflau.strip(), check=True)
        assert u.data[0] == "U" and len(u.data) == 11, pflau
        rx, tx, gps, power, alarm = u.data[1:6]
        assert 0 <= int(rx) <= 99 and tx == "1" and gps == "2" and power == "1"
        if int(alarm) > 0:
            bearing = int(u.data[6])
            assert -180 <= bearing <= 180 and u.data[7] == "2" and len(u.data[10]) == 6, pflau
