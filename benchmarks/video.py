"""`pvhdet video` at rig scale: 7 cameras of 1920 x 1080 mp4, end to end, with and without reader threads.

Makes the input once (in ``--data``): the first ``--frames`` frames of the synthetic Wildtrack rig
rendered at image scale 0.5 (960 x 540) and upscaled to the cameras' 1920 x 1080, written as one
mp4 (OpenCV's ``mp4v``) per camera; the rendered dataset's folder is the rig (``dataset.yaml`` +
the real Wildtrack calibrations). Upscaled renders are smoother than real footage, so they
decode somewhat faster than a real camera's 1080p would; the decode row says how much it cost.

Then runs ``pvhdet video ckpt_path=<--ckpt> rig=... videos=...`` (the online background
subtractor for a PVH model, ``tracker=online``, ``bev.mp4`` with the views) once per
``read_ahead`` in ``--read-ahead`` (0: decoding, undistortion and background subtraction in the
loop's thread before the model; 4: one reader thread per camera doing them ahead of the model),
and per model runtime in ``--runtime`` (``eager`` torch, or ``openvino`` / ``onnx``: the model
exported into the run folder first, not timed), each in its own process with ``--threads`` torch
threads, and reads back each run's
``video.json``: frames/s of the loop (the warm-up before it not counted) and the seconds of
each stage. The loop-thread stages (waiting for frames, model, tracker, writing) add up to the
loop's wall time; the reader stages (decode, undistort, silhouettes) are summed over the seven
cameras' threads, so with reader threads they overlap the loop and each other.

Prints a table and writes ``--out`` (JSON, with the machine). Run:
``python benchmarks/video.py --ckpt outputs/demo/<run>/pvh/checkpoints/<best>.ckpt``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
from rich.console import Console
from rich.table import Table

from pvhdet.data.formats import image_size_of, load_index, resolve_layout
from pvhdet.data.images import read_image
from pvhdet.hardware import describe
from pvhdet.simulator import synthesize

RESULTS = Path(__file__).parent / "results" / "video.json"
DATA = Path(tempfile.gettempdir()) / "pvhdet-benchmark-video"
SIZE = (1920, 1080)  # W x H of every camera's mp4
LOOP_STAGES = ("waiting for frames", "model", "tracker", "writing bev.mp4")
READER_STAGES = ("decode", "undistort", "silhouettes")


def make_videos(data: Path, frames: int) -> Path:
    """``data/videos/C<n>.mp4`` (1920 x 1080, 10 frames/s) from the rendered rig in ``data/rig``."""
    rig = data / "rig"
    synthesize("wildtrack", rig, frames=frames, image_scale=0.5, seed=0, workers=2, progress=True)
    videos = data / "videos"
    index = load_index(rig, resolve_layout(rig, "wildtrack"))
    if all((videos / f"{d}.mp4").is_file() for d in index.layout.image_dirs):
        return videos
    videos.mkdir(parents=True, exist_ok=True)
    size = image_size_of(index.image_paths[index.frames[0]][0])
    for v, d in enumerate(index.layout.image_dirs):
        writer = cv2.VideoWriter(str(videos / f"{d}.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, SIZE)
        for frame in index.frames:
            writer.write(cv2.resize(read_image(index.image_paths[frame][v], size), SIZE, interpolation=cv2.INTER_LINEAR))
        writer.release()
    return videos


def run_video(ckpt: Path, data: Path, videos: Path, read_ahead: int, runtime: str, threads: int, out: Path) -> dict:
    """One ``pvhdet video`` run (its own process, ``threads`` torch threads); its video.json."""
    env = {**os.environ, **dict.fromkeys(("OMP_NUM_THREADS", "MKL_NUM_THREADS"), str(threads))}
    cmd = [sys.executable, "-m", "pvhdet", "video", f"ckpt_path={ckpt}", f"rig={data / 'rig'}", f"videos={videos}"]
    cmd += [f"read_ahead={read_ahead}", f"runtime={runtime}", f"out={out}", "progress=false", f"hydra.run.dir={out}"]
    subprocess.run(cmd, check=True, env=env)
    return json.loads((out / "video.json").read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ckpt", type=Path, required=True, help="a trained checkpoint (e.g. the demo's PVH model)")
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--read-ahead", type=int, nargs="+", default=[0, 4])
    ap.add_argument("--runtime", nargs="+", default=["eager"], help="model runtimes: eager, openvino, onnx")
    ap.add_argument("--threads", type=int, default=2, help="torch threads of each run")
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    videos = make_videos(args.data, args.frames)
    runs = {
        f"{runtime}, read_ahead {ahead}": run_video(
            args.ckpt, args.data, videos, ahead, runtime, args.threads, args.data / f"run_{runtime}_ahead{ahead}"
        )
        for runtime in args.runtime
        for ahead in args.read_ahead
    }

    table = Table(title=f"pvhdet video: 7 cameras, {SIZE[0]} x {SIZE[1]} mp4, {args.frames} frames, {args.threads} torch threads")
    table.add_column("runtime, read_ahead")
    table.add_column("frames/s", justify="right")
    for stage in (*LOOP_STAGES, *READER_STAGES):
        table.add_column(f"{stage} s/frame", justify="right")
    for name, run in runs.items():
        per_frame = {stage: run["stage_seconds"].get(stage, 0.0) / run["frames"] for stage in (*LOOP_STAGES, *READER_STAGES)}
        table.add_row(name, f"{run['frames_per_second']:.2f}", *(f"{t:.3f}" for t in per_frame.values()))
    Console(width=160).print(table)
    print("loop stages add up to the loop's wall time; reader stages are summed over the 7 cameras (in their threads when read_ahead > 0)")

    result = {
        "input": {"cameras": 7, "size_wh": list(SIZE), "frames": args.frames, "codec": "mp4v", "rendered_at": "960 x 540, upscaled"},
        "checkpoint": str(args.ckpt),
        "machine": {**describe("cpu"), "torch_threads_per_run": args.threads, "load_average": list(os.getloadavg())},
        "runs": runs,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
