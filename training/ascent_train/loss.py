"""The training loss of docs/MODEL.md and the paper's metrics."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor


def winners(positions: Tensor, target: Tensor) -> Tensor:
    """m* = argmin_m Σ_j ‖F_mj − Y_j‖₂; positions [B, K, T, 3], target [B, T, 3] → [B]."""
    return (positions - target[:, None]).norm(dim=-1).sum(dim=-1).argmin(dim=-1)


#: smooth-L1's β of docs/MODEL.md unless `--beta` says otherwise, km.
DEFAULT_BETA_KM = 1.0


def wta_loss(positions: Tensor, scores: Tensor, target: Tensor,
             beta: float = DEFAULT_BETA_KM) -> tuple[Tensor, dict[str, float]]:
    """Winner-takes-all: smooth-L1 (β km) on the winning mode only, plus cross-entropy of the
    score logits towards the winner, both averaged over the batch."""
    m = winners(positions.detach(), target)
    best = positions[torch.arange(len(m)), m]
    reg = F.smooth_l1_loss(best, target, beta=beta)
    cls = F.cross_entropy(scores, m)
    return reg + cls, {"reg": reg.item(), "cls": cls.item()}


def min_ade_fde(positions: Tensor, target: Tensor) -> tuple[Tensor, Tensor]:
    """Per aircraft, the best of K independently for ADE (mean 3D distance over the steps) and FDE
    (distance at the last step), km; returns two [B] tensors."""
    d = (positions - target[:, None]).norm(dim=-1)  # [B, K, T]
    return d.mean(dim=-1).amin(dim=-1), d[..., -1].amin(dim=-1)
