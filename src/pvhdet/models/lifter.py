"""Lifters: pull per-view image features into a voxel volume (3D feature pulling, the paper's §3.2).

Features are bilinearly sampled at each voxel's projection in every valid view (zero outside
the feature map, exactly as ``grid_sample(align_corners=False, padding_mode="zeros")``; validity
and sampling positions: :mod:`.plan`) and averaged over the valid views; voxels no view sees are
zero.
"""

from __future__ import annotations

import torch

from pvhdet.geometry import VoxelGrid
from pvhdet.models.parts import Lifter
from pvhdet.models.plan import SamplingPlan, build_plan, full_content


class FeaturePullingLifter(Lifter):
    """3D feature pulling over a Z x Y x X voxel grid (the paper's lifter).

    Built with the voxel grid (the run's one grid definition: the data's BEV grid and the
    ``grid`` config's ``z_range``/``nz``). ``plan(...)`` -> SamplingPlan; ``forward(feat, plan)``: feat B*V x C x h x w ->
    B x C x Z x Y x X (a channels-last view), mean over valid views.
    """

    def __init__(self, grid: VoxelGrid, cache_plans: bool = True) -> None:
        super().__init__()
        self.voxels = grid
        self.register_buffer("voxel_xyz", self.voxels.centres().reshape(-1, 3), persistent=False)  # N x 3
        self.cache_plans = cache_plans
        self._cache: tuple[tuple, SamplingPlan] | None = None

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
        """The (possibly cached) plan for B x V x 3 x 4 cameras with B x V x 4 content boxes
        (None: whole images); the cache key is the camera and content values."""
        content = full_content(*pix_T_world.shape[:2], image_size) if content is None else content
        values = (pix_T_world, depth_sign, content)
        key = (pix_T_world.shape, *(tuple(t.reshape(-1).tolist()) for t in values), image_size, feat_size)
        if self.cache_plans and self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        plan = build_plan(self.voxel_xyz, pix_T_world, depth_sign, image_size, feat_size, self.voxels.shape, content)
        if self.cache_plans:
            self._cache = (key, plan)
        return plan

    def forward(self, feat: torch.Tensor, plan: SamplingPlan) -> torch.Tensor:
        BV, C, h, w = feat.shape
        table = feat.permute(0, 2, 3, 1).reshape(BV * h * w, C)  # channels-last lookup table
        pulled = plan.sample(table, mean=True)  # B*N x C
        Z, Y, X = plan.volume
        # B x C x Z x Y x X, channels-last in memory: no second copy of the volume is made here
        return pulled.reshape(plan.batch, Z, Y, X, C).permute(0, 4, 1, 2, 3)


class GroundHomographyLifter(FeaturePullingLifter):
    """MVDet-style baseline: each view warped to the ground plane z=0 (one level), mean over valid views.

    Sampling the features at the projections of the BEV cell centres on z=0 is exactly the
    inverse-homography warp MVDet applies; output B x C x 1 x Y x X. Of ``grid`` it uses the BEV
    grid only.
    """

    def __init__(self, grid: VoxelGrid, cache_plans: bool = True) -> None:
        super().__init__(VoxelGrid(grid.bev, (0.0, 0.0), 1), cache_plans=cache_plans)
