"""The load-time silhouette error model (misses, boundary error, false blobs, blur), by hand-made masks."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pvhdet.data.box_pixels import fill_boxes
from pvhdet.data.mask_errors import MaskErrorModel


def grid_of_people(rng, n_rows=6, n_cols=10, size=(120, 200)):
    """A mask of non-overlapping filled boxes (value 1) and their extents; two rows not visible."""
    h, w = size[0] // n_rows, size[1] // n_cols
    corners = [(c * w, r * h) for r in range(n_rows) for c in range(n_cols)]
    boxes = np.array([[x + 2, y + 2, x + w - 3, y + h - 3] for x, y in corners], float)
    boxes += rng.uniform(-0.4, 0.4, boxes.shape)
    mask = fill_boxes(boxes, size).astype(np.float32) / 255
    boxes[:2] = np.nan
    return mask, boxes


def test_zero_strength_returns_input_exactly():
    rng = np.random.default_rng(0)
    mask, boxes = grid_of_people(rng)
    mask = np.clip(mask + rng.uniform(0, 0.3, mask.shape), 0, 1)  # float64: a float32 copy would differ
    for model in (MaskErrorModel(), MaskErrorModel.preset("none"), MaskErrorModel(fp_blob_size=0.3, seed=5)):
        out = model(mask, boxes, rng)
        assert out.dtype == mask.dtype and np.array_equal(out, mask)


def test_miss_prob_drops_that_share_of_people():
    p, dropped, total = 0.3, 0, 0
    model = MaskErrorModel(miss_prob=p, seed=1)
    rng = np.random.default_rng(1)
    for image in range(100):
        mask, boxes = grid_of_people(rng)
        out = model(mask, boxes, model.generator(image))
        for box in boxes[np.isfinite(boxes).all(1)]:
            region = out[fill_boxes(box[None], mask.shape) > 0]
            assert region.max() == region.min(), "a person is either dropped entirely or kept entirely"
            dropped += region.max() == 0
            total += 1
    share = dropped / total
    tolerance = 4 * np.sqrt(p * (1 - p) / total)
    print(f"\nmiss_prob {p}: dropped {dropped} of {total} people ({share:.3f})")
    assert abs(share - p) <= tolerance


def test_missed_person_keeps_pixels_of_overlapping_kept_person():
    size = (20, 30)
    a, b = np.array([2.0, 2.0, 14.0, 17.0]), np.array([10.0, 4.0, 25.0, 18.0])
    mask = (fill_boxes(np.stack([a, b]), size) > 0).astype(np.float32)
    in_a, in_b = fill_boxes(a[None], size) > 0, fill_boxes(b[None], size) > 0
    expected = {
        "none": mask,
        "a": mask * ~(in_a & ~in_b),
        "b": mask * ~(in_b & ~in_a),
        "both": np.zeros(size, np.float32),
    }
    model = MaskErrorModel(miss_prob=0.5)
    seen = set()
    for k in range(60):
        out = model(mask, np.stack([a, b, np.full(4, np.nan)]), model.generator(k))
        match = [name for name, e in expected.items() if np.array_equal(out, e)]
        assert len(match) == 1
        seen.add(match[0])
    assert seen == set(expected)


def test_dilation_and_erosion_use_a_disc_of_the_sampled_radius():
    point = np.zeros((15, 15), np.float32)
    point[7, 7] = 1.0
    out = MaskErrorModel(erode_dilate_px=3.0)(point, np.zeros((0, 4)))
    rr, cc = np.mgrid[0:15, 0:15]
    assert np.array_equal(out > 0, (rr - 7) ** 2 + (cc - 7) ** 2 <= 9)
    square = np.zeros((15, 15), np.float32)
    square[3:10, 4:11] = 1.0  # 7 x 7
    eroded = MaskErrorModel(erode_dilate_px=-1.0)(square, np.zeros((0, 4)))
    assert np.argwhere(eroded > 0).min(0).tolist() == [4, 5] and np.argwhere(eroded > 0).max(0).tolist() == [8, 9]


def test_false_positive_blobs_follow_the_rate():
    rate, n_images = 3.0, 200
    model = MaskErrorModel(false_positive_rate=rate, fp_blob_size=0.06)
    counts = []
    for k in range(n_images):
        out = model(np.zeros((200, 300), np.float32), np.zeros((0, 4)), model.generator(k))
        counts.append(cv2.connectedComponents((out > 0).astype(np.uint8))[0] - 1)
    assert abs(np.mean(counts) - rate) <= 4 * np.sqrt(rate / n_images) + 0.1  # + overlaps merging blobs


def test_blur_spreads_mass_and_validation():
    point = np.zeros((31, 31), np.float32)
    point[15, 15] = 1.0
    out = MaskErrorModel(blur_sigma=2.0)(point, np.zeros((0, 4)))
    assert abs(out.sum() - 1.0) < 1e-3 and out.max() < 0.1 and out[15, 15] == out.max()
    with pytest.raises(ValueError, match="miss_prob"):
        MaskErrorModel(miss_prob=1.5)
    with pytest.raises(ValueError, match="boxes"):
        MaskErrorModel(miss_prob=0.5)(point, np.zeros((3, 5)))
    with pytest.raises(ValueError, match="preset"):
        MaskErrorModel.preset("sam_like")
