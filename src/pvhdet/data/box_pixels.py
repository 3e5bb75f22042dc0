"""Annotation boxes in other images' pixels: scaling, rasterising, filling.

Annotation boxes are pixel-inclusive integer-like ``(xmin, ymin, xmax, ymax)`` in calibration
pixels: pixel ``xmin`` through pixel ``xmax`` belong to the person, ``ymax`` is the foot row.
:func:`scale_boxes` turns them into continuous *extents* in another image's pixel-centre
coordinates (the convention of :mod:`pvhdet.geometry.camera`: resizing by ``s`` maps
``u -> (u + 0.5) s - 0.5``), so the extent of a box covers exactly the area of the pixels it
covered at calibration size. :func:`box_slices` rasterises an extent conservatively (every pixel
the extent overlaps), so each visible person's foot point is inside its filled box at any scale.
"""

from __future__ import annotations

import math

import numpy as np


def scale_boxes(boxes: np.ndarray, from_size: tuple[int, int], to_size: tuple[int, int]) -> np.ndarray:
    """Pixel-inclusive boxes ... x 4 at ``from_size`` -> extents ... x 4 at ``to_size`` (NaN stays NaN).

    Sizes are (H, W). A box covering pixels ``x0..x1`` covers ``[x0 - 0.5, x1 + 0.5]``; that
    interval is mapped with ``u -> (u + 0.5) s - 0.5``, giving ``[x0 s - 0.5, (x1 + 1) s - 0.5]``.
    """
    boxes = np.asarray(boxes, dtype=np.float64)
    if boxes.shape[-1] != 4:
        raise ValueError(f"boxes must have 4 values in the last axis, got shape {boxes.shape}")
    sy = to_size[0] / from_size[0]
    sx = to_size[1] / from_size[1]
    scale = np.array([sx, sy, sx, sy])
    offset = np.array([0.0, 0.0, 1.0, 1.0])
    return (boxes + offset) * scale - 0.5


def box_slices(extent: np.ndarray, size: tuple[int, int]) -> tuple[slice, slice] | None:
    """Rows and columns of the pixels that overlap ``extent`` (x0, y0, x1, y1), clipped to ``size``.

    Pixel ``c`` spans ``(c - 0.5, c + 0.5)``; it is covered when that open interval meets
    ``[x0, x1]``. Returns None for a NaN extent or one entirely outside the image.
    """
    if not np.isfinite(extent).all():
        return None
    x0, y0, x1, y1 = (float(e) for e in extent)
    c0 = max(math.floor(x0 - 0.5) + 1, 0)
    c1 = min(math.ceil(x1 + 0.5) - 1, size[1] - 1)
    r0 = max(math.floor(y0 - 0.5) + 1, 0)
    r1 = min(math.ceil(y1 + 0.5) - 1, size[0] - 1)
    if c0 > c1 or r0 > r1:
        return None
    return slice(r0, r1 + 1), slice(c0, c1 + 1)


def fill_boxes(extents: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """uint8 H x W mask: 255 on every pixel any of the N x 4 ``extents`` overlaps, else 0."""
    mask = np.zeros(size, dtype=np.uint8)
    for extent in extents:
        region = box_slices(extent, size)
        if region is not None:
            mask[region] = 255
    return mask
