"""The Z compressor: shapes, gradients, and the channel order it folds Z into."""

from __future__ import annotations

import math

import pytest
import torch
import torch.nn.functional as F

from pvhdet.models.bev import ZCompressor
from tests.models.blocks import assert_grad_reaches


@pytest.mark.parametrize("size", [(45, 30), (8, 9), (17, 64)])
def test_zcompressor_shape_and_gradient(size):
    compressor = ZCompressor(in_channels=6, nz=4, out_channels=10)
    volume = torch.randn(2, 6, 4, *size)
    out = compressor(volume)
    assert compressor.out_channels == 10
    assert out.shape == (2, 10, *size)
    out.square().mean().backward()
    assert_grad_reaches(compressor.conv[0].weight)


@pytest.mark.parametrize("requires_grad", [False, True], ids=["inference fold", "training fold"])
def test_zcompressor_folds_z_into_channels_as_c_times_z_plus_z(requires_grad):
    c, nz = 3, 4
    compressor = ZCompressor(in_channels=c, nz=nz, out_channels=1).eval()
    with torch.no_grad():
        compressor.conv[0].weight.zero_()
        compressor.conv[0].weight[0, 1 * nz + 2, 1, 1] = 1.0  # centre tap of channel c=1, level z=2
    volume = torch.randn(2, c, nz, 5, 7, requires_grad=requires_grad)
    expected = F.relu(volume[:, 1, 2]) / math.sqrt(1 + compressor.conv[1].eps)
    torch.testing.assert_close(compressor(volume)[:, 0], expected)


@pytest.mark.parametrize("shape", [(2, 6, 4, 8), (2, 5, 4, 8, 8), (2, 6, 3, 8, 8)])
def test_zcompressor_rejects_bad_shape(shape):
    with pytest.raises(ValueError, match="B x C x Z x Y x X"):
        ZCompressor(in_channels=6, nz=4, out_channels=10)(torch.randn(*shape))
