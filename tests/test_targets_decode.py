"""BEV / image target encoding and BEV decoding, checked against hand-worked cells and formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from pvhdet.data.targets import draw_gaussian, encode_bev_targets, encode_image_targets
from pvhdet.geometry import WorldGrid
from pvhdet.models.decode import decode_bev

# Wildtrack-like BEV: origin (-3, -9) m, 10 cm cells, 60 x 180.
BEV = WorldGrid(origin=(-3.0, -9.0), cell=0.1, nx=60, ny=180)


def gaussian_reference(shape: tuple[int, int], cx: int, cy: int, sigma: float) -> np.ndarray:
    """Independent per-cell evaluation of the truncated Gaussian."""
    out = np.zeros(shape)
    for iy in range(shape[0]):
        for ix in range(shape[1]):
            d2 = (ix - cx) ** 2 + (iy - cy) ** 2
            if d2 <= (3 * sigma) ** 2:
                out[iy, ix] = math.exp(-d2 / (2 * sigma**2))
    return out


def test_draw_gaussian_matches_formula_and_peaks_at_one():
    heatmap = torch.zeros(10, 12)
    draw_gaussian(heatmap, centre_ix=5, centre_iy=4, sigma=1.5)
    assert heatmap[4, 5].item() == 1.0
    np.testing.assert_allclose(heatmap.numpy(), gaussian_reference((10, 12), 5, 4, 1.5), atol=1e-6)
    # truncation: (ix, iy) = (5 + 4, 4 + 2) is sqrt(20) = 4.47 <= 4.5 cells away, (5 + 4, 4 + 3) is 5 > 4.5
    assert heatmap[6, 9] > 0 and heatmap[7, 9] == 0


def test_draw_gaussian_max_combines_and_clips_at_border():
    heatmap = torch.zeros(6, 6)
    heatmap[0, 2] = 0.9  # the Gaussian gives exp(-4 / 2) = 0.135 there: keeps 0.9
    heatmap[0, 1] = 0.1  # the Gaussian gives exp(-1 / 2) = 0.607 there: takes it
    draw_gaussian(heatmap, centre_ix=0, centre_iy=0, sigma=1.0)
    assert heatmap[0, 2].item() == pytest.approx(0.9)
    assert heatmap[0, 1].item() == pytest.approx(math.exp(-0.5))
    assert heatmap[0, 0].item() == 1.0
    with pytest.raises(ValueError, match="sigma"):
        draw_gaussian(heatmap, 0, 0, sigma=0.0)


def test_encode_bev_peak_cell_and_offset_by_hand():
    # (1.234, 5.678) m: ix = floor((1.234 + 3) / 0.1) = floor(42.34) = 42, iy = floor((5.678 + 9) / 0.1)
    # = floor(146.78) = 146, offset (0.34, 0.78). (10, 0) is off the 6 m wide grid; the NaN row too.
    xy = np.array([[1.234, 5.678], [10.0, 0.0], [np.nan, 1.0]])
    t = encode_bev_targets(xy, BEV, sigma_cells=1.0, max_objects=4)
    assert t["heatmap"].shape == (1, 180, 60)
    peak = int(t["heatmap"].flatten().argmax())
    assert divmod(peak, 60) == (146, 42)
    assert t["heatmap"][0, 146, 42].item() == 1.0
    assert t["offset_mask"].tolist() == [True, False, False, False]
    assert t["offset_index"][0].item() == 146 * 60 + 42
    np.testing.assert_allclose(t["offset"][0].numpy(), [0.34, 0.78], atol=1e-5)
    assert t["offset"].dtype == torch.float32 and t["offset_index"].dtype == torch.int64


def test_encode_bev_too_many_people_raises():
    with pytest.raises(ValueError, match="max_objects"):
        encode_bev_targets(np.array([[0.0, 0.0], [1.0, 1.0]]), BEV, sigma_cells=1.0, max_objects=1)
    with pytest.raises(ValueError, match="N x 2"):
        encode_bev_targets(np.zeros((3, 3)), BEV, sigma_cells=1.0, max_objects=4)


def perfect_head_outputs(targets: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """Logits reproducing the target heatmap and an offset map holding the target offsets."""
    logits = torch.logit(targets["heatmap"].clamp(1e-4, 1 - 1e-4))[None]  # 1 x 1 x Y x X
    offset = torch.zeros(1, 2, BEV.ny * BEV.nx)
    mask = targets["offset_mask"]
    offset[0][:, targets["offset_index"][mask]] = targets["offset"][mask].T
    return logits, offset.view(1, 2, BEV.ny, BEV.nx)


def test_encode_decode_round_trip_below_one_millimetre():
    xy = np.array([[1.234, 5.678], [-2.951, -8.999], [2.95, 8.95], [0.0, 0.0], [0.5, 0.05]])
    logits, offset = perfect_head_outputs(encode_bev_targets(xy, BEV, sigma_cells=1.0, max_objects=8))
    (det,) = decode_bev(logits, offset, BEV)
    assert det["xy"].shape == (5, 2) and det["xy"].dtype == torch.float64
    got = det["xy"].numpy()
    for p in xy:
        assert np.min(np.linalg.norm(got - p, axis=1)) < 1e-3
    assert torch.all(det["score"][:-1] >= det["score"][1:])


def test_decode_nms_topk_threshold():
    logits = torch.full((2, 1, 180, 60), -10.0)
    logits[0, 0, 10, 10] = 3.0  # a peak ...
    logits[0, 0, 10, 11] = 2.0  # ... and its weaker neighbour: suppressed by the 3x3 NMS
    logits[0, 0, 50, 30] = 1.0
    logits[0, 0, 90, 40] = 0.0  # sigmoid 0.5
    logits[0, 0, 120, 5] = -1.0  # sigmoid 0.27 < 0.4: below the threshold
    offset = torch.zeros(2, 2, 180, 60)
    dets = decode_bev(logits, offset, BEV)
    # cell (iy, ix) with zero offset is at x = -3 + 0.1 ix, y = -9 + 0.1 iy
    np.testing.assert_allclose(dets[0]["xy"].numpy(), [[-2.0, -8.0], [0.0, -4.0], [1.0, 0.0]], atol=1e-9)
    np.testing.assert_allclose(dets[0]["score"].numpy(), torch.sigmoid(torch.tensor([3.0, 1.0, 0.0])).numpy())
    assert len(dets[1]["xy"]) == 0
    assert len(decode_bev(logits, offset, BEV, k=2)[0]["xy"]) == 2


def test_decode_nan_logits_are_no_detection_and_nan_offsets_go_to_cell_centre():
    logits = torch.full((1, 1, 180, 60), float("nan"))
    offset = torch.zeros(1, 2, 180, 60)
    assert len(decode_bev(logits, offset, BEV)[0]["xy"]) == 0
    logits[0, 0, 20, 30] = 2.0  # a real peak next to NaN cells must survive NMS
    offset[0, :, 20, 30] = float("nan")
    (det,) = decode_bev(logits, offset, BEV, threshold=0.0)
    np.testing.assert_allclose(det["xy"].numpy(), [[-3.0 + 3.05, -9.0 + 2.05]], atol=1e-9)


def test_decode_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="offset"):
        decode_bev(torch.zeros(1, 1, 180, 60), torch.zeros(1, 2, 180, 61), BEV)
    with pytest.raises(ValueError, match="BEV grid"):
        decode_bev(torch.zeros(1, 1, 10, 10), torch.zeros(1, 2, 10, 10), BEV)


def test_image_targets_centre_and_foot_by_hand():
    # box (10, 20, 30, 100) on a 128 x 64 image, stride 4: u = 20 -> (20.5) / 4 - 0.5 = 4.625 -> col 5;
    # centre v = 60 -> 14.625 -> row 15; foot v = ymax = 100 -> 24.625 -> row 25; head v = ymin = 20 -> row 5.
    boxes = np.array([[10.0, 20.0, 30.0, 100.0], [np.nan] * 4, [500.0, 10.0, 520.0, 50.0]])
    t = encode_image_targets(boxes, image_size=(128, 64), stride=4, sigma=1.0)
    centre, foot = t["img_center_heatmap"], t["img_foot_heatmap"]
    assert centre.shape == foot.shape == (1, 32, 16)
    assert divmod(int(centre.flatten().argmax()), 16) == (15, 5)
    assert divmod(int(foot.flatten().argmax()), 16) == (25, 5)
    assert foot[0, 25, 5].item() == 1.0 and foot[0, 5, 5].item() == 0.0  # the foot is not at ymin
    # the off-image box (x 500-520 on a 64 px wide image) drew nothing: one peak per map
    assert int((centre == 1.0).sum()) == 1 and int((foot == 1.0).sum()) == 1
    assert encode_image_targets(boxes, (130, 66), 4, 1.0)["img_foot_heatmap"].shape == (1, 33, 17)
