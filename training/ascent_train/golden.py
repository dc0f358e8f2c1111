"""`python -m ascent_train.golden`: the golden parity fixtures for the Rust engine.

For each case it writes tests/fixtures/golden-<name>.weights.safetensors (a normal weights file) and
tests/fixtures/golden-<name>.io.safetensors with `histories` [B, T_h, 3] f32, `positions`
[B, K, T_f, 3] f64 and `probabilities` [B, K] f64, computed by the PyTorch model in float64 from
exactly the stored weights (after rounding to the stored dtype) and the stored f32 histories.

- `default`: the default config, weights stored as F16 (exercises the F16 loader).
- `small`: d_model 32, 2 heads, 1 layer, hist_len 6, 3 modes, other head widths, F32.

Weights: PyTorch default init under a fixed seed, LayerNorm weights 1 ± 0.1 and biases ± 0.1.
Histories: turning, climbing and descending tracks at 60-120 kt near KBTP; some repeat the last
fix (the stationary-last-step fallback) and one stands still (the identity frame).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import torch
from safetensors.numpy import save_file

from .config import Config
from .export import load_weights, save_weights
from .model import Ascent, perturb_norms
from .synth import FIELD_KM, FT, KT

CASES = {
    "default": (Config(), torch.float16, 11),
    "small": (Config(d_model=32, n_layers=1, n_heads=2, ffn_dim=48, head_hidden=40, hist_len=6,
                     fut_len=8, fut_dt_s=5.0, modes=3), torch.float32, 12),
}


def histories(hist_len: int, dt: float, seed: int) -> np.ndarray:
    """Realistic histories [B, hist_len, 3] (float32): straight, turning, climbing, descending."""
    rng = np.random.default_rng(seed)
    # (x, y, z km, heading deg, speed kt, turn deg/s, climb ft/min, stationary-last-step)
    specs = [
        (3.2, 1.1, FIELD_KM + 1000 * FT, 180, 90, 0, 0, False),  # downwind, level
        (1.6, 0.05, FIELD_KM + 0.15, 0, 75, 0, 700, False),  # climbing out of 08
        (-1.9, 1.3, FIELD_KM + 900 * FT, 180, 80, 3, -500, False),  # descending base turn
        (-4.0, -3.0, 1.2, 40, 110, 0, 0, False),  # transient
        (5.5, -2.0, 0.95, 250, 120, -2, 300, False),  # right turn while climbing
        (0.8, 2.4, 0.7, 100, 62, 1.5, -200, True),  # slow turn, last fix repeated
        (-6.0, 4.5, 1.4, 315, 95, 0, -800, True),  # descending, last fix repeated
        (2.0, -0.6, 0.8, 30, 105, -3, 900, False),  # climbing turn
    ]
    out = []
    for x, y, z, hdg, v, turn, climb, stale in specs:
        x, y = x + rng.normal(0, 0.05), y + rng.normal(0, 0.05)
        h = math.radians(90 - hdg)  # compass heading to scene angle (approximate, realism only)
        pts = []
        for _ in range(hist_len):
            pts.append((x + rng.normal(0, 0.003), y + rng.normal(0, 0.003), z))
            x += v * KT * dt * math.cos(h)
            y += v * KT * dt * math.sin(h)
            z += climb / 60 * FT * dt
            h += math.radians(turn * dt)
        if stale:
            pts[-1] = pts[-2]
        out.append(pts)
    out.append([(0.3, -0.05, FIELD_KM)] * hist_len)  # holding short, no movement at all
    return np.array(out, dtype=np.float32)


def make(name: str, out_dir: Path) -> dict:
    config, dtype, seed = CASES[name]
    torch.manual_seed(seed)
    model = Ascent(config)
    perturb_norms(model)
    w_path = out_dir / f"golden-{name}.weights.safetensors"
    save_weights(model, w_path, {"ascent.note": f"golden fixture `{name}`: random weights, written by "
                                 "python -m ascent_train.golden"}, dtype=dtype)
    # Reload what was stored so the reference is computed from the rounded values.
    ref = load_weights(w_path, torch.float64)
    hist = histories(config.hist_len, config.hist_dt_s, seed)
    with torch.no_grad():
        out = ref(torch.from_numpy(hist).to(torch.float64))
    io_path = out_dir / f"golden-{name}.io.safetensors"
    save_file({"histories": hist, "positions": out["positions"].numpy(),
               "probabilities": out["probabilities"].numpy()}, str(io_path),
              metadata={"ascent.note": f"inputs and float64 PyTorch outputs for golden-{name}.weights"})
    return {"name": name, "aircraft": len(hist), "weights_bytes": w_path.stat().st_size,
            "io_bytes": io_path.stat().st_size}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m ascent_train.golden", description=__doc__.split("\n")[0])
    root = Path(__file__).resolve().parents[2]
    ap.add_argument("--out", default=str(root / "tests" / "fixtures"))
    a = ap.parse_args(argv)
    for name in CASES:
        print(make(name, Path(a.out)))


if __name__ == "__main__":
    main()
