"""Fusion of the feature volume F (B x C x Z x Y x X) with the occupancy volume O (B x 1 x Z x Y x X).

The five rows of the paper's fusion table: ``none`` (F), ``concat`` ([F, O]), ``mult`` (F*O),
``mult_add`` (F + F*O) and ``mult_concat`` ([F, F*O], the paper's best). Each is built with the
channels of F and O and declares ``out_channels`` (:class:`~pvhdet.models.parts.Fusion`), so the
Z compressor after it sizes itself.
"""

from __future__ import annotations

import torch

from pvhdet.models.parts import Fusion


class NoFusion(Fusion):
    """The baseline: F alone (no occupancy volume is built)."""

    needs_occupancy = False

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat


class ConcatFusion(Fusion):
    """[F, O]: the occupancy volume as extra channels."""

    @staticmethod
    def output_channels(feature_channels: int, occupancy_channels: int) -> int:
        return feature_channels + occupancy_channels

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return torch.cat([feat, self._require(occupancy, feat)], dim=1)


class _Weighting(Fusion):
    """A fusion that weights every feature channel by the (single-channel) occupancy volume."""

    def __init__(self, feature_channels: int, occupancy_channels: int = 1) -> None:
        if occupancy_channels != 1:
            raise ValueError(
                f"fusion '{type(self).__name__}' weights the features by a 1-channel occupancy volume, got {occupancy_channels} channels"
            )
        super().__init__(feature_channels, occupancy_channels)


class MultFusion(_Weighting):
    """F * O: only the occupied voxels' features remain."""

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat * self._require(occupancy, feat)


class MultAddFusion(_Weighting):
    """F + F * O: the occupied voxels' features boosted."""

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat + feat * self._require(occupancy, feat)


class MultConcatFusion(_Weighting):
    """[F, F * O], the paper's: the weighted features beside the original ones."""

    @staticmethod
    def output_channels(feature_channels: int, occupancy_channels: int) -> int:
        return 2 * feature_channels

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return torch.cat([feat, feat * self._require(occupancy, feat)], dim=1)
