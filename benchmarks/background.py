"""Background-subtraction silhouettes against the rendered masks of a synthetic rig.

Renders (or reuses, in ``--data``) the first 30 frames of the synthetic Wildtrack rig (or
``--rig multiviewx``) at image scale 0.25 (480 x 270), runs the ``background`` source with the
offline OpenCV method (``mog2``: a warm-up pass over all frames, then every frame classified
against the frozen model) and with the online method
(:class:`~pvhdet.silhouettes.background.OnlineBackgroundSubtractor`, one frame at a time), and
compares every mask with the rendered one (255 = visible person), by the IoUs of
:mod:`pvhdet.silhouettes.quality` (pooled, pooled from the second frame on, per image):

- ``online, warm-up``: the source's default, warmed up on 30 frames spread over the sequence
  (here: all of them) before the first (``warmup_frames=30``; ``pvhdet video`` does the same);
- ``online, no look-ahead``: ``warmup_frames=0``, the first frame starts the model;
- ``online, empty-scene plate``: started from an image of the empty scene per camera
  (``pvhdet video background.plates=<folder>``): here the simulator's static layer of each
  camera (the scene without people, as a photo of the empty square would be).
- frames/s per camera on one core (the process is pinned to one CPU, ``cv2.setNumThreads(1)``),
  by process CPU time (wall time on a shared core counts the other jobs): ``fps source``, masks
  produced by the source per second, PNG reading and warm-up (offline: the warm-up pass)
  included; ``fps apply``, ``OnlineBackgroundSubtractor.apply`` alone on frames in memory;
  ``warm-up s``, the CPU seconds of one camera's ``warm_up`` on frames in memory.

Prints a table and writes ``--out`` (JSON, with the machine). Run: ``python benchmarks/background.py``
(``--rig multiviewx --seed 1 --out /tmp/other.json`` for a second case).
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from rich.console import Console
from rich.table import Table

from pvhdet.data.formats import DatasetIndex, load_index, resolve_layout
from pvhdet.data.images import read_image
from pvhdet.data.masks import mask_size
from pvhdet.silhouettes.background import OnlineBackgroundSubtractor, background_masks
from pvhdet.silhouettes.quality import iou_scores, read_source_masks
from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, load_rig, synthesize

RESULTS = Path(__file__).parent / "results" / "background.json"
DATA = Path(tempfile.gettempdir()) / "pvhdet-benchmark-background"  # default: DATA / <rig>30-seed<seed>
FRAMES, IMAGE_SCALE = 30, 0.25


def pin_to_one_core() -> str:
    """Run this process on one CPU (Linux); returns which, or why not."""
    if not hasattr(os, "sched_setaffinity"):
        return "not pinned (no sched_setaffinity on this platform)"
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return f"cpu {cpu}"


def cpu_model() -> str | None:
    """The CPU's model name from /proc/cpuinfo (Linux), else None."""
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.is_file() else []
    return next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")), None)


def run_source(index: DatasetIndex, method: str, **options) -> tuple[dict, float]:
    """Masks {(view, frame): bool} of the ``background`` source with ``method``, and frames/s per camera (CPU time)."""
    todo = [(v, f) for v in range(index.layout.num_views) for f in index.frames]
    start = time.process_time()
    masks = {(v, f): m > 0 for v, f, m in background_masks(index, todo, method=method, **options)}
    return masks, len(todo) / (time.process_time() - start)


def empty_scene_plates(rig: str, seed: int, size: tuple[int, int]) -> list[np.ndarray]:
    """Per camera, the rendered scene without people (uint8 BGR at ``size``): the background plates."""
    scene = build_scene(load_rig(rig), FRAMES, seed, None, ground_texel(IMAGE_SCALE))
    return [static.image for static in FrameRenderer(scene, size).statics]


def run_online_with_plates(index: DatasetIndex, plates: list[np.ndarray]) -> tuple[dict, float]:
    """Masks {(view, frame): bool} of one online subtractor per camera fed its plate first, and
    frames/s per camera (CPU time, PNG reading included)."""
    size = mask_size(index)
    masks = {}
    start = time.process_time()
    for view, plate in enumerate(plates):
        subtractor = OnlineBackgroundSubtractor()
        subtractor.apply(plate)
        for frame in index.frames:
            masks[(view, frame)] = subtractor.apply(read_image(index.image_paths[frame][view], size)) > 0
    return masks, len(masks) / (time.process_time() - start)


def online_rates(index: DatasetIndex, repeats: int = 2) -> tuple[float, float]:
    """Frames/s per camera of ``OnlineBackgroundSubtractor.apply`` on frames in memory and CPU
    seconds per camera of ``warm_up`` on all its frames (best of ``repeats``)."""
    size = mask_size(index)
    videos = [[read_image(index.image_paths[f][v], size) for f in index.frames] for v in range(index.layout.num_views)]
    best_rate, best_warmup = 0.0, np.inf
    for _ in range(repeats):
        warmup = apply = 0.0
        for video in videos:
            subtractor = OnlineBackgroundSubtractor()
            start = time.process_time()
            subtractor.warm_up(video)
            warmup += time.process_time() - start
            start = time.process_time()
            for image in video:
                subtractor.apply(image)
            apply += time.process_time() - start
        best_rate, best_warmup = max(best_rate, sum(map(len, videos)) / apply), min(best_warmup, warmup / len(videos))
    return best_rate, best_warmup


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=None, help=f"the rendered dataset, rendered there when missing (default: {DATA}/<rig>30-seed<seed>)")
    ap.add_argument("--rig", choices=("wildtrack", "multiviewx"), default="wildtrack", help="the synthetic rig")
    ap.add_argument("--seed", type=int, default=0, help="the synthetic dataset's seed (appearance, textures)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    pinned = pin_to_one_core()
    data = args.data or DATA / f"{args.rig}30-seed{args.seed}"
    synthesize(args.rig, data, frames=FRAMES, image_scale=IMAGE_SCALE, seed=args.seed, workers=1, progress=False)
    index = load_index(data, resolve_layout(data, args.rig))
    truth = read_source_masks(index, "rendered")
    views = index.layout.num_views
    rows = {}
    for name, method, options in (
        ("offline mog2", "mog2", {}),
        ("online, warm-up (default)", "online", {}),
        ("online, no look-ahead", "online", {"warmup_frames": 0}),
    ):
        masks, rate = run_source(index, method, **options)
        rows[name] = {"method": method, **options, **iou_scores(masks, truth, index.frames, views), "frames_per_s_source": rate}
    masks, rate = run_online_with_plates(index, empty_scene_plates(args.rig, args.seed, mask_size(index)))
    rows["online, empty-scene plate"] = {"method": "online", **iou_scores(masks, truth, index.frames, views), "frames_per_s_source": rate}
    apply_rate, warmup_s = online_rates(index)

    H, W = mask_size(index)
    table = Table(
        title=f"IoU vs rendered masks, frames/s per camera on one core (CPU time)\nsynthetic {args.rig}, {views} cameras x {len(index.frames)} frames, {W}x{H}"
    )
    for col in ("method", "IoU pooled", "pooled, frames 2+", "per image", "fps source"):
        table.add_column(col, justify="left" if col == "method" else "right")
    for name, r in rows.items():
        table.add_row(
            name, f"{r['iou_pooled']:.3f}", f"{r['iou_pooled_frames_2plus']:.3f}", f"{r['iou_per_image']:.3f}", f"{r['frames_per_s_source']:.1f}"
        )
    Console(width=100).print(table)
    print(
        f"online apply on frames in memory: {apply_rate:.1f} frames/s per camera; warm-up on {len(index.frames)} frames: {warmup_s:.2f} s per camera"
    )
    for name, r in rows.items():
        print(f"{name}: pooled IoU per camera {' '.join(f'{x:.3f}' for x in r['iou_pooled_per_camera'])}")

    result = {
        "dataset": {
            "rig": args.rig,
            "frames": FRAMES,
            "image_scale": IMAGE_SCALE,
            "seed": args.seed,
            "image_size": [H, W],
            "views": views,
            "path": str(data),
        },
        "machine": {
            "node": platform.node(),
            "cpu_count": os.cpu_count(),
            "pinned": pinned,
            "processor": platform.processor(),
            "cpu_model": cpu_model(),
            "machine": platform.machine(),
            "python": platform.python_version(),
            "opencv": cv2.__version__,
            "numpy": np.__version__,
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        },
        "online_parameters": {k: p.default for k, p in inspect.signature(OnlineBackgroundSubtractor).parameters.items()},
        "methods": rows,
        "online_apply_frames_per_s_in_memory": apply_rate,
        "online_warm_up_s_per_camera": warmup_s,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
