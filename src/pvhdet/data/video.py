"""Synchronized cameras as streams: one video file or image folder per camera, read in lockstep.

Frames are decoded one at a time (never all in memory) and kept in sync by frame index:

- an image folder holds ``<frame number>.<ext>`` files; a frame number missing in some camera's
  folder is reported and skipped for every camera (the others are not shifted onto it);
- a video is read in order; its frame index is its timestamp times its frame rate, so a gap in
  the timestamps (a dropped frame) is reported and that index skipped for every camera;
- a camera that ends before the others is reported, and the streams stop there.

Every problem is a warning naming the camera's file; :attr:`SynchronizedStreams.problems` keeps
them (the caller reports how many frames were skipped).
:meth:`SynchronizedStreams.synchronized` can give every camera its own reader thread that decodes
(and prepares: undistorts, resizes, segments) up to ``read_ahead`` frames ahead of the caller
(:func:`read_ahead_of`): OpenCV and NumPy release the GIL in that work, so seven decoders run beside
the model instead of before it. :func:`read_plates` reads an
optional image of the empty scene per camera (the background subtractor's start);
:meth:`CameraStream.sample` reads frames spread over a camera's video (its warm-up instead).
"""

from __future__ import annotations

import logging
import queue
import re
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

import cv2
import numpy as np

from pvhdet.data.formats import IMAGE_EXTENSIONS, check_image_size
from pvhdet.errors import DatasetError
from pvhdet.stage_times import StageTimes

log = logging.getLogger(__name__)

T = TypeVar("T")
Prepare = Callable[[int, int, np.ndarray], object]  # (camera, frame index, BGR image) -> what the caller needs of it


def read_ahead_of(items: Iterable[T], depth: int, name: str = "reader") -> Iterator[T]:
    """The items of ``items`` in order, produced by a daemon thread at most ``depth`` (>= 1) ahead
    of the consumer. An exception raised while producing is raised to the consumer at the item
    where it happened. Closing this generator (a ``break`` out of its loop, or its garbage
    collection) stops the thread and closes ``items``' iterator in it (releasing, e.g., a video)."""
    if depth < 1:
        raise ValueError(f"read_ahead depth must be >= 1, got {depth}")
    slots: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def put(entry: tuple[str, object]) -> bool:
        """Queue ``entry`` unless the consumer has gone; False when it has."""
        while not stop.is_set():
            try:
                slots.put(entry, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        iterator = iter(items)
        try:
            for item in iterator:
                if not put(("item", item)):
                    return
            put(("end", None))
        except BaseException as error:  # re-raised in the consumer
            put(("error", error))
        finally:
            close = getattr(iterator, "close", None)
            if close is not None:
                close()

    thread = threading.Thread(target=produce, name=name, daemon=True)
    thread.start()
    try:
        while True:
            kind, value = slots.get()
            if kind == "end":
                return
            if kind == "error":
                raise value
            yield value
    finally:
        stop.set()
        thread.join()


def evenly_spaced(length: int, count: int) -> list[int]:
    """``min(count, length)`` distinct positions in ``range(length)`` (``count`` >= 0), spread
    evenly, the first and (for ``count`` > 1) the last included."""
    return sorted({int(i) for i in np.linspace(0, length - 1, min(count, length)).round()}) if length else []


@dataclass(frozen=True)
class SyncedFrame:
    """Frame ``index`` of every camera, in camera order: BGR uint8 H x W x 3 images (or what the
    streams' ``prepare`` made of them)."""

    index: int
    images: list


class CameraStream:
    """One camera's frames as ``(frame index, BGR image)`` in increasing index order."""

    def __init__(self, source: Path | str) -> None:
        self.source = Path(source)
        if self.source.is_dir():
            files = {int(p.stem): p for p in self.source.iterdir() if p.suffix.lower() in IMAGE_EXTENSIONS and re.fullmatch(r"\d+", p.stem)}
            if not files:
                raise DatasetError(self.source, "no <frame number>.png|jpg images in this camera folder")
            self.files = dict(sorted(files.items()))
            self.fps = None
            self.frame_count = None  # numbered files: a gap is seen by number, not by length
        elif self.source.is_file():
            capture = cv2.VideoCapture(str(self.source))
            if not capture.isOpened():
                raise DatasetError(self.source, "OpenCV cannot open this video")
            self.fps = capture.get(cv2.CAP_PROP_FPS) or None
            self.frame_count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) or None
            capture.release()
            self.files = None
        else:
            raise DatasetError(self.source, "no such video file or image folder")

    def sample(self, count: int, within: int | None = None) -> list[np.ndarray]:
        """``count`` BGR images spread evenly over the camera's first ``within`` frames (None: all),
        first and last included, in time order: the background subtractor's warm-up. A video
        whose length is unknown gives its first ``count`` frames."""
        if self.files is not None:
            paths = list(self.files.values())[:within]
            return [self._read(paths[i]) for i in evenly_spaced(len(paths), count)]
        length = self.frame_count if within is None or self.frame_count is None else min(within, self.frame_count)
        capture = cv2.VideoCapture(str(self.source))
        try:
            images = []
            for i in evenly_spaced(length, count) if length else range(count):
                if length:
                    capture.set(cv2.CAP_PROP_POS_FRAMES, i)
                ok, image = capture.read()
                if not ok:
                    break
                images.append(image)
        finally:
            capture.release()
        if not images:
            raise DatasetError(self.source, "no frame could be read")
        return images

    @staticmethod
    def _read(path: Path) -> np.ndarray:
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise DatasetError(path, "not a readable image")
        return image

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        if self.files is not None:
            for index, path in self.files.items():
                yield index, self._read(path)
            return
        capture = cv2.VideoCapture(str(self.source))
        try:
            expected = 0
            while True:
                ok, image = capture.read()
                if not ok:
                    return
                millis = capture.get(cv2.CAP_PROP_POS_MSEC)
                index = int(round(millis * self.fps / 1000.0)) if self.fps and millis > 0 else expected
                yield max(index, expected), image
                expected = max(index, expected) + 1
        finally:
            capture.release()


@dataclass
class SynchronizedStreams:
    """The cameras ``sources`` (one video or image folder each, in the rig's camera order) in
    lockstep: iterating yields a :class:`SyncedFrame` per frame index every camera has (see
    :meth:`synchronized` for reader threads and per-camera work)."""

    sources: list[Path]
    problems: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.streams = [CameraStream(s) for s in self.sources]
        counts = {s.source: s.frame_count for s in self.streams if s.frame_count is not None}
        if len(set(counts.values())) > 1:  # a constant-rate file that lost a frame is only shorter
            longest = max(counts.values())
            short = ", ".join(f"{p} has {n}" for p, n in counts.items() if n < longest)
            self._report(f"cameras differ in length: {short} of {longest} frames (a dropped frame shifts every later one)")

    @property
    def length(self) -> int | None:
        """Frames of the shortest camera (a video's header count; None when one is unknown)."""
        lengths = [len(s.files) if s.files is not None else s.frame_count for s in self.streams]
        return None if None in lengths else min(lengths)

    @property
    def fps(self) -> float | None:
        """The videos' frame rate (None for image folders)."""
        return next((s.fps for s in self.streams if s.fps), None)

    def _report(self, message: str) -> None:
        log.warning(message)
        self.problems.append(message)

    def __iter__(self) -> Iterator[SyncedFrame]:
        return self.synchronized()

    def _frames(self, camera: int, prepare: Prepare | None, times: StageTimes) -> Iterator[tuple[int, object]]:
        """Camera ``camera``'s ``(index, prepared image)``, its decoding timed as ``decode``."""
        frames = iter(self.streams[camera])
        while True:
            with times("decode"):
                head = next(frames, None)
            if head is None:
                return
            yield head[0], (head[1] if prepare is None else prepare(camera, *head))

    def synchronized(self, prepare: Prepare | None = None, read_ahead: int = 0, times: StageTimes | None = None) -> Iterator[SyncedFrame]:
        """The synchronized frames, each camera's images passed through ``prepare(camera, index,
        image)`` first when given (the SyncedFrame then holds what it returns). ``read_ahead`` >
        0: each camera is decoded and prepared by its own thread, that many frames ahead at most
        (``prepare`` must then be safe to call for different cameras at once); 0: all in the
        caller's thread. ``times`` adds up the decoding's seconds (over all cameras)."""
        times = StageTimes() if times is None else times
        iterators = [self._frames(c, prepare, times) for c in range(len(self.streams))]
        if read_ahead:
            iterators = [read_ahead_of(it, read_ahead, f"camera {s.source.name}") for it, s in zip(iterators, self.streams)]
        try:
            heads: list[tuple[int, np.ndarray] | None] = [next(it, None) for it in iterators]
            while True:
                ended = [s.source for s, h in zip(self.streams, heads) if h is None]
                if ended:
                    if len(ended) < len(self.streams):
                        self._report(f"{', '.join(map(str, ended))}: ended while other cameras have frames; stopping")
                    return
                index = max(h[0] for h in heads)  # the earliest index every camera can still have
                for c, it in enumerate(iterators):
                    while heads[c] is not None and heads[c][0] < index:
                        lacking = [str(s.source) for s, h in zip(self.streams, heads) if h is not None and h[0] > heads[c][0]]
                        self._report(f"frame {heads[c][0]}: no image from {', '.join(lacking)}; skipped for every camera")
                        heads[c] = next(it, None)
                if any(h is None for h in heads):
                    continue
                if all(h[0] == index for h in heads):
                    yield SyncedFrame(index, [h[1] for h in heads])
                    heads = [next(it, None) for it in iterators]
        finally:  # stop the reader threads (the caller may stop early)
            for it in iterators:
                it.close()


VIDEO_EXTENSIONS = (".mp4", ".avi", ".mov", ".mkv", ".m4v")


def camera_sources(videos: str | Path | list, image_dirs: tuple[str, ...], camera_names: tuple[str, ...]) -> list[Path]:
    """One source per camera, in rig order: ``videos`` is that list already, or a folder holding
    per camera an image folder or a video named like its image folder (``C1``) or its camera
    (``CVLab1``): ``C1/``, ``C1.mp4``, ``CVLab1.mp4``, ..."""
    if isinstance(videos, (list, tuple)):
        if len(videos) != len(image_dirs):
            raise DatasetError(str(videos), f"camera count mismatch: {len(videos)} videos for a rig of {len(image_dirs)} cameras")
        return [Path(v) for v in videos]
    folder = Path(videos)
    if not folder.is_dir():
        raise DatasetError(folder, "videos= must be a list of files/folders (one per camera) or a folder of them")
    sources = []
    for d, name in zip(image_dirs, camera_names):
        found = [folder / d] if (folder / d).is_dir() else [folder / f"{stem}{ext}" for stem in (d, name) for ext in VIDEO_EXTENSIONS]
        found = [p for p in found if p.exists()]
        if not found:
            raise DatasetError(folder, f"no video or image folder for camera {name}: expected {d}/, {d}.mp4 or {name}.mp4")
        sources.append(found[0])
    return sources


def read_plates(
    folder: str | Path, image_dirs: tuple[str, ...], camera_names: tuple[str, ...], calibration_size: tuple[int, int]
) -> list[np.ndarray]:
    """One *background plate* per camera, in rig order: a BGR uint8 image of the empty scene, named
    like the camera's image folder (``C1.png``) or the camera (``CVLab1.jpg``) in ``folder``, at
    any scale of ``calibration_size`` (raw pixels, like the videos). DatasetError naming the file
    or folder when one is missing, unreadable or of another aspect ratio."""
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetError(folder, "background plates: not a folder (one image of the empty scene per camera: C1.png, ...)")
    plates = []
    for d, name in zip(image_dirs, camera_names):
        found = [folder / f"{stem}{ext}" for stem in (d, name) for ext in IMAGE_EXTENSIONS if (folder / f"{stem}{ext}").is_file()]
        if not found:
            raise DatasetError(folder, f"no background plate for camera {name}: expected {d}.png or {name}.png (or .jpg)")
        image = cv2.imread(str(found[0]), cv2.IMREAD_COLOR)
        if image is None:
            raise DatasetError(found[0], "not a readable image")
        check_image_size(found[0], image.shape[:2], calibration_size)
        plates.append(image)
    return plates
