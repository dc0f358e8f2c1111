"""Weights files: safetensors with the tensors of docs/MODEL.md and the config under `ascent.config`."""

from __future__ import annotations

import os
from pathlib import Path

import torch
from safetensors import safe_open
from safetensors.torch import save_file

from .config import Config
from .model import Ascent

CONFIG_KEY = "ascent.config"


def save_weights(model: Ascent, path: str | Path, metadata: dict[str, str] | None = None,
                 dtype: torch.dtype = torch.float32) -> None:
    meta = {k: str(v) for k, v in (metadata or {}).items()}
    meta[CONFIG_KEY] = model.config.to_json()
    tensors = {k: v.detach().to(dtype).contiguous().cpu() for k, v in model.state_dict().items()}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    write_safetensors(tensors, path, meta)


def write_safetensors(tensors: dict[str, torch.Tensor], path: str | Path, metadata: dict[str, str]) -> None:
    """Write a safetensors file whole or not at all, readable as any file the user writes.

    safetensors creates its files owner-only (0600); a weights file is meant to be shared (a server
    user, a container, a web page's folder), so it gets the mode of the file it replaces, or of a
    new file under the process's umask.
    """
    path = Path(path)
    tmp = Path(str(path) + ".tmp")
    save_file(tensors, str(tmp), metadata=metadata)
    try:
        mode = path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)
    tmp.replace(path)  # no half-written weights file if interrupted


def read_metadata(path: str | Path) -> dict[str, str]:
    with safe_open(str(path), framework="pt") as f:
        return dict(f.metadata() or {})


def load_weights(path: str | Path, dtype: torch.dtype = torch.float32) -> Ascent:
    """A model from a weights file (any stored dtype, upcast like the Rust loader); unknown or
    missing tensors are an error, as in Rust."""
    with safe_open(str(path), framework="pt") as f:
        meta = f.metadata() or {}
        if CONFIG_KEY not in meta:
            raise ValueError(f"{path}: metadata key `{CONFIG_KEY}` is missing")
        config = Config.from_json(meta[CONFIG_KEY])
        state = {k: f.get_tensor(k).to(dtype) for k in f.keys()}
    model = Ascent(config).to(dtype)
    model.load_state_dict(state, strict=True)
    return model.eval()
