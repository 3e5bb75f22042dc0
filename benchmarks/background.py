"""Background-subtraction silhouettes against the rendered masks of the synthetic Wildtrack rig.

Renders (or reuses, in ``--data``) the rig's first 30 frames at image scale 0.25 (7 cameras,
480 x 270), runs the ``background`` source with today's offline method (``mog2``: a warm-up
pass over all frames, then every frame classified against the frozen model) and with the
online method (:class:`~pvhdet.silhouettes.background.OnlineBackgroundSubtractor`, one frame at
a time), and compares every mask with the rendered one (255 = visible person), by the IoUs of
:mod:`pvhdet.silhouettes.quality` (pooled, pooled from the second frame on, per image):

- ``online, empty-scene plate``: the online method started from an image of the empty scene per
  camera (``pvhdet video background.plates=<folder>``): here the simulator's static layer of
  each camera (the scene without people, as a photo of the empty square would be).
- ``frames/s``: per camera on one core (the process is pinned to one CPU, ``cv2.setNumThreads(1)``):
  masks produced by the source per second, PNG reading included (offline: the warm-up pass
  too); for the online method also ``apply`` alone on frames already in memory.

Prints a table and writes ``--out`` (JSON, with the machine). Run: ``python benchmarks/background.py``.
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
DATA = Path(tempfile.gettempdir()) / "pvhdet-benchmark-background"  # default: DATA / wildtrack30-seed<seed>
FRAMES, IMAGE_SCALE = 30, 0.25


def pin_to_one_core() -> str:
    """Run this process on one CPU (Linux); returns which, or why not."""
    if not hasattr(os, "sched_setaffinity"):
        return "not pinned (no sched_setaffinity on this platform)"
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return f"cpu {cpu}"


def run_source(index: DatasetIndex, method: str) -> tuple[dict, float]:
    """Masks {(view, frame): bool} of the ``background`` source with ``method``, and frames/s per camera."""
    todo = [(v, f) for v in range(index.layout.num_views) for f in index.frames]
    start = time.perf_counter()
    masks = {(v, f): m > 0 for v, f, m in background_masks(index, todo, method=method)}
    return masks, len(todo) / (time.perf_counter() - start)


def empty_scene_plates(seed: int, size: tuple[int, int]) -> list[np.ndarray]:
    """Per camera, the rendered scene without people (uint8 BGR at ``size``): the background plates."""
    scene = build_scene(load_rig("wildtrack"), FRAMES, seed, None, ground_texel(IMAGE_SCALE))
    return [static.image for static in FrameRenderer(scene, size).statics]


def run_online_with_plates(index: DatasetIndex, plates: list[np.ndarray]) -> tuple[dict, float]:
    """Masks {(view, frame): bool} of one online subtractor per camera fed its plate first, and
    frames/s per camera (PNG reading included)."""
    size = mask_size(index)
    masks = {}
    start = time.perf_counter()
    for view, plate in enumerate(plates):
        subtractor = OnlineBackgroundSubtractor()
        subtractor.apply(plate)
        for frame in index.frames:
            masks[(view, frame)] = subtractor.apply(read_image(index.image_paths[frame][view], size)) > 0
    return masks, len(masks) / (time.perf_counter() - start)


def online_apply_rate(index: DatasetIndex, repeats: int = 3) -> float:
    """Frames/s per camera of ``OnlineBackgroundSubtractor.apply`` on frames in memory (best of ``repeats``)."""
    size = mask_size(index)
    videos = [[read_image(index.image_paths[f][v], size) for f in index.frames] for v in range(index.layout.num_views)]
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for video in videos:
            subtractor = OnlineBackgroundSubtractor()
            for image in video:
                subtractor.apply(image)
        best = max(best, sum(map(len, videos)) / (time.perf_counter() - start))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--data", type=Path, default=None, help=f"the rendered dataset, rendered there when missing (default: {DATA}/wildtrack30-seed<seed>)"
    )
    ap.add_argument("--seed", type=int, default=0, help="the synthetic dataset's seed (appearance, textures)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    pinned = pin_to_one_core()
    data = args.data or DATA / f"wildtrack30-seed{args.seed}"
    synthesize("wildtrack", data, frames=FRAMES, image_scale=IMAGE_SCALE, seed=args.seed, workers=1, progress=False)
    index = load_index(data, resolve_layout(data, "wildtrack"))
    truth = read_source_masks(index, "rendered")
    views = index.layout.num_views
    rows = {}
    for name, method in (("offline mog2 (today)", "mog2"), ("online", "online")):
        masks, rate = run_source(index, method)
        rows[name] = {"method": method, **iou_scores(masks, truth, index.frames, views), "frames_per_s_source": rate}
    rows["online"]["frames_per_s_apply_in_memory"] = online_apply_rate(index)
    masks, rate = run_online_with_plates(index, empty_scene_plates(args.seed, mask_size(index)))
    rows["online, empty-scene plate"] = {"method": "online", **iou_scores(masks, truth, index.frames, views), "frames_per_s_source": rate}

    H, W = mask_size(index)
    table = Table(
        title=f"IoU vs rendered masks, frames/s per camera on one core\nsynthetic wildtrack, {views} cameras x {len(index.frames)} frames, {W}x{H}"
    )
    for col in ("method", "IoU pooled", "pooled, frames 2+", "per image", "fps source", "fps apply"):
        table.add_column(col, justify="left" if col == "method" else "right")
    for name, r in rows.items():
        apply_rate = r.get("frames_per_s_apply_in_memory")
        table.add_row(
            name,
            f"{r['iou_pooled']:.3f}",
            f"{r['iou_pooled_frames_2plus']:.3f}",
            f"{r['iou_per_image']:.3f}",
            f"{r['frames_per_s_source']:.1f}",
            "" if apply_rate is None else f"{apply_rate:.1f}",
        )
    Console(width=100).print(table)
    for name, r in rows.items():
        print(f"{name}: pooled IoU per camera {' '.join(f'{x:.3f}' for x in r['iou_pooled_per_camera'])}")

    result = {
        "dataset": {
            "rig": "wildtrack",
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
            "machine": platform.machine(),
            "python": platform.python_version(),
            "opencv": cv2.__version__,
            "numpy": np.__version__,
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        },
        "online_parameters": {k: p.default for k, p in inspect.signature(OnlineBackgroundSubtractor).parameters.items()},
        "methods": rows,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
