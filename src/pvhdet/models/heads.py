"""CenterNet-style prediction heads for the BEV map and the per-view image features, and the
per-view person-mask head (:class:`SilhouetteHead`)."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

HEATMAP_BIAS = -2.19  # sigmoid(-2.19) ~ 0.1: the CenterNet prior for a sparse heatmap


NORMS = ("none", "instance")


class CenterNetHead(nn.Module):
    """conv3x3 (``hidden`` channels) -> [InstanceNorm] -> ReLU -> conv1x1;
    B x in_channels x H x W -> B x out_channels x H x W.

    ``norm``: ``none`` (CenterNet's head) or ``instance`` (TrackTacular's: the 3x3 conv without
    bias, then InstanceNorm). The final conv's bias starts at ``bias`` (use
    :data:`HEATMAP_BIAS` for heatmap logits).
    """

    def __init__(self, in_channels: int, out_channels: int, hidden: int, norm: str, bias: float = 0.0) -> None:
        super().__init__()
        if norm not in NORMS:
            raise ValueError(f"head norm must be one of {', '.join(NORMS)}, got {norm!r}")
        self.hidden = nn.Conv2d(in_channels, hidden, 3, padding=1, bias=norm == "none")
        self.norm = nn.InstanceNorm2d(hidden) if norm == "instance" else nn.Identity()
        self.relu = nn.ReLU(inplace=True)
        self.out = nn.Conv2d(hidden, out_channels, 1)
        nn.init.constant_(self.out.bias, bias)

    def forward(self, x: Tensor) -> Tensor:
        return self.out(self.relu(self.norm(self.hidden(x))))


class DetectionHeads(nn.Module):
    """BEV centre heatmap + sub-cell offset heads and, when ``image_channels`` is given, image heads
    for the box-centre and foot heatmaps. All heatmaps are logits (apply sigmoid to score). Every
    head has ``hidden`` channels and ``norm`` (see :class:`CenterNetHead`)."""

    def __init__(self, bev_channels: int, image_channels: int | None, hidden: int, norm: str) -> None:
        super().__init__()
        self.bev_center = CenterNetHead(bev_channels, 1, hidden, norm, bias=HEATMAP_BIAS)
        self.bev_offset = CenterNetHead(bev_channels, 2, hidden, norm, bias=0.0)
        self.has_image_heads = image_channels is not None
        if image_channels is not None:
            self.img_center = CenterNetHead(image_channels, 1, hidden, norm, bias=HEATMAP_BIAS)
            self.img_foot = CenterNetHead(image_channels, 1, hidden, norm, bias=HEATMAP_BIAS)

    def forward_bev(self, bev: Tensor) -> dict[str, Tensor]:
        """bev B x C x Y x X -> center B x 1 x Y x X (logits), offset B x 2 x Y x X."""
        return {"center": self.bev_center(bev), "offset": self.bev_offset(bev)}

    def forward_image(self, feat: Tensor) -> dict[str, Tensor]:
        """feat BV x C x h x w -> img_center, img_foot BV x 1 x h x w (logits)."""
        if not self.has_image_heads:
            raise ValueError("DetectionHeads was built with image_channels=None: it has no image heads")
        return {"img_center": self.img_center(feat), "img_foot": self.img_foot(feat)}


class SilhouetteHead(CenterNetHead):
    """Person-mask logits of each view from its image features: BV x C x h x w -> BV x 1 x
    (h * upsample) x (w * upsample) (output ``img_silhouette``). With ``upsample`` 1 it predicts one
    value per feature pixel, at the encoder's stride; with ``upsample`` k its last conv predicts
    k * k values per feature pixel, rearranged into a k times finer grid (sub-pixel convolution,
    :class:`torch.nn.PixelShuffle`), so a mask edge can fall inside a feature pixel. Trained
    against the stored masks averaged over each cell of its grid
    (:func:`pvhdet.data.targets.encode_silhouette_target` at the encoder's stride / k). Its bias
    starts at :data:`HEATMAP_BIAS` (people cover a small part of a view)."""

    def __init__(self, in_channels: int, hidden: int, norm: str, upsample: int = 1) -> None:
        if int(upsample) != upsample or upsample < 1:
            raise ValueError(f"silhouette head upsample must be a positive integer, got {upsample!r}")
        super().__init__(in_channels, upsample * upsample, hidden, norm, bias=HEATMAP_BIAS)
        self.upsample = int(upsample)
        self.shuffle = nn.PixelShuffle(self.upsample)

    def forward(self, x: Tensor) -> Tensor:
        return self.shuffle(super().forward(x))  # BV x k*k x h x w -> BV x 1 x kh x kw

    @staticmethod
    def probabilities(logits: Tensor, size: tuple[int, int]) -> Tensor:
        """Logits N x 1 x h x w -> person probabilities N x 1 x H x W at ``size`` (the input's, or
        any size of its aspect: bilinear upsampling of the logits, pixel centres aligned as the
        view transform's resize aligns them, then the sigmoid)."""
        return torch.sigmoid(F.interpolate(logits.float(), size=size, mode="bilinear", align_corners=False))
