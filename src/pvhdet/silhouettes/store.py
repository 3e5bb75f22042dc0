"""Where silhouettes live on disk, how they are written and read, and the resumable driver.

Masks are 8-bit single-channel PNGs at the stored image size, one per view and frame::

    <root>/silhouettes/<source>/<image_dir>/<frame>.png      0 = background, 255 = person
    <root>/silhouettes/<source>/source.json                  what the masks are (see below)

A source stores what it produces: ``maskrcnn`` soft person probabilities (``round(255 p)``), the
others binary 0 / 255 masks. ``source.json`` records which (``"values": "soft" | "binary"``), the
threshold that turns them into silhouettes (``"threshold": 0.5``; the occupancy volume binarises
with its ``mask_threshold``, 0.5 by default) and the source's options.

:func:`compute_silhouettes` precomputes one source for a whole dataset. It skips masks that
already exist (a run can be interrupted at any point and restarted), never overwrites a file,
and writes each mask through :mod:`pvhdet.atomic` (a temporary file in the same folder renamed
into place), so a mask file is either complete or absent; the driver deletes temporaries of
killed runs when it starts (it assumes one writer per source folder at a time).

A source is a generator ``(index, todo, **kwargs) -> iterator of (view, frame, uint8 H x W)``
that yields every ``(view, frame)`` of ``todo`` once: ``maskrcnn`` (:mod:`.maskrcnn`),
``background`` (:mod:`.background`) and ``boxes`` (:mod:`.boxes`). ``rendered`` masks are
written by the synthetic generator and can only be checked for, not computed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import json

import cv2
import numpy as np
from PIL import Image
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from pvhdet.atomic import remove_temporaries, write_bytes_atomic
from pvhdet.data.formats import DatasetIndex, Layout
from pvhdet.errors import DatasetError

SOURCES = ("maskrcnn", "background", "boxes", "rendered")
SOFT_SOURCES = ("maskrcnn",)  # store probabilities; the rest store binary masks
MANIFEST = "source.json"

MaskSource = Callable[..., Iterator[tuple[int, int, np.ndarray]]]


def silhouette_path(root: Path | str, layout: Layout, source: str, view: int, frame: int) -> Path:
    """``<root>/silhouettes/<source>/<image_dir of view>/<image name of frame, as .png>``."""
    if not 0 <= view < layout.num_views:
        raise ValueError(f"view {view} outside 0..{layout.num_views - 1}")
    name = Path(layout.image_name(frame)).with_suffix(".png").name
    return Path(root) / "silhouettes" / source / layout.image_dirs[view] / name


def mask_size(index: DatasetIndex) -> tuple[int, int]:
    """(H, W) of the masks of ``index``: the stored image size, or the calibration's without images."""
    return index.image_size if index.image_size is not None else index.layout.calibration_size


def write_manifest(root: Path | str, source: str, options: dict | None = None, threshold: float = 0.5) -> Path:
    """Record in ``silhouettes/<source>/source.json`` what the masks of ``source`` hold."""
    values = "soft" if source in SOFT_SOURCES else "binary"
    spec = {"source": source, "values": values, "threshold": threshold, "options": options or {}}
    path = Path(root) / "silhouettes" / source / MANIFEST
    write_bytes_atomic(path, (json.dumps(spec, indent=1, sort_keys=True, default=str) + "\n").encode())
    return path


def write_mask_atomic(path: Path | str, mask: np.ndarray, durable: bool = True) -> None:
    """Write ``mask`` (uint8 H x W) as a PNG at ``path``, atomically; ``durable``: fsync it too."""
    path = Path(path)
    if mask.dtype != np.uint8 or mask.ndim != 2:
        raise ValueError(f"mask for {path} must be a 2-D uint8 array, got {mask.dtype} with shape {mask.shape}")
    ok, png = cv2.imencode(".png", mask)
    if not ok:
        raise RuntimeError(f"OpenCV could not encode the mask for {path} as PNG")
    write_bytes_atomic(path, png.tobytes(), durable)


def read_mask(path: Path | str, size: tuple[int, int]) -> np.ndarray:
    """Read an 8-bit single-channel mask as float32 H x W in [0, 1]; DatasetError if unusable.

    ``size`` is the expected (H, W). Truncated or non-image files, other pixel formats and
    other sizes are reported with the file's name.
    """
    path = Path(path)
    try:
        with Image.open(path) as im:
            im.load()
            mode, array = im.mode, np.asarray(im)
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise DatasetError(path, f"not a readable mask image ({exc.__class__.__name__}: {exc})") from None
    if mode != "L":
        raise DatasetError(path, f"mask must be 8-bit single-channel (PIL mode 'L'), got mode {mode!r}")
    if array.shape != tuple(size):
        raise DatasetError(path, f"mask is {array.shape[1]}x{array.shape[0]}, expected {size[1]}x{size[0]} (W x H)")
    return array.astype(np.float32) / 255.0


def read_image(path: Path | str, size: tuple[int, int]) -> np.ndarray:
    """Read a camera image as uint8 H x W x 3 BGR; DatasetError if unreadable or not ``size``."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise DatasetError(path, "not a readable image")
    if image.shape[:2] != tuple(size):
        raise DatasetError(path, f"image is {image.shape[1]}x{image.shape[0]}, expected {size[1]}x{size[0]} (W x H)")
    return image


def _source(name: str) -> MaskSource:
    # Imported here: the sources import this module for read_image.
    from pvhdet.silhouettes import background, boxes, maskrcnn

    return {"maskrcnn": maskrcnn.maskrcnn_masks, "background": background.background_masks, "boxes": boxes.box_masks}[name]


def compute_silhouettes(
    index: DatasetIndex,
    source: str,
    batch_size: int = 4,
    progress: bool = True,
    **source_kwargs,
) -> int:
    """Write the ``source`` mask of every frame and view of ``index`` that is not on disk yet.

    Returns the number of masks written. ``batch_size`` is the number of images per forward
    pass for ``maskrcnn``; the other sources stream one image at a time. ``source_kwargs`` go
    to the source (see :func:`.maskrcnn.maskrcnn_masks`, :func:`.background.background_masks`,
    :func:`.boxes.box_masks`). Asking for ``rendered`` checks that those masks exist.
    """
    if source not in SOURCES:
        raise ValueError(f"unknown silhouette source {source!r}; expected one of {', '.join(SOURCES)}")
    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    layout = index.layout
    paths = {
        (v, f): silhouette_path(index.root, layout, source, v, f) for v in range(layout.num_views) for f in index.frames
    }
    todo = [key for key, path in paths.items() if not path.is_file()]
    if source == "rendered":
        if todo:
            raise DatasetError(
                paths[todo[0]],
                f"{len(todo)} of {len(paths)} rendered masks are missing; 'rendered' masks are written by the "
                "synthetic generator (pvhdet.data.synthetic) and cannot be computed here",
            )
        return 0
    for folder in sorted({p.parent for p in paths.values()}):
        remove_temporaries(folder)
    write_manifest(index.root, source, source_kwargs)
    if not todo:
        return 0
    kwargs = dict(source_kwargs, batch_size=batch_size) if source == "maskrcnn" else source_kwargs
    size = mask_size(index)
    written = 0
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, disable=not progress) as bar:
        task = bar.add_task(f"silhouettes/{source}", total=len(todo))
        for view, frame, mask in _source(source)(index, todo, **kwargs):
            if mask.shape != size:
                raise RuntimeError(f"source {source!r} produced a {mask.shape} mask, expected {size}")
            path = paths[(view, frame)]
            if not path.exists():  # never overwrite, even a file that appeared meanwhile
                write_mask_atomic(path, mask)
                written += 1
            bar.advance(task)
    return written
