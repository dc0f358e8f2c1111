"""`python -m ascent_train.blend`: the weights (1 - alpha) * A + alpha * B of two fine-tunings of one start.

Interpolating the weights of a model and of a further fine-tuning of it on one kind of traffic
(WiSE-FT, Wortsman et al. 2022) can keep much of what each knows when both descend from the same
weights. Tried on the generalist and its KBTP specialization, it traded real accuracy for KBTP's
faster than mixing KBTP into the fine-tuning did, and was not adopted (docs/EVAL.md). The two must have the
same config and the same tensors; the blend drops the calibration (a temperature folded into
either one's score logits is not the blend's), so calibrate it again (`ascent_train.calibrate`).
"""

from __future__ import annotations

import argparse
import json
import sys

import torch

from .export import CONFIG_KEY, load_weights, read_metadata, save_weights
from .model import Ascent


def blend(a: Ascent, b: Ascent, alpha: float) -> Ascent:
    """A new model with (1 - alpha) * a + alpha * b in every tensor; a and b are not changed."""
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha {alpha}: must be in [0, 1]")
    if a.config != b.config:
        raise ValueError(f"configs differ: {a.config} and {b.config}")
    sa, sb = a.state_dict(), b.state_dict()
    if sa.keys() != sb.keys():
        raise ValueError(f"tensors differ: {sorted(set(sa) ^ set(sb))}")
    out = Ascent(a.config)
    with torch.no_grad():
        out.load_state_dict({k: torch.lerp(sa[k].float(), sb[k].float(), alpha) for k in sa}, strict=True)
    return out.eval()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m ascent_train.blend", description=__doc__.split("\n")[0])
    ap.add_argument("--a", required=True, help="weights at alpha 0 (the model to keep most of)")
    ap.add_argument("--b", required=True, help="weights at alpha 1 (a further fine-tuning of --a)")
    ap.add_argument("--alpha", required=True, type=float, help="share of --b, in [0, 1]")
    ap.add_argument("--out", required=True, help="weights to write (uncalibrated)")
    ap.add_argument("--note", default="", help="free text stored as ascent.training.note")
    a = ap.parse_args(argv)
    try:
        model = blend(load_weights(a.a), load_weights(a.b), a.alpha)
    except ValueError as e:
        raise SystemExit(f"error: blending {a.a} and {a.b}: {e}")
    # A's provenance stays (it is most of the blend), its calibration goes.
    meta = {k: v for k, v in read_metadata(a.a).items()
            if not k.startswith("ascent.calibration.") and k != CONFIG_KEY}
    meta["ascent.blend"] = json.dumps({"a": a.a, "b": a.b, "alpha": a.alpha})
    if a.note:
        meta["ascent.training.note"] = a.note
    save_weights(model, a.out, meta)
    print(f"wrote {a.out}: {1 - a.alpha:g} x {a.a} + {a.alpha:g} x {a.b} (uncalibrated)", file=sys.stderr)


if __name__ == "__main__":
    main()
