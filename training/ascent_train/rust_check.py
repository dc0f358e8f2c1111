"""Runs the Rust CPU reference (`ascent predict --format json`) on a scene file and compares it with
this package's model on the same weights:

    python -m ascent_train.rust_check --bin target/release/ascent --weights W.safetensors FILE.txt
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import torch

from .data import read_scene
from .export import load_weights


def histories_at_last_frame(path: Path, hist_len: int, step: int) -> tuple[list[str], np.ndarray]:
    """What `ascent predict` selects: every aircraft with all hist_len samples ending at the file's
    last frame, in id order, as float32 (the engine's input type)."""
    tracks = read_scene(path)
    last = max(max(t) for t in tracks.values())
    need = [last - step * (hist_len - 1 - i) for i in range(hist_len)]
    ids, hist = [], []
    for ident in sorted(tracks):
        t = tracks[ident]
        if all(f in t for f in need):
            ids.append(ident)
            hist.append([t[f] for f in need])
    return ids, np.array(hist, dtype=np.float32).reshape(-1, hist_len, 3)


def compare(binary: str | Path, weights: str | Path, scene: str | Path) -> dict:
    """Max |Rust − PyTorch (float64)| over positions (km) and probabilities."""
    out = subprocess.run([str(binary), "predict", "--weights", str(weights), "--backend", "cpu",
                          "--format", "json", str(scene)], check=True, capture_output=True, text=True)
    rust = json.loads(out.stdout)
    model = load_weights(weights, torch.float64)
    c = model.config
    ids, hist = histories_at_last_frame(Path(scene), c.hist_len, c.hist_step_frames())
    if [a["id"] for a in rust["aircraft"]] != ids:
        raise AssertionError(f"aircraft differ: Rust {[a['id'] for a in rust['aircraft']]}, Python {ids}")
    with torch.no_grad():
        py = model(torch.from_numpy(hist).to(torch.float64))
    dpos, dprob = 0.0, 0.0
    for b, a in enumerate(rust["aircraft"]):
        for m in a["modes"]:
            k = m["mode"]
            pts = np.array([p[1:] for p in m["points"]])
            dpos = max(dpos, float(np.abs(pts - py["positions"][b, k].numpy()).max()))
            dprob = max(dprob, abs(m["probability"] - py["probabilities"][b, k].item()))
    return {"aircraft": len(ids), "max_pos_diff_km": dpos, "max_prob_diff": dprob}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m ascent_train.rust_check", description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="the ascent binary")
    ap.add_argument("--weights", required=True)
    ap.add_argument("scene")
    a = ap.parse_args(argv)
    r = compare(a.bin, a.weights, a.scene)
    print(json.dumps(r))
    if r["max_pos_diff_km"] > 1e-4 or r["max_prob_diff"] > 1e-5:
        sys.exit("Rust and PyTorch disagree beyond 1e-4 km / 1e-5")


if __name__ == "__main__":
    main()
