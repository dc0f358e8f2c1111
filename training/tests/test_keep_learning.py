"""scripts/keep-learning.sh end to end at a tiny size: three SIMULATED days of KLAX traffic recorded
by `ascent watch --record` (the path a field's box takes), a night whose fine-tuned candidate beats
the model in use on the newest day and replaces it, and a night whose candidate (the KBTP-only
model, which never saw KLAX) does not and is not taken; each night logged with both figures."""

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "keep-learning.sh"


def sha(p):
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    binary = os.environ.get("ASCENT_BIN")
    if not binary:
        pytest.skip("ASCENT_BIN is not set: the script needs the Rust CLI")
    tmp = tmp_path_factory.mktemp("keep-learning")
    scene = ROOT / "scenes" / "klax.json"
    base = tmp / "rec" / "klax.csv"
    base.parent.mkdir()
    for day, seed in [(1, 81), (2, 82), (3, 83)]:
        sbs = tmp / f"day{day}.sbs"
        subprocess.run([binary, "simulate", "--scene", str(scene), "--sbs", str(sbs), "--hours", "0.3",
                        "--seed", str(seed)], check=True, capture_output=True)
        # The simulator starts every log on 2026-06-01: each day moved to its own date.
        sbs.write_text(sbs.read_text().replace("2026/06/01", f"2026/06/0{day}"))
        subprocess.run([binary, "watch", "--sbs-file", str(sbs), "--speed", "max", "--backend", "cpu",
                        "--scene", str(scene), "--record", str(base)], check=True, capture_output=True)
    assert sorted(p.name for p in base.parent.glob("*.csv")) == [
        "klax-2026-06-01.csv", "klax-2026-06-02.csv", "klax-2026-06-03.csv"]
    return binary, scene, base, tmp


def run(recorded, model, **env):
    binary, scene, base, tmp = recorded
    e = {**os.environ, "ASCENT_BIN": binary, "PYTHON": sys.executable, "NEWEST": "2026-06-03", "THREADS": "1",
         "FINETUNE_EPOCHS": "2", "PATIENCE": "1", "VAL_FRACTION": "0.3", **env}
    return subprocess.run(["bash", str(SCRIPT), str(base), str(scene), str(model)], env=e,
                          capture_output=True, text=True, timeout=900)


def test_a_better_candidate_replaces_the_model_in_use_and_a_worse_one_does_not(recorded):
    binary, scene, base, tmp = recorded
    model = tmp / "in-use.safetensors"
    kbtp = ROOT / "weights" / "ascent-kbtp-h11-k5.safetensors"
    model.write_bytes(kbtp.read_bytes())
    log = tmp / "nights.jsonl"
    # Night 1: fine-tuned on June 1-2 from the KBTP-only model, scored on June 3.
    r = run(recorded, model, LOG=str(log), WORK=str(tmp / "night1"))
    assert r.returncode == 0, r.stderr[-3000:]
    night = json.loads(log.read_text().splitlines()[-1])
    assert night["newest_day"] == "2026-06-03" and night["train_files"] == 2 and night["windows"] > 100
    assert night["in_use"]["sha256"] == sha(kbtp)
    assert night["candidate"]["min_fde_km"] < night["in_use"]["min_fde_km"], night
    assert night["taken"] is True and sha(model) == night["candidate"]["sha256"]
    assert "taken: the model in use is replaced" in r.stdout
    tuned = sha(model)
    # Night 2: the KBTP-only model as the candidate, worse at KLAX than the model now in use.
    r = run(recorded, model, LOG=str(log), WORK=str(tmp / "night2"), CANDIDATE=str(kbtp))
    assert r.returncode == 0, r.stderr[-3000:]
    night = json.loads(log.read_text().splitlines()[-1])
    assert night["candidate"]["min_fde_km"] > night["in_use"]["min_fde_km"], night
    assert night["taken"] is False and sha(model) == tuned, "a worse candidate replaced the model"
    assert "not taken: the model in use stays" in r.stdout
    assert len(log.read_text().splitlines()) == 2


def test_bad_days_and_inputs_are_refused_and_the_model_left_alone(recorded, tmp_path):
    binary, scene, base, tmp = recorded
    model = tmp_path / "m.safetensors"
    model.write_bytes((ROOT / "weights" / "ascent-kbtp-h11-k5.safetensors").read_bytes())
    before = sha(model)
    r = run(recorded, model, NEWEST="2026-06-09", WORK=str(tmp_path / "w1"), LOG=str(tmp_path / "l"))
    assert r.returncode != 0 and "NEWEST=2026-06-09: no day file" in r.stderr, r.stderr
    r = run(recorded, model, NEWEST="2026-06-01", WORK=str(tmp_path / "w2"), LOG=str(tmp_path / "l"))
    assert r.returncode != 0 and "no day of recording in the 7 days before 2026-06-01" in r.stderr, r.stderr
    r = run(recorded, model, DAYS="0", LOG=str(tmp_path / "l"))
    assert r.returncode == 2 and "DAYS=0" in r.stderr
    r = subprocess.run(["bash", str(SCRIPT), str(tmp_path / "none.csv"), str(scene), str(model)],
                       env={**os.environ, "PYTHON": sys.executable, "ASCENT_BIN": binary},
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "no day files" in r.stderr, r.stderr
    assert sha(model) == before and not (tmp_path / "l").exists()
