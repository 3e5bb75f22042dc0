"""Fusion of the feature volume F (B x C x Z x Y x X) with the occupancy volume O (B x 1 x Z x Y x X).

The five rows of the paper's fusion table: ``none`` (F), ``concat`` ([F, O]), ``mult`` (F*O),
``mult_add`` (F + F*O) and ``mult_concat`` ([F, F*O], the paper's best). Each declares
``out_channels(c)`` so the Z compressor after it sizes itself.
"""

from __future__ import annotations

import torch
from torch import nn


class Fusion(nn.Module):
    """``forward(F, O) -> B x out_channels(C) x Z x Y x X``; O may be None only for ``none``."""

    needs_occupancy = True

    def out_channels(self, c: int) -> int:
        return c

    def _require(self, occupancy: torch.Tensor | None, feat: torch.Tensor) -> torch.Tensor:
        """The occupancy volume in ``feat``'s dtype; a clear error when there is none."""
        if occupancy is None:
            raise ValueError(f"fusion '{type(self).__name__}' needs an occupancy volume; set occupancy=pvh or visual_hull")
        return occupancy.to(dtype=feat.dtype)


class NoFusion(Fusion):
    needs_occupancy = False

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat


class ConcatFusion(Fusion):
    def out_channels(self, c: int) -> int:
        return c + 1

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return torch.cat([feat, self._require(occupancy, feat)], dim=1)


class MultFusion(Fusion):
    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat * self._require(occupancy, feat)


class MultAddFusion(Fusion):
    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return feat + feat * self._require(occupancy, feat)


class MultConcatFusion(Fusion):
    def out_channels(self, c: int) -> int:
        return 2 * c

    def forward(self, feat: torch.Tensor, occupancy: torch.Tensor | None) -> torch.Tensor:
        return torch.cat([feat, feat * self._require(occupancy, feat)], dim=1)
