"""How good a checkpoint's learned silhouettes are, and how good they could be at its resolution
(a diagnostic for README "Pixels it has never seen"; not a test).

``python experiments/results/transfer_multiviewx/mask_iou.py <synthetic folder> <ckpt> [frames]``
runs the checkpoint's silhouette head on ``frames`` (default 10) frames of a rendered folder,
spread over it, every view, through the pipeline of ``pvhdet silhouettes source=learned``
(:func:`pvhdet.silhouettes.learned.learned_probabilities`: the view undistorted, resized to the
checkpoint's input size, the probabilities put back into the raw pixels), and prints, pooled over all those pixels:

- the IoU of the learned masks against the renderer's exact ones (``silhouettes/rendered``) at
  several thresholds (``pvhdet silhouettes`` uses 0.5);
- the **resolution bound**: the IoU of the exact masks themselves after the head's grid, i.e.
  averaged over its cells (the network input size divided by the head's stride, the encoder's
  divided by ``model.silhouette_upsample``; like the head's
  training target, :func:`pvhdet.data.targets.encode_silhouette_target`), upsampled back and
  thresholded at 0.5. No head on that grid can do better on average. The same bound on grids
  2 and 4 times finer says what a head at a finer stride could reach.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import cv2
import numpy as np
import torch

from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.data.masks import mask_size, read_mask, silhouette_path
from pvhdet.silhouettes.learned import learned_probabilities, load_segmenter

THRESHOLDS = (0.2, 0.3, 0.4, 0.5, 0.6)
FINER = (1, 2, 4)  # the resolution bound on the head's grid and on grids this many times finer


def mask_iou(root: Path, ckpt: Path, frames: int = 10, norm_stats: str = "running") -> dict:
    """``norm_stats=frame``: the encoder's BatchNorms normalise each frame by its own views (as
    ``pvhdet silhouettes source=learned options.norm_stats=frame``). Returns
    ``{"frames": n, "cells": (h, w), "learned_iou": {threshold: IoU}, "resolution_bound_iou": {finer: IoU}}``."""
    index = load_index(root, resolve_layout(root, "auto"))
    size = mask_size(index)  # stored (H, W)
    chosen = index.frames[:: max(1, len(index.frames) // frames)][:frames]
    net, input_size = load_segmenter(ckpt)
    net.use_frame_statistics(norm_stats == "frame")
    cells = (input_size[0] // net.silhouette_stride, input_size[1] // net.silhouette_stride)
    inter, union = np.zeros(len(THRESHOLDS)), np.zeros(len(THRESHOLDS))
    bound_inter, bound_union = np.zeros(len(FINER)), np.zeros(len(FINER))
    todo = [(view, frame) for frame in chosen for view in range(index.layout.num_views)]
    for view, frame, p in learned_probabilities(index, todo, net, input_size):  # H x W probabilities, raw pixels
        truth = read_mask(silhouette_path(root, index.layout, "rendered", view, frame), size) >= 0.5  # H x W
        for k, threshold in enumerate(THRESHOLDS):
            inter[k] += (truth & (p >= threshold)).sum()
            union[k] += (truth | (p >= threshold)).sum()
        for k, finer in enumerate(FINER):
            grid = (cells[1] * finer, cells[0] * finer)  # (w, h), as cv2 takes sizes
            pooled = cv2.resize(truth.astype(np.float32), grid, interpolation=cv2.INTER_AREA)
            back = cv2.resize(pooled, size[::-1], interpolation=cv2.INTER_LINEAR) >= 0.5
            bound_inter[k] += (truth & back).sum()
            bound_union[k] += (truth | back).sum()
    return {
        "frames": len(chosen),
        "cells": cells,
        "learned_iou": {t: float(i / u) for t, i, u in zip(THRESHOLDS, inter, union)},
        "resolution_bound_iou": {f: float(i / u) for f, i, u in zip(FINER, bound_inter, bound_union)},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("root", type=Path, help="a rendered folder (with silhouettes/rendered)")
    parser.add_argument("ckpt", type=Path, help="a checkpoint trained with model.silhouette_head=true")
    parser.add_argument("frames", type=int, nargs="?", default=10)
    parser.add_argument("--norm-stats", choices=("running", "frame"), default="running", help="the encoder's BatchNorm statistics")
    parser.add_argument("--out", type=Path, help="also write the result as JSON")
    args = parser.parse_args()
    torch.set_num_threads(1)
    result = mask_iou(args.root, args.ckpt, args.frames, args.norm_stats)
    print(f"head grid {result['cells'][0]} x {result['cells'][1]} cells, {result['frames']} frames")
    print("learned IoU by threshold", {t: round(v, 3) for t, v in result["learned_iou"].items()})
    print(
        "resolution bound IoU (exact masks on the head's grid, and on grids 2 and 4 times finer)",
        {f: round(v, 3) for f, v in result["resolution_bound_iou"].items()},
    )
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
