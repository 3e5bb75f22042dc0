"""Source ``boxes``: filled annotation boxes as silhouettes, the oracle / upper bound on person
coverage (see :mod:`pvhdet.data.box_pixels` for how boxes map to mask pixels)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from pvhdet.data.box_pixels import fill_boxes, scale_boxes
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.masks import mask_size


def box_masks(index: DatasetIndex, todo: Sequence[tuple[int, int]]) -> Iterator[tuple[int, int, np.ndarray]]:
    """Source ``boxes``: the filled annotation boxes of each ``(view, frame)`` at the mask size."""
    size = mask_size(index)
    by_frame: dict[int, list[int]] = {}
    for view, frame in todo:
        by_frame.setdefault(frame, []).append(view)
    for frame, views in sorted(by_frame.items()):
        extents = scale_boxes(index.annotation(frame).boxes, index.layout.calibration_size, size)  # N x V x 4
        for view in views:
            yield view, frame, fill_boxes(extents[:, view], size)
