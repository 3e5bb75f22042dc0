"""Deformable 3x3 convolution kernels: torchvision's on GPUs, a project-then-sample form on CPUs.

torchvision's CPU ``deform_conv2d`` (im2col in a scalar loop) is ~15x slower than a plain conv and
has no bf16. :func:`deform_conv2d_sampled` computes the same function (same offset layout, same
bilinear sampling with zeros outside) in a different order. A deformable convolution is
``out(p) = sum_k W_k x(p + k + d_k(p))``, and bilinear sampling commutes with the per-pixel
linear map ``W_k``, so it equals ``sum_k (W_k x)(p + k + d_k(p))``: one matmul projects the input
to the K taps' output channels first (``x @ W`` -> K x O values per pixel), then one
``embedding_bag`` sums, for every output pixel, its K x 4 bilinear corners weighted by the
bilinear fractions. Sampling O instead of C channels, without the K x C x H x W tap tensor of an
im2col or ``grid_sample`` form, makes it 3-5x faster than a ``grid_sample`` formulation in bf16
training (``benchmarks/results``); gradients reach the input, the weights and the offsets (through
the bilinear fractions) by autograd. Tested against torchvision's kernel in float64.
"""

from __future__ import annotations

import torch
from torch import Tensor
from torchvision.ops import deform_conv2d

from pvhdet.models.bags import weighted_bag_sum


def bilinear_corners(offset: Tensor, kernel: tuple[int, int]) -> tuple[Tensor, Tensor]:
    """Flat table rows and weights of the bilinear corners of every (output pixel, tap).

    offset: B x 2K x H x W, (dy, dx) per tap in row-major tap order (torchvision's layout) for a
    stride-1, 'same'-padded kernel of ``kernel`` (kh, kw). Returns ``rows`` (B*H*W) x (K*4) int64
    indices into a table whose row ``((b * H + y) * W + x) * K + k`` holds tap k's values at
    pixel (y, x) of sample b, and ``weights`` (B*H*W) x (K*4) (0 for corners outside the
    image, whose row index is clamped), in float32 (float64 for a float64 ``offset``).
    Differentiable in ``offset`` through the weights."""
    B, _, H, W = offset.shape
    kh, kw = kernel
    K = kh * kw
    dev = offset.device
    ky, kx = torch.meshgrid(torch.arange(kh, device=dev) - kh // 2, torch.arange(kw, device=dev) - kw // 2, indexing="ij")
    off = offset.to(torch.promote_types(offset.dtype, torch.float32))  # bf16 positions would be ~0.1 px off
    off = off.permute(0, 2, 3, 1).reshape(B, H, W, K, 2)  # B x H x W x K x (dy, dx)
    py = torch.arange(H, device=dev).view(1, H, 1, 1) + ky.reshape(1, 1, 1, K) + off[..., 0]  # B x H x W x K
    px = torch.arange(W, device=dev).view(1, 1, W, 1) + kx.reshape(1, 1, 1, K) + off[..., 1]
    y0, x0 = py.detach().floor(), px.detach().floor()
    ay, ax = py - y0, px - x0  # the fractions carry the offsets' gradient
    ys = torch.stack([y0, y0, y0 + 1, y0 + 1], -1).long()  # B x H x W x K x 4
    xs = torch.stack([x0, x0 + 1, x0, x0 + 1], -1).long()
    weights = torch.stack([(1 - ay) * (1 - ax), (1 - ay) * ax, ay * (1 - ax), ay * ax], -1)
    weights = weights * ((ys >= 0) & (ys < H) & (xs >= 0) & (xs < W))
    b = torch.arange(B, device=dev).view(B, 1, 1, 1, 1)
    tap = torch.arange(K, device=dev).view(1, 1, 1, K, 1)
    rows = ((b * H + ys.clamp_(0, H - 1)) * W + xs.clamp_(0, W - 1)) * K + tap
    return rows.view(B * H * W, K * 4), weights.view(B * H * W, K * 4)


def deform_conv2d_sampled(x: Tensor, offset: Tensor, weight: Tensor) -> Tensor:
    """Stride-1, 'same'-padded deformable convolution, project first, then sample (module docstring).

    x: B x C x H x W (channels-last memory avoids a copy); offset: B x 2K x H x W, (dy, dx) per
    kernel tap in row-major tap order (torchvision's layout); weight: Co x C x kh x kw with odd
    kh, kw -> B x Co x H x W (channels-last memory)."""
    B, C, H, W = x.shape
    Co, _, kh, kw = weight.shape
    K = kh * kw
    projected = x.permute(0, 2, 3, 1).reshape(B * H * W, C) @ weight.permute(1, 2, 3, 0).reshape(C, K * Co)  # BHW x K*Co
    rows, weights = bilinear_corners(offset, (kh, kw))
    out = weighted_bag_sum(projected.view(B * H * W * K, Co), rows, weights)
    return out.view(B, H, W, Co).permute(0, 3, 1, 2)  # BHW x Co viewed as B x Co x H x W


def deform_conv3x3(x: Tensor, offset: Tensor, weight: Tensor) -> Tensor:
    """Deformable 3x3 conv (padding 1): torchvision's kernel on CUDA, the sampled form elsewhere."""
    if x.is_cuda:
        return deform_conv2d(x, offset, weight, padding=1)
    return deform_conv2d_sampled(x, offset, weight)
