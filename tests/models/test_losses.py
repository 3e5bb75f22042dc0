"""The focal loss, the offset L1 and their weighted sum, against numpy and hand-worked cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from pvhdet.models.losses import DetectionLoss, focal_loss, offset_l1


def numpy_focal(logits: np.ndarray, target: np.ndarray) -> float:
    """CenterNet's focal loss written out: alpha 2, beta 4, p clipped to [1e-4, 1 - 1e-4]."""
    p = np.clip(1.0 / (1.0 + np.exp(-logits.astype(np.float64))), 1e-4, 1 - 1e-4)
    pos = target == 1.0
    per_cell = np.where(pos, -((1 - p) ** 2) * np.log(p), -((1 - target) ** 4) * p**2 * np.log(1 - p))
    return float(per_cell.sum() / max(1, pos.sum()))


def test_focal_loss_hand_case():
    # one positive and one plain negative, both at logit 0 (p = 1/2): 2 * (1/4) log 2, one positive
    logits = torch.zeros(1, 1, 1, 2)
    target = torch.tensor([[[[1.0, 0.0]]]])
    assert focal_loss(logits, target).item() == pytest.approx(0.5 * math.log(2), rel=1e-6)


@pytest.mark.parametrize("case", ["mixed", "no_positive", "extreme"])
def test_focal_loss_matches_numpy(case):
    rng = np.random.default_rng(1)
    logits = rng.normal(0, 2, size=(2, 1, 3, 4)).astype(np.float32)
    target = rng.uniform(0, 0.9, size=(2, 1, 3, 4)).astype(np.float32)
    if case != "no_positive":
        target[0, 0, 1, 2] = target[1, 0, 0, 0] = target[1, 0, 2, 3] = 1.0
    if case == "extreme":
        logits[0, 0, 1, 2] = -60.0  # positive far below the clamp
        logits[0, 0, 0, 0] = 60.0  # negative far above it
    logits_t = torch.from_numpy(logits).requires_grad_()
    loss = focal_loss(logits_t, torch.from_numpy(target))
    assert loss.item() == pytest.approx(numpy_focal(logits, target), rel=1e-5)
    loss.backward()
    assert torch.isfinite(logits_t.grad).all()


def test_focal_loss_rejects_shape_mismatch():
    with pytest.raises(ValueError, match="shape"):
        focal_loss(torch.zeros(1, 1, 4, 4), torch.zeros(1, 4, 4))


def test_offset_l1_hand_case():
    pred = torch.arange(2 * 2 * 3, dtype=torch.float32).view(1, 2, 2, 3) / 10  # dx: 0..0.5, dy: 0.6..1.1
    target = torch.tensor([[[0.1, 0.5], [0.0, 0.0], [0.3, 1.0]]])
    index = torch.tensor([[4, 99, 0]])  # (iy, ix) = (1, 1); ignored; (0, 0)
    mask = torch.tensor([[True, False, True]])
    # cell 4: pred (0.4, 1.0) vs (0.1, 0.5) -> 0.3 + 0.5; cell 0: pred (0.0, 0.6) vs (0.3, 1.0) -> 0.3 + 0.4
    expected = (0.3 + 0.5 + 0.3 + 0.4) / 4
    assert offset_l1(pred, target, index, mask).item() == pytest.approx(expected, rel=1e-6)
    # TrackTacular's form adds the two components: (0.8 + 0.7) / 2 entries
    assert offset_l1(pred, target, index, mask, axes="sum").item() == pytest.approx((0.3 + 0.5 + 0.3 + 0.4) / 2, rel=1e-6)


def test_offset_l1_empty_mask_is_zero_and_differentiable():
    pred = torch.randn(2, 2, 4, 5, requires_grad=True)
    loss = offset_l1(pred, torch.randn(2, 3, 2), torch.full((2, 3), -7), torch.zeros(2, 3, dtype=torch.bool))
    assert loss.item() == 0.0
    loss.backward()
    torch.testing.assert_close(pred.grad, torch.zeros_like(pred))


def test_offset_l1_rejects_masked_index_off_the_map():
    with pytest.raises(ValueError, match="outside"):
        offset_l1(torch.zeros(1, 2, 4, 5), torch.zeros(1, 1, 2), torch.tensor([[20]]), torch.tensor([[True]]))


def test_detection_loss_weights_terms_and_flattens_views():
    b, v, y, x, h, w = 2, 3, 6, 5, 4, 8
    rng = np.random.default_rng(2)
    heatmap = rng.uniform(0, 0.9, size=(b, 1, y, x)).astype(np.float32)
    heatmap[0, 0, 2, 3] = heatmap[1, 0, 5, 0] = 1.0
    img_target = rng.uniform(0, 0.9, size=(b, v, 1, h, w)).astype(np.float32)
    img_target[1, 2, 0, 3, 7] = 1.0
    outputs = {
        "center": torch.randn(b, 1, y, x),
        "offset": torch.randn(b, 2, y, x),
        "img_center": torch.randn(b * v, 1, h, w),
        "img_foot": torch.randn(b * v, 1, h, w),
    }
    batch = {
        "target_center": torch.from_numpy(heatmap),
        "target_offset": torch.rand(b, 4, 2),
        "target_index": torch.randint(0, y * x, (b, 4)),
        "target_mask": torch.tensor([[True, True, False, False], [True, False, False, False]]),
        "target_img_center": torch.from_numpy(img_target),
    }
    terms = DetectionLoss(w_center=2.0, w_offset=0.5, w_img_center=3.0, w_img_foot=7.0)(outputs, batch)
    assert set(terms) == {"center", "offset", "img_center", "loss"}  # no foot target -> no foot term
    assert terms["center"].item() == pytest.approx(numpy_focal(outputs["center"].numpy(), heatmap), rel=1e-5)
    img_expected = numpy_focal(outputs["img_center"].numpy(), img_target.reshape(b * v, 1, h, w))
    assert terms["img_center"].item() == pytest.approx(img_expected, rel=1e-5)
    expected = offset_l1(outputs["offset"], batch["target_offset"], batch["target_index"], batch["target_mask"])
    assert terms["offset"].item() == pytest.approx(expected.item())
    weighted = 2.0 * terms["center"] + 0.5 * terms["offset"] + 3.0 * terms["img_center"]
    assert terms["loss"].item() == pytest.approx(weighted.item(), rel=1e-6)


def test_detection_loss_with_learned_uncertainty_and_per_view_image_terms():
    """TrackTacular's form: 10 e^-s L + s for centre and offset (s learned, from 0), image terms / V."""
    b, v, y, x, h, w = 1, 4, 5, 5, 4, 4
    heatmap = torch.zeros(b, 1, y, x)
    heatmap[0, 0, 2, 2] = 1.0
    img = torch.zeros(b, v, 1, h, w)
    img[0, 1, 0, 1, 1] = 1.0
    outputs = {"center": torch.randn(b, 1, y, x), "offset": torch.randn(b, 2, y, x), "img_center": torch.randn(b * v, 1, h, w)}
    batch = {
        "images": torch.zeros(b, v, 3, 16, 16),
        "target_center": heatmap,
        "target_offset": torch.rand(b, 2, 2),
        "target_index": torch.tensor([[12, 3]]),
        "target_mask": torch.tensor([[True, True]]),
        "target_img_center": img,
    }
    loss = DetectionLoss(w_center=10.0, w_offset=10.0, learned_uncertainty=True, image_per_view=True)
    assert sorted(n for n, _ in loss.named_parameters()) == ["log_variance.center", "log_variance.offset"]
    plain = DetectionLoss()(outputs, batch)
    terms = loss(outputs, batch)
    assert terms["img_center"].item() == pytest.approx(plain["img_center"].item() / v, rel=1e-6)
    at_zero = 10 * plain["center"] + 10 * plain["offset"] + plain["img_center"] / v  # e^0 = 1, s = 0
    assert terms["loss"].item() == pytest.approx(at_zero.item(), rel=1e-6)
    with torch.no_grad():
        loss.log_variance["center"].fill_(math.log(2.0))
    moved = 5 * plain["center"] + math.log(2.0) + 10 * plain["offset"] + plain["img_center"] / v
    terms = loss(outputs, batch)
    assert terms["loss"].item() == pytest.approx(moved.item(), rel=1e-6)
    terms["loss"].backward()
    assert loss.log_variance["center"].grad is not None  # the weights are learned


def test_detection_loss_without_image_outputs_has_bev_terms_only():
    batch = {
        "target_center": torch.zeros(1, 1, 4, 4),
        "target_offset": torch.zeros(1, 2, 2),
        "target_index": torch.zeros(1, 2, dtype=torch.long),
        "target_mask": torch.zeros(1, 2, dtype=torch.bool),
        "target_img_center": torch.zeros(1, 2, 1, 4, 4),
        "target_img_foot": torch.zeros(1, 2, 1, 4, 4),
    }
    outputs = {"center": torch.zeros(1, 1, 4, 4, requires_grad=True), "offset": torch.zeros(1, 2, 4, 4)}
    terms = DetectionLoss()(outputs, batch)
    assert set(terms) == {"center", "offset", "loss"}
    terms["loss"].backward()
    assert outputs["center"].grad is not None
