"""Speed of the synthetic renderer on the wildtrack rig (7 views), the demo's dataset.

Two measurements:

- ``render``: one process renders frames in memory (no PNG encoding, no disk) after one
  warm-up frame; the scene and the per-camera static layers are built beforehand.
- ``synthesize``: ``pvhdet.simulator.synthesize`` end to end into a temporary folder with
  ``--workers`` processes: scene, static layers, process start, rendering, PNG encoding and
  atomic writes; the ``steady`` rate excludes the time to the first finished frame.

Prints a table and writes ``benchmarks/results/render.json``. Run: ``python benchmarks/render.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, image_size_for, load_rig, synthesize
from pvhdet.simulator.writer import annotation_path

RESULTS = Path(__file__).parent / "results" / "render.json"


def bench_render(frames: int, image_scale: float) -> dict:
    rig = load_rig("wildtrack")
    t0 = time.perf_counter()
    scene = build_scene(rig, frames + 1, 0, texel=ground_texel(image_scale))
    t1 = time.perf_counter()
    renderer = FrameRenderer(scene, image_size_for(rig.layout.calibration_size, image_scale))
    t2 = time.perf_counter()
    renderer.render(0)  # warm-up
    t3 = time.perf_counter()
    for k in range(1, frames + 1):
        renderer.render(k)
    dt = time.perf_counter() - t3
    V = rig.layout.num_views
    return {
        "frames": frames,
        "views": V,
        "seconds": dt,
        "frames_per_s": frames / dt,
        "images_per_s": frames * V / dt,
        "scene_s": t1 - t0,
        "static_layers_s": t2 - t1,
    }


def bench_synthesize(frames: int, image_scale: float, workers: int) -> dict:
    rig = load_rig("wildtrack")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "synthetic_wildtrack"
        first = annotation_path(out, rig.layout, 0)
        t0 = time.perf_counter()
        synthesize("wildtrack", out, frames=frames, image_scale=image_scale, workers=workers, progress=False)
        dt = time.perf_counter() - t0
        stamps = sorted(p.stat().st_mtime for p in first.parent.glob("*.json"))
        steady = (stamps[-1] - stamps[0]) if len(stamps) > 1 else float("nan")
        size = sum(p.stat().st_size for p in (out / "Image_subsets").rglob("*.png"))
    V = rig.layout.num_views
    steady_fps = (len(stamps) - 1) / steady if steady > 0 else float("nan")  # NaN > 0 is False
    return {
        "frames": frames,
        "views": V,
        "workers": workers,
        "seconds": dt,
        "frames_per_s": frames / dt,
        "images_per_s": frames * V / dt,
        "steady_frames_per_s": steady_fps,
        "steady_images_per_s": steady_fps * V,
        "image_bytes_per_frame": size / frames,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=8, help="timed frames of the in-memory render")
    ap.add_argument("--synth-frames", type=int, default=40, help="frames of the end-to-end run (0: skip)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--image-scale", type=float, default=0.25)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    render = bench_render(args.frames, args.image_scale)
    synth = bench_synthesize(args.synth_frames, args.image_scale, args.workers) if args.synth_frames else None
    size = image_size_for((1080, 1920), args.image_scale)
    table = Table(title=f"synthetic wildtrack rig, 7 views, images {size[1]}x{size[0]}")
    for col in ("measurement", "frames", "seconds", "frames/s", "images/s"):
        table.add_column(col, justify="right" if col != "measurement" else "left")
    table.add_row(
        "render (1 process, in memory)",
        str(render["frames"]),
        f"{render['seconds']:.2f}",
        f"{render['frames_per_s']:.2f}",
        f"{render['images_per_s']:.1f}",
    )
    if synth:
        table.add_row(
            f"synthesize ({synth['workers']} workers, end to end)",
            str(synth["frames"]),
            f"{synth['seconds']:.2f}",
            f"{synth['frames_per_s']:.2f}",
            f"{synth['images_per_s']:.1f}",
        )
        table.add_row(
            f"synthesize ({synth['workers']} workers, steady)",
            str(synth["frames"] - 1),
            "",
            f"{synth['steady_frames_per_s']:.2f}",
            f"{synth['steady_images_per_s']:.1f}",
        )
    Console().print(table)
    print(
        f"scene {render['scene_s']:.2f} s, static layers {render['static_layers_s']:.2f} s"
        + (f", {synth['image_bytes_per_frame'] / 1e6:.2f} MB of PNG per frame" if synth else "")
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    result = {
        "image_scale": args.image_scale,
        "image_size": list(size),
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "render": render,
        "synthesize": synth,
    }
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
