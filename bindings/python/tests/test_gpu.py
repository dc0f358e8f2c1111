"""The WGSL engine through Python, on whatever adapter wgpu finds (lavapipe or llvmpipe in CI):
the same forecasts as the native CPU backend. Without an adapter it skips loudly, and fails
instead with ASCENT_REQUIRE_GPU=1, as the Rust GPU tests do."""

from __future__ import annotations

import os

import numpy as np
import pytest

import ascent
from conftest import LFBO, no_scene_warning
from test_predict_array import histories


@pytest.fixture(scope="module")
def gpu():
    try:
        return ascent.Predictor(backend="gpu")
    except ascent.GpuError as e:
        # A RuntimeError that says what to do.
        assert isinstance(e, RuntimeError) and "--backend cpu" in str(e)
        if os.environ.get("ASCENT_REQUIRE_GPU") == "1":
            pytest.fail(f"ASCENT_REQUIRE_GPU=1 and no GPU adapter: {e}")
        print(f"SKIPPED: no GPU adapter ({e})")
        pytest.skip(f"no GPU adapter: {e}")


def test_the_gpu_engine_agrees_with_the_cpu_backend(gpu, cpu, tracks):
    assert gpu.backend == "gpu" and gpu.describe().startswith("gpu: ")
    h = histories(7)  # a software adapter takes ~0.1 s per aircraft
    a, pa = gpu.predict_array(h)
    b, pb = cpu.predict_array(h)
    assert np.abs(a - b).max() <= 1e-3 and np.abs(pa - pb).max() <= 1e-4
    with no_scene_warning():
        x = gpu.predict_tracks(tracks, scene=LFBO)
        y = cpu.predict_tracks(tracks, scene=LFBO)
    assert x.attrs["backend"].startswith("gpu: ")
    assert np.abs(x[["x_km", "y_km", "z_km"]].to_numpy() - y[["x_km", "y_km", "z_km"]].to_numpy()).max() <= 1e-3
