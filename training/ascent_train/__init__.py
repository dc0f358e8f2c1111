"""ascent_train: the PyTorch side of ASCENT (docs/MODEL.md): the model, TrajAir windows, the
winner-takes-all trainer, safetensors export and the golden parity fixtures for the Rust engine."""

from .config import Config, Scene
from .model import Ascent

__all__ = ["Config", "Scene", "Ascent"]
