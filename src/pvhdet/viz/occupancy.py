"""The occupancy volume (the paper's first figure): top view (max over Z), height slices, 3D voxels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pvhdet.geometry import VoxelGrid
from pvhdet.viz.bev import show_map
from pvhdet.viz.save import save_figure


def occupancy_figure(volume: np.ndarray, voxels: VoxelGrid, path: Path, gt_xy: np.ndarray | None = None, max_points: int = 20000) -> Path:
    """volume: Z x Y x X occupancy in [0, 1] on ``voxels``. Writes top view, slices and a 3D view."""
    Z = volume.shape[0]
    slices = sorted({0, Z // 2, Z - 1})
    fig = Figure(figsize=(4 * (2 + len(slices)), 5))
    ax = fig.add_subplot(1, 2 + len(slices), 1)
    show_map(ax, volume.max(0), voxels.bev, "occupancy: max over height", cmap="magma", vmax=1.0)
    if gt_xy is not None and len(gt_xy):
        ax.scatter(gt_xy[:, 0], gt_xy[:, 1], s=10, facecolors="none", edgecolors="cyan", linewidths=0.6)
    dz = (voxels.z_range[1] - voxels.z_range[0]) / Z
    for i, z in enumerate(slices):
        h = voxels.z_range[0] + dz * (z + 0.5)
        show_map(fig.add_subplot(1, 2 + len(slices), 2 + i), volume[z], voxels.bev, f"slice z = {h:.2f} m", cmap="magma", vmax=1.0)
    ax3 = fig.add_subplot(1, 2 + len(slices), 2 + len(slices), projection="3d")
    centres = voxels.centres().numpy()  # Z x Y x X x 3
    occupied = volume > 0.05
    pts, vals = centres[occupied], volume[occupied]
    if len(pts) > max_points:
        keep = np.argsort(vals)[-max_points:]
        pts, vals = pts[keep], vals[keep]
    ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=vals, cmap="magma", s=2, vmin=0, vmax=1)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.set_title("occupied voxels", fontsize=9)
    return save_figure(fig, path, dpi=100)
