"""Trajectories on the ground plane: ground-truth identities beside tracks, one colour per identity."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from pvhdet.geometry import WorldGrid
from pvhdet.viz.save import save_figure


def _draw(ax, paths: dict[int, np.ndarray], bev: WorldGrid, title: str) -> None:
    """``paths``: identity -> T x 2 metres in time order; each a line, its start a dot."""
    palette = colormaps["tab20"]
    for k, (_, xy) in enumerate(sorted(paths.items())):
        colour = palette(k % 20)
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, linewidth=1.0)
        ax.plot(xy[:1, 0], xy[:1, 1], "o", color=colour, markersize=2.5)
    x0, x1, y0, y1 = bev.extent
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(f"{title} ({len(paths)})", fontsize=9)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)


def trajectories(points: Iterable[tuple[int, int, float, float]]) -> dict[int, np.ndarray]:
    """(frame, identity, x, y) rows -> identity -> T x 2 metres ordered by frame."""
    rows: dict[int, list[tuple[int, float, float]]] = {}
    for frame, identity, x, y in points:
        rows.setdefault(int(identity), []).append((frame, x, y))
    return {i: np.array([(x, y) for _, x, y in sorted(r)]) for i, r in rows.items()}


def trajectories_figure(
    ground_truth: dict[int, np.ndarray], tracks: dict[str, dict[int, np.ndarray]], bev: WorldGrid, path: Path, title: str = ""
) -> Path:
    """Ground-truth trajectories beside the tracks of each model (``tracks``: name -> identity ->
    T x 2 metres, see :func:`trajectories`), on the BEV grid's extent."""
    panels = [("ground truth", ground_truth), *((f"{name}: tracks", t) for name, t in tracks.items())]
    aspect = (bev.extent[3] - bev.extent[2]) / (bev.extent[1] - bev.extent[0])
    fig = Figure(figsize=(3.2 * len(panels), 3.0 * max(aspect, 0.5) + 0.6))
    for ax, (name, paths) in zip(fig.subplots(1, len(panels), squeeze=False)[0], panels):
        _draw(ax, paths, bev, name)
    return save_figure(fig, path, title)
