"""Annotation boxes scaled to other image sizes keep the area they covered."""

from __future__ import annotations

import numpy as np

from pvhdet.data.box_pixels import fill_boxes, scale_boxes


def test_scale_boxes_keeps_covered_area():
    # A box covering pixels 10..19 x 4..7 at calibration size covers [9.5, 19.5] x [3.5, 7.5];
    # at half size that area is [4.5, 9.5] x [1.5, 3.5] in pixel-centre coordinates.
    extent = scale_boxes(np.array([[10.0, 4.0, 19.0, 7.0]]), (100, 200), (50, 100))
    assert np.allclose(extent, [[4.5, 1.5, 9.5, 3.5]])
    mask = fill_boxes(extent, (50, 100))
    assert np.array_equal(np.argwhere(mask.any(0)).ravel(), np.arange(5, 10))
    assert np.array_equal(np.argwhere(mask.any(1)).ravel(), np.arange(2, 4))
    assert np.isnan(scale_boxes(np.full((1, 4), np.nan), (100, 200), (50, 100))).all()
