"""Per-view pictures: each camera's image with projected detections (red) and ground truth (green)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from matplotlib.figure import Figure

from pvhdet.geometry import project_points
from pvhdet.viz.save import save_figure


def project_ground(xy: np.ndarray, K: torch.Tensor, cam_T_world: torch.Tensor, depth_sign: float, size: tuple[int, int]) -> np.ndarray:
    """Ground points N x 2 metres -> pixels M x 2 of those in front of the camera and inside the image."""
    if len(xy) == 0:
        return np.zeros((0, 2))
    xyz = torch.tensor(np.c_[xy, np.zeros(len(xy))], dtype=torch.float64)
    uv, w = project_points((K.double() @ cam_T_world.double()), xyz)
    uv = uv.numpy()
    ok = (depth_sign * w.numpy() > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < size[1]) & (uv[:, 1] >= 0) & (uv[:, 1] < size[0])
    return uv[ok]


def views_figure(sample: dict[str, torch.Tensor], detections: np.ndarray, path: Path, silhouettes: bool = False) -> Path:
    """A grid of the sample's views (network input) with ground-truth feet and detections projected."""
    images = sample["images"]  # V x 3 x H x W
    V, _, H, W = images.shape
    gt = sample["world_xy"][sample["world_mask"]].double().numpy()
    cols = min(V, 4)
    rows = (V + cols - 1) // cols * (2 if silhouettes and "silhouettes" in sample else 1)
    fig = Figure(figsize=(3.2 * cols, 2.0 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for v in range(V):
        ax = axes.flat[v]
        ax.imshow(images[v].permute(1, 2, 0).clamp(0, 1).numpy())
        g = project_ground(gt, sample["K"][v], sample["cam_T_world"][v], float(sample["depth_sign"][v]), (H, W))
        d = project_ground(np.asarray(detections), sample["K"][v], sample["cam_T_world"][v], float(sample["depth_sign"][v]), (H, W))
        ax.scatter(g[:, 0], g[:, 1], s=16, facecolors="none", edgecolors="lime", linewidths=0.9)
        ax.scatter(d[:, 0], d[:, 1], s=7, c="red", marker="x", linewidths=0.8)
        ax.set_title(f"view {v + 1}", fontsize=8)
        if silhouettes and "silhouettes" in sample:
            axes.flat[V + v + (cols - V % cols) % cols].imshow(sample["silhouettes"][v, 0].numpy(), cmap="gray", vmin=0, vmax=1)
    return save_figure(fig, path)
