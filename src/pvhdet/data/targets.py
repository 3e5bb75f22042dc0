"""Training targets: the BEV centre heatmap with sub-cell offsets, and the image-view heatmaps.

BEV (CenterNet style, on a :class:`~pvhdet.geometry.WorldGrid` ``bev``): a person at world ``xy``
has continuous cell coordinate ``c = bev.cell_from_world(xy)`` = (ix, iy); its centre cell is
``floor(c)`` and its offset ``c - floor(c)`` in [0, 1), channel order (dx, dy). A Gaussian with peak
exactly 1.0 is drawn at the centre cell (:func:`gaussian_heatmap`); decoding inverts this with
``bev.world_from_cell(floor_cell + offset)`` (see :func:`pvhdet.models.decode.decode_bev`).

Image view: Gaussians at each box's centre and at its foot, the bottom centre
``((xmin + xmax) / 2, ymax)`` (``ymax`` is the foot; EarlyBird's ``ymin`` is the head); and the
person mask averaged over each feature pixel's ``stride x stride`` input pixels (the silhouette
head's target, :func:`encode_silhouette_target`).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import Tensor

from pvhdet.geometry import WorldGrid


def gaussian_heatmap(shape: tuple[int, int], centres: np.ndarray, sigma: float) -> np.ndarray:
    """Y x X float32 map: the max over ``centres`` (N x 2 integer cells (ix, iy)) of
    ``exp(-d^2 / (2 sigma^2))``, ``d`` the distance in cells to the centre, so each centre cell is
    exactly 1.0. Cells with ``d > 3 sigma`` get nothing from that centre (truncation). The part of a
    Gaussian that falls outside the map is dropped, so a centre off the map only draws its visible
    tail. One stamp is computed and max-combined at each centre (the targets of every sample are
    drawn with it, so it is vectorised rather than evaluated per cell)."""
    if not sigma > 0:
        raise ValueError(f"sigma must be > 0, got {sigma}")
    ny, nx = shape
    r = int(math.floor(3.0 * sigma))
    d = np.arange(-r, r + 1, dtype=np.float32)
    d2 = d[:, None] ** 2 + d[None, :] ** 2  # (2r+1) x (2r+1)
    stamp = np.where(d2 <= (3.0 * sigma) ** 2, np.exp(-d2 / np.float32(2.0 * sigma**2)), np.float32(0.0)).astype(np.float32)
    m = 2 * r  # margin: a centre up to r cells off the map still reaches it
    canvas = np.zeros((ny + 2 * m, nx + 2 * m), dtype=np.float32)  # cell (ix, iy) at [iy + m, ix + m]
    for ix, iy in np.asarray(centres, dtype=np.int64).reshape(-1, 2):
        if -r <= ix < nx + r and -r <= iy < ny + r:  # else no part of it is on the map
            window = canvas[iy + m - r : iy + m + r + 1, ix + m - r : ix + m + r + 1]
            np.maximum(window, stamp, out=window)
    return np.ascontiguousarray(canvas[m : m + ny, m : m + nx])


def encode_bev_targets(xy: np.ndarray, bev: WorldGrid, sigma_cells: float, max_objects: int) -> dict[str, Tensor]:
    """Encode the people at world ``xy`` (N x 2 metres) as BEV targets on ``bev``.

    Returns (M = ``max_objects``, Y x X = ``bev.shape``):
      - ``target_center``  1 x Y x X float32, Gaussians (``sigma_cells`` in cells) at the centre cells;
      - ``target_offset``  M x 2 float32, (dx, dy) = c - floor(c) in [0, 1) for the first entries;
      - ``target_index``   M int64, ``iy * X + ix`` of the centre cell (0 where unused);
      - ``target_mask``    M bool, True for the entries that hold a person.
    People whose centre cell ``floor(c)`` is off the grid (and rows containing NaN) are skipped.
    Raises ValueError when more than ``max_objects`` people remain.
    """
    xy = np.asarray(xy, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy must be N x 2 world metres, got shape {xy.shape}")
    if max_objects < 0:
        raise ValueError(f"max_objects must be >= 0, got {max_objects}")
    cell = bev.cell_from_world(xy)  # N x 2 (ix, iy), continuous
    centre = np.floor(cell)  # N x 2
    inside = (centre[:, 0] >= 0) & (centre[:, 0] < bev.nx) & (centre[:, 1] >= 0) & (centre[:, 1] < bev.ny)
    cell, centre = cell[inside], centre[inside].astype(np.int64)
    if len(centre) > max_objects:
        raise ValueError(f"{len(centre)} people on the BEV grid exceed max_objects={max_objects}")

    heatmap = torch.from_numpy(gaussian_heatmap(bev.shape, centre, sigma_cells))  # Y x X
    n = len(centre)
    offset = torch.zeros(max_objects, 2, dtype=torch.float32)
    offset[:n] = torch.from_numpy(cell - centre).float()
    offset_index = torch.zeros(max_objects, dtype=torch.int64)
    offset_index[:n] = torch.from_numpy(centre[:, 1] * bev.nx + centre[:, 0])
    offset_mask = torch.zeros(max_objects, dtype=torch.bool)
    offset_mask[:n] = True
    return {"target_center": heatmap[None], "target_offset": offset, "target_index": offset_index, "target_mask": offset_mask}


def feature_pixel(uv: np.ndarray, stride: int) -> np.ndarray:
    """Image pixel coordinates N x 2 -> nearest feature-map pixel N x 2 (int64) at ``stride``.

    Half-pixel convention (pixel centres at integers on both maps): ``u_f = (u + 0.5) / stride - 0.5``,
    then rounded half up.
    """
    uv_f = (np.asarray(uv, dtype=np.float64) + 0.5) / stride - 0.5
    return np.floor(uv_f + 0.5).astype(np.int64)


def encode_image_targets(boxes: np.ndarray, image_size: tuple[int, int], stride: int, sigma: float) -> dict[str, Tensor]:
    """Encode one view's person boxes as image-view heatmaps on the stride-``stride`` feature map.

    ``boxes`` is N x 4 (xmin, ymin, xmax, ymax) in input-image pixels of an image of ``image_size``
    (H, W). Returns ``target_img_center`` and ``target_img_foot``, each 1 x ceil(H/stride) x
    ceil(W/stride) float32 (the output size of a ResNet stem at that stride), with a Gaussian of
    ``sigma`` feature pixels (fixed, not scaled with the box size) at the box centre
    ((xmin+xmax)/2, (ymin+ymax)/2) and at the foot ((xmin+xmax)/2, ymax) respectively, placed at
    the nearest feature pixel (:func:`feature_pixel`). Rows with any NaN (not visible) are skipped,
    and so is each point whose feature pixel falls outside the map.
    """
    boxes = np.asarray(boxes, dtype=np.float64)
    if boxes.ndim != 2 or boxes.shape[1] != 4:
        raise ValueError(f"boxes must be N x 4 (xmin, ymin, xmax, ymax), got shape {boxes.shape}")
    if stride < 1:
        raise ValueError(f"stride must be >= 1, got {stride}")
    height, width = image_size
    hf, wf = -(-height // stride), -(-width // stride)
    boxes = boxes[~np.isnan(boxes).any(axis=1)]
    u = (boxes[:, 0] + boxes[:, 2]) / 2.0
    points = {
        "target_img_center": np.stack([u, (boxes[:, 1] + boxes[:, 3]) / 2.0], axis=-1),  # N x 2
        "target_img_foot": np.stack([u, boxes[:, 3]], axis=-1),  # N x 2
    }
    out = {}
    for name, uv in points.items():
        cells = feature_pixel(uv, stride)  # N x 2
        on_map = (cells[:, 0] >= 0) & (cells[:, 0] < wf) & (cells[:, 1] >= 0) & (cells[:, 1] < hf)
        out[name] = torch.from_numpy(gaussian_heatmap((hf, wf), cells[on_map], sigma))[None]  # 1 x H/s x W/s
    return out


def encode_silhouette_target(mask: np.ndarray, stride: int) -> Tensor:
    """A view's person mask at the input size (float H x W in [0, 1], H and W multiples of
    ``stride``) -> 1 x H/stride x W/stride float32: the mean of each feature pixel's
    ``stride x stride`` input pixels (the share of it that is person)."""
    mask = np.asarray(mask, dtype=np.float32)
    if mask.ndim != 2 or mask.shape[0] % stride or mask.shape[1] % stride:
        raise ValueError(f"mask must be H x W with H and W multiples of the stride {stride}, got shape {mask.shape}")
    h, w = mask.shape[0] // stride, mask.shape[1] // stride
    return torch.from_numpy(mask.reshape(h, stride, w, stride).mean(axis=(1, 3)))[None]
