"""`ascent_train.blend`: the interpolation of two models' weights, and what its file keeps."""

import json
from pathlib import Path

import pytest
import torch

from ascent_train import Ascent, Config
from ascent_train.blend import blend, main
from ascent_train.export import load_weights, read_metadata, save_weights

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "kbtp-h11-k5.json"


def model(seed: int, **changes) -> Ascent:
    torch.manual_seed(seed)
    cfg = json.loads(CONFIG.read_text()) | changes
    return Ascent(Config.from_json(json.dumps(cfg))).eval()


def test_blend_is_each_end_and_the_line_between():
    a, b = model(1), model(2)
    sa, sb = a.state_dict(), b.state_dict()
    for alpha, want in ((0.0, lambda k: sa[k]), (1.0, lambda k: sb[k]),
                        (0.25, lambda k: 0.75 * sa[k] + 0.25 * sb[k])):
        got = blend(a, b, alpha).state_dict()
        for k in sa:
            torch.testing.assert_close(got[k], want(k), rtol=1e-6, atol=1e-7, msg=f"{k} at alpha {alpha}")
    assert any(not torch.equal(sa[k], sb[k]) for k in sa)  # the two ends differ
    torch.testing.assert_close(a.state_dict()["decoder.mode_queries"], sa["decoder.mode_queries"])


def test_blend_refuses_other_shapes_and_alphas_outside_0_1():
    with pytest.raises(ValueError, match="configs differ"):
        blend(model(1), model(2, modes=3), 0.5)
    with pytest.raises(ValueError, match="alpha"):
        blend(model(1), model(2), 1.5)


def test_cli_drops_the_calibration_and_records_the_blend(tmp_path):
    a, b = tmp_path / "a.safetensors", tmp_path / "b.safetensors"
    save_weights(model(1), a, {"ascent.calibration.temperature": "2.0", "ascent.training.note": "A"})
    save_weights(model(2), b, {"ascent.training.note": "B"})
    out = tmp_path / "c.safetensors"
    main(["--a", str(a), "--b", str(b), "--alpha", "0.3", "--out", str(out)])
    meta = read_metadata(out)
    assert not any(k.startswith("ascent.calibration.") for k in meta)
    assert json.loads(meta["ascent.blend"]) == {"a": str(a), "b": str(b), "alpha": 0.3}
    assert meta["ascent.training.note"] == "A"
    got = load_weights(out).state_dict()
    want = blend(load_weights(a), load_weights(b), 0.3).state_dict()
    for k in want:
        torch.testing.assert_close(got[k], want[k], rtol=0, atol=0)
    save_weights(model(3, modes=3), b)
    with pytest.raises(SystemExit, match="configs differ"):
        main(["--a", str(a), "--b", str(b), "--alpha", "0.3", "--out", str(tmp_path / "d.safetensors")])
