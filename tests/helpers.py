"""Shared test helpers: hand-made cameras and the naive reference lift (the oracle)."""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from pvhdet.geometry import Camera, project_points


def look_at_camera(name: str, centre, target, f: float, size: tuple[int, int], depth_sign: int = 1) -> Camera:
    """A pinhole camera at ``centre`` looking at ``target`` (world z up), principal point at the image centre."""
    centre, target = np.asarray(centre, float), np.asarray(target, float)
    fwd = target - centre
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    R = np.stack([right, down, fwd])  # rows: camera x, y, z axes in world
    H, W = size
    K = np.array([[f, 0, (W - 1) / 2], [0, f, (H - 1) / 2], [0, 0, 1.0]])
    t = -R @ centre
    if depth_sign < 0:  # the same pixels with visible points at negative camera z (MultiviewX-like)
        R, t = -R, -t
    return Camera(name=name, K=K, R=R, t=t, image_size=size, depth_sign=depth_sign)


def naive_lift(feat: torch.Tensor, pix_T_world: torch.Tensor, depth_sign: torch.Tensor, xyz: torch.Tensor, image_size) -> torch.Tensor:
    """simple_bev-style reference: every view sampled with a 5-D grid_sample, stacked, masked mean.

    feat: B x V x C x h x w; pix_T_world: B x V x 3 x 4; xyz: Z x Y x X x 3 -> B x C x Z x Y x X.
    """
    B, V, C, h, w = feat.shape
    Z, Y, X, _ = xyz.shape
    H, W = image_size
    uv, z = project_points(pix_T_world.double(), xyz.reshape(1, 1, -1, 3).double())
    valid = (depth_sign[..., None].double() * z > 1e-6) & (uv[..., 0] >= -0.5) & (uv[..., 0] <= W - 0.5)
    valid &= (uv[..., 1] >= -0.5) & (uv[..., 1] <= H - 0.5)
    gx = (uv[..., 0] + 0.5) / W * 2 - 1
    gy = (uv[..., 1] + 0.5) / H * 2 - 1
    grid = torch.stack([gx, gy, torch.zeros_like(gx)], -1).float().reshape(B * V, Z, Y, X, 3)
    vol = F.grid_sample(feat.reshape(B * V, C, 1, h, w), grid, align_corners=False, padding_mode="zeros")
    vol = vol.reshape(B, V, C, Z, Y, X)
    m = valid.reshape(B, V, 1, Z, Y, X).float()
    return (vol * m).sum(1) / m.sum(1).clamp(min=1)
