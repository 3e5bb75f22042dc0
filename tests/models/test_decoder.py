"""The BEV decoder and its deformable fusion blocks: sizes, gradients, offsets that shift the sampling, bf16."""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F

from pvhdet.models.decoder import DeformFusion, ResNetBEVDecoder
from tests.models.blocks import assert_grad_reaches, relative_error


@pytest.mark.parametrize("size", [(45, 30), (8, 8), (9, 13), (31, 64)])
def test_decoder_keeps_the_bev_size(size):
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16)
    out = decoder(torch.randn(2, 12, *size))
    assert decoder.out_channels == 16
    assert out.shape == (2, 16, *size)


def test_decoder_gradients_reach_stem_and_offset_convs():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16)
    decoder(torch.randn(1, 12, 20, 27)).square().mean().backward()
    assert_grad_reaches(decoder.stem[0].weight)
    for fuse in (decoder.fuse0, decoder.fuse1, decoder.fuse2):
        assert_grad_reaches(fuse.offset.weight)
        assert_grad_reaches(fuse.deform.weight)


@pytest.mark.parametrize("shape", [(1, 12, 7, 20), (1, 12, 20, 5), (1, 11, 20, 20)])
def test_decoder_rejects_bad_input(shape):
    with pytest.raises(ValueError, match="BEV size|B x 12"):
        ResNetBEVDecoder(in_channels=12)(torch.randn(*shape))


def plain_conv_bn_relu(block: DeformFusion, x_padded: torch.Tensor) -> torch.Tensor:
    """Reference: an ordinary unpadded 3x3 conv with the block's weights, then its BN (eval) and ReLU."""
    bn = block.bn
    y = F.conv2d(x_padded, block.deform.weight, block.deform.bias)
    return F.relu(F.batch_norm(y, bn.running_mean, bn.running_var, bn.weight, bn.bias, False, 0.0, bn.eps))


def test_deform_fusion_starts_as_a_plain_conv():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16).eval()
    for fuse in (decoder.fuse0, decoder.fuse1, decoder.fuse2):
        x = torch.randn(2, fuse.deform.in_channels, 9, 14)
        with torch.no_grad():
            reference = plain_conv_bn_relu(fuse, F.pad(x, (1, 1, 1, 1)))
            torch.testing.assert_close(fuse(x), reference, rtol=1e-4, atol=1e-4)


def test_deform_fusion_offsets_shift_the_sampling():
    """An offset of +1 in x on every tap samples the input one cell to the right."""
    block = DeformFusion(5, 4).eval()
    with torch.no_grad():
        block.offset.bias[1::2] = 1.0  # channels 2k are dy, 2k+1 are dx
    x = torch.randn(1, 5, 8, 11)
    # tap (a, b) of output (i, j) reads x(i + a - 1, j + b): pad one row each side, two columns right
    shifted = F.pad(x, (0, 2, 1, 1))
    with torch.no_grad():
        torch.testing.assert_close(block(x), plain_conv_bn_relu(block, shifted), rtol=1e-4, atol=1e-4)


def test_decoder_runs_under_bf16_autocast():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16).eval()
    bev = torch.randn(1, 12, 21, 34)
    with torch.no_grad():
        reference = decoder(bev)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            low = decoder(bev)
    assert relative_error(low, reference) < 0.05


def test_frozen_batchnorm_decoder_trunk_is_fixed_and_its_fusion_still_trains():
    """frozen_bn (TrackTacular's decoder): layer1-3 use batch-independent FrozenBatchNorm2d, so the
    trunk gives the same output in train and eval mode; the stem's and fusion blocks' BatchNorms
    still train."""
    from torchvision.ops.misc import FrozenBatchNorm2d

    dec = ResNetBEVDecoder(in_channels=8, out_channels=8, frozen_bn=True)
    trunk = (dec.layer1, dec.layer2, dec.layer3)
    assert sum(isinstance(m, FrozenBatchNorm2d) for layer in trunk for m in layer.modules()) == 2 * 2 * 3 + 2
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for layer in trunk for m in layer.modules())
    assert isinstance(dec.stem[1], torch.nn.BatchNorm2d) and isinstance(dec.fuse0.bn, torch.nn.BatchNorm2d)
    x = torch.rand(2, 64, 16, 16)
    dec.train()
    a = dec.layer3(dec.layer2(dec.layer1(x)))
    dec.eval()
    torch.testing.assert_close(a, dec.layer3(dec.layer2(dec.layer1(x))))
