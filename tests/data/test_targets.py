"""BEV and image-view target encoding, checked against hand-worked cells and the Gaussian formula."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from pvhdet.data.targets import encode_bev_targets, encode_image_targets, gaussian_heatmap
from tests.helpers import TARGET_BEV as BEV


def gaussian_reference(shape: tuple[int, int], cx: int, cy: int, sigma: float) -> np.ndarray:
    """Independent per-cell evaluation of the truncated Gaussian."""
    out = np.zeros(shape)
    for iy in range(shape[0]):
        for ix in range(shape[1]):
            d2 = (ix - cx) ** 2 + (iy - cy) ** 2
            if d2 <= (3 * sigma) ** 2:
                out[iy, ix] = math.exp(-d2 / (2 * sigma**2))
    return out


def test_gaussian_matches_formula_and_peaks_at_one():
    heatmap = gaussian_heatmap((10, 12), np.array([[5, 4]]), sigma=1.5)
    assert heatmap[4, 5] == 1.0 and heatmap.dtype == np.float32
    np.testing.assert_allclose(heatmap, gaussian_reference((10, 12), 5, 4, 1.5), atol=1e-6)
    # truncation: (ix, iy) = (5 + 4, 4 + 2) is sqrt(20) = 4.47 <= 4.5 cells away, (5 + 4, 4 + 3) is 5 > 4.5
    assert heatmap[6, 9] > 0 and heatmap[7, 9] == 0


def test_gaussians_max_combine_and_clip_at_border():
    # centres (0, 0) and (2, 0): at (1, 0) both give exp(-1 / 2) = 0.607 (the max, not the sum);
    # a centre 2 cells off the map draws its visible tail, one 4 cells off (> 3 sigma) nothing
    heatmap = gaussian_heatmap((6, 6), np.array([[0, 0], [2, 0], [-2, 5], [-4, 3]]), sigma=1.0)
    assert heatmap[0, 0] == 1.0 and heatmap[0, 2] == 1.0
    assert heatmap[0, 1] == pytest.approx(math.exp(-0.5))
    np.testing.assert_allclose(heatmap[5, :2], [math.exp(-4 / 2), math.exp(-9 / 2)], rtol=1e-6)  # tail of (-2, 5)
    expected = np.maximum(gaussian_reference((6, 6), 0, 0, 1.0), gaussian_reference((6, 6), 2, 0, 1.0))
    expected = np.maximum(expected, gaussian_reference((6, 6), -2, 5, 1.0))
    np.testing.assert_allclose(heatmap, expected, atol=1e-6)
    with pytest.raises(ValueError, match="sigma"):
        gaussian_heatmap((6, 6), np.array([[0, 0]]), sigma=0.0)


def test_encode_bev_peak_cell_and_offset_by_hand():
    # (1.234, 5.678) m: ix = floor((1.234 + 3) / 0.1) = floor(42.34) = 42, iy = floor((5.678 + 9) / 0.1)
    # = floor(146.78) = 146, offset (0.34, 0.78). (10, 0) is off the 6 m wide grid; the NaN row too.
    xy = np.array([[1.234, 5.678], [10.0, 0.0], [np.nan, 1.0]])
    t = encode_bev_targets(xy, BEV, sigma_cells=1.0, max_objects=4)
    assert t["target_center"].shape == (1, 180, 60)
    peak = int(t["target_center"].flatten().argmax())
    assert divmod(peak, 60) == (146, 42)
    assert t["target_center"][0, 146, 42].item() == 1.0
    assert t["target_mask"].tolist() == [True, False, False, False]
    assert t["target_index"][0].item() == 146 * 60 + 42
    np.testing.assert_allclose(t["target_offset"][0].numpy(), [0.34, 0.78], atol=1e-5)
    assert t["target_offset"].dtype == torch.float32 and t["target_index"].dtype == torch.int64


def test_encode_bev_too_many_people_raises():
    with pytest.raises(ValueError, match="max_objects"):
        encode_bev_targets(np.array([[0.0, 0.0], [1.0, 1.0]]), BEV, sigma_cells=1.0, max_objects=1)
    with pytest.raises(ValueError, match="N x 2"):
        encode_bev_targets(np.zeros((3, 3)), BEV, sigma_cells=1.0, max_objects=4)


def test_image_targets_centre_and_foot_by_hand():
    # box (10, 20, 30, 100) on a 128 x 64 image, stride 4: u = 20 -> (20.5) / 4 - 0.5 = 4.625 -> col 5;
    # centre v = 60 -> 14.625 -> row 15; foot v = ymax = 100 -> 24.625 -> row 25; head v = ymin = 20 -> row 5.
    boxes = np.array([[10.0, 20.0, 30.0, 100.0], [np.nan] * 4, [500.0, 10.0, 520.0, 50.0]])
    t = encode_image_targets(boxes, image_size=(128, 64), stride=4, sigma=1.0)
    centre, foot = t["target_img_center"], t["target_img_foot"]
    assert centre.shape == foot.shape == (1, 32, 16)
    assert divmod(int(centre.flatten().argmax()), 16) == (15, 5)
    assert divmod(int(foot.flatten().argmax()), 16) == (25, 5)
    assert foot[0, 25, 5].item() == 1.0 and foot[0, 5, 5].item() == 0.0  # the foot is not at ymin
    # the off-image box (x 500-520 on a 64 px wide image) drew nothing: one peak per map
    assert int((centre == 1.0).sum()) == 1 and int((foot == 1.0).sum()) == 1
    assert encode_image_targets(boxes, (130, 66), 4, 1.0)["target_img_foot"].shape == (1, 33, 17)
