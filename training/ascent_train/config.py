"""The model config of docs/MODEL.md. Field names and JSON layout match `src/config/mod.rs` exactly,
because the Rust loader rejects unknown fields."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Scene:
    name: str = "KBTP"
    origin_lat_deg: float = 40.774548
    origin_lon_deg: float = -79.959237
    x_bearing_deg: float = 71.9001115


@dataclass
class Config:
    d_model: int = 128
    n_layers: int = 2
    n_heads: int = 8
    ffn_dim: int = 256
    head_hidden: int = 256
    hist_len: int = 11
    hist_dt_s: float = 1.0
    fut_len: int = 12
    fut_dt_s: float = 10.0
    modes: int = 5
    speed_scale_km_s: float = 0.1
    ln_eps: float = 1e-5
    scene: Scene = field(default_factory=Scene)

    def __post_init__(self):
        if isinstance(self.scene, dict):
            self.scene = Scene(**self.scene)
        if self.d_model % self.n_heads:
            raise ValueError(f"d_model ({self.d_model}) must be a multiple of n_heads ({self.n_heads})")
        if self.hist_len < 2:
            raise ValueError(f"hist_len must be at least 2, got {self.hist_len}")

    @property
    def head_dim(self) -> int:
        return self.d_model // self.n_heads

    def hist_step_frames(self) -> int:
        return frames(self.hist_dt_s, "hist_dt_s")

    def fut_step_frames(self) -> int:
        return frames(self.fut_dt_s, "fut_dt_s")

    def to_json(self) -> str:
        # Floats stay floats (serde would accept 1 for 1.0 too, but keep the file explicit).
        d = dataclasses.asdict(self)
        for k in ("hist_dt_s", "fut_dt_s", "speed_scale_km_s", "ln_eps"):
            d[k] = float(d[k])
        return json.dumps(d)

    @classmethod
    def from_json(cls, text: str) -> "Config":
        d = json.loads(text)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"unknown config field(s): {sorted(unknown)}")
        return cls(**d)

    @classmethod
    def load(cls, path: str | Path) -> "Config":
        return cls.from_json(Path(path).read_text())


def frames(seconds: float, name: str) -> int:
    """TrajAir has one frame per second, so a spacing must be a whole number of frames."""
    n = round(seconds)
    if abs(seconds - n) > 1e-9 or n < 1:
        raise ValueError(f"{name} = {seconds} is not a whole number of 1 s frames")
    return n
