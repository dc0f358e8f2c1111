"""scripts/new-airport.sh end to end at a tiny size, both ways it starts: from the shipped generalist
(the default), and from its own simulation (PRETRAINED=none: simulate, pretrain); then convert,
fine-tune with the time split, score with `ascent eval`. The recorded tracks are stood in for by a
SIMULATED SBS-1 log of another seed (the script reads any track format `ascent convert` reads)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from safetensors import safe_open

ROOT = Path(__file__).resolve().parents[2]


def recorded_klax(tmp_path, seed):
    """The CLI, the KLAX scene, and half an hour of SIMULATED KLAX traffic as an SBS-1 log standing
    in for a recording (skips without ASCENT_BIN)."""
    binary = os.environ.get("ASCENT_BIN")
    if not binary:
        pytest.skip("ASCENT_BIN is not set: the script needs the Rust CLI")
    scene = ROOT / "scenes" / "klax.json"
    tracks = tmp_path / "recorded.sbs"
    subprocess.run([binary, "simulate", "--scene", str(scene), "--sbs", str(tracks), "--hours", "0.5",
                    "--seed", str(seed)], check=True, capture_output=True)
    return binary, scene, tracks


def test_new_airport_from_its_own_simulation_runs_the_whole_path_and_reports_against_constant_velocity(tmp_path):
    binary, scene, tracks = recorded_klax(tmp_path, seed=77)
    # EXTRA_DATA stands in for other recordings on frames of their own: simulated KBTP traffic.
    subprocess.run([binary, "simulate", "--out", str(tmp_path / "extra"), "--hours", "0.3", "--test-hours", "0.1",
                    "--seed", "78"], check=True, capture_output=True)
    out = tmp_path / "klax.safetensors"
    env = {**os.environ, "ASCENT_BIN": binary, "PYTHON": sys.executable, "EXTRA_DATA": str(tmp_path / "extra"),
           "WORK": str(tmp_path / "work"), "PRETRAINED": "none", "SIM_HOURS": "1", "PRETRAIN_EPOCHS": "1", "PRETRAIN_STRIDE": "8",
           "FINETUNE_EPOCHS": "2", "PATIENCE": "1", "THREADS": "1", "VAL_FRACTION": "0.3"}
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(scene), str(tracks), str(out)],
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    for step in range(1, 7):
        assert f"== [{step}/6]" in r.stderr
    # stderr is a pipe here, as in a log: no progress-bar frames.
    assert "\r" not in r.stderr, r.stderr.count("\r")
    with safe_open(str(out), framework="pt") as f:
        meta = f.metadata()
    with safe_open(str(tmp_path / "work" / "scored.safetensors"), framework="pt") as f:
        scored = f.metadata()
    assert '"name": "KLAX"' in meta["ascent.config"]
    assert "time split" in scored["ascent.training.split"]
    assert "ascent.calibration.temperature" in scored
    # The delivered model: all of the recording, the scored run's epoch and temperature.
    assert meta["ascent.training.data"] == str(tmp_path / "work" / "all"), meta["ascent.training.data"]
    assert "ascent.training.split" not in meta
    assert meta["ascent.training.epochs"] == scored["ascent.training.best_epoch"]
    assert meta["ascent.calibration.temperature"] == scored["ascent.calibration.temperature"]
    assert "carried over" in meta["ascent.calibration.data"]
    assert "with the recipe of" in meta["ascent.training.note"]
    # The extra data trained (all of DATA/train at EXTRA_STRIDE) and did not validate.
    assert str(tmp_path / "extra" / "train") in meta["ascent.training.extra_data"]
    assert "extra training data" in r.stderr
    report = (tmp_path / "work" / "report.txt").read_text().splitlines()
    # Two tables, each saying what chose what: the validation windows, then the held-out part.
    assert report[0].startswith("VALIDATION:") and "chose the epoch and the temperature" in report[0], report
    assert report[7].startswith("HELD OUT:") and "which chose nothing" in report[7], report
    for top in (0, 7):
        names = [line[:34].strip() for line in report[top + 2:top + 6]]
        assert names == ["fine-tuned (OUT)", "pretrained on simulation only", "KBTP-only kbtp-h11-k5, as it is",
                         "constant velocity (K = 1)"], report
        assert report[top + 5].split()[-2] == "1.000"  # the FDE ratio column of CV itself
        assert report[top + 6].startswith("mode probabilities of OUT") and "ECE" in report[top + 6]
    assert report[14].startswith("DELIVERED: OUT is trained on all of TRACKS"), report
    assert (tmp_path / "work" / "split" / "val" / "tracks.txt").stat().st_size > 0
    # The held-out part starts a whole window after the last frame that trained or validated.
    frames = lambda p: [int(line.split()[0]) for line in p.read_text().splitlines()]
    train, test = frames(tmp_path / "work" / "tracks" / "tracks.txt"), frames(tmp_path / "work" / "test" / "tracks.txt")
    assert test and min(test) >= max(train) + 11 + 120, (max(train), min(test))
    assert "held out for the final score" in r.stderr


def test_new_airport_starts_from_the_generalist_by_default(tmp_path):
    binary, scene, tracks = recorded_klax(tmp_path, seed=79)
    out = tmp_path / "klax.safetensors"
    env = {**os.environ, "ASCENT_BIN": binary, "PYTHON": sys.executable, "WORK": str(tmp_path / "work"),
           "FINETUNE_EPOCHS": "1", "PATIENCE": "1", "THREADS": "1", "VAL_FRACTION": "0.3"}
    env.pop("PRETRAINED", None)
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(scene), str(tracks), str(out)],
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "no simulation: fine-tuning starts from PRETRAINED=" in r.stderr
    assert not (tmp_path / "work" / "sim").exists() and not (tmp_path / "work" / "pretrained.safetensors").exists()
    with safe_open(str(out), framework="pt") as f:
        meta = f.metadata()
    assert meta["ascent.training.init"].endswith("weights/ascent-general-h11-k5.safetensors"), meta["ascent.training.init"]
    assert '"name": "KLAX"' in meta["ascent.config"]
    assert "ascent-general-h11-k5.safetensors" in meta["ascent.training.note"]
    # The generalist's 19 real fields, and the new one (the recording is real to the script).
    names = [f["name"] for f in json.loads(meta["ascent.fields"])]
    assert len(names) == 20 and names[-1] == "KLAX" and "LFBO" in names, names
    report = (tmp_path / "work" / "report.txt").read_text().splitlines()
    for top in (0, 7):
        names = [line[:34].strip() for line in report[top + 2:top + 6]]
        assert names == ["fine-tuned (OUT)", "the starting model, as it is", "KBTP-only kbtp-h11-k5, as it is",
                         "constant velocity (K = 1)"], report
    # DELIVER=scored keeps the model the tables score as OUT.
    out2 = tmp_path / "scored.safetensors"
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(scene), str(tracks), str(out2)],
                       env={**env, "DELIVER": "scored", "WORK": str(tmp_path / "work2")},
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    with safe_open(str(out2), framework="pt") as f:
        assert "time split" in f.metadata()["ascent.training.split"]
    assert not (tmp_path / "work2" / "scored.safetensors").exists()
    assert (tmp_path / "work2" / "report.txt").read_text().splitlines()[-1].startswith("DELIVERED: OUT is the model")


def test_new_airport_refuses_missing_inputs(tmp_path):
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(tmp_path / "none.json"),
                        str(tmp_path / "none.csv"), str(tmp_path / "out.safetensors")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no such file" in r.stderr
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "Usage" in r.stderr
    (tmp_path / "scene.json").write_text("{}")
    (tmp_path / "tracks.csv").write_text("time_s,id,lat,lon,alt_ft\n")
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(tmp_path / "scene.json"),
                        str(tmp_path / "tracks.csv"), str(tmp_path / "out.safetensors")],
                       env={**os.environ, "EXTRA_DATA": f"{tmp_path}:{tmp_path / 'missing'}"},
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "EXTRA_DATA" in r.stderr and "missing: no such folder" in r.stderr
    # A PRETRAINED that is not there is refused before anything runs (ASCENT_BIN given: no build).
    r = subprocess.run(["bash", str(ROOT / "scripts" / "new-airport.sh"), str(tmp_path / "scene.json"),
                        str(tmp_path / "tracks.csv"), str(tmp_path / "out.safetensors")],
                       env={**os.environ, "PYTHON": sys.executable, "ASCENT_BIN": "/bin/false",
                            "PRETRAINED": str(tmp_path / "gone.safetensors")},
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "PRETRAINED" in r.stderr and "gone.safetensors: no such file" in r.stderr, r.stderr
