"""The benchmark peers' model: the trainer's PyTorch implementation of docs/MODEL.md
(`ascent_train.model.Ascent`, the project's one PyTorch model), loaded from a weights file and
wrapped so that it returns the (positions, probabilities) tuple that ONNX export and timing want."""

import dataclasses

import torch
from torch import nn

from ascent_train.export import load_weights


class Inference(nn.Module):
    """`forward(hist [B, T_h, 3]) -> (positions [B, K, T_f, 3], probabilities [B, K])`."""

    def __init__(self, model):
        super().__init__()
        self.model = model
        # The config as a dict, for flops_per_aircraft and the peers' reports.
        self.c = dataclasses.asdict(model.config)

    def forward(self, hist):
        out = self.model(hist)
        return out["positions"], out["probabilities"]


def load(path):
    """The weights file `path` (any dtype, upcast to f32) as an inference-only peer."""
    return Inference(load_weights(path, torch.float32)).eval()
