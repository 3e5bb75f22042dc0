"""The naive lift that simple_bev-style code uses, kept as the oracle for tests and benchmarks.

Every view's features are sampled with a 5-D ``grid_sample`` on ``feat.unsqueeze(2)``, the V
volumes are stacked, and a masked mean over the valid views is taken. It materialises
B x V x C x Z x Y x X; :class:`pvhdet.models.lifter.FeaturePullingLifter` computes the same
numbers without doing so.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from pvhdet.geometry import project_points


def naive_lift(
    feat: torch.Tensor,
    pix_T_world: torch.Tensor,
    depth_sign: torch.Tensor,
    xyz: torch.Tensor,
    image_size: tuple[int, int],
    content: torch.Tensor | None = None,
) -> torch.Tensor:
    """feat: B x V x C x h x w; pix_T_world: B x V x 3 x 4; depth_sign: B x V; xyz: Z x Y x X x 3
    voxel centres; image_size: (H, W) of the images the cameras describe; content: B x V x 4
    pixel-edge boxes (u0, v0, u1, v1) of real image content (None: whole images)
    -> B x C x Z x Y x X."""
    B, V, C, h, w = feat.shape
    Z, Y, X, _ = xyz.shape
    H, W = image_size
    uv, z = project_points(pix_T_world.double(), xyz.reshape(1, 1, -1, 3).double())  # B x V x N x 2, B x V x N
    u, v = uv[..., 0], uv[..., 1]
    if content is None:
        content = torch.tensor([-0.5, -0.5, W - 0.5, H - 0.5], dtype=torch.float64).expand(B, V, 4)
    u0, v0, u1, v1 = content.double()[..., None].unbind(2)  # B x V x 1 each
    valid = (depth_sign[..., None].double() * z > 1e-6) & (u >= u0) & (u <= u1) & (v >= v0) & (v <= v1)
    gx = (u + 0.5) / W * 2 - 1
    gy = (v + 0.5) / H * 2 - 1
    grid = torch.stack([gx, gy, torch.zeros_like(gx)], -1).to(feat.dtype).reshape(B * V, Z, Y, X, 3)
    vol = F.grid_sample(feat.reshape(B * V, C, 1, h, w), grid, align_corners=False, padding_mode="zeros")
    vol = vol.reshape(B, V, C, Z, Y, X)
    mask = valid.reshape(B, V, 1, Z, Y, X).to(feat.dtype)
    return (vol * mask).sum(1) / mask.sum(1).clamp(min=1)
