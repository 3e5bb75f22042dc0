"""``pvhdet video ckpt_path=<file.ckpt> rig=<dir> videos=<dir>|[<C1.mp4>, ...]``: a trained model
on a calibrated rig's synchronized cameras, frame by frame.

The rig is a ``dataset.yaml`` + ``calibrations/`` folder (no annotations, no images; see
:func:`pvhdet.data.formats.read_rig`); ``videos`` gives one video file or image folder per camera
(:func:`pvhdet.data.video.camera_sources`). Frames are streamed in lockstep
(:class:`pvhdet.data.video.SynchronizedStreams`: a dropped or missing frame is reported and
skipped for every camera, never shifted). Per frame: cameras with lens distortion are undistorted
first (:class:`pvhdet.data.undistort.Undistorter`, OpenCV remap maps built once per camera;
the calibration's K holds for the undistorted image), then each view is resized to the checkpoint's
input size, the PVH's silhouettes come from one online background subtractor per camera
(:class:`pvhdet.silhouettes.background.OnlineBackgroundSubtractor`, run at most
``background.max_width`` pixels wide, started from an image of the empty scene per camera with
``background.plates=<folder>``, else warmed up on ``background.warmup_frames`` frames spread over
each video; or masks stored in the rig folder: ``silhouettes=<source>``), the model runs with its sampling plan fixed for the rig
(:class:`pvhdet.models.fixed_rig.FixedRigDetector`), the heatmap is decoded and the tracker
(``tracker`` group) steps online. Writes to the run folder (or ``out``): ``detections.json``,
``detections.csv``, ``frame_rate.txt``, ``frames.txt``, ``tracks.csv``, ``tracks.json``, ``bev.mp4`` (the occupancy
map with detections and tracks, beside the camera views with ``views=true``) and ``video.json``
(frames, frames/second, the problems seen).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import hydra
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from pvhdet.commands.build import load_checkpoint, output_dir, resolve_ckpt, rig_detector
from pvhdet.data.augment import identity_transform
from pvhdet.data.dataset import network_view, stack_views
from pvhdet.data.detections import write_detections
from pvhdet.data.formats import FrameClock, Layout, check_image_size, read_rig
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.data.undistort import Undistorter
from pvhdet.data.video import SyncedFrame, SynchronizedStreams, camera_sources, read_plates
from pvhdet.errors import ConfigError
from pvhdet.metrics import write_frames
from pvhdet.silhouettes.background import OnlineBackgroundSubtractor
from pvhdet.tracking import Detections, TrackPoint, write_tracks_csv, write_tracks_json
from pvhdet.viz.bev_video import BevVideo

log = logging.getLogger(__name__)


def background_size(image_size: tuple[int, int], max_width: int) -> tuple[int, int]:
    """(H, W) the background subtractor runs at: the camera's aspect, at most ``max_width`` wide."""
    h, w = image_size
    scale = min(1.0, max_width / w)
    return max(1, int(round(h * scale))), max(1, int(round(w * scale)))


def silhouette_reader(
    cfg: DictConfig, layout: Layout, undistort: Undistorter, streams: SynchronizedStreams
) -> Callable[[SyncedFrame], list[np.ndarray]]:
    """``frame -> [float32 H x W mask in [0, 1] per camera]`` for a frame of undistorted images.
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

        def resized(image: np.ndarray, like: np.ndarray) -> np.ndarray:
            """``image`` at the size the subtractor runs at for frames like ``like``."""
            h, w = background_size(like.shape[:2], cfg.background.max_width)
            return cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)

        plates = None
        if cfg.background.get("plates"):  # read (and checked) now, before any frame
            plates = read_plates(cfg.background.plates, layout.image_dirs, layout.camera_names, layout.calibration_size)
            plates = [undistort.image(v, plate) for v, plate in enumerate(plates)]
        elif warmup:
            for v, (stream, subtractor) in enumerate(zip(streams.streams, subtractors)):
                subtractor.warm_up([resized(undistort.image(v, image), image) for image in stream.sample(warmup, cfg.max_frames)])

        def subtract(synced: SyncedFrame) -> list[np.ndarray]:
            masks = []
            for v, (image, subtractor) in enumerate(zip(synced.images, subtractors)):
                if plates is not None and subtractor.background is None:  # the empty scene is its first frame
                    subtractor.apply(resized(plates[v], image))
                masks.append(subtractor.apply(resized(image, image)).astype(np.float32) / 255.0)
            return masks

        return subtract
    root = Path(cfg.rig)

    def stored(synced: SyncedFrame) -> list[np.ndarray]:
        paths = [silhouette_path(root, layout, cfg.silhouettes, v, synced.index) for v in range(layout.num_views)]
        return [undistort.mask(v, read_mask(p, image.shape[:2])) for v, (p, image) in enumerate(zip(paths, synced.images))]

    return stored


def main(cfg: DictConfig) -> dict[str, float]:
    if not cfg.get("rig") or not cfg.get("videos"):
        raise ConfigError("`pvhdet video` needs rig=<folder with dataset.yaml and calibrations/> and videos=<folder>|[<one per camera>]")
    module = load_checkpoint(resolve_ckpt(cfg, required=True)).eval()
    layout, cameras = read_rig(cfg.rig, cfg.rig_format)
    videos = OmegaConf.to_container(cfg.videos) if OmegaConf.is_list(cfg.videos) else cfg.videos
    streams = SynchronizedStreams(camera_sources(videos, layout.image_dirs, layout.camera_names))
    hint = "image folders have none: give frame_rate=<frames per second> or frame_rate in dataset.yaml"
    clock = FrameClock.first_known(cfg.get("frame_rate"), streams.fps, layout.frame_rate, source=cfg.rig, hint=hint)
    undistort = Undistorter(cameras)
    cameras = [c.undistorted() for c in cameras]  # the cameras of the undistorted images
    detector, _ = rig_detector(module, cameras)
    tf = identity_transform(detector.image_size)
    silhouette_masks = silhouette_reader(cfg, layout, undistort, streams) if detector.needs_silhouettes else None
    tracker = hydra.utils.instantiate(cfg.tracker)
    if not tracker.online:
        log.warning(
            "%s is offline: its tracks come at the end, into tracks.csv, not into bev.mp4 (tracker=online draws them)", type(tracker).__name__
        )
    out = Path(cfg.out) if cfg.get("out") else output_dir(cfg)
    out.mkdir(parents=True, exist_ok=True)
    bev_video = BevVideo(out / "bev.mp4", module.bev_grid, clock.frame_rate, cameras if cfg.views else None) if cfg.bev_video else None
    torch.set_grad_enabled(False)

    frames, xys, scores, points = [], [], [], []
    start = time.perf_counter()
    columns = (TextColumn("video"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[fps]} frames/s"), TimeElapsedColumn())
    with Progress(*columns, disable=not cfg.progress) as bar:
        task = bar.add_task("video", total=streams.length, fps="-")
        for synced in streams:
            if cfg.max_frames is not None and len(frames) >= cfg.max_frames:
                break
            if not frames:  # the first frame fixes the image size of every camera
                for source, image in zip(streams.sources, synced.images):
                    check_image_size(source, image.shape[:2], layout.calibration_size)
            synced = SyncedFrame(synced.index, [undistort.image(v, image) for v, image in enumerate(synced.images)])
            batch = stack_views([network_view(image, cam, tf) for image, cam in zip(synced.images, cameras)])
            silhouettes = None
            if detector.needs_silhouettes:
                masks = [tf.apply_image(m, interpolation=cv2.INTER_AREA) for m in silhouette_masks(synced)]
                silhouettes = torch.from_numpy(np.stack(masks))[:, None]
            center, offset = detector(batch["images"], silhouettes)
            found = module.detections({"center": center, "offset": offset}, torch.tensor([synced.index]))[0]
            xy, score = found["xy"].numpy(), found["score"].numpy()
            step = tracker.step(Detections(synced.index, clock.time_of(synced.index), xy, score))
            frames.append(synced.index)
            xys.append(xy)
            scores.append(score)
            points += step
            if bev_video is not None:
                heat = torch.sigmoid(center.float())[0, 0].numpy()
                bev_video.write(heat, xy, {p.track_id: (p.x_m, p.y_m) for p in step}, synced.images)
            fps = len(frames) / (time.perf_counter() - start)
            bar.update(task, advance=1, fps=f"{fps:.1f}")
            if len(frames) % 50 == 0:
                log.info("frame %d: %d frames at %.2f frames/s", synced.index, len(frames), fps)
    if bev_video is not None:
        bev_video.close()
    points += tracker.finish()  # an offline tracker's points all come at the end (not in bev.mp4)
    seconds = time.perf_counter() - start
    return write_outputs(out, module.position_grid, clock, frames, xys, scores, points, streams.problems, seconds)


def write_outputs(
    out: Path, grid, clock: FrameClock, frames: list[int], xys: list, scores: list, points: list[TrackPoint], problems: list[str], seconds: float
) -> dict:
    """The per-frame files (see the module docstring) and the run's summary."""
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
        "problems": problems,
    }
    (out / "video.json").write_text(json.dumps(summary, indent=2))
    log.info(
        "%d frames (%.2f frames/s): %d detections, %d tracks written to %s", len(frames), summary["frames_per_second"], count, summary["tracks"], out
    )
    if problems:
        log.warning("%d problem(s) with the inputs, listed in %s", len(problems), out / "video.json")
    return {k: float(v) for k, v in summary.items() if k != "problems"}
