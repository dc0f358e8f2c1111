"""evaluate: what `ascent eval --json` reports, for a DataFrame, a track file and a folder."""

from __future__ import annotations

import pytest

import ascent
from conftest import LFBO, REPO, cli_json, run_cli

SAMPLE = REPO / "examples" / "kbtp-sample.txt"
SAME = ["files", "windows", "aircraft", "outside_envelope", "k", "protocol", "window", "model"]


def assert_same_scores(mine, want):
    for key in SAME:
        assert mine[key] == want[key], key
    assert mine["min_ade_km"] == pytest.approx(want["min_ade_km"], abs=1e-6)
    assert mine["min_fde_km"] == pytest.approx(want["min_fde_km"], abs=1e-6)
    assert mine["per_step_km"] == pytest.approx(want["per_step_km"], abs=1e-6)


def test_a_dataframe_scores_as_the_cli_scores_its_csv(cli, cpu, tracks, tracks_csv):
    want = cli_json(cli, "eval", "--json", "--backend", "cpu", "--scene", LFBO, tracks_csv)
    mine = cpu.evaluate(tracks, scene=LFBO)
    assert want["windows"] > 10
    for key in SAME:
        if key not in ("files",):
            assert mine[key] == want[key], key
    assert mine["min_ade_km"] == pytest.approx(want["min_ade_km"], abs=1e-6)
    assert mine["per_step_km"] == pytest.approx(want["per_step_km"], abs=1e-6)


def test_a_folder_and_the_baseline(cli, tmp_path):
    # A small SIMULATED data set (train/ and test/ scene files), as `ascent simulate` writes it.
    run_cli(cli, "simulate", "--out", tmp_path, "--hours", "0.1", "--seed", "3")
    want = cli_json(cli, "eval", "--json", "--backend", "cpu", "--model", "h11-k5", "--calibration", tmp_path)
    mine = ascent.evaluate(tmp_path, model="h11-k5", backend="cpu", calibration=True)
    assert_same_scores(mine, want)
    assert mine["calibration"]["samples"] == want["calibration"]["samples"]
    assert mine["calibration"]["best"]["temperature"] == pytest.approx(want["calibration"]["best"]["temperature"])
    one = tmp_path / "test" / "hour-0000.txt"
    want = cli_json(cli, "eval", "--json", "--baseline", "cv", "--protocol", "scene", "--stride", "3", one)
    mine = ascent.evaluate(str(one), baseline="cv", protocol="scene", stride=3)
    assert_same_scores(mine, want)
    assert mine["model"] == "constant velocity" and mine["k"] == 1
    # A K = 20 model on its 5 most probable modes, as `ascent eval --top-k 5` scores it.
    want = cli_json(cli, "eval", "--json", "--backend", "cpu", "--model", "h40-k20", "--top-k", "5", tmp_path)
    mine = ascent.evaluate(tmp_path, model="h40-k20", backend="cpu", top_k=5)
    assert_same_scores(mine, want)
    assert (mine["k"], mine["model_modes"]) == (5, 20)
    every = ascent.evaluate(tmp_path, model="h40-k20", backend="cpu")
    assert every["min_fde_km"] < mine["min_fde_km"]


def test_evaluate_errors(cpu, tracks, tmp_path):
    with pytest.raises(FileNotFoundError):
        cpu.evaluate(tmp_path)
    with pytest.raises(ValueError, match="protocol"):
        cpu.evaluate(SAMPLE, protocol="fleet")
    with pytest.raises(ValueError, match="batch=0"):
        cpu.evaluate(SAMPLE, batch=0)
    with pytest.raises(ValueError, match="'cv'"):
        ascent.evaluate(SAMPLE, baseline="kalman")
    with pytest.raises(ascent.ConfigError, match="the forecaster has 5"):
        cpu.evaluate(SAMPLE, top_k=6)
    with pytest.raises(ValueError, match="top_k= needs a model"):
        ascent.evaluate(SAMPLE, baseline="cv", top_k=1)
    with pytest.raises(ValueError, match="no window"):
        cpu.evaluate(tracks.iloc[:30], scene=LFBO)
