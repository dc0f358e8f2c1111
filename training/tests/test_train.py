"""A tiny training run end to end: generated data, a few steps, export, reload, and the Rust CLI."""

import json
import os
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors import safe_open

from ascent_train.export import load_weights
from ascent_train.loss import wta_loss
from ascent_train.rust_check import compare
from ascent_train.synth import generate
from ascent_train.train import main, milestones

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "training" / "configs" / "kbtp-h11-k5.json"


def test_milestones_scale_with_the_epochs():
    assert milestones(20) == [10, 15]
    assert milestones(8) == [4, 6]
    assert milestones(1) == [1]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    generate(d / "data", hours=1.0, seed=3, file_s=1200, rate_per_h=30)
    out = d / "weights" / "tiny.safetensors"
    main(["--data", str(d / "data"), "--config", str(CONFIG), "--out", str(out), "--epochs", "2",
          "--batch", "16", "--max-steps", "3", "--stride", "2", "--val-stride", "4", "--threads", "1", "--seed", "5", "--quiet"])
    return out


def test_training_writes_weights_metadata_and_log(trained):
    with safe_open(str(trained), framework="pt") as f:
        meta = f.metadata()
        dtypes = {f.get_tensor(k).dtype for k in f.keys()}
    assert dtypes == {torch.float32}
    assert json.loads(meta["ascent.config"])["modes"] == 5
    for key in ("data", "seed", "epochs", "val_minADE_km", "val_minFDE_km"):
        assert f"ascent.training.{key}" in meta
    assert meta["ascent.training.seed"] == "5" and meta["ascent.training.epochs"] == "2"
    assert meta["ascent.training.beta_km"] == "1.0"
    log = [json.loads(line) for line in trained.with_suffix(".log.jsonl").read_text().splitlines()]
    assert [e["event"] for e in log] == ["start", "epoch", "epoch", "done"]


def test_reloaded_weights_give_the_same_forecast(trained):
    a = load_weights(trained)
    b = load_weights(trained, torch.float64)
    h = torch.tensor([[[0.1 * i, 0.02 * i, 0.8] for i in range(11)]])
    torch.testing.assert_close(a(h)["positions"].double(), b(h.double())["positions"], rtol=0, atol=1e-4)


def test_rust_cli_agrees(trained):
    binary = os.environ.get("ASCENT_BIN")
    if not binary:
        pytest.skip("ASCENT_BIN is not set: build with `cargo build --release` and set "
                    "ASCENT_BIN=target/release/ascent to compare with the Rust CLI")
    r = compare(binary, trained, ROOT / "examples" / "kbtp-sample.txt")
    assert r["aircraft"] > 0
    assert r["max_pos_diff_km"] < 1e-4, r
    assert r["max_prob_diff"] < 1e-5, r


def test_fine_tuning_from_init_with_a_time_split_keeps_the_best_epoch(trained, tmp_path):
    from ascent_train.synth import generate

    generate(tmp_path / "rec", hours=0.6, seed=8, file_s=2160, test_frac=0.01, rate_per_h=40)
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"name": "LFXX", "origin_lat_deg": 43.6, "origin_lon_deg": 1.3,
                                 "x_bearing_deg": 143.0, "field_elevation_ft": 499.0}))
    out = tmp_path / "tuned.safetensors"
    r = main(["--data", str(tmp_path / "rec" / "train"), "--init", str(trained), "--scene", str(scene),
              "--out", str(out), "--epochs", "3", "--batch", "16", "--max-steps", "2", "--lr", "1e-4",
              "--val-split-time", "0.3", "--patience", "1", "--threads", "1", "--seed", "2", "--quiet"])
    with safe_open(str(out), framework="pt") as f:
        meta = f.metadata()
    assert json.loads(meta["ascent.config"])["scene"]["name"] == "LFXX"
    assert meta["ascent.training.init"] == str(trained)
    assert "time split" in meta["ascent.training.split"]
    log = [json.loads(line) for line in out.with_suffix(".log.jsonl").read_text().splitlines()]
    events = [e["event"] for e in log]
    assert events[0] == "start" and events[1] == "init" and events[-1] == "done"
    best = log[-1]["best_epoch"]
    assert meta["ascent.training.best_epoch"] == str(best) if best else True
    # The kept weights are the best epoch's (epoch 0: the pretrained model itself).
    fdes = {0: log[1]["val_minFDE_km"], **{e["epoch"]: e["val_minFDE_km"] for e in log if e["event"] == "epoch"}}
    assert fdes[best] == min(fdes.values())
    assert abs(r["minFDE"] - fdes[best]) < 1e-9
    if best == 0:
        a, b = load_weights(trained), load_weights(out)
        for k, v in a.state_dict().items():
            torch.testing.assert_close(v, b.state_dict()[k], rtol=0, atol=0)


def test_a_smaller_beta_pulls_harder_on_sub_kilometre_errors():
    # Every mode 0.2 km off at every step: below β the pull is error / β, above it 1 (per coordinate).
    target = torch.zeros(1, 12, 3)
    positions = torch.full((1, 5, 12, 3), 0.2, requires_grad=True)
    scores = torch.zeros(1, 5)
    pulls = {}
    for beta in (1.0, 0.1):
        positions.grad = None
        wta_loss(positions, scores, target, beta)[0].backward()
        pulls[beta] = positions.grad.abs().sum().item()
    assert pulls[0.1] == pytest.approx(5 * pulls[1.0], rel=1e-5)


def test_a_beta_outside_its_bounds_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="--beta must be between"):
        main(["--data", "unused", "--out", str(tmp_path / "x.safetensors"), "--beta", "0", "--quiet"])


def test_init_with_a_config_of_other_shapes_is_refused(trained, tmp_path):
    config = json.loads(CONFIG.read_text())
    config["d_model"] = 64
    other = tmp_path / "other.json"
    other.write_text(json.dumps(config))
    with pytest.raises(RuntimeError, match="size mismatch"):
        main(["--data", "unused", "--init", str(trained), "--config", str(other), "--out",
              str(tmp_path / "x.safetensors"), "--quiet"])


def test_calibration_folds_the_temperature_into_the_score_layer_only(trained, tmp_path):
    from ascent_train.calibrate import calibrate, fit_temperature, nll

    base = load_weights(trained)
    rng = np.random.default_rng(0)
    hist = np.cumsum(rng.normal(0.0, 0.05, size=(300, 11, 3)), axis=1).astype(np.float32)
    fut = (hist[:, -1:, :] + np.cumsum(rng.normal(0.02, 0.1, size=(300, 12, 3)), axis=1)).astype(np.float32)
    model = load_weights(trained)
    r = calibrate(model, hist, fut)
    assert 0.05 <= r["temperature"] <= 20 and r["nll_after"] <= r["nll_before"] + 1e-12
    h = torch.from_numpy(hist[:20])
    a, b = base(h), model(h)
    torch.testing.assert_close(a["positions"], b["positions"], rtol=0, atol=0)
    torch.testing.assert_close(a["scores"] / r["temperature"], b["scores"], rtol=1e-5, atol=1e-6)
    # Targets drawn from softmax(s / 2): the fitted T is near 2, and a little either side is worse.
    gen = torch.Generator().manual_seed(1)
    scores = torch.randn(4000, 5, dtype=torch.float64, generator=gen) * 3
    target = torch.multinomial(torch.softmax(scores / 2, dim=-1), 1, generator=gen)[:, 0]
    t = fit_temperature(scores, target)
    assert 1.7 < t < 2.3, t
    assert nll(scores, target, t) <= min(nll(scores, target, t * 1.05), nll(scores, target, t / 1.05))


def test_extra_data_adds_training_windows_only(trained, tmp_path):
    from ascent_train.data import WindowSpec, concat, load_windows
    from ascent_train.synth import generate

    generate(tmp_path / "rec", hours=0.6, seed=8, file_s=2160, test_frac=0.01, rate_per_h=40)
    generate(tmp_path / "more", hours=0.5, seed=9, file_s=900, test_frac=0.01, rate_per_h=40)
    spec = WindowSpec(stride=2)
    more = load_windows(tmp_path / "more" / "train", spec, cache=False)
    assert len(more) > 0

    def run(extra, name):
        out = tmp_path / f"{name}.safetensors"
        main(["--data", str(tmp_path / "rec" / "train"), "--init", str(trained), "--out", str(out),
              "--epochs", "1", "--batch", "16", "--max-steps", "1", "--stride", "2", "--val-split-time", "0.3",
              "--threads", "1", "--seed", "2", "--quiet", "--no-cache", *extra])
        with safe_open(str(out), framework="pt") as f:
            return f.metadata()

    plain = run([], "plain")
    more_meta = run(["--extra-data", str(tmp_path / "more")], "more")  # DIR/train is found
    n_plain = int(plain["ascent.training.train_samples"])
    assert int(more_meta["ascent.training.train_samples"]) == n_plain + len(more)
    # The validation windows are the recording's own, with or without the extra data.
    assert more_meta["ascent.training.val_samples"] == plain["ascent.training.val_samples"]
    assert more_meta["ascent.training.val_minFDE_km"] != "nan"
    assert f"{len(more)} of {tmp_path / 'more' / 'train'}" in more_meta["ascent.training.extra_data"]
    with pytest.raises(SystemExit, match="no such folder"):
        run(["--extra-data", str(tmp_path / "none")], "none")

    # concat keeps each window's file: indices are renumbered into the joined list.
    a = load_windows(tmp_path / "rec" / "train", spec, cache=False)
    c = concat([a, more])
    assert len(c) == len(a) + len(more) and c.files == a.files + more.files
    for i in (0, len(a) - 1, len(a), len(c) - 1):
        src, j = (a, i) if i < len(a) else (more, i - len(a))
        assert c.files[c.file_index[i]] == src.files[src.file_index[j]]
        np.testing.assert_array_equal(c.hist[i], src.hist[j])


def test_the_fields_of_the_recordings_are_listed_and_carried_through_fine_tuning(trained, tmp_path):
    from ascent_train import fields
    from ascent_train.export import read_metadata

    generate(tmp_path / "rec", hours=0.6, seed=8, file_s=2160, test_frac=0.01, rate_per_h=40)

    def scene(name, lat, lon, bearing):
        p = tmp_path / f"{name}-{lat}.json"
        p.write_text(json.dumps({"name": name, "origin_lat_deg": lat, "origin_lon_deg": lon,
                                 "x_bearing_deg": bearing, "field_elevation_ft": 100.0}))
        return str(p)

    def tune(init, out, *field):
        main(["--data", str(tmp_path / "rec" / "train"), "--init", str(init), "--out", str(out),
              "--epochs", "1", "--batch", "16", "--max-steps", "1", "--stride", "4", "--val-split-time", "0.3",
              "--threads", "1", "--seed", "2", "--quiet", "--no-cache",
              *[x for f in field for x in ("--field", f)]])
        return fields.from_metadata(read_metadata(out))

    assert fields.from_metadata(read_metadata(trained)) == []  # simulated only: no real field
    a = tune(trained, tmp_path / "a.safetensors", scene("LFBO", 43.6451, 1.3449, 142.9),
             scene("EKRN", 55.0633, 14.7596, 290.0))
    assert [f["name"] for f in a] == ["LFBO", "EKRN"]
    # From `a`: its fields stay; LFBO's other runway (3 km away) is the same field, LFBO 60 km off is not.
    b = tune(tmp_path / "a.safetensors", tmp_path / "b.safetensors", scene("LFBO", 43.62, 1.37, 322.9),
             scene("LFBO", 44.2, 1.3449, 0.0))
    assert [(f["name"], f["origin_lat_deg"]) for f in b] == [("LFBO", 43.6451), ("EKRN", 55.0633), ("LFBO", 44.2)]
    with pytest.raises(SystemExit, match="missing origin_lon_deg"):
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps({"name": "X", "origin_lat_deg": 1.0, "x_bearing_deg": 0.0}))
        tune(trained, tmp_path / "c.safetensors", str(bad))

    # Weights made before: the tool adds fields and keeps the tensors and the other metadata as they were.
    fields.main([str(trained), "--add", scene("YSSY", -33.9461, 151.1772, 160.0), "--out", str(tmp_path / "d.safetensors")])
    meta, old = read_metadata(tmp_path / "d.safetensors"), read_metadata(trained)
    assert [f["name"] for f in fields.from_metadata(meta)] == ["YSSY"]
    assert {k: v for k, v in meta.items() if k != fields.FIELDS_KEY} == old
    x, y = load_weights(trained), load_weights(tmp_path / "d.safetensors")
    for k, v in x.state_dict().items():
        torch.testing.assert_close(v, y.state_dict()[k], rtol=0, atol=0)


def test_a_recipe_carried_over_trains_its_epochs_and_folds_its_temperature(trained, tmp_path):
    generate(tmp_path / "rec", hours=0.3, seed=9, file_s=1080, test_frac=0.2, rate_per_h=40)
    common = ["--data", str(tmp_path / "rec"), "--init", str(trained), "--batch", "16", "--max-steps", "2",
              "--epochs", "4", "--threads", "1", "--seed", "3", "--quiet"]
    out = tmp_path / "two.safetensors"
    main([*common, "--out", str(out), "--stop-after-epoch", "2", "--temperature", "1.5"])
    with safe_open(str(out), framework="pt") as f:
        meta = f.metadata()
    assert meta["ascent.training.epochs"] == "2" and meta["ascent.training.epochs_planned"] == "4"
    assert meta["ascent.calibration.temperature"] == "1.500000"
    assert "carried over" in meta["ascent.calibration.data"]
    log = [json.loads(line) for line in out.with_suffix(".log.jsonl").read_text().splitlines()]
    assert [e["epoch"] for e in log if e["event"] == "epoch"] == [1, 2]
    # Epoch 0: the --init model as it is, its scores divided by T, its positions untouched.
    zero = tmp_path / "zero.safetensors"
    main([*common, "--out", str(zero), "--stop-after-epoch", "0", "--temperature", "2.0"])
    a, b = load_weights(trained), load_weights(zero)
    h = torch.from_numpy(np.cumsum(np.random.default_rng(1).normal(0, 0.05, (8, 11, 3)), axis=1).astype(np.float32))
    torch.testing.assert_close(a(h)["positions"], b(h)["positions"], rtol=0, atol=0)
    torch.testing.assert_close(a(h)["scores"] / 2.0, b(h)["scores"], rtol=1e-5, atol=1e-6)
    for bad, why in [(["--stop-after-epoch", "5"], "between 0 and --epochs"),
                     (["--stop-after-epoch", "1", "--patience", "1"], "both choose the epoch"),
                     (["--temperature", "0.01"], "between 0.05 and 20"),
                     (["--temperature", "1.2", "--calibrate"], "not with --calibrate")]:
        with pytest.raises(SystemExit, match=why):
            main([*common, "--out", str(tmp_path / "bad.safetensors"), *bad])
