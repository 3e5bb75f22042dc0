"""Ground-plane pictures: predicted heatmaps, localisation maps (after NMS + threshold), ground truth.

Every map is drawn with ``imshow(origin="lower", extent=bev.extent)``: the horizontal axis is
world x in metres, the vertical axis world y, so a pixel of a BEV tensor ``[iy, ix]`` appears at
the world position of that cell and detections can be overplotted in metres directly.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pvhdet.data.targets import encode_bev_targets
from pvhdet.geometry import WorldGrid
from pvhdet.viz.save import save_figure


def ground_truth_map(xy: np.ndarray, bev: WorldGrid, sigma_cells: float = 1.0) -> np.ndarray:
    """The training target heatmap (Y x X) of world positions ``xy`` (N x 2 metres)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    inside = bev.contains(xy)
    return encode_bev_targets(xy[inside], bev, sigma_cells, max(1, int(inside.sum())))["target_center"][0].numpy()


def localisation_map(xy: np.ndarray, bev: WorldGrid) -> np.ndarray:
    """Binary Y x X map with a 1 at the cell of each detection (the paper's localisation map)."""
    out = np.zeros(bev.shape, dtype=np.float32)
    cells = np.floor(bev.cell_from_world(np.asarray(xy).reshape(-1, 2))).astype(int)
    ok = (cells[:, 0] >= 0) & (cells[:, 0] < bev.nx) & (cells[:, 1] >= 0) & (cells[:, 1] < bev.ny)
    out[cells[ok, 1], cells[ok, 0]] = 1.0
    return out


def show_map(ax, grid_map: np.ndarray, bev: WorldGrid, title: str, cmap: str = "viridis", vmax: float | None = None) -> None:
    """Draw a Y x X map in world metres (x right, y up)."""
    ax.imshow(grid_map, origin="lower", extent=bev.extent, cmap=cmap, vmin=0.0, vmax=vmax, interpolation="nearest")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)


def comparison_figure(
    bev: WorldGrid,
    gt_xy: np.ndarray,
    rows: Sequence[tuple[str, np.ndarray, np.ndarray]],
    path: Path,
    title: str = "",
) -> Path:
    """The paper's qualitative figure: per model a row (predicted heatmap, localisation map) and
    the ground truth beside them. ``rows``: (name, heatmap Y x X in [0,1], detections N x 2 m)."""
    fig = Figure(figsize=(9, 3.6 * len(rows) * max(0.6, bev.ny / bev.nx / 2)))
    axes = fig.subplots(len(rows), 3, squeeze=False)
    gt = ground_truth_map(gt_xy, bev)
    for r, (name, heat, dets) in enumerate(rows):
        show_map(axes[r, 0], heat, bev, f"{name}: predicted heatmap", vmax=1.0)
        show_map(axes[r, 1], localisation_map(dets, bev), bev, f"{name}: localisation ({len(dets)})", cmap="gray_r", vmax=1.0)
        show_map(axes[r, 2], gt, bev, f"ground truth ({len(gt_xy)})", vmax=1.0)
        if len(gt_xy):
            axes[r, 1].scatter(gt_xy[:, 0], gt_xy[:, 1], s=14, facecolors="none", edgecolors="tab:green", linewidths=0.8)
    return save_figure(fig, path, title)
