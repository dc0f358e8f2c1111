"""Temperature scaling of the mode probabilities, folded into the weights.

The mode probabilities are softmax(s / T) of the score logits s. T is fitted on a validation set
by minimising the negative log-likelihood of the closest mode m* (the mode the training loss's
cross-entropy aims at: argmin_m Σ_j ‖F_mj − Y_j‖₂). Dividing the logits by T is the same as
dividing the last score layer, `decoder.score.linear3.{weight,bias}`, by T, so the calibrated
model is an ordinary weights file: every backend (CPU reference, native, WGSL, the browser)
runs it unchanged, and the positions do not move. The file records T under
`ascent.calibration.*`.

    python -m ascent_train.calibrate --weights IN.safetensors --data VAL_DIR --out OUT.safetensors
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
import torch
import torch.nn.functional as F

from .data import WindowSpec, load_windows
from .export import load_weights, read_metadata, save_weights
from .loss import winners
from .model import Ascent

#: The temperatures searched (log-uniformly), wide enough for any sane model.
T_RANGE = (0.05, 20.0)


@torch.no_grad()
def logits_and_winners(model: Ascent, hist: np.ndarray, fut: np.ndarray, batch: int = 2048):
    model.eval()
    s, m = [], []
    for i in range(0, len(hist), batch):
        out = model(torch.from_numpy(hist[i:i + batch]))
        s.append(out["scores"].double())
        m.append(winners(out["positions"], torch.from_numpy(fut[i:i + batch])))
    return torch.cat(s), torch.cat(m)


def nll(scores: torch.Tensor, target: torch.Tensor, t: float) -> float:
    return F.cross_entropy(scores / t, target).item()


def fit_temperature(scores: torch.Tensor, target: torch.Tensor) -> float:
    """The T in T_RANGE of least NLL: golden-section search on log T (the NLL is convex in 1/T)."""
    lo, hi = math.log(T_RANGE[0]), math.log(T_RANGE[1])
    g = (math.sqrt(5) - 1) / 2
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = nll(scores, target, math.exp(a)), nll(scores, target, math.exp(b))
    for _ in range(60):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = nll(scores, target, math.exp(a))
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = nll(scores, target, math.exp(b))
    return math.exp((lo + hi) / 2)


def fold(model: Ascent, t: float) -> None:
    """Divides the score logits by t, in the weights."""
    with torch.no_grad():
        model.decoder.score.linear3.weight.div_(t)
        model.decoder.score.linear3.bias.div_(t)


def calibrate(model: Ascent, hist: np.ndarray, fut: np.ndarray) -> dict[str, float]:
    """Fits T on (hist, fut), folds it into `model`, returns T and the NLL before and after."""
    scores, target = logits_and_winners(model, hist, fut)
    t = fit_temperature(scores, target)
    before, after = nll(scores, target, 1.0), nll(scores, target, t)
    fold(model, t)
    return {"temperature": t, "nll_before": before, "nll_after": after, "samples": len(hist)}


def apply_temperature(model: Ascent, t: float, hist: np.ndarray, fut: np.ndarray) -> dict[str, float]:
    """Folds a given T into `model` (chosen elsewhere); the NLL before and after on (hist, fut)."""
    scores, target = logits_and_winners(model, hist, fut)
    before, after = nll(scores, target, 1.0), nll(scores, target, t)
    fold(model, t)
    return {"temperature": t, "nll_before": before, "nll_after": after, "samples": len(hist)}


def metadata(result: dict[str, float], data: str) -> dict[str, str]:
    return {
        "ascent.calibration.temperature": f"{result['temperature']:.6f}",
        "ascent.calibration.data": data,
        "ascent.calibration.samples": str(result["samples"]),
        "ascent.calibration.nll_before": f"{result['nll_before']:.5f}",
        "ascent.calibration.nll_after": f"{result['nll_after']:.5f}",
    }


def main(argv=None) -> dict[str, float]:
    ap = argparse.ArgumentParser(prog="python -m ascent_train.calibrate", description=__doc__.split("\n")[0])
    ap.add_argument("--weights", required=True)
    ap.add_argument("--data", required=True, help="validation folder of scene files (not the test set)")
    ap.add_argument("--out", required=True, help="weights to write (may be --weights)")
    ap.add_argument("--stride", type=int, default=1)
    a = ap.parse_args(argv)
    model = load_weights(a.weights)
    meta = read_metadata(a.weights)
    if "ascent.calibration.temperature" in meta:
        raise SystemExit(f"{a.weights} is calibrated already (T = {meta['ascent.calibration.temperature']})")
    w = load_windows(a.data, WindowSpec.from_config(model.config, a.stride))
    if len(w) == 0:
        raise SystemExit(f"no windows in {a.data}")
    r = calibrate(model, w.hist, w.fut)
    meta.pop("ascent.config", None)
    save_weights(model, a.out, {**meta, **metadata(r, a.data)})
    print(f"T = {r['temperature']:.4f}: NLL of the closest mode {r['nll_before']:.4f} -> {r['nll_after']:.4f} "
          f"on {r['samples']} windows of {a.data}; wrote {a.out}", file=sys.stderr)
    return r


if __name__ == "__main__":
    main()
