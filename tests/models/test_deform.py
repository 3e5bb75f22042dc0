"""The CPU deformable convolution equals torchvision's, in values and gradients."""

from __future__ import annotations

import pytest
import torch


@pytest.mark.parametrize("size", [(9, 13), (20, 8)])
def test_sampled_deform_conv_equals_torchvision(size):
    """The CPU kernel against torchvision.ops.deform_conv2d: values and all three gradients."""
    from torchvision.ops import deform_conv2d

    from pvhdet.models.deform import deform_conv2d_sampled

    torch.manual_seed(0)
    x = torch.randn(2, 5, *size, dtype=torch.float64, requires_grad=True)
    offset = (3 * torch.randn(2, 18, *size, dtype=torch.float64)).requires_grad_(True)  # many taps land outside
    weight = torch.randn(4, 5, 3, 3, dtype=torch.float64, requires_grad=True)
    ref = deform_conv2d(x, offset, weight, padding=1)
    ours = deform_conv2d_sampled(x, offset, weight)
    torch.testing.assert_close(ours, ref, rtol=1e-9, atol=1e-9)
    g_ref = torch.autograd.grad(ref.square().sum(), [x, offset, weight])
    g_ours = torch.autograd.grad(ours.square().sum(), [x, offset, weight])
    for a, b in zip(g_ours, g_ref):
        torch.testing.assert_close(a, b, rtol=1e-7, atol=1e-7)
