"""Where silhouettes live on disk and how they are written and read (what the datasets read and
the silhouette sources write).

Masks are 8-bit single-channel PNGs at the stored image size, one per view and frame::

    <root>/silhouettes/<source>/<image_dir>/<frame>.png      0 = background, 255 = person
    <root>/silhouettes/<source>/source.json                  what the masks are (see below)

A source stores what it produces: ``maskrcnn`` soft person probabilities (``round(255 p)``), the
others binary 0 / 255 masks. ``source.json`` records which (``"values": "soft" | "binary"``), the
threshold that turns them into silhouettes (``"threshold": 0.5``) and the source's options. The
occupancy volume binarises at its ``mask_threshold``: :func:`check_threshold` refuses a soft
source recorded at another threshold (a binary one gives the same silhouette at any threshold
strictly between 0 and 1).

Masks are written through :mod:`pvhdet.atomic` (a temporary file in the same folder renamed into
place), so a mask file is either complete or absent. The producers are :mod:`pvhdet.silhouettes`
(``maskrcnn``, ``background``, ``boxes``, ``learned``) and the simulator (``rendered``).
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
from PIL import Image

from pvhdet.atomic import write_bytes_atomic
from pvhdet.data.formats import DatasetIndex, Layout
from pvhdet.errors import DatasetError

SOURCES = ("maskrcnn", "background", "boxes", "learned", "rendered")
SOFT_SOURCES = ("maskrcnn",)  # store probabilities; the rest store binary masks
MANIFEST = "source.json"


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
    path = manifest_path(root, source)
    write_bytes_atomic(path, (json.dumps(spec, indent=1, sort_keys=True, default=str) + "\n").encode())
    return path


def manifest_path(root: Path | str, source: str) -> Path:
    """``<root>/silhouettes/<source>/source.json``."""
    return Path(root) / "silhouettes" / source / MANIFEST


def read_manifest(root: Path | str, source: str) -> dict | None:
    """``silhouettes/<source>/source.json`` of ``root``, or None where the source has none (masks
    written before manifests existed, or by hand)."""
    path = manifest_path(root, source)
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise DatasetError(path, f"not valid JSON ({exc})") from None


def check_threshold(root: Path | str, source: str, mask_threshold: float | None) -> None:
    """Refuse silhouettes of ``source`` that the occupancy would binarise at another threshold than
    the one the source records: a soft source's recorded threshold must equal ``mask_threshold``; a
    binary source needs one strictly between 0 and 1. No manifest or no threshold: nothing to check."""
    spec = read_manifest(root, source)
    if spec is None or mask_threshold is None:
        return
    path = manifest_path(root, source)
    if spec.get("values") == "soft" and abs(float(spec["threshold"]) - mask_threshold) > 1e-9:
        raise DatasetError(
            path,
            f"soft masks recorded for threshold {spec['threshold']}, but the occupancy binarises at {mask_threshold}: set occupancy.mask_threshold={spec['threshold']}",
        )
    if spec.get("values") == "binary" and not 0.0 < mask_threshold < 1.0:
        raise DatasetError(path, f"binary 0/255 masks need occupancy.mask_threshold strictly between 0 and 1, got {mask_threshold}")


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
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:  # SyntaxError: PIL's broken PNG chunk
        raise DatasetError(path, f"not a readable mask image ({exc.__class__.__name__}: {exc})") from None
    if mode != "L":
        raise DatasetError(path, f"mask must be 8-bit single-channel (PIL mode 'L'), got mode {mode!r}")
    if array.shape != tuple(size):
        raise DatasetError(path, f"mask is {array.shape[1]}x{array.shape[0]}, expected {size[1]}x{size[0]} (W x H)")
    return array.astype(np.float32) / 255.0
