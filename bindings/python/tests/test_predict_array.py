"""predict_array against `ascent predict` on a scene file (scene frame, km), its shapes, dtypes,
copies and limits."""

from __future__ import annotations

import numpy as np
import pytest

import ascent
from conftest import REPO, cli_json

SAMPLE = REPO / "examples" / "kbtp-sample.txt"


def scene_rows(path):
    """{id: {frame: (x, y, z)}} of a TrajAir scene file."""
    tracks = {}
    for line in path.read_text().splitlines():
        f = line.split()
        if len(f) >= 5:
            tracks.setdefault(f[1], {})[int(f[0])] = tuple(map(float, f[2:5]))
    return tracks


def test_same_forecasts_as_the_cli_on_a_scene_file(cli, cpu):
    want = cli_json(cli, "predict", "--backend", "cpu", SAMPLE)
    rows = scene_rows(SAMPLE)
    frame, t = want["frame"], cpu.config["hist_len"]
    ids = [a["id"] for a in want["aircraft"]]
    assert len(ids) >= 2
    hist = np.array(
        [[rows[i][frame - t + 1 + j] for j in range(t)] for i in ids], dtype=np.float32
    )
    points, probs = cpu.predict_array(hist)
    k, f = cpu.config["modes"], cpu.config["fut_len"]
    assert points.shape == (len(ids), k, f, 3) and probs.shape == (len(ids), k)
    assert points.dtype == np.float32 and probs.dtype == np.float32
    for b, a in enumerate(want["aircraft"]):
        for m in a["modes"]:
            assert abs(probs[b, m["mode"]] - m["probability"]) <= 1e-5
            pts = np.array(m["points"])[:, 1:]
            assert np.abs(points[b, m["mode"]] - pts).max() <= 1e-4


def histories(b, t=11, seed=7):
    """Straight climbing tracks at 90 kt near the origin, with some scatter."""
    rng = np.random.default_rng(seed)
    h = np.zeros((b, t, 3), np.float32)
    start = rng.uniform(-3, 3, (b, 1, 3)).astype(np.float32)
    start[..., 2] = rng.uniform(0.4, 1.0, (b, 1))
    v = rng.uniform(-0.05, 0.05, (b, 1, 3)).astype(np.float32)
    v[..., 2] = rng.uniform(-0.003, 0.003, (b, 1))
    h[:] = start + v * np.arange(t, dtype=np.float32)[None, :, None]
    return h


def test_every_backend_on_the_cpu_agrees_with_the_reference(cpu):
    h = histories(7)
    ref = ascent.Predictor(backend="reference")
    p1, q1 = cpu.predict_array(h)
    p2, q2 = ref.predict_array(h)
    assert np.abs(p1 - p2).max() <= 1e-3 and np.abs(q1 - q2).max() <= 1e-4
    assert ref.describe() == "reference: f64" and ref.backend == "reference"


def test_outputs_own_their_buffers_and_inputs_are_not_copied_needlessly(cpu):
    h = histories(3)
    points, probs = cpu.predict_array(h)
    # Moved from the engine's Vec into numpy: no copy, the array keeps the Rust buffer alive.
    assert not points.flags.owndata and points.base is not None and points.flags.c_contiguous
    assert np.allclose(probs.sum(axis=1), 1.0, atol=1e-5)
    # float64 and strided inputs are converted (one copy), with the same result.
    p64, _ = cpu.predict_array(h.astype(np.float64))
    wide = np.zeros((3, 11, 6), np.float32)
    wide[..., ::2] = h
    pst, _ = cpu.predict_array(wide[..., ::2])
    assert np.array_equal(p64, points) and np.array_equal(pst, points)


def test_an_empty_batch_is_an_empty_answer(cpu):
    points, probs = cpu.predict_array(np.zeros((0, 11, 3), np.float32))
    assert points.shape == (0, 5, 12, 3) and probs.shape == (0, 5)


def test_shapes_and_values_are_checked(cpu):
    with pytest.raises(ValueError, match=r"\[B, 11, 3\]"):
        cpu.predict_array(np.zeros((2, 10, 3), np.float32))
    with pytest.raises(ValueError, match="dimensions"):
        cpu.predict_array(np.zeros((11, 3), np.float32))
    h = histories(4)
    h[2, 5, 1] = np.nan
    with pytest.raises(ascent.InputError, match="batch index 2") as e:
        cpu.predict_array(h)
    assert e.value.index == 2 and isinstance(e.value, ValueError)


def test_the_batch_limit_is_documented_and_checked(cpu):
    assert ascent.MAX_BATCH == 1_048_576
    big = np.broadcast_to(np.float32(0), (ascent.MAX_BATCH + 1, 11, 3))
    with pytest.raises(ValueError, match="at most 1048576"):
        cpu.predict_array(np.ascontiguousarray(big))
