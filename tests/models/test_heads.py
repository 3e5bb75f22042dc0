"""The CenterNet heads: shapes, gradients and the heatmap bias."""

from __future__ import annotations

import pytest
import torch

from pvhdet.models.heads import CenterNetHead, DetectionHeads
from tests.models.blocks import assert_grad_reaches


def test_heads_shapes_and_gradient():
    heads = DetectionHeads(bev_channels=16, image_channels=8, hidden=64, norm="none")
    bev = heads.forward_bev(torch.randn(2, 16, 11, 7))
    assert bev["center"].shape == (2, 1, 11, 7) and bev["offset"].shape == (2, 2, 11, 7)
    img = heads.forward_image(torch.randn(6, 8, 12, 20))
    assert img["img_center"].shape == (6, 1, 12, 20) and img["img_foot"].shape == (6, 1, 12, 20)
    (bev["center"].sum() + bev["offset"].sum() + img["img_center"].sum() + img["img_foot"].sum()).backward()
    for head in (heads.bev_center, heads.bev_offset, heads.img_center, heads.img_foot):
        assert_grad_reaches(head.hidden.weight)


def test_heads_without_image_channels_have_no_image_heads():
    heads = DetectionHeads(bev_channels=16, image_channels=None, hidden=64, norm="none")
    assert not hasattr(heads, "img_center") and not hasattr(heads, "img_foot")
    with pytest.raises(ValueError, match="image"):
        heads.forward_image(torch.randn(2, 8, 4, 4))


def test_heatmap_bias_gives_about_ten_percent_at_init():
    heads = DetectionHeads(bev_channels=16, image_channels=8, hidden=64, norm="none")
    for head in (heads.bev_center, heads.img_center, heads.img_foot):
        assert abs(torch.sigmoid(head.out.bias).item() - 0.1) < 0.002
    torch.testing.assert_close(heads.bev_offset.out.bias, torch.zeros(2))
    scores = torch.sigmoid(heads.forward_bev(0.1 * torch.randn(1, 16, 32, 32))["center"])
    assert abs(scores.mean().item() - 0.1) < 0.03


def test_centernet_head_bias_argument():
    head = CenterNetHead(4, 3, hidden=5, norm="none", bias=0.7)
    assert head(torch.randn(2, 4, 6, 6)).shape == (2, 3, 6, 6)
    torch.testing.assert_close(head.out.bias, torch.full((3,), 0.7))


def test_instance_norm_heads_normalise_each_sample_and_channel():
    """TrackTacular's head form: the 3x3 conv has no bias and its output is instance-normalised, so
    the hidden activations of every sample and channel have mean 0 and variance 1 before the ReLU;
    the BEV map's scale then no longer reaches the logits."""
    head = CenterNetHead(4, 1, hidden=8, norm="instance")
    assert head.hidden.bias is None
    x = torch.randn(2, 4, 9, 9)
    hidden = head.norm(head.hidden(x))
    torch.testing.assert_close(hidden.mean((-2, -1)), torch.zeros(2, 8), atol=1e-5, rtol=0)
    torch.testing.assert_close(hidden.var((-2, -1), unbiased=False), torch.ones(2, 8), atol=1e-3, rtol=0)
    torch.testing.assert_close(head(10 * x), head(x), atol=1e-4, rtol=1e-4)
    with pytest.raises(ValueError, match="head norm"):
        CenterNetHead(4, 1, hidden=8, norm="batch")
