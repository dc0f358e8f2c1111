"""ASCENT's forward pass (docs/MODEL.md) in PyTorch, batched, float32, inference only.

Module names mirror the safetensors tensor names, so a weights file loads with load_state_dict.
Written for benchmarking and for checking our WGSL engine, not for training (the trainer lives on
branch `train`); the math follows the spec step by step."""

import json
import math

import torch
from torch import nn
from safetensors import safe_open
from safetensors.torch import load_file

CONFIG_KEY = "ascent.config"
MIN_HORIZONTAL_KM = 1e-6
MIN_PAIR_NORM = 1e-12


class Attention(nn.Module):
    def __init__(self, d, n_heads):
        super().__init__()
        self.n_heads = n_heads
        self.in_proj = nn.Linear(d, 3 * d)
        self.out_proj = nn.Linear(d, d)

    def forward(self, x):
        b, t, d = x.shape
        h, dh = self.n_heads, d // self.n_heads
        q, k, v = self.in_proj(x).chunk(3, dim=-1)
        q, k, v = (z.reshape(b, t, h, dh).transpose(1, 2) for z in (q, k, v))
        a = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(dh), dim=-1)
        o = (a @ v).transpose(1, 2).reshape(b, t, d)
        return self.out_proj(o)


class TwoLayer(nn.Module):
    """Linear, ReLU, Linear: the encoder's feed-forward and the pose embedding."""

    def __init__(self, inp, hidden, out):
        super().__init__()
        self.linear1 = nn.Linear(inp, hidden)
        self.linear2 = nn.Linear(hidden, out)

    def forward(self, x):
        return self.linear2(torch.relu(self.linear1(x)))


class Block(nn.Module):
    def __init__(self, c):
        super().__init__()
        d = c["d_model"]
        self.norm1 = nn.LayerNorm(d, eps=c["ln_eps"])
        self.attn = Attention(d, c["n_heads"])
        self.norm2 = nn.LayerNorm(d, eps=c["ln_eps"])
        self.ffn = TwoLayer(d, c["ffn_dim"], d)

    def forward(self, x):
        x = x + self.attn(self.norm1(x))
        return x + self.ffn(self.norm2(x))


class Encoder(nn.Module):
    def __init__(self, c):
        super().__init__()
        d = c["d_model"]
        self.input = nn.Linear(3, d)
        self.time = nn.Linear(1, d)
        self.layers = nn.ModuleList(Block(c) for _ in range(c["n_layers"]))
        self.norm = nn.LayerNorm(d, eps=c["ln_eps"])


class Mlp(nn.Module):
    def __init__(self, d, g, out):
        super().__init__()
        self.linear1 = nn.Linear(d, g)
        self.linear2 = nn.Linear(g, g)
        self.linear3 = nn.Linear(g, out)

    def forward(self, x):
        return self.linear3(torch.relu(self.linear2(torch.relu(self.linear1(x)))))


class Decoder(nn.Module):
    def __init__(self, c):
        super().__init__()
        d, g, tf = c["d_model"], c["head_hidden"], c["fut_len"]
        self.mode_queries = nn.Parameter(torch.zeros(c["modes"], d))
        self.speed = Mlp(d, g, tf)
        self.yaw = Mlp(d, g, 2 * tf)
        self.pitch = Mlp(d, g, 2 * tf)
        self.score = Mlp(d, g, 1)


def unit_pair(ab):
    """(cos, sin) from interleaved (sin, cos) pairs up to scale; (1, 0) for a null pair."""
    a, b = ab[..., 0::2], ab[..., 1::2]
    n = torch.sqrt(a * a + b * b)
    ok = n >= MIN_PAIR_NORM
    safe = torch.where(ok, n, torch.ones_like(n))
    return torch.where(ok, b / safe, torch.ones_like(n)), torch.where(ok, a / safe, torch.zeros_like(n))


class Ascent(nn.Module):
    """history (B × T_h × 3, km) → positions (B × K × T_f × 3, km), probabilities (B × K)."""

    def __init__(self, c):
        super().__init__()
        self.c = c
        self.encoder = Encoder(c)
        self.pose = TwoLayer(7, c["d_model"], c["d_model"])
        self.decoder = Decoder(c)

    def frame(self, hist):
        """Steps 1: cγ, sγ, cθ, sθ from the latest pair with a horizontal movement."""
        dv = hist[:, 1:] - hist[:, :-1]
        h = torch.sqrt(dv[..., 0] ** 2 + dv[..., 1] ** 2)
        valid = h >= MIN_HORIZONTAL_KM
        steps = torch.arange(1, hist.shape[1], device=hist.device).expand_as(h)
        latest = torch.where(valid, steps, torch.zeros_like(steps)).amax(dim=1)
        any_valid = latest > 0
        pick = (latest - 1).clamp(min=0)
        d = torch.gather(dv, 1, pick[:, None, None].expand(-1, 1, 3))[:, 0]
        hh = torch.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
        n = torch.sqrt(hh * hh + d[:, 2] ** 2)
        hs = torch.where(any_valid, hh, torch.ones_like(hh))
        ns = torch.where(any_valid, n, torch.ones_like(n))
        one, zero = torch.ones_like(hh), torch.zeros_like(hh)
        cg = torch.where(any_valid, d[:, 0] / hs, one)
        sg = torch.where(any_valid, d[:, 1] / hs, zero)
        ct = torch.where(any_valid, hh / ns, one)
        st = torch.where(any_valid, d[:, 2] / ns, zero)
        return cg, sg, ct, st

    def forward(self, hist):
        c = self.c
        t = hist.shape[1]
        cg, sg, ct, st = self.frame(hist)
        p = hist[:, -1]
        d = hist - p[:, None]
        g, s, co, si = (v[:, None] for v in (cg, sg, ct, st))
        ux = g * d[..., 0] + s * d[..., 1]
        uy = -s * d[..., 0] + g * d[..., 1]
        uz = d[..., 2]
        local = torch.stack([co * ux + si * uz, uy, -si * ux + co * uz], dim=-1)
        tau = (torch.arange(t, device=hist.device, dtype=hist.dtype) / (t - 1))[:, None]
        x = self.encoder.input(local) + self.encoder.time(tau)
        for block in self.encoder.layers:
            x = block(x)
        m = self.encoder.norm(x).amax(dim=1)
        e = torch.stack([p[:, 0], p[:, 1], p[:, 2], sg, cg, st, ct], dim=-1)
        a = m + self.pose(e)
        em = a[:, None] + self.decoder.mode_queries[None]
        dec = self.decoder
        speed, yaw, pitch = dec.speed(em), dec.yaw(em), dec.pitch(em)
        score = dec.score(em)[..., 0]
        cy, sy = unit_pair(yaw)
        cp, sp = unit_pair(pitch)
        step = (c["speed_scale_km_s"] * c["fut_dt_s"]) * speed
        q = torch.cumsum(torch.stack([step * cp * cy, step * cp * sy, step * sp], dim=-1), dim=2)
        g4, s4, co4, si4 = (v[:, None, None] for v in (cg, sg, ct, st))
        vx = co4 * q[..., 0] - si4 * q[..., 2]
        vy = q[..., 1]
        vz = si4 * q[..., 0] + co4 * q[..., 2]
        pos = p[:, None, None] + torch.stack([g4 * vx - s4 * vy, s4 * vx + g4 * vy, vz], dim=-1)
        return pos, torch.softmax(score, dim=-1)


def load(path):
    """The model of a weights file, in eval mode (config from its `ascent.config` metadata)."""
    with safe_open(path, framework="pt") as f:
        config = json.loads(f.metadata()[CONFIG_KEY])
    model = Ascent(config)
    model.load_state_dict({k: v.float() for k, v in load_file(path).items()}, strict=True)
    return model.eval()
