"""The model's post-processing: BEV head outputs (centre logits + sub-cell offsets) to world ground positions.

Inverse of :func:`pvhdet.data.targets.encode_bev_targets`: a detection at cell (iy, ix) with
offset (dx, dy) lies at ``bev.world_from_cell((ix + dx, iy + dy))``.
"""

from __future__ import annotations

import inspect

import torch
import torch.nn.functional as F
from torch import Tensor

from pvhdet.geometry import WorldGrid


def peak_scores(center_logits: Tensor, nms_kernel: int = 3) -> Tensor:
    """B x 1 x Y x X logits -> B x Y x X scores in [0, 1], zero except at local maxima.

    Scores are ``sigmoid(logits)`` with NaN logits treated as -inf (score 0, never a detection);
    a cell survives when it equals the max of its ``nms_kernel`` x ``nms_kernel`` neighbourhood
    (ties on a plateau all survive, as in CenterNet).
    """
    if nms_kernel < 1 or nms_kernel % 2 == 0:
        raise ValueError(f"nms_kernel must be a positive odd integer, got {nms_kernel}")
    logits = torch.nan_to_num(center_logits.float(), nan=float("-inf"))
    scores = torch.sigmoid(logits)[:, 0]  # B x Y x X
    pooled = F.max_pool2d(scores, nms_kernel, stride=1, padding=nms_kernel // 2)
    return torch.where(pooled == scores, scores, torch.zeros_like(scores))


def decode_bev(
    center_logits: Tensor,
    offset: Tensor,
    bev: WorldGrid,
    k: int = 100,
    threshold: float = 0.4,
    nms_kernel: int = 3,
) -> list[dict[str, Tensor]]:
    """Detections per sample from B x 1 x Y x X centre logits and B x 2 x Y x X (dx, dy) offsets.

    Steps: sigmoid, ``nms_kernel`` max-pool NMS (:func:`peak_scores`), the top ``k`` peaks, keep
    scores strictly above ``threshold``, add the offsets. Returns, per sample, ``{"xy": N x 2
    float64 world metres, "score": N float32}`` on the CPU, sorted by decreasing score.
    NaN logits never produce a detection; a NaN offset at a detection puts it at its cell centre
    (offset 0.5) so that a diverged model still yields finite positions.
    """
    if center_logits.ndim != 4 or center_logits.shape[1] != 1:
        raise ValueError(f"center_logits must be B x 1 x Y x X, got {tuple(center_logits.shape)}")
    batch, _, ny, nx = center_logits.shape
    if tuple(offset.shape) != (batch, 2, ny, nx):
        raise ValueError(f"offset must be B x 2 x Y x X = {(batch, 2, ny, nx)}, got {tuple(offset.shape)}")
    if (ny, nx) != bev.shape:
        raise ValueError(f"head outputs are {ny} x {nx} but the BEV grid is {bev.shape[0]} x {bev.shape[1]}")
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k}")

    scores = peak_scores(center_logits, nms_kernel).flatten(1)  # B x YX
    top_score, top_index = scores.topk(min(k, ny * nx), dim=1)  # B x K
    offset = torch.nan_to_num(offset.detach().double(), nan=0.5).flatten(2)  # B x 2 x YX
    detections = []
    for b in range(batch):
        keep = top_score[b] > threshold
        index = top_index[b][keep]  # N
        cell = torch.stack([index % nx, index // nx], dim=-1).double() + offset[b][:, index].T  # N x 2
        xy = torch.from_numpy(bev.world_from_cell(cell.cpu().numpy()))  # N x 2
        detections.append({"xy": xy, "score": top_score[b][keep].detach().cpu()})
    return detections


DECODE_DEFAULTS = {  # decode_bev's options (k, threshold, nms_kernel) and their default values
    name: p.default for name, p in inspect.signature(decode_bev).parameters.items() if p.default is not inspect.Parameter.empty
}
