"""CenterNet losses: penalty-reduced focal loss on heatmaps, L1 on sub-cell offsets; binary
cross-entropy plus soft Dice on the silhouette head's person masks."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from pvhdet.records import Batch, DetectorOutputs

FOCAL_ALPHA = 2
FOCAL_BETA = 4
PROB_EPS = 1e-4  # probabilities are clamped to [eps, 1 - eps], as CenterNet does
DICE_SMOOTH = 1.0  # added to the Dice numerator and denominator: an empty view with an empty prediction costs 0


def focal_loss(logits: Tensor, target: Tensor) -> Tensor:
    """CenterNet's penalty-reduced pixel-wise focal loss (alpha=2, beta=4), any (equal) shapes.

    With p = sigmoid(logits) clamped to [1e-4, 1 - 1e-4]: at positives (target == 1)
    ``-(1 - p)^2 log p``, elsewhere ``-(1 - target)^4 p^2 log(1 - p)``; the sum is divided by
    max(1, number of positives). Computed in float32 from log-sigmoids for stability.
    """
    if logits.shape != target.shape:
        raise ValueError(f"focal_loss: logits {tuple(logits.shape)} and target {tuple(target.shape)} differ in shape")
    logits, target = logits.float(), target.float()
    log_min = math.log(PROB_EPS)
    log_p = F.logsigmoid(logits).clamp(log_min, math.log1p(-PROB_EPS))
    log_1mp = F.logsigmoid(-logits).clamp(log_min, math.log1p(-PROB_EPS))
    p = log_p.exp()
    pos = target == 1
    pos_loss = (1 - p).pow(FOCAL_ALPHA) * log_p
    neg_loss = (1 - target).pow(FOCAL_BETA) * p.pow(FOCAL_ALPHA) * log_1mp
    total = torch.where(pos, pos_loss, neg_loss).sum()
    return -total / pos.sum().clamp(min=1)


def silhouette_loss(logits: Tensor, target: Tensor) -> Tensor:
    """Person-mask loss of logits N x 1 x h x w against soft targets in [0, 1] of the same shape:
    the binary cross-entropy averaged over every pixel plus the soft Dice loss averaged over the
    N maps, ``1 - (2 sum(p t) + s) / (sum p + sum t + s)`` with ``p = sigmoid(logits)`` and
    ``s`` = :data:`DICE_SMOOTH`. Computed in float32."""
    if logits.shape != target.shape:
        raise ValueError(f"silhouette_loss: logits {tuple(logits.shape)} and target {tuple(target.shape)} differ in shape")
    logits, target = logits.float(), target.float()
    bce = F.binary_cross_entropy_with_logits(logits, target)
    p = torch.sigmoid(logits).flatten(1)  # N x hw
    t = target.flatten(1)
    dice = 1 - (2 * (p * t).sum(1) + DICE_SMOOTH) / (p.sum(1) + t.sum(1) + DICE_SMOOTH)  # N
    return bce + dice.mean()


OFFSET_AXES = ("mean", "sum")


def offset_l1(pred: Tensor, target: Tensor, index: Tensor, mask: Tensor, axes: str = "mean") -> Tensor:
    """Absolute error of the offsets read at the objects' cells, averaged over the masked entries.

    pred B x 2 x Y x X; target B x M x 2; index B x M (flat cell ``iy * X + ix``); mask B x M bool.
    ``axes``: the two components' errors are averaged (``mean``) or added (``sum``, TrackTacular's
    form: twice the mean). With no masked entry the loss is 0 (still attached to ``pred``'s
    graph). Indices of unmasked entries are ignored.
    """
    if axes not in OFFSET_AXES:
        raise ValueError(f"offset_l1: axes must be one of {', '.join(OFFSET_AXES)}, got {axes!r}")
    b, two, y, x = pred.shape
    if two != 2 or target.shape[:1] != (b,) or target.shape[2:] != (2,):
        raise ValueError(f"offset_l1: pred must be B x 2 x Y x X and target B x M x 2, got {tuple(pred.shape)} and {tuple(target.shape)}")
    if index.shape != target.shape[:2] or mask.shape != target.shape[:2]:
        raise ValueError(f"offset_l1: index {tuple(index.shape)} and mask {tuple(mask.shape)} must be B x M = {tuple(target.shape[:2])}")
    mask = mask.bool()
    index = index.long().masked_fill(~mask, 0)
    if bool(((index < 0) | (index >= y * x)).any()):
        raise ValueError(f"offset_l1: a masked index lies outside the {y} x {x} map")
    gathered = pred.flatten(2).gather(2, index[:, None, :].expand(b, 2, -1))  # B x 2 x M
    err = (gathered.transpose(1, 2).float() - target.float()).abs()  # B x M x 2
    err = err * mask[..., None]
    return err.sum() / ((2 if axes == "mean" else 1) * mask.sum()).clamp(min=1)


class DetectionLoss(nn.Module):
    """Weighted sum of the BEV centre focal loss, the offset L1 and, when present, the image
    centre and foot focal losses and the silhouette loss (:func:`silhouette_loss`, not divided
    by V: it is a mean over the views already).

    ``outputs`` (:class:`~pvhdet.records.DetectorOutputs`) and the targets of ``batch``
    (:class:`~pvhdet.records.Batch`): the term of output ``<name>`` compares it with
    ``target_<name>`` (the offset with ``target_offset`` at ``target_index`` where
    ``target_mask``). An image term is computed only when both its output and its target are
    present. Returns the terms under their output names plus ``loss``.

    ``learned_uncertainty``: the BEV terms are weighted ``w exp(-s) L + s`` with one learnable
    ``s`` per term (starting at 0), TrackTacular's form (``world_track.py``: centre and offset x10,
    ``1 / exp(weight)`` plus the weight), instead of ``w L``. ``image_per_view``: each image term
    is divided by the number of views V (TrackTacular's ``center_img_loss / S``), so adding
    cameras does not outweigh the BEV terms. ``offset_axes``: see :func:`offset_l1`.
    """

    IMAGE_TERMS = ("img_center", "img_foot")
    BEV_TERMS = ("center", "offset")

    def __init__(
        self,
        w_center: float = 1.0,
        w_offset: float = 1.0,
        w_img_center: float = 1.0,
        w_img_foot: float = 1.0,
        w_img_silhouette: float = 1.0,
        learned_uncertainty: bool = False,
        image_per_view: bool = False,
        offset_axes: str = "mean",
    ) -> None:
        super().__init__()
        self.offset_axes = offset_axes
        self.weights = {
            "center": w_center,
            "offset": w_offset,
            "img_center": w_img_center,
            "img_foot": w_img_foot,
            "img_silhouette": w_img_silhouette,
        }
        self.image_per_view = image_per_view
        self.log_variance = nn.ParameterDict({name: nn.Parameter(torch.zeros(())) for name in self.BEV_TERMS} if learned_uncertainty else {})

    def forward(self, outputs: DetectorOutputs, batch: Batch) -> dict[str, Tensor]:
        terms = {
            "center": focal_loss(outputs["center"], batch["target_center"]),
            "offset": offset_l1(outputs["offset"], batch["target_offset"], batch["target_index"], batch["target_mask"], self.offset_axes),
        }
        views = batch["images"].shape[1] if self.image_per_view else 1
        for name in self.IMAGE_TERMS:
            if name in outputs and f"target_{name}" in batch:
                terms[name] = focal_loss(outputs[name], batch[f"target_{name}"].flatten(0, 1)) / views  # BV x 1 x h x w
        if "img_silhouette" in outputs and "target_img_silhouette" in batch:
            terms["img_silhouette"] = silhouette_loss(outputs["img_silhouette"], batch["target_img_silhouette"].flatten(0, 1))
        total = outputs["center"].new_zeros((), dtype=torch.float32)
        for name, value in terms.items():
            if name in self.log_variance:
                s = self.log_variance[name]
                total = total + self.weights[name] * torch.exp(-s) * value + s
            else:
                total = total + self.weights[name] * value
        terms["loss"] = total
        return terms
