"""Several trained detectors of one rig as one: their outputs averaged (``pvhdet test|predict|track
ensemble=[<ckpt>, ...]``; README "Pixels it has never seen", where pairs of the same recipe beat
either member on the held-out synthetic scene beyond the interval).

The rule (fixed on a synthetic held-out scene, never on the realistic frames): every logit map
(``center``, the image heads' ``img_center``/``img_foot``, ``img_silhouette``) becomes the logit of
the members' mean probability; ``offset`` and ``occupancy`` are the members' means. So one
ensemble decodes, scores and writes exactly as one model does.
"""

from __future__ import annotations

import torch
from torch import nn

from pvhdet.models.detector import MultiviewDetector
from pvhdet.records import Batch, DetectorOutputs

LOGIT_KEYS = ("center", "img_center", "img_foot", "img_silhouette")  # DetectorOutputs that are logits


def mean_outputs(outputs: list[DetectorOutputs]) -> DetectorOutputs:
    """One model's outputs from several models' outputs of the same batch (same keys and shapes):
    logit maps through the mean of their probabilities (``logit(mean(sigmoid))``, eps 1e-6), the
    other maps averaged. Every output in fp32."""
    keys = outputs[0].keys()
    if any(o.keys() != keys for o in outputs):
        raise ValueError(f"the members' outputs differ in their keys: {[sorted(o) for o in outputs]}")
    mean = {}
    for key in keys:
        stacked = torch.stack([o[key].float() for o in outputs])  # members x ...
        mean[key] = torch.logit(torch.sigmoid(stacked).mean(0), eps=1e-6) if key in LOGIT_KEYS else stacked.mean(0)
    return mean  # type: ignore[return-value]


def _of_first(name: str) -> property:
    """A read-only property that is the first member's ``name`` (members agree on it, or it is
    the same setting applied to all of them)."""
    return property(lambda self: getattr(self.members[0], name), doc=f"The members' ``{name}``.")


class DetectorEnsemble(nn.Module):
    """``forward(batch, image_heads) -> DetectorOutputs`` of the members' averaged outputs
    (:func:`mean_outputs`), with the properties the DataModule and the commands read of a
    :class:`MultiviewDetector` (whether it needs silhouettes and at which threshold, its strides,
    its silhouette head). Members must agree on all of them (ValueError otherwise), since one
    batch is served to all; that they share the BEV grid and input size is the caller's check
    (the checkpoint holds those)."""

    AGREE = ("needs_silhouettes", "mask_threshold", "has_silhouette_head", "image_stride", "silhouette_stride")

    def __init__(self, members: list[MultiviewDetector]) -> None:
        super().__init__()
        if len(members) < 2:
            raise ValueError(f"an ensemble needs at least two members, got {len(members)}")
        for name in self.AGREE:
            values = [getattr(m, name) for m in members]
            if len(set(values)) > 1:
                raise ValueError(f"the ensemble's members differ in {name}: {values}")
        self.members = nn.ModuleList(members)

    def forward(self, batch: Batch, image_heads: bool = True) -> DetectorOutputs:
        return mean_outputs([m(batch, image_heads=image_heads) for m in self.members])

    def segment(self, images: torch.Tensor, size: tuple[int, int] | None = None) -> torch.Tensor:
        """The members' mean person probabilities (:meth:`MultiviewDetector.segment`)."""
        return torch.stack([m.segment(images, size) for m in self.members]).mean(0)

    def use_frame_statistics(self, enabled: bool = True) -> None:
        for m in self.members:
            m.use_frame_statistics(enabled)

    frame_statistics = _of_first("frame_statistics")
    needs_silhouettes = _of_first("needs_silhouettes")
    mask_threshold = _of_first("mask_threshold")
    has_silhouette_head = _of_first("has_silhouette_head")
    image_stride = _of_first("image_stride")
    silhouette_stride = _of_first("silhouette_stride")
