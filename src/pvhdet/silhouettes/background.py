"""Background subtraction silhouettes (OpenCV MOG2 / KNN); needs no weights.

Each camera is static, so its frames in frame order are a video. The model is learned in a
warm-up pass over *all* of the camera's frames, then every requested frame is classified
against the frozen model (``learningRate = 0``). The first frames therefore get a model as good
as the last, and a resumed run produces the same masks as an uninterrupted one. By default the
warm-up uses the rate ``1 / min(n, history)`` for its n-th frame, a plain running average in
which every frame counts the same; OpenCV's automatic rate, ``1 / min(2 n, history)``, gives the
first frames far more weight, so the people standing in them become background modes. People
who stand still for most of the sequence are absorbed into the background: that is the
method's limit, not a bug.

Clean-up of the raw foreground (0 / 127 shadow / 255): shadows are dropped, an optional median
blur removes speckle, then a morphological opening (removes specks smaller than ``open_px``)
and closing (fills holes and gaps up to ``close_px``) with elliptical kernels.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import cv2
import numpy as np

from pvhdet.data.formats import DatasetIndex
from pvhdet.errors import DatasetError
from pvhdet.silhouettes.store import mask_size, read_image

DEFAULT_THRESHOLD = {"mog2": 16.0, "knn": 400.0}  # OpenCV's varThreshold / dist2Threshold defaults


def make_subtractor(
    method: str = "mog2",
    history: int = 500,
    threshold: float | None = None,
    background_ratio: float = 0.6,
    knn_samples: int = 4,
) -> cv2.BackgroundSubtractor:
    """A shadow-detecting OpenCV subtractor; ``threshold`` is varThreshold (mog2) or dist2Threshold (knn).

    ``background_ratio`` (mog2; OpenCV's default is 0.9) is the share of time the background
    modes must explain, ``knn_samples`` (knn; OpenCV's default is 2) the number of close stored
    samples that make a pixel background. The warm-up pass learns from frames that contain
    people, so every pixel also has (small) person modes or samples; with OpenCV's defaults a
    pixel covered by people 10 % of the time already treats them as background. The mog2
    default here tolerates people on a pixel for up to about 40 % of the sequence.
    """
    if method not in DEFAULT_THRESHOLD:
        raise ValueError(f"background method must be one of {sorted(DEFAULT_THRESHOLD)}, got {method!r}")
    if history < 1:
        raise ValueError(f"history must be >= 1, got {history}")
    if not 0.0 < background_ratio <= 1.0 or knn_samples < 1:
        raise ValueError(f"need 0 < background_ratio <= 1 and knn_samples >= 1, got {background_ratio} and {knn_samples}")
    threshold = DEFAULT_THRESHOLD[method] if threshold is None else float(threshold)
    if method == "mog2":
        subtractor = cv2.createBackgroundSubtractorMOG2(history=history, varThreshold=threshold, detectShadows=True)
        subtractor.setBackgroundRatio(background_ratio)
    else:
        subtractor = cv2.createBackgroundSubtractorKNN(history=history, dist2Threshold=threshold, detectShadows=True)
        subtractor.setkNNSamples(knn_samples)
    return subtractor


def _ellipse(px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (px, px))


def clean_foreground(raw: np.ndarray, open_px: int = 3, close_px: int = 7, median_px: int = 0) -> np.ndarray:
    """Raw subtractor output uint8 H x W (0, 127 = shadow, 255) -> uint8 mask of 0 / 255.

    ``median_px`` (odd, 0 = off) median blur, then opening by ``open_px`` and closing by
    ``close_px`` (kernel diameters in pixels, 0 or 1 = off).
    """
    if median_px and median_px % 2 == 0:
        raise ValueError(f"median_px must be odd (or 0 = off), got {median_px}")
    if open_px < 0 or close_px < 0:
        raise ValueError(f"open_px and close_px must be >= 0, got {open_px} and {close_px}")
    mask = np.where(raw == 255, np.uint8(255), np.uint8(0))
    if median_px > 1:
        mask = cv2.medianBlur(mask, median_px)
    if open_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _ellipse(open_px))
    if close_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _ellipse(close_px))
    return mask


def background_masks(
    index: DatasetIndex,
    todo: Sequence[tuple[int, int]],
    method: str = "mog2",
    history: int = 500,
    threshold: float | None = None,
    background_ratio: float = 0.6,
    knn_samples: int = 4,
    learning_rate: float | None = None,
    warmup_passes: int = 1,
    open_px: int = 3,
    close_px: int = 7,
    median_px: int = 0,
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Source ``background``: learn each requested camera over all its frames, then classify ``todo``.

    ``warmup_passes`` passes over the camera's frames (in frame order) learn the model before
    the classification pass, at the fixed ``learning_rate`` or, when None, at the running-average
    rate ``1 / min(n, history)`` of the n-th warm-up frame. The other arguments are those of
    :func:`make_subtractor` and :func:`clean_foreground`.
    """
    if index.image_paths is None:
        raise DatasetError(index.root / "Image_subsets", "background subtraction needs the camera images")
    if warmup_passes < 1:
        raise ValueError(f"warmup_passes must be >= 1, got {warmup_passes}")
    size = mask_size(index)
    frames_of_view: dict[int, list[int]] = {}
    for view, frame in todo:
        frames_of_view.setdefault(view, []).append(frame)
    for view, frames in sorted(frames_of_view.items()):
        subtractor = make_subtractor(method, history, threshold, background_ratio, knn_samples)
        for n, frame in enumerate(index.frames * warmup_passes, start=1):
            rate = 1.0 / min(n, history) if learning_rate is None else learning_rate
            subtractor.apply(read_image(index.image_paths[frame][view], size), learningRate=rate)
        for frame in sorted(frames):
            raw = subtractor.apply(read_image(index.image_paths[frame][view], size), learningRate=0.0)
            yield view, frame, clean_foreground(raw, open_px, close_px, median_px)
