"""Offline background subtraction (MOG2/KNN) against exact masks on the toy rig, and its clean-up."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.data.formats import load_index
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.silhouettes import compute_silhouettes
from pvhdet.silhouettes.background import clean_foreground
from tests.toy_rig import IMG_SIZE, LAYOUT, build_dataset


@pytest.mark.parametrize("method", ["mog2", "knn"])
def test_background_subtraction_iou_against_ground_truth(tmp_path, method):
    gt = build_dataset(tmp_path, frames=30, people=5, seed=2)
    index = load_index(tmp_path, LAYOUT)
    assert compute_silhouettes(index, "background", progress=False, method=method) == 2 * 30
    inter = union = 0
    per_frame = []
    for (v, f), truth in gt.items():
        pred = read_mask(silhouette_path(tmp_path, LAYOUT, "background", v, f), IMG_SIZE) > 0.5
        i, u = (pred & truth).sum(), (pred | truth).sum()
        inter, union = inter + i, union + u
        per_frame.append(i / max(u, 1))
    iou = inter / union
    first = np.round(per_frame[:3], 3).tolist()
    print(f"\nbackground ({method}) vs ground truth: pooled IoU {iou:.3f}, mean per-image {np.mean(per_frame):.3f}, first {first}")
    assert iou >= 0.6
    assert min(per_frame[:3]) >= 0.4  # the warm-up pass gives the first frames a model too
    assert compute_silhouettes(index, "background", progress=False) == 0  # everything exists: nothing to do


def test_clean_foreground_drops_shadows_specks_and_fills_holes():
    raw = np.zeros((40, 40), np.uint8)
    raw[5:30, 5:20] = 255  # a person ...
    raw[15:17, 11:13] = 0  # ... with a 2 x 2 hole
    raw[34, 34] = 255  # a one-pixel speck
    raw[20:35, 22:38] = 127  # a shadow
    out = clean_foreground(raw, open_px=3, close_px=5)
    expected = np.zeros_like(raw)
    expected[5:30, 5:20] = 255
    expected[[5, 5, 29, 29], [5, 19, 5, 19]] = 0  # opening by the 3 x 3 cross cuts the corners
    assert np.array_equal(out, expected)
