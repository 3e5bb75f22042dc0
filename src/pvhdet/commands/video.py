"""``pvhdet video ckpt_path=<file.ckpt> rig=<dir> videos=<dir>|[<C1.mp4>, ...]``: a trained model
on a calibrated rig's synchronized cameras, frame by frame.

The rig is a ``dataset.yaml`` + ``calibrations/`` folder (no annotations, no images; see
:func:`pvhdet.data.formats.read_rig`); ``videos`` gives one video file or image folder per camera
(:func:`pvhdet.data.video.camera_sources`). Frames are streamed in lockstep
(:class:`pvhdet.data.video.SynchronizedStreams`: a dropped or missing frame is reported and
skipped for every camera, never shifted). Per frame: cameras with lens distortion are undistorted
first (:class:`pvhdet.data.undistort.Undistorter`, OpenCV remap maps built once per camera;
the calibration's K holds for the undistorted image) and area-averaged once to the larger of
the network's input width and ``background.max_width``, then each view is resized to the
checkpoint's input size, the PVH's silhouettes come from one online background subtractor per camera
(:class:`pvhdet.silhouettes.background.OnlineBackgroundSubtractor`, run at most
``background.max_width`` pixels wide, started from an image of the empty scene per camera with
``background.plates=<folder>``, else warmed up on ``background.warmup_frames`` frames spread over
each video; or masks stored in the rig folder: ``silhouettes=<source>``). That per-camera work
(decoding included) runs in one reader thread per camera, up to ``read_ahead`` frames ahead of
the loop (0: in the loop's thread), so the loop is bound by the model, not by decoding. The
model runs with its sampling plan fixed for the rig
(:class:`pvhdet.models.fixed_rig.FixedRigDetector`), eagerly or, with ``runtime=openvino|onnx``,
exported into the run folder at the start and run by that runtime in fp32
(:func:`pvhdet.models.fixed_rig.deployed`), the heatmap is decoded and the tracker
(``tracker`` group) steps online. Writes to the run folder (or ``out``): ``detections.json``,
``detections.csv``, ``frame_rate.txt``, ``frames.txt``, ``tracks.csv``, ``tracks.json``, ``bev.mp4`` (the occupancy
map with detections and tracks, beside the camera views with ``views=true``) and ``video.json``
(frames, frames/second, the runtime, the seconds of each stage, the problems seen).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import hydra
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from pvhdet.commands.build import apply_decode, apply_norm_stats, load_checkpoint, output_dir, resolve_ckpt, rig_detector
from pvhdet.data.augment import identity_transform
from pvhdet.data.dataset import NetworkView, network_view, stack_views
from pvhdet.data.detections import write_detections
from pvhdet.data.formats import FrameClock, Layout, check_image_size, read_rig
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.data.undistort import Undistorter
from pvhdet.data.video import SynchronizedStreams, camera_sources, read_plates
from pvhdet.errors import ConfigError
from pvhdet.metrics import write_frames
from pvhdet.models.fixed_rig import RUNTIMES, deployed
from pvhdet.silhouettes.background import OnlineBackgroundSubtractor
from pvhdet.stage_times import StageTimes
from pvhdet.tracking import Detections, TrackPoint, write_tracks_csv, write_tracks_json
from pvhdet.viz.bev_video import BevVideo

log = logging.getLogger(__name__)

Silhouette = Callable[[int, int, np.ndarray], np.ndarray]  # (camera, frame index, undistorted BGR image) -> mask


def reduced_size(image_size: tuple[int, int], max_width: int) -> tuple[int, int]:
    """(H, W) of an image of ``image_size`` at its aspect, at most ``max_width`` wide."""
    h, w = image_size
    scale = min(1.0, max_width / w)
    return max(1, int(round(h * scale))), max(1, int(round(w * scale)))


def reduced(image: np.ndarray, max_width: int, like: np.ndarray | None = None) -> np.ndarray:
    """``image`` area-averaged to the size an image like ``like`` (default: ``image`` itself) has
    at most ``max_width`` wide; ``image`` itself when it already has that size."""
    h, w = reduced_size((image if like is None else like).shape[:2], max_width)
    return image if (h, w) == image.shape[:2] else cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)


def silhouette_source(cfg: DictConfig, layout: Layout, undistort: Undistorter, streams: SynchronizedStreams) -> Silhouette:
    """``(camera, frame index, undistorted BGR image) -> float32 H x W mask in [0, 1]``, called for
    every frame of a camera in order (from that camera's reader thread only).
    ``silhouettes=background``: one online subtractor per camera, fed every (undistorted) frame in
    order, after the camera's background plate (an image of the empty scene, ``background.plates``)
    when there is one, else after a warm-up on ``background.warmup_frames`` of its frames spread
    over the video (the first ``max_frames``), undistorted and resized as in the run (0: none, the
    first frame starts the model); any other value names masks stored in the rig folder
    (``pvhdet silhouettes source=<name>`` run on its raw images), read by frame number and
    undistorted like the images. Plates and warm-up are read before the first frame."""
    if cfg.silhouettes == "background":
        settings = OmegaConf.to_container(cfg.background)
        options = {k: v for k, v in settings.items() if k not in ("max_width", "plates", "warmup_frames")}
        subtractors = [OnlineBackgroundSubtractor(**options) for _ in range(layout.num_views)]
        warmup = settings.get("warmup_frames") or 0
        if not isinstance(warmup, int) or warmup < 0:
            raise ConfigError(f"background.warmup_frames must be a whole number >= 0 (0: no warm-up), got {warmup!r}")

        width = cfg.background.max_width  # the subtractor runs at most this wide
        plates = None
        if cfg.background.get("plates"):  # read (and checked) now, before any frame
            plates = read_plates(cfg.background.plates, layout.image_dirs, layout.camera_names, layout.calibration_size)
            plates = [undistort.image(v, plate) for v, plate in enumerate(plates)]
        elif warmup:
            for v, (stream, subtractor) in enumerate(zip(streams.streams, subtractors)):
                subtractor.warm_up([reduced(undistort.image(v, image), width) for image in stream.sample(warmup, cfg.max_frames)])

        def subtract(camera: int, index: int, image: np.ndarray) -> np.ndarray:
            subtractor = subtractors[camera]
            if plates is not None and subtractor.background is None:  # the empty scene is its first frame
                subtractor.apply(reduced(plates[camera], width, like=image))
            return subtractor.apply(reduced(image, width)).astype(np.float32) / 255.0

        return subtract
    root = Path(cfg.rig)

    def stored(camera: int, index: int, image: np.ndarray) -> np.ndarray:
        return undistort.mask(camera, read_mask(silhouette_path(root, layout, cfg.silhouettes, camera, index), image.shape[:2]))

    return stored


@dataclass(frozen=True)
class CameraFrame:
    """One camera's frame as the loop uses it: the undistorted BGR ``image`` at the working
    width (the views of bev.mp4), the network's ``view`` of it, and the PVH's ``silhouette`` at
    the network's input size (None when the model takes none)."""

    image: np.ndarray
    view: NetworkView
    silhouette: np.ndarray | None


def camera_work(
    streams: SynchronizedStreams,
    calibration_size: tuple[int, int],
    undistort: Undistorter,
    cameras: list,
    tf,
    silhouette: Silhouette | None,
    work_width: int,
    times: StageTimes,
) -> Callable[[int, int, np.ndarray], CameraFrame]:
    """What each camera's reader does to a decoded raw frame: check its size against the
    calibration's aspect, undistort, area-average it once to at most ``work_width`` pixels wide
    (the network's input and the subtractor's width are read from that image, not each from the
    full frame: one large resize per frame instead of three) and make the network's view (timed
    as ``undistort``), then the silhouette at the network's input size (``silhouettes``)."""

    def prepare(camera: int, index: int, raw: np.ndarray) -> CameraFrame:
        check_image_size(streams.sources[camera], raw.shape[:2], calibration_size)
        with times("undistort"):
            image = reduced(undistort.image(camera, raw), work_width)
            view = network_view(image, cameras[camera], tf)
        if silhouette is None:
            return CameraFrame(image, view, None)
        with times("silhouettes"):
            mask = tf.apply_image(silhouette(camera, index, image), interpolation=cv2.INTER_AREA)
        return CameraFrame(image, view, mask)

    return prepare


def main(cfg: DictConfig) -> dict[str, float]:
    if not cfg.get("rig") or not cfg.get("videos"):
        raise ConfigError("`pvhdet video` needs rig=<folder with dataset.yaml and calibrations/> and videos=<folder>|[<one per camera>]")
    if cfg.runtime not in RUNTIMES:
        raise ConfigError(f"runtime must be one of {list(RUNTIMES)}, got {cfg.runtime!r}")
    if not isinstance(cfg.read_ahead, int) or cfg.read_ahead < 0:
        raise ConfigError(f"read_ahead must be a whole number >= 0 (0: decode in the loop's thread), got {cfg.read_ahead!r}")
    module = load_checkpoint(resolve_ckpt(cfg, required=True)).eval()
    apply_norm_stats(module.net, cfg.norm_stats)
    apply_decode(module, cfg)
    layout, cameras = read_rig(cfg.rig, cfg.rig_format)
    videos = OmegaConf.to_container(cfg.videos) if OmegaConf.is_list(cfg.videos) else cfg.videos
    streams = SynchronizedStreams(camera_sources(videos, layout.image_dirs, layout.camera_names))
    hint = "image folders have none: give frame_rate=<frames per second> or frame_rate in dataset.yaml"
    clock = FrameClock.first_known(cfg.get("frame_rate"), streams.fps, layout.frame_rate, source=cfg.rig, hint=hint)
    undistort = Undistorter(cameras)
    cameras = [c.undistorted() for c in cameras]  # the cameras of the undistorted images
    detector, _ = rig_detector(module, cameras)
    silhouette = silhouette_source(cfg, layout, undistort, streams) if detector.needs_silhouettes else None
    times = StageTimes()
    work_width = max(detector.image_size[1], cfg.background.max_width)  # the network's input, the subtractor's, bev.mp4's views
    tf = identity_transform(detector.image_size)
    prepare = camera_work(streams, layout.calibration_size, undistort, cameras, tf, silhouette, work_width, times)
    tracker = hydra.utils.instantiate(cfg.tracker)
    if not tracker.online:
        log.warning(
            "%s is offline: its tracks come at the end, into tracks.csv, not into bev.mp4 (tracker=online draws them)", type(tracker).__name__
        )
    out = Path(cfg.out) if cfg.get("out") else output_dir(cfg)
    out.mkdir(parents=True, exist_ok=True)
    forward = deployed(detector, cfg.runtime, out)
    bev_video = BevVideo(out / "bev.mp4", module.bev_grid, clock.frame_rate, cameras if cfg.views else None) if cfg.bev_video else None
    torch.set_grad_enabled(False)

    frames, xys, scores, points = [], [], [], []
    start = time.perf_counter()
    columns = (TextColumn("video"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[fps]} frames/s"), TimeElapsedColumn())
    with Progress(*columns, disable=not cfg.progress) as bar:
        task = bar.add_task("video", total=streams.length, fps="-")
        synchronized = streams.synchronized(prepare, cfg.read_ahead, times)
        while cfg.max_frames is None or len(frames) < cfg.max_frames:
            with times("waiting for frames"):
                synced = next(synchronized, None)
            if synced is None:
                break
            with times("model"):
                batch = stack_views([f.view for f in synced.images])
                silhouettes = torch.from_numpy(np.stack([f.silhouette for f in synced.images]))[:, None] if silhouette else None
                center, offset = forward(batch["images"], silhouettes)
                found = module.detections({"center": center, "offset": offset}, torch.tensor([synced.index]))[0]
            xy, score = found["xy"].numpy(), found["score"].numpy()
            with times("tracker"):
                step = tracker.step(Detections(synced.index, clock.time_of(synced.index), xy, score))
            frames.append(synced.index)
            xys.append(xy)
            scores.append(score)
            points += step
            if bev_video is not None:
                with times("writing bev.mp4"):
                    heat = torch.sigmoid(center.float())[0, 0].numpy()
                    bev_video.write(heat, xy, {p.track_id: (p.x_m, p.y_m) for p in step}, [f.image for f in synced.images])
            fps = len(frames) / (time.perf_counter() - start)
            bar.update(task, advance=1, fps=f"{fps:.1f}")
            if len(frames) % 50 == 0:
                log.info("frame %d: %d frames at %.2f frames/s", synced.index, len(frames), fps)
        synchronized.close()  # stops the reader threads
    if bev_video is not None:
        bev_video.close()
    with times("tracker"):
        points += tracker.finish()  # an offline tracker's points all come at the end (not in bev.mp4)
    seconds = time.perf_counter() - start
    return write_outputs(out, module.position_grid, clock, frames, xys, scores, points, streams.problems, seconds, times.seconds(), cfg.runtime)


def write_outputs(
    out: Path,
    grid,
    clock: FrameClock,
    frames: list[int],
    xys: list,
    scores: list,
    points: list[TrackPoint],
    problems: list[str],
    seconds: float,
    stage_seconds: dict[str, float],
    runtime: str,
) -> dict:
    """The per-frame files (see the module docstring) and the run's summary, with the seconds of
    each stage (``stage_seconds``; the per-camera stages summed over the cameras' threads)."""
    if not frames:
        raise ConfigError(f"no frame was read from every camera ({'; '.join(problems) or 'the sources are empty'})")
    count = write_detections(out, frames, xys, scores, grid, frame_rate=clock.frame_rate)
    points = sorted(points, key=lambda p: (p.frame, p.track_id))
    write_frames(out / "frames.txt", frames)
    write_tracks_csv(out / "tracks.csv", points)
    write_tracks_json(out / "tracks.json", points, frames)
    summary = {
        "frames": len(frames),
        "detections": count,
        "tracks": len({p.track_id for p in points}),
        "seconds": round(seconds, 3),
        "frames_per_second": round(len(frames) / seconds, 3),
        "runtime": runtime,
        "stage_seconds": {stage: round(t, 3) for stage, t in stage_seconds.items()},
        "problems": problems,
    }
    (out / "video.json").write_text(json.dumps(summary, indent=2))
    log.info(
        "%d frames (%.2f frames/s): %d detections, %d tracks written to %s", len(frames), summary["frames_per_second"], count, summary["tracks"], out
    )
    if problems:
        log.warning("%d problem(s) with the inputs, listed in %s", len(problems), out / "video.json")
    return {k: float(v) for k, v in summary.items() if k not in ("problems", "stage_seconds", "runtime")}
