"""The model against docs/MODEL.md: names, shapes, normalization and its inverse."""

import torch

from ascent_train import Ascent, Config
from ascent_train.model import heading_frame, to_local, to_scene


def layout(c: Config):
    """The tensor table of docs/MODEL.md (as `src/config/tensors.rs`)."""
    d, f, g = c.d_model, c.ffn_dim, c.head_hidden
    t = {}

    def lin(n, o, i):
        t[f"{n}.weight"], t[f"{n}.bias"] = (o, i), (o,)

    lin("encoder.input", d, 3)
    lin("encoder.time", d, 1)
    for l in range(c.n_layers):
        p = f"encoder.layers.{l}"
        t[f"{p}.norm1.weight"] = t[f"{p}.norm1.bias"] = (d,)
        lin(f"{p}.attn.in_proj", 3 * d, d)
        lin(f"{p}.attn.out_proj", d, d)
        t[f"{p}.norm2.weight"] = t[f"{p}.norm2.bias"] = (d,)
        lin(f"{p}.ffn.linear1", f, d)
        lin(f"{p}.ffn.linear2", d, f)
    t["encoder.norm.weight"] = t["encoder.norm.bias"] = (d,)
    lin("pose.linear1", d, 7)
    lin("pose.linear2", d, d)
    t["decoder.mode_queries"] = (c.modes, d)
    for h, out in (("speed", c.fut_len), ("yaw", 2 * c.fut_len), ("pitch", 2 * c.fut_len), ("score", 1)):
        lin(f"decoder.{h}.linear1", g, d)
        lin(f"decoder.{h}.linear2", g, g)
        lin(f"decoder.{h}.linear3", out, g)
    return t


def test_parameter_names_and_shapes_are_the_weights_file():
    c = Config()
    m = Ascent(c)
    got = {k: tuple(v.shape) for k, v in m.state_dict().items()}
    assert got == layout(c)
    # The table above sums to 695,101 (docs/MODEL.md's prose says 695,613, which is 512 too many).
    assert sum(v.numel() for v in m.parameters()) == 695_101


def climbing_turn(dtype):
    t = torch.arange(11, dtype=dtype)
    return torch.stack([1.0 + 0.05 * torch.cos(0.1 * t), -2.0 + 0.05 * torch.sin(0.1 * t), 0.9 + 0.002 * t],
                       dim=-1)[None]


def test_normalize_and_to_scene_round_trip():
    torch.manual_seed(0)
    h = climbing_turn(torch.float64).repeat(4, 1, 1) + torch.randn(4, 1, 3, dtype=torch.float64)
    f = heading_frame(h)
    local = to_local(h, f)
    torch.testing.assert_close(to_scene(h[:, -1], f, local), h, rtol=0, atol=1e-12)
    # The last step lies on +x: the previous sample is on −x with y = z = 0.
    torch.testing.assert_close(local[:, -2, 1:], torch.zeros(4, 2, dtype=torch.float64), rtol=0, atol=1e-12)
    assert (local[:, -2, 0] < 0).all()


def test_stationary_last_step_falls_back_to_the_earlier_pair():
    h = climbing_turn(torch.float64)
    stale = h.clone()
    stale[:, -1] = stale[:, -2]
    f, g = heading_frame(h[:, :-1]), heading_frame(stale)
    for a, b in ((f.cg, g.cg), (f.sg, g.sg), (f.ct, g.ct), (f.st, g.st)):
        torch.testing.assert_close(a, b)


def test_no_movement_is_the_identity_frame():
    f = heading_frame(torch.full((1, 11, 3), 0.7, dtype=torch.float64))
    assert (f.cg.item(), f.sg.item(), f.ct.item(), f.st.item()) == (1.0, 0.0, 1.0, 0.0)


def test_runs_in_float32_and_float64():
    torch.manual_seed(1)
    m = Ascent(Config())
    h = climbing_turn(torch.float32)
    out32 = m(h)
    out64 = m.to(torch.float64)(h.to(torch.float64))
    assert out32["positions"].dtype == torch.float32 and out64["positions"].dtype == torch.float64
    assert out64["positions"].shape == (1, 5, 12, 3)
    torch.testing.assert_close(out64["probabilities"].sum(-1), torch.ones(1, dtype=torch.float64))
    torch.testing.assert_close(out32["positions"].double(), out64["positions"], rtol=0, atol=1e-4)


def test_a_weights_file_is_written_whole_with_the_mode_a_user_expects(tmp_path):
    # safetensors alone creates 0600 files: a server or container user could not read the weights.
    import os
    import stat

    from ascent_train.export import load_weights, save_weights

    c = Config(d_model=16, n_layers=1, n_heads=2, ffn_dim=32, head_hidden=16, modes=3)
    out = tmp_path / "w.safetensors"
    old = os.umask(0o027)
    try:
        save_weights(Ascent(c), out)
        assert stat.S_IMODE(out.stat().st_mode) == 0o640  # a new file: 0666 under the umask
        os.chmod(out, 0o604)
        save_weights(Ascent(c), out)
        assert stat.S_IMODE(out.stat().st_mode) == 0o604  # a rewrite keeps the file's mode
    finally:
        os.umask(old)
    assert [p.name for p in tmp_path.iterdir()] == ["w.safetensors"]  # no .tmp left
    assert load_weights(out).config == c
