"""Figures: orientation of BEV maps against the world grid, and that the PNGs get written."""

from __future__ import annotations

import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from pvhdet.geometry import VoxelGrid, WorldGrid
from pvhdet.viz import comparison_figure, ground_truth_map, localisation_map, occupancy_figure
from pvhdet.viz.bev import show_map

BEV = WorldGrid(origin=(-3.0, -9.0), cell=0.2, nx=60, ny=180)  # Wildtrack's area at 20 cm
PEOPLE = np.array([[-2.13, -8.31], [7.53, 20.11], [1.05, 26.55], [8.71, -8.93]])  # off cell borders


def test_ground_truth_peaks_at_the_positions():
    heat = ground_truth_map(PEOPLE, BEV)
    assert heat.shape == (180, 60)
    peaks = np.argwhere(heat == 1.0)  # (iy, ix)
    assert len(peaks) == len(PEOPLE)
    # independent: the cell containing each position, computed from the grid definition
    expected = {(int((y + 9.0) // 0.2), int((x + 3.0) // 0.2)) for x, y in PEOPLE}
    assert {tuple(p) for p in peaks} == expected


def test_drawn_map_puts_peaks_at_world_positions():
    """Render with show_map and read the picture back: bright pixels sit at the people's metres."""
    heat = ground_truth_map(PEOPLE, BEV, sigma_cells=1.5)
    fig = plt.figure(figsize=(3, 9), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    show_map(ax, heat, BEV, "", cmap="gray", vmax=1.0)
    ax.set_axis_off()
    ax.set_xlim(BEV.extent[0], BEV.extent[1])
    ax.set_ylim(BEV.extent[2], BEV.extent[3])
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., 0].astype(float)
    plt.close(fig)
    h, w = img.shape
    x0, x1, y0, y1 = BEV.extent
    for x, y in PEOPLE:
        col = (x - x0) / (x1 - x0) * w
        row = (1 - (y - y0) / (y1 - y0)) * h  # y grows upwards in the picture
        r0, c0 = int(np.clip(row, 0, h - 1)), int(np.clip(col, 0, w - 1))
        assert img[max(r0 - 4, 0) : r0 + 5, max(c0 - 4, 0) : c0 + 5].max() > 200, (x, y)
    assert np.median(img) < 30  # elsewhere dark


def test_localisation_map_marks_detection_cells():
    m = localisation_map(PEOPLE[:2], BEV)
    assert m.sum() == 2 and m[int((-8.31 + 9) // 0.2), int((-2.13 + 3) // 0.2)] == 1


def test_figures_are_written(tmp_path):
    heat = ground_truth_map(PEOPLE, BEV)
    p = comparison_figure(BEV, PEOPLE, [("a", heat, PEOPLE), ("b", heat * 0.5, PEOPLE[:2])], tmp_path / "bev.png")
    voxels = VoxelGrid(BEV, (0.0, 2.0), 4)
    vol = np.zeros(voxels.shape, np.float32)
    vol[:, 10:14, 5:8] = 0.8
    q = occupancy_figure(vol, voxels, tmp_path / "occ.png", PEOPLE)
    for path in (p, q):
        with Image.open(path) as im:
            assert im.size[0] > 200 and im.size[1] > 200


def test_importing_viz_keeps_the_callers_matplotlib_backend():
    code = "import matplotlib; matplotlib.use('svg'); import pvhdet.viz, pvhdet.lit.callbacks; print(matplotlib.get_backend())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"
