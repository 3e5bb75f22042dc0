"""The detector's swappable roles and their contracts: what each part consumes, produces and declares.

:class:`~pvhdet.models.detector.MultiviewDetector` wires one part of each role and sizes each from
what the previous one declares, so a new part (another backbone, lifter, hull or fusion) only
has to subclass its role here and declare the same attributes. Shapes for B samples, V views,
network input H x W, a Z x Y x X voxel grid:

========== ============================================== ============================================
role       consumes -> produces                            declares
========== ============================================== ============================================
Encoder    images BV x 3 x H x W in [0, 1]                 ``out_channels`` C, ``stride`` s (the image
           -> features BV x C x H/s x W/s                  heads and their targets use it)
Lifter     features + cameras -> B x C x Z x Y x X         ``voxels`` (its VoxelGrid), ``nz``;
           (through a :class:`SamplingPlan` it builds)      ``plan(...)`` builds the shared geometry
Occupancy  silhouettes B x V x 1 x H x W + plan            ``out_channels`` (1, or 0: no volume),
           -> B x out_channels x Z x Y x X or None         ``needs_silhouettes``
Fusion     F B x C x Z x Y x X, O (or None)                ``needs_occupancy``; built with the feature
           -> B x out_channels x Z x Y x X                 and occupancy channels, ``out_channels``
Decoder    BEV B x in_channels x Y x X -> B x out x Y x X  ``in_channels``, ``out_channels``
========== ============================================== ============================================
"""

from __future__ import annotations

import torch
from torch import nn

from pvhdet.geometry import VoxelGrid
from pvhdet.models.plan import SamplingPlan


class Encoder(nn.Module):
    """Per-view image features. Subclasses set ``out_channels`` and ``stride``."""

    out_channels: int
    stride: int


class Lifter(nn.Module):
    """Image features -> voxel feature volume. Subclasses set ``voxels`` and implement
    ``plan(pix_T_world, depth_sign, image_size, feat_size, content) -> SamplingPlan`` and
    ``forward(feat, plan) -> B x C x Z x Y x X``."""

    voxels: VoxelGrid

    @property
    def nz(self) -> int:
        return self.voxels.nz

    def plan(
        self,
        pix_T_world: torch.Tensor,
        depth_sign: torch.Tensor,
        image_size: tuple[int, int],
        feat_size: tuple[int, int],
        content: torch.Tensor | None = None,
    ) -> SamplingPlan:
        raise NotImplementedError


class Occupancy(nn.Module):
    """Silhouettes -> occupancy volume on the lifter's plan, ``forward(silhouettes, plan)``."""

    #: channels of the volume it produces (0: it produces none)
    out_channels: int = 1
    #: whether batches must carry silhouettes
    needs_silhouettes: bool = True
    #: the threshold silhouettes are binarised at (None: not binarised); the data checks it
    #: against the threshold the silhouette source recorded
    mask_threshold: float | None = None


class Fusion(nn.Module):
    """Feature volume F and occupancy volume O -> the fused volume, ``forward(F, O)``.

    Built with the channels of both (``feature_channels``, ``occupancy_channels``), it declares
    ``out_channels``; ``needs_occupancy = False`` fusions ignore O (and the detector skips it)."""

    needs_occupancy: bool = True

    def __init__(self, feature_channels: int, occupancy_channels: int = 1) -> None:
        super().__init__()
        self.feature_channels, self.occupancy_channels = feature_channels, occupancy_channels
        self.out_channels = self.output_channels(feature_channels, occupancy_channels)

    @staticmethod
    def output_channels(feature_channels: int, occupancy_channels: int) -> int:
        """The channels ``forward`` produces (the same as the features unless overridden)."""
        return feature_channels

    def _require(self, occupancy: torch.Tensor | None, feat: torch.Tensor) -> torch.Tensor:
        """The occupancy volume in ``feat``'s dtype; a clear error when there is none."""
        if occupancy is None:
            raise ValueError(f"fusion '{type(self).__name__}' needs an occupancy volume; set occupancy=pvh or visual_hull")
        return occupancy.to(dtype=feat.dtype)


class Decoder(nn.Module):
    """BEV features B x in_channels x Y x X -> B x out_channels x Y x X. Subclasses set both."""

    in_channels: int
    out_channels: int
