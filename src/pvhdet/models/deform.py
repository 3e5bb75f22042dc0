"""Deformable 3x3 convolution kernels: torchvision's on GPUs, a grid_sample formulation on CPUs.

torchvision's CPU ``deform_conv2d`` (im2col in a scalar loop) is ~15x slower than a plain conv and
dominates a CPU training step. :func:`deform_conv2d_sampled` computes the same function (same
offset layout, same bilinear sampling with zeros outside) as one ``grid_sample`` of the K kernel
taps followed by one matmul; it is 3-4x faster on a CPU and equal to float rounding
(tests/test_models_blocks.py checks values and gradients against torchvision).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor
from torchvision.ops import deform_conv2d


def deform_conv2d_sampled(x: Tensor, offset: Tensor, weight: Tensor) -> Tensor:
    """Stride-1, 'same'-padded deformable convolution.

    x: B x C x H x W; offset: B x 2K x H x W, (dy, dx) per kernel tap in row-major tap order
    (torchvision's layout); weight: Co x C x kh x kw with odd kh, kw -> B x Co x H x W.
    """
    B, C, H, W = x.shape
    Co, _, kh, kw = weight.shape
    K = kh * kw
    dt, dev = x.dtype, x.device
    ky, kx = torch.meshgrid(torch.arange(kh, device=dev, dtype=dt) - kh // 2, torch.arange(kw, device=dev, dtype=dt) - kw // 2, indexing="ij")
    off = offset.view(B, K, 2, H, W)
    py = torch.arange(H, device=dev, dtype=dt).view(1, 1, H, 1) + ky.reshape(1, K, 1, 1) + off[:, :, 0]  # B x K x H x W
    px = torch.arange(W, device=dev, dtype=dt).view(1, 1, 1, W) + kx.reshape(1, K, 1, 1) + off[:, :, 1]
    grid = torch.stack([px * (2.0 / max(W - 1, 1)) - 1.0, py * (2.0 / max(H - 1, 1)) - 1.0], dim=-1)
    taps = F.grid_sample(x, grid.view(B, K * H, W, 2), mode="bilinear", padding_mode="zeros", align_corners=True)  # B x C x K*H x W
    return (weight.reshape(Co, C * K) @ taps.view(B, C * K, H * W)).view(B, Co, H, W)


def deform_conv3x3(x: Tensor, offset: Tensor, weight: Tensor) -> Tensor:
    """Deformable 3x3 conv (padding 1): torchvision's kernel on CUDA, the sampled form elsewhere."""
    if x.is_cuda:
        return deform_conv2d(x, offset, weight, padding=1)
    return deform_conv2d_sampled(x, offset, weight)
