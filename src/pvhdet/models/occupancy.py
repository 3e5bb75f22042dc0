"""Occupancy volumes from silhouettes (the paper's §3.3): none, visual hull (VH), probabilistic VH.

Silhouettes B x V x 1 x H x W in [0, 1] (a soft source such as Mask R-CNN stores probabilities)
are first binarised, ``> mask_threshold`` (0.5, Mask R-CNN's standard rule), then blurred
(Gaussian, kornia) against aliasing and area-downsampled to the feature size, then sampled with the
lifter's :class:`~pvhdet.models.lifter.SamplingPlan`, so a voxel's per-view silhouette value
``F_i^o`` comes from exactly the pixel its features come from. With ``N_v`` the number of valid
views of a voxel:

    VH  = 1 if #{i valid : F_i^o > 0} == N_v and N_v >= min_views (1: the paper), else 0
    PVH = prod_{i valid} F_i^o  where VH == 1, else 0

Binarising first is what makes VH the intersection of the silhouette cones (up to the
anti-aliasing blur): without it, any faint probability (a 0.01 halo around a person) would count
as "inside" and the hull would approach the box frustum.

Both are B x 1 x Z x Y x X and carry no gradient (no learnable parameters).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from kornia.filters import gaussian_blur2d

from pvhdet.models.parts import Occupancy
from pvhdet.models.plan import SamplingPlan


def prepare_silhouettes(silhouettes: torch.Tensor, feat_size: tuple[int, int], blur_sigma: float, mask_threshold: float) -> torch.Tensor:
    """B x V x 1 x H x W -> (B*V*h*w) x 1 float32 lookup table: binarised (> mask_threshold),
    blurred, area-downsampled to feat_size. Always float32, autocast or not: the blur is a
    one-channel convolution, which oneDNN runs about 9x slower in bf16 than in fp32 on an
    AVX512_BF16 CPU (299 against 32 ms at 7 x 720 x 1280, one thread), for no gain in memory."""
    B, V, _, H, W = silhouettes.shape
    with torch.autocast(silhouettes.device.type, enabled=False):
        x = (silhouettes.reshape(B * V, 1, H, W) > mask_threshold).float()
        if blur_sigma > 0:
            k = 2 * int(round(3 * blur_sigma)) + 1
            x = gaussian_blur2d(x, (k, k), (blur_sigma, blur_sigma), border_type="replicate")
        x = F.interpolate(x, size=feat_size, mode="area")
    return x.reshape(-1, 1)


def per_view_samples(silhouettes: torch.Tensor, plan: SamplingPlan, blur_sigma: float, mask_threshold: float = 0.5) -> torch.Tensor:
    """Silhouette value of every valid (voxel, view) pair of the plan: E."""
    table = prepare_silhouettes(silhouettes, plan.feat_size, blur_sigma, mask_threshold)
    return plan.sample(table, mean=False)[:, 0]


def hull_and_product(samples: torch.Tensor, plan: SamplingPlan, min_views: int = 1) -> tuple[torch.Tensor, torch.Tensor]:
    """(visual hull, product of samples) per voxel, both B*N, from the E per-pair samples. The
    hull needs at least ``min_views`` valid views (1: the paper's rule)."""
    total = plan.count.numel()
    positive = torch.zeros(total, dtype=torch.long, device=samples.device).index_add_(0, plan.voxel, (samples > 0).long())
    hull = (positive == plan.count) & (plan.count >= min_views)
    product = torch.ones(total, dtype=samples.dtype, device=samples.device).scatter_reduce_(0, plan.voxel, samples, reduce="prod")
    return hull, product


class NoOccupancy(Occupancy):
    """No occupancy volume (the baseline); needs no silhouettes."""

    out_channels = 0
    needs_silhouettes = False

    def forward(self, silhouettes: torch.Tensor | None, plan: SamplingPlan) -> None:
        return None


class SilhouetteHull(Occupancy):
    """The hulls' common part: binarised, blurred silhouette samples per valid (voxel, view) pair.

    ``min_views``: a voxel is in the hull only where at least that many valid views see it.
    The paper's rule is 1; 2 removes the phantom volumes a single camera's silhouette cone leaves
    where no other camera sees (at the edges of the area)."""

    def __init__(self, blur_sigma: float = 1.0, mask_threshold: float = 0.5, min_views: int = 1) -> None:
        super().__init__()
        if not 0.0 <= mask_threshold < 1.0:
            raise ValueError(f"mask_threshold must be in [0, 1), got {mask_threshold}")
        if min_views < 1:
            raise ValueError(f"min_views must be >= 1, got {min_views}")
        self.blur_sigma = blur_sigma
        self.mask_threshold = mask_threshold
        self.min_views = min_views

    def samples(self, silhouettes: torch.Tensor, plan: SamplingPlan) -> torch.Tensor:
        """The binarised, blurred silhouette value of every valid (voxel, view) pair: E."""
        return per_view_samples(silhouettes, plan, self.blur_sigma, self.mask_threshold)

    def _volume(self, flat: torch.Tensor, plan: SamplingPlan) -> torch.Tensor:
        Z, Y, X = plan.volume
        return flat.reshape(plan.batch, 1, Z, Y, X)


class VisualHull(SilhouetteHull):
    """Binary visual hull: 1 where every valid view's silhouette sample is > 0."""

    @torch.no_grad()
    def forward(self, silhouettes: torch.Tensor, plan: SamplingPlan) -> torch.Tensor:
        hull, _ = hull_and_product(self.samples(silhouettes, plan), plan, self.min_views)
        return self._volume(hull.float(), plan)


class ProbabilisticVisualHull(SilhouetteHull):
    """PVH: product of the valid views' silhouette samples inside the visual hull, 0 elsewhere."""

    @torch.no_grad()
    def forward(self, silhouettes: torch.Tensor, plan: SamplingPlan) -> torch.Tensor:
        hull, product = hull_and_product(self.samples(silhouettes, plan), plan, self.min_views)
        return self._volume(torch.where(hull, product, torch.zeros_like(product)), plan)
