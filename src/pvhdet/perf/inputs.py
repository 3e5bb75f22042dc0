"""What the benchmark cases run on: a batch on the real Wildtrack rig at a scale, and the detector.

Scales: ``cpu`` (the CPU configuration: 7 views, 144 x 256 input, C=64 features, 60 x 180 BEV)
and ``paper`` (7 views, 720 x 1280 input, C=128 features at stride 4, 120 x 360 BEV).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from pvhdet.data.formats import WILDTRACK, read_camera
from pvhdet.geometry import WorldGrid
from pvhdet.models import MultiviewDetector, build_detector, voxel_grid
from pvhdet.resources import resource_path


@dataclass(frozen=True)
class Scale:
    views: int
    image: tuple[int, int]  # network input H x W
    channels: int  # feature, BEV and decoder channels
    bev_cell: float  # metres


SCALES = {"cpu": Scale(7, (144, 256), 64, 0.2), "paper": Scale(7, (720, 1280), 128, 0.1)}


@dataclass
class Inputs:
    """A batch of one frame on the real Wildtrack rig at one scale, on ``device``."""

    images: torch.Tensor  # 1 x V x 3 x H x W in [0, 1]
    feat: torch.Tensor  # V x C x h x w, channels-last memory as the encoder returns it
    K: torch.Tensor  # 1 x V x 3 x 3
    cam_T_world: torch.Tensor  # 1 x V x 3 x 4
    pix_T_world: torch.Tensor  # 1 x V x 3 x 4
    depth_sign: torch.Tensor  # 1 x V
    silhouettes: torch.Tensor  # 1 x V x 1 x H x W
    image: tuple[int, int]
    bev: WorldGrid

    def batch(self, targets: bool = False) -> dict[str, torch.Tensor]:
        """The detector's batch (with zero training targets when ``targets``)."""
        out = {"images": self.images, "K": self.K, "cam_T_world": self.cam_T_world, "depth_sign": self.depth_sign, "silhouettes": self.silhouettes}
        if targets:
            (Y, X), V, (H, W) = self.bev.shape, self.images.shape[1], self.image
            dev = self.images.device
            out.update(
                target_center=torch.zeros(1, 1, Y, X, device=dev),
                target_offset=torch.zeros(1, 64, 2, device=dev),
                target_index=torch.zeros(1, 64, dtype=torch.long, device=dev),
                target_mask=torch.zeros(1, 64, dtype=torch.bool, device=dev),
                target_img_center=torch.zeros(1, V, 1, H // 4, W // 4, device=dev),
                target_img_foot=torch.zeros(1, V, 1, H // 4, W // 4, device=dev),
            )
        return out


def make_inputs(scale: str, device: str = "cpu") -> Inputs:
    s = SCALES[scale]
    H, W = s.image
    root = Path(resource_path("wildtrack"))
    cams = [read_camera(root, WILDTRACK, v).resized(H, W) for v in range(s.views)]
    g = torch.Generator().manual_seed(0)
    as_tensor = lambda arrays: torch.tensor(np.stack(arrays), dtype=torch.float32, device=device)[None]
    return Inputs(
        images=torch.rand(1, s.views, 3, H, W, generator=g).to(device),
        feat=torch.randn(s.views, s.channels, H // 4, W // 4, generator=g).to(device).contiguous(memory_format=torch.channels_last),
        K=as_tensor([c.K for c in cams]),
        cam_T_world=as_tensor([c.cam_T_world for c in cams]),
        pix_T_world=as_tensor([c.pix_T_world for c in cams]),
        depth_sign=torch.ones(1, s.views, device=device),
        silhouettes=(torch.rand(1, s.views, 1, H, W, generator=g) > 0.7).float().to(device),
        image=(H, W),
        bev=WILDTRACK.grid.with_cell(s.bev_cell),
    )


def make_detector(
    scale: str, nz: int, occupancy: str = "pvh", fusion: str = "mult_concat", cache_plans: bool = True, checkpoint_encoder: bool = False
) -> MultiviewDetector:
    """The detector at ``scale``: ResNet-18 encoder and decoder of the scale's width, ``nz`` levels."""
    c = SCALES[scale].channels
    return build_detector(
        grid=voxel_grid(WILDTRACK.grid.with_cell(SCALES[scale].bev_cell), nz=nz),
        encoder={"out_channels": c, "checkpoint": checkpoint_encoder},
        lifter={"cache_plans": cache_plans},
        occupancy=occupancy,
        fusion=fusion,
        decoder={"out_channels": c},
        bev_channels=c,
    )
