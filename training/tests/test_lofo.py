"""scripts/lofo.py's helpers: the window shape read from the weights picks constant velocity's
windows and the embedded model of the same shape, and the report names the horizons and modes of
that shape (a model of the 16 s / 0.2 Hz setting is not scored on the default setting's windows)."""

import importlib.util
import math
from argparse import Namespace
from pathlib import Path

from ascent_train.config import Config
from ascent_train.export import save_weights
from ascent_train.model import Ascent

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "lofo.py"
spec = importlib.util.spec_from_file_location("lofo", SCRIPT)
lofo = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lofo)


def scored(ade: float, fde: float, steps: int) -> dict:
    return {"min_ade_km": ade, "min_fde_km": fde, "windows": 100,
            "per_step_km": [fde * (i + 1) / steps for i in range(steps)]}


def test_the_weights_shape_chooses_the_windows_and_the_shipped_model(tmp_path):
    h16 = Config(hist_len=4, hist_dt_s=5.0, fut_len=24, fut_dt_s=5.0)
    path = tmp_path / "h16.safetensors"
    save_weights(Ascent(h16), path)
    cfg = lofo.weights_config(path)
    assert lofo.shape(cfg) == (4, 5, 24, 5)
    assert lofo.SHIPPED[lofo.shape(cfg)] == "kbtp-h16-k5"
    assert lofo.window_frames(cfg) == 3 * 5 + 24 * 5 + 1
    assert lofo.cv_args(cfg) == ["--baseline", "cv", "--hist-len", "4", "--hist-step", "5",
                                 "--fut-len", "24", "--fut-step", "5"]
    default = Config()
    save_weights(Ascent(default), tmp_path / "h11.safetensors")
    cfg11 = lofo.weights_config(tmp_path / "h11.safetensors")
    assert lofo.SHIPPED[lofo.shape(cfg11)] == "kbtp-h11-k5"
    assert lofo.window_frames(cfg11) == 10 + 120 + 1


def test_the_report_uses_the_shape_and_leaves_out_a_missing_default(tmp_path):
    cfg = {"hist_len": 4, "hist_dt_s": 5.0, "fut_len": 24, "fut_dt_s": 5.0, "modes": 7}
    calib = {"samples": 100, "as_given": {"nll": 1.5, "bins": [
        {"lo": 0.2, "count": 60, "hit_rate": 0.30, "mean_p": 0.25},
        {"lo": 0.3, "count": 40, "hit_rate": 0.35, "mean_p": 0.38}]}}
    rows = []
    for field, ratio in (("AAAA", 0.4), ("BBBB", 0.6), ("CCCC", 0.5)):
        tuned = scored(1.0 * ratio, 2.0 * ratio, 24) | {"calibration": calib}
        rows.append({"field": field, "fold": 0, "tuned": tuned, "pretrained": scored(0.9, 1.8, 24),
                     "default": None, "cv": scored(1.0, 2.0, 24)})
    a = Namespace(out=tmp_path, cfg=cfg, sim_test=None, val_fields=False, no_folds=False, top_k=None)
    lofo.report(a, rows, {0: 12}, {})
    md = (tmp_path / "report.md").read_text()
    assert "| **median over 3 fields** | | | | | **0.500** | **0.500** | 0.900 | — |" in md
    assert "| s ahead | 5 | 10 | 15 |" in md and "| 120 |" in md
    assert f"ln 7 = {math.log(7):.3f}" in md
    # ECE of the pooled bins: (60·0.05 + 40·0.03) / 100 (each field adds the same bins).
    assert "ECE 0.042" in md


def test_the_report_adds_the_most_probable_modes_of_a_k20_model(tmp_path):
    cfg = {"hist_len": 40, "hist_dt_s": 1.0, "fut_len": 12, "fut_dt_s": 10.0, "modes": 20}
    calib = {"samples": 100, "as_given": {"nll": 2.5, "bins": [
        {"lo": 0.1, "count": 100, "hit_rate": 0.15, "mean_p": 0.12}]}}
    rows = []
    for field, ratio, top in (("AAAA", 0.2, 0.3), ("BBBB", 0.3, 0.5), ("CCCC", 0.25, 0.4)):
        rows.append({"field": field, "fold": 0, "tuned": scored(ratio, 2.0 * ratio, 12) | {"calibration": calib},
                     "pretrained": scored(0.9, 1.8, 12), "default": scored(1.0, 1.0, 12),
                     "cv": scored(1.0, 2.0, 12), "top": scored(top, 2.0 * top, 12)})
    a = Namespace(out=tmp_path, cfg=cfg, sim_test=Path("sim"), val_fields=False, no_folds=False, top_k=5)
    lofo.report(a, rows, {0: 12}, {0: (0.1, 0.2, 0.05, 0.08)})
    md = (tmp_path / "report.md").read_text()
    assert "fine-tuned, 5 most probable: ADE / CV | FDE / CV |" in md
    assert "| AAAA | 0 | 100 | 1.000 / 2.000 | 0.200 / 0.400 | 0.200 | 0.200 | 0.900 | 0.500 | 0.300 | 0.300 |" in md
    assert "| **median over 3 fields** | | | | | **0.250** | **0.250** | 0.900 | 0.500 | **0.400** | **0.400** |" in md
    assert "| fine-tuned (min of 20) |" in md and "| its 5 most probable (min of 5) |" in md
    assert "minADE_20 / minFDE_20 km" in md and "fold 0: 0.100 / 0.200, 0.050, 0.080" in md


def test_scores_are_reused_only_under_the_same_key(tmp_path):
    calls = []

    def compute():
        calls.append(1)
        return {"min_fde_km": float(len(calls))}

    model = tmp_path / "model.safetensors"
    model.write_bytes(b"one")
    key = {"model": lofo.stamp(model), "top_k": 5}
    path = tmp_path / "score" / "AAAA.json"
    path.parent.mkdir()
    assert lofo.cached(path, key, compute) == {"min_fde_km": 1.0}
    assert lofo.cached(path, dict(key), compute) == {"min_fde_km": 1.0} and len(calls) == 1
    # Another option, or the model written again: scored again.
    assert lofo.cached(path, key | {"top_k": None}, compute) == {"min_fde_km": 2.0}
    model.write_bytes(b"two, longer")
    assert lofo.cached(path, {"model": lofo.stamp(model), "top_k": 5}, compute) == {"min_fde_km": 3.0}
    path.write_text("torn")
    assert lofo.cached(path, key, compute) == {"min_fde_km": 4.0}


def test_a_fold_trained_earlier_reports_the_trainers_time(tmp_path):
    model = tmp_path / "model.safetensors"
    assert lofo.trained_for(model) is None
    (tmp_path / "model.log.jsonl").write_text('{"event": "start"}\n{"event": "done", "time_s": 1137.4}\n')
    assert lofo.trained_for(model) == 1137
    (tmp_path / "model.log.jsonl").write_text('{"event": "start"}\nnot json\n')
    assert lofo.trained_for(model) is None


def test_each_fold_lists_the_fields_it_trains_on_and_never_a_held_out_one(tmp_path):
    import json
    import pytest

    real = tmp_path / "real"
    (real / "scenes").mkdir(parents=True)
    (real / "train").mkdir()
    stems = {"aa": "EAAA", "bb": "EBBB", "bb2": "EBBB", "cc": "ECCC", "dd": "EDDD"}
    for i, (stem, code) in enumerate(stems.items()):
        (real / "scenes" / f"{stem}.json").write_text(json.dumps(
            {"name": code, "origin_lat_deg": 50.0 + i, "origin_lon_deg": 4.0, "x_bearing_deg": 90.0}))
        (real / "train" / f"{stem}.txt").write_text("".join(f"{t} A 1.0 2.0 0.5\n" for t in range(0, 2000, 5)))
    pre = tmp_path / "pre.safetensors"
    save_weights(Ascent(Config()), pre)
    # A stand-in for the trainer: it writes down its arguments and fails, so the script stops there.
    args = tmp_path / "args.txt"
    stub = tmp_path / "python"
    stub.write_text(f"#!/bin/sh\nprintf '%s\\n' \"$@\" > {args}\nexit 3\n")
    stub.chmod(0o755)
    for fold, held in ((0, {"EAAA"}), (1, {"EBBB"})):
        with pytest.raises(SystemExit, match="the trainer failed"):
            lofo.main([str(real), str(pre), str(tmp_path / "out"), "--folds", "4", "--only-fold", str(fold),
                       "--python", str(stub), "--ascent", "/nonexistent"])
        argv = args.read_text().splitlines()
        listed = {json.loads(Path(argv[i + 1]).read_text())["name"]
                  for i, a in enumerate(argv) if a == "--field"}
        assert listed == set(stems.values()) - held, (fold, listed)
        # One flag per training recording (EBBB has two; the trainer keeps one field of them).
        assert argv.count("--field") == {0: 4, 1: 3}[fold], argv
    # With --val-fields the next group's fields only validate (whole): not listed either.
    with pytest.raises(SystemExit, match="the trainer failed"):
        lofo.main([str(real), str(pre), str(tmp_path / "out-vf"), "--folds", "4", "--only-fold", "0", "--val-fields",
                   "--python", str(stub), "--ascent", "/nonexistent"])
    argv = args.read_text().splitlines()
    assert {json.loads(Path(argv[i + 1]).read_text())["name"] for i, a in enumerate(argv) if a == "--field"} \
        == {"ECCC", "EDDD"}
