"""The silhouette head: shapes, gradients into the encoder, probabilities at any size, its loss
worked by hand, and its term in the detection loss."""

from __future__ import annotations

import math

import pytest
import torch

from pvhdet.data.targets import encode_silhouette_target
from pvhdet.models.heads import SilhouetteHead
from pvhdet.models.losses import DetectionLoss, silhouette_loss
from tests.helpers import module_for
from tests.models.blocks import assert_grad_reaches
from tests.models.test_detector import tiny_batch


def test_the_head_predicts_a_mask_per_view_and_its_gradient_reaches_the_encoder():
    net = module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true"]).net
    batch = tiny_batch(V=3, B=2, with_sil=False)  # 64 x 96 input
    out = net(batch)
    assert out["img_silhouette"].shape == (6, 1, 16, 24)
    batch["target_img_silhouette"] = (torch.rand(2, 3, 1, 16, 24) > 0.8).float()
    silhouette_loss(out["img_silhouette"], batch["target_img_silhouette"].flatten(0, 1)).backward()
    assert_grad_reaches(net.silhouette_head.hidden.weight)
    assert_grad_reaches(net.encoder.layer1[0].conv1.weight)
    assert net.heads.bev_center.hidden.weight.grad is None  # the mask loss does not reach the BEV head
    p = net.segment(batch["images"][0])
    assert p.shape == (3, 1, 64, 96) and p.min() >= 0 and p.max() <= 1
    assert net.segment(batch["images"][0], (120, 180)).shape == (3, 1, 120, 180)
    baseline = module_for(["occupancy=none", "fusion=none"]).net
    assert "img_silhouette" not in baseline(tiny_batch(with_sil=False)) and not baseline.has_silhouette_head
    with pytest.raises(ValueError, match="no silhouette head"):
        baseline.segment(batch["images"][0])


def test_a_finer_head_predicts_on_a_grid_k_times_the_encoders():
    """``silhouette_upsample=2``: a 32 x 48 map for the 64 x 96 input (stride 2), the gradient in
    the encoder; its last conv's k * k channels are the sub-pixels of each feature pixel, row by
    row (a head whose conv weights are zero shows its four biases in every 2 x 2 block). An
    upsampling that does not divide the encoder's stride, or is not positive, is refused."""
    net = module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true", "model.silhouette_upsample=2"]).net
    assert net.silhouette_stride == 2 and net.image_stride == 4
    batch = tiny_batch(V=3, B=2, with_sil=False)  # 64 x 96 input
    out = net(batch)
    assert out["img_silhouette"].shape == (6, 1, 32, 48) and out["img_center"].shape == (6, 1, 16, 24)
    silhouette_loss(out["img_silhouette"], (torch.rand(6, 1, 32, 48) > 0.8).float()).backward()
    assert_grad_reaches(net.encoder.layer1[0].conv1.weight)
    assert net.segment(batch["images"][0], (120, 180)).shape == (3, 1, 120, 180)
    head = SilhouetteHead(8, hidden=4, norm="none", upsample=2)
    with torch.no_grad():
        head.out.weight.zero_()
        head.out.bias.copy_(torch.tensor([1.0, 2.0, 3.0, 4.0]))
    logits = head(torch.rand(1, 8, 3, 5))
    torch.testing.assert_close(logits, torch.tensor([[1.0, 2.0], [3.0, 4.0]]).repeat(3, 5)[None, None])
    with pytest.raises(ValueError, match="must divide the encoder's stride 4"):
        module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true", "model.silhouette_upsample=3"])
    with pytest.raises(ValueError, match="upsample must be a positive integer, got 0"):
        module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true", "model.silhouette_upsample=0"])


def test_probabilities_upsample_the_logits_with_aligned_pixel_centres():
    """A 1 x 2 logit map upsampled to 1 x 8: the outer pixels keep the end values (clamped), the
    centre pair is half way, then the sigmoid; a fresh head predicts about 10 % everywhere."""
    logits = torch.tensor([[[[-2.0, 2.0]]]])
    p = SilhouetteHead.probabilities(logits, (1, 8))[0, 0, 0]
    expected = torch.sigmoid(torch.tensor([-2.0, -2.0, -1.5, -0.5, 0.5, 1.5, 2.0, 2.0]))
    torch.testing.assert_close(p, expected)
    head = SilhouetteHead(8, hidden=16, norm="none")
    assert abs(torch.sigmoid(head.out.bias).item() - 0.1) < 0.002


def test_silhouette_loss_by_hand():
    """Logit 0 (p = 1/2) on a 2 x 2 map with one person pixel: BCE log 2, Dice
    1 - (2 * 0.5 + 1) / (2 + 1 + 1) = 0.5. A second map, logit log 3 (p = 3/4) on a soft target
    of 1/4 everywhere: BCE -(1/4 log 3/4 + 3/4 log 1/4), Dice 1 - (2 * 4 * 3/16 + 1) / (3 + 1 + 1)
    = 0.5. Both in one batch: the BCE of all 8 pixels, the mean of the two Dice terms."""
    first_logits, first_target = torch.zeros(1, 1, 2, 2), torch.tensor([[[[1.0, 0.0], [0.0, 0.0]]]])
    assert silhouette_loss(first_logits, first_target).item() == pytest.approx(math.log(2) + 0.5, rel=1e-6)
    second_logits, second_target = torch.full((1, 1, 2, 2), math.log(3)), torch.full((1, 1, 2, 2), 0.25)
    bce = -(0.25 * math.log(0.75) + 0.75 * math.log(0.25))
    assert silhouette_loss(second_logits, second_target).item() == pytest.approx(bce + 0.5, rel=1e-6)
    both = silhouette_loss(torch.cat([first_logits, second_logits]), torch.cat([first_target, second_target]))
    assert both.item() == pytest.approx((math.log(2) + bce) / 2 + 0.5, rel=1e-6)
    with pytest.raises(ValueError, match="differ in shape"):
        silhouette_loss(first_logits, first_target[..., :1])


def test_the_detection_loss_weighs_the_silhouette_term_when_both_sides_are_there():
    net = module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true"]).net
    batch = tiny_batch(V=2, with_sil=False)
    outputs = net(batch)
    without = DetectionLoss(w_img_silhouette=3.0)(outputs, batch)
    assert "img_silhouette" not in without  # no target: no term
    batch["target_img_silhouette"] = torch.rand(1, 2, 1, 16, 24)
    with_term = DetectionLoss(w_img_silhouette=3.0)(outputs, batch)
    expected = silhouette_loss(outputs["img_silhouette"], batch["target_img_silhouette"].flatten(0, 1))
    torch.testing.assert_close(with_term["img_silhouette"], expected)
    torch.testing.assert_close(with_term["loss"], without["loss"] + 3.0 * expected)


def test_the_mask_target_is_the_share_of_each_block_that_is_person():
    mask = torch.zeros(4, 8)
    mask[:2, :4] = 1.0  # the top half of the first 4 x 4 block
    mask[:, 4:] = 0.5
    target = encode_silhouette_target(mask.numpy(), 4)
    torch.testing.assert_close(target, torch.tensor([[[0.5, 0.5]]]))
    with pytest.raises(ValueError, match="multiples of the stride 4"):
        encode_silhouette_target(mask[:3].numpy(), 4)
