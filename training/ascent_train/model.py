"""ASCENT in PyTorch, stage by stage as in docs/MODEL.md and `src/cpu/mod.rs::stages`.

Parameter names are exactly the safetensors names of docs/MODEL.md, so `state_dict()` is the
weights file. Every stage works in the dtype of the parameters (float32 for training, float64 for
the golden fixtures).
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from .config import Config

MIN_HORIZONTAL_KM = 1e-6  # below this the last step has no usable yaw (spec step 1)
MIN_PAIR_NORM = 1e-12  # a (sin, cos) pair shorter than this integrates as angle 0 (spec step 9)


def hypot(a: Tensor, b: Tensor) -> Tensor:
    """torch.hypot (overflow-safe), or sqrt(a² + b²) while exporting to ONNX, which has no hypot
    operator; for the km-sized values of this model the two agree to f32 rounding."""
    if torch.onnx.is_in_onnx_export():
        return torch.sqrt(a * a + b * b)
    return torch.hypot(a, b)


class Frame:
    """cos/sin of yaw γ and pitch θ per aircraft, each [B]."""

    def __init__(self, cg: Tensor, sg: Tensor, ct: Tensor, st: Tensor):
        self.cg, self.sg, self.ct, self.st = cg, sg, ct, st


def heading_frame(hist: Tensor) -> Frame:
    """Spec step 1: the orientation of the latest pair with ≥ 1e-6 km horizontal movement, trig-free;
    identity when the aircraft never moved horizontally. `hist` is [B, T, 3]."""
    d = hist[:, 1:] - hist[:, :-1]  # pair i (1-based in the spec) is d[:, i-1]
    h = hypot(d[..., 0], d[..., 1])
    ok = h >= MIN_HORIZONTAL_KM
    n_pairs = d.shape[1]
    # Index of the latest usable pair: the largest i with ok; argmax finds the first True.
    last = n_pairs - 1 - torch.argmax(ok.flip(1).to(torch.int8), dim=1)
    any_ok = ok.any(dim=1)
    # gather, not d[arange(B), last]: an ONNX trace would bake B into the arange.
    pair = d.gather(1, last[:, None, None].expand(-1, 1, 3)).squeeze(1)
    dx, dy, dz = pair[:, 0], pair[:, 1], pair[:, 2]
    hh = h.gather(1, last[:, None]).squeeze(1)
    # Scalars, not ones_like: an ONNX trace would bake the batch size into a ones_like.
    safe_h = torch.where(any_ok, hh, 1.0)
    n = hypot(safe_h, dz)
    return Frame(
        cg=torch.where(any_ok, dx / safe_h, 1.0),
        sg=torch.where(any_ok, dy / safe_h, 0.0),
        ct=torch.where(any_ok, safe_h / n, 1.0),
        st=torch.where(any_ok, dz / n, 0.0),
    )


def to_local(hist: Tensor, f: Frame) -> Tensor:
    """Spec step 2: translate to the current position, rotate by −γ about z, then −θ about y."""
    d = hist - hist[:, -1:, :]
    cg, sg, ct, st = (v[:, None] for v in (f.cg, f.sg, f.ct, f.st))
    ux = cg * d[..., 0] + sg * d[..., 1]
    uy = -sg * d[..., 0] + cg * d[..., 1]
    uz = d[..., 2]
    return torch.stack([ct * ux + st * uz, uy, -st * ux + ct * uz], dim=-1)


def to_scene(p: Tensor, f: Frame, q: Tensor) -> Tensor:
    """Spec step 10, the inverse of `to_local`: q is [B, ..., 3] local, p [B, 3]."""
    shape = (-1,) + (1,) * (q.dim() - 2)
    cg, sg, ct, st = (v.reshape(shape) for v in (f.cg, f.sg, f.ct, f.st))
    ux = ct * q[..., 0] - st * q[..., 2]
    uy = q[..., 1]
    uz = st * q[..., 0] + ct * q[..., 2]
    p = p.reshape(p.shape[:1] + (1,) * (q.dim() - 2) + (3,))
    return p + torch.stack([cg * ux - sg * uy, sg * ux + cg * uy, uz], dim=-1)


def unit_pair(pair: Tensor) -> tuple[Tensor, Tensor]:
    """(a, b) = (sin, cos) → (cos, sin) normalized; (1, 0) for a degenerate pair."""
    a, b = pair[..., 0], pair[..., 1]
    n = hypot(a, b)
    small = n < MIN_PAIR_NORM
    safe = torch.where(small, 1.0, n)  # keeps the gradient finite
    return torch.where(small, 1.0, b / safe), torch.where(small, 0.0, a / safe)


class Attention(nn.Module):
    """Multi-head self-attention with one stacked in-projection (rows q, k, v) and no mask."""

    def __init__(self, d: int, heads: int):
        super().__init__()
        self.heads = heads
        self.in_proj = nn.Linear(d, 3 * d)
        self.out_proj = nn.Linear(d, d)

    def forward(self, x: Tensor) -> Tensor:
        b, t, d = x.shape
        dh = d // self.heads
        q, k, v = self.in_proj(x).split(d, dim=-1)
        q, k, v = (z.reshape(b, t, self.heads, dh).transpose(1, 2) for z in (q, k, v))
        a = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(dh), dim=-1)
        o = (a @ v).transpose(1, 2).reshape(b, t, d)
        return self.out_proj(o)


class FeedForward(nn.Module):
    def __init__(self, d: int, f: int):
        super().__init__()
        self.linear1 = nn.Linear(d, f)
        self.linear2 = nn.Linear(f, d)

    def forward(self, x: Tensor) -> Tensor:
        return self.linear2(torch.relu(self.linear1(x)))


class EncoderBlock(nn.Module):
    """Spec step 4, pre-norm: X += MHA(LN1(X)); X += FFN(LN2(X))."""

    def __init__(self, c: Config):
        super().__init__()
        self.norm1 = nn.LayerNorm(c.d_model, eps=c.ln_eps)
        self.attn = Attention(c.d_model, c.n_heads)
        self.norm2 = nn.LayerNorm(c.d_model, eps=c.ln_eps)
        self.ffn = FeedForward(c.d_model, c.ffn_dim)

    def forward(self, x: Tensor) -> Tensor:
        x = x + self.attn(self.norm1(x))
        return x + self.ffn(self.norm2(x))


class Encoder(nn.Module):
    def __init__(self, c: Config):
        super().__init__()
        self.input = nn.Linear(3, c.d_model)
        self.time = nn.Linear(1, c.d_model)
        self.layers = nn.ModuleList(EncoderBlock(c) for _ in range(c.n_layers))
        self.norm = nn.LayerNorm(c.d_model, eps=c.ln_eps)

    def tokens(self, local: Tensor) -> Tensor:
        """Spec step 3: X_i = W_in·l_i + b_in + w_t·τ_i + b_t, τ_i = i / (T_h − 1)."""
        t = local.shape[1]
        tau = torch.arange(t, dtype=local.dtype, device=local.device)[:, None] / (t - 1)
        return self.input(local) + self.time(tau)

class Pose(nn.Module):
    """Spec step 6: P = W_p2·ReLU(W_p1·e + b_p1) + b_p2, e = (p, sγ, cγ, sθ, cθ)."""

    def __init__(self, c: Config):
        super().__init__()
        self.linear1 = nn.Linear(7, c.d_model)
        self.linear2 = nn.Linear(c.d_model, c.d_model)

    def forward(self, p: Tensor, f: Frame) -> Tensor:
        e = torch.stack([p[:, 0], p[:, 1], p[:, 2], f.sg, f.cg, f.st, f.ct], dim=-1)
        return self.linear2(torch.relu(self.linear1(e)))


class Head(nn.Module):
    """Linear(D→G), ReLU, Linear(G→G), ReLU, Linear(G→out)."""

    def __init__(self, d: int, g: int, out: int):
        super().__init__()
        self.linear1 = nn.Linear(d, g)
        self.linear2 = nn.Linear(g, g)
        self.linear3 = nn.Linear(g, out)

    def forward(self, x: Tensor) -> Tensor:
        return self.linear3(torch.relu(self.linear2(torch.relu(self.linear1(x)))))


class Decoder(nn.Module):
    def __init__(self, c: Config):
        super().__init__()
        # Standard normal, as `Weights::random` in Rust.
        self.mode_queries = nn.Parameter(torch.randn(c.modes, c.d_model))
        self.speed = Head(c.d_model, c.head_hidden, c.fut_len)
        self.yaw = Head(c.d_model, c.head_hidden, 2 * c.fut_len)
        self.pitch = Head(c.d_model, c.head_hidden, 2 * c.fut_len)
        self.score = Head(c.d_model, c.head_hidden, 1)

    def modes(self, a: Tensor) -> Tensor:
        """Spec step 7: E_m = A + Q_m, [B, K, D]."""
        return a[:, None, :] + self.mode_queries[None]

    def heads(self, e: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """Spec step 8: speed [B, K, T_f], yaw and pitch [B, K, 2·T_f], score [B, K]."""
        return self.speed(e), self.yaw(e), self.pitch(e), self.score(e)[..., 0]


def max_pool(x: Tensor) -> Tensor:
    """Spec step 5: per channel, the maximum over the tokens: [B, T, D] → [B, D]."""
    return x.amax(dim=1)


class Ascent(nn.Module):
    """The whole network. `forward(hist)` takes [B, T_h, 3] scene-frame km and returns positions
    [B, K, T_f, 3] (scene frame, km), score logits [B, K] and probabilities [B, K]."""

    def __init__(self, config: Config):
        super().__init__()
        self.config = config
        self.encoder = Encoder(config)
        self.pose = Pose(config)
        self.decoder = Decoder(config)

    def normalize(self, hist: Tensor) -> tuple[Tensor, Frame]:
        f = heading_frame(hist)
        return to_local(hist, f), f

    def integrate(self, speed: Tensor, yaw: Tensor, pitch: Tensor) -> Tensor:
        """Spec step 9: local trajectories [B, K, T_f, 3] from the head outputs."""
        c = self.config
        v = c.speed_scale_km_s * speed
        cy, sy = unit_pair(yaw.unflatten(-1, (c.fut_len, 2)))
        cp, sp = unit_pair(pitch.unflatten(-1, (c.fut_len, 2)))
        step = (v * c.fut_dt_s)[..., None] * torch.stack([cp * cy, cp * sy, sp], dim=-1)
        return step.cumsum(dim=-2)

    def stages(self, hist: Tensor) -> dict[str, Tensor]:
        """Every stage of the forward pass, named as the fields of `cpu::Stages` in Rust."""
        p = hist[:, -1, :]
        local, f = self.normalize(hist)
        x = tokens = self.encoder.tokens(local)
        blocks = []
        for block in self.encoder.layers:
            x = block(x)
            blocks.append(x)
        final_norm = self.encoder.norm(x)
        pooled = max_pool(final_norm)
        pose = self.pose(p, f)
        modes = self.decoder.modes(pooled + pose)
        speed, yaw, pitch, score = self.decoder.heads(modes)
        local_traj = self.integrate(speed, yaw, pitch)
        return {
            "frame": torch.stack([f.cg, f.sg, f.ct, f.st], dim=-1), "local": local, "tokens": tokens,
            "blocks": blocks, "final_norm": final_norm, "pooled": pooled, "pose": pose, "modes": modes,
            "speed": speed, "yaw": yaw, "pitch": pitch, "score": score, "local_traj": local_traj,
            "scene_traj": to_scene(p, f, local_traj), "probabilities": torch.softmax(score, dim=-1),
        }

    def forward(self, hist: Tensor) -> dict[str, Tensor]:
        s = self.stages(hist)
        return {"positions": s["scene_traj"], "scores": s["score"], "probabilities": s["probabilities"]}


def perturb_norms(model: Ascent, gen: torch.Generator | None = None) -> None:
    """LayerNorm weight 1 ± 0.1 and bias ± 0.1, as `Weights::random`: a kernel that ignores them
    then fails the parity tests."""
    with torch.no_grad():
        for name, p in model.named_parameters():
            base = name.rsplit(".", 1)[0]
            if base.endswith(("norm", "norm1", "norm2")):
                u = torch.rand(p.shape, generator=gen, dtype=p.dtype) * 0.2 - 0.1
                p.copy_(u + (1.0 if name.endswith(".weight") else 0.0))
