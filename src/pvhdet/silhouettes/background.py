"""Background subtraction silhouettes for static cameras; needs no weights.

Each camera is static, so its frames in frame order are a video. Two methods:

- ``online`` (the default, :class:`OnlineBackgroundSubtractor`): one frame at a time, the state
  carried over. By default it is first warmed up (:meth:`OnlineBackgroundSubtractor.warm_up`,
  ``warmup_frames``) on frames spread over the whole video: a bounded look-ahead that estimates
  the empty scene (:func:`estimate_plate`) when no image of it exists. With ``warmup_frames=0``
  there is no look-ahead: a frame's mask depends on that frame and the earlier ones only.
- ``mog2`` / ``knn`` (:func:`offline_masks`): OpenCV's subtractors learn the model in a warm-up
  pass over *all* of the camera's frames, then classify every frame against the frozen model.

The online model, per pixel, holds two colour hypotheses, each the running mean of the colours
it explained and a *support* (how many frames it explained, capped at ``memory``): the
*background* and a *candidate* (the latest other colour that stayed put). Frames are first
corrected for exposure (a per-channel gain, the median ratio of frame to background). A pixel
is foreground when its colour is more than ``threshold`` away from the background and is not a
shadow of it (same chromaticity, brightness ratio in ``[shadow_min_ratio, 1 / shadow_min_ratio]``;
above 1: a shadow that was in the model and has gone). The candidate replaces the background
when it has more support: a person present in the first frame who walks away stops being
background after as many frames as they stood there.

That counting alone cannot tell a *ghost* (the background holds a person who has left; the
frame shows the ground) from a person standing where the background was seen before: the pixel
histories are mirror images. The outline can: a silhouette's outline is an edge in the image
where a person is, in the background model where a ghost is. So every foreground blob (after a
closing and hole filling) is scored by the edge strength of the frame over that of the model
along its outline: a ghost blob (ratio below ``ghost_edge_ratio``) becomes background at once,
and the pixels near an object blob (ratio above ``object_edge_ratio``) keep their background in
the next frame however long the person stands. A person present from the first frame who never
moves is background from the start, for this and for every method without look-ahead; the
warm-up finds them when they move within the sampled frames.

Pixel sizes are given for 1080-row images and scaled by height / 1080.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import cv2
import numpy as np

from pvhdet.data.formats import DatasetIndex
from pvhdet.data.images import read_image
from pvhdet.data.masks import mask_size
from pvhdet.data.video import evenly_spaced
from pvhdet.errors import DatasetError

DEFAULT_THRESHOLD = {"mog2": 16.0, "knn": 400.0}  # OpenCV's varThreshold / dist2Threshold defaults
METHODS = ("online", "mog2", "knn")
REFERENCE_ROWS = 1080  # pixel parameters are stated for images of this height


def _ellipse(px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (px, px))


def scaled_px(px_at_reference: float, rows: int, minimum: int = 1) -> int:
    """An odd kernel diameter: ``px_at_reference`` (for 1080-row images) scaled to ``rows``."""
    px = max(minimum, int(round(px_at_reference * rows / REFERENCE_ROWS)))
    return px if px % 2 else px + 1


# --------------------------------------------------------------------------------------------
# Online


def channel_max(x: np.ndarray) -> np.ndarray:
    """The largest of the three channels of a ... x 3 array, shape ... (elementwise on the
    channel slices: numpy's ``max(-1)`` over three is many times slower)."""
    return np.maximum(np.maximum(x[..., 0], x[..., 1]), x[..., 2])


def colour_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest per-channel absolute difference of two float32 H x W x 3 images, H x W."""
    return channel_max(cv2.absdiff(a, b))


def exposure_gain(frame: np.ndarray, reference: np.ndarray, step: int) -> np.ndarray:
    """Per-channel gain of H x W x 3 ``frame`` (uint8 or float32) over float32 ``reference``: the
    median ratio (in float32) on a grid of ``step``, float32 3."""
    ratio = (frame[::step, ::step].astype(np.float32) + 1.0) / (reference[::step, ::step] + 1.0)
    return np.median(ratio.reshape(-1, 3), axis=0).astype(np.float32)


LEVELS = np.arange(256, dtype=np.float32)[:, None]  # 256 x 1: the uint8 levels as float32


def divided(image: np.ndarray, gain: np.ndarray) -> np.ndarray:
    """uint8 H x W x 3 ``image`` as float32 divided by the float32 3 ``gain`` per channel, float32 H x W x 3.

    Exactly ``image.astype(np.float32) / gain``, by a table of the 256 levels per channel.
    """
    return cv2.LUT(image, (LEVELS / gain).reshape(256, 1, 3))


def sample_step(rows: int) -> int:
    """The grid step of :func:`exposure_gain` for ``rows``-row images: about 64 x 114 pixels at 16:9."""
    return max(1, rows // 64)


def estimate_plate(frames: Sequence[np.ndarray], threshold: float = 12.0) -> np.ndarray:
    """An image of the empty scene (uint8 H x W x 3) from frames of one static camera (uint8 H x W x 3 each).

    The frames are brought to a common exposure (each divided by its per-channel gain over the
    per-pixel median of all of them). Per pixel, the colour that the most frames agree with
    (largest per-channel difference at most ``threshold``; ties go to the earlier frame) seeds
    the background, whose value is the mean of the frames that agree with that seed: the
    background is the colour seen most often, not only when it is seen in over half the frames
    (where a median would find it). A person who stands on a pixel in more of the frames than
    any other colour is seen there is in the plate; spreading the frames over the video keeps
    that rare.
    """
    if len(frames) < 1:
        raise ValueError("estimate_plate needs at least one frame")
    shapes = {f.shape for f in frames}
    if len(shapes) > 1 or any(f.dtype != np.uint8 or f.ndim != 3 or f.shape[2] != 3 for f in frames):
        raise ValueError(f"frames must be uint8 H x W x 3 BGR of one size, got shapes {sorted(shapes)}")
    stack = np.stack(frames).astype(np.float32)  # N x H x W x 3
    step = sample_step(stack.shape[1])
    median = np.median(stack, axis=0)
    for frame in stack:
        frame /= exposure_gain(frame, median, step)
    agree = np.zeros(stack.shape[:3], np.int32)  # N x H x W: frames that agree with frame i, itself included
    for i in range(len(stack)):
        agree[i] += 1
        for j in range(i + 1, len(stack)):
            close = colour_distance(stack[i], stack[j]) <= threshold
            agree[i] += close
            agree[j] += close
    seed = np.take_along_axis(stack, agree.argmax(0)[None, ..., None], axis=0)[0]  # H x W x 3
    total, count = np.zeros_like(seed), np.zeros(seed.shape[:2], np.float32)
    for frame in stack:
        member = colour_distance(frame, seed) <= threshold  # the seed's own frame always is
        total += frame * member[..., None]
        count += member
    return np.clip(np.rint(total / count[..., None]), 0, 255).astype(np.uint8)


def shadow_like(colour: np.ndarray, model: np.ndarray, min_ratio: float, chroma: float) -> np.ndarray:
    """Which N x 3 colours are a shade of the N x 3 ``model`` colours: bool N.

    Shade: the brightness ratio (sum of channels, +1 each) lies in ``[min_ratio, 1 / min_ratio]``
    and every chromaticity coordinate (channel / sum) differs by less than ``chroma``.
    """
    s_colour = (colour[:, 0] + colour[:, 1] + colour[:, 2] + 3.0)[:, None]  # N x 1, summed as numpy's sum(1)
    s_model = (model[:, 0] + model[:, 1] + model[:, 2] + 3.0)[:, None]
    ratio = s_colour[:, 0] / s_model[:, 0]
    chroma_shift = channel_max(np.abs(colour / s_colour - model / s_model))
    return (ratio >= min_ratio) & (ratio <= 1.0 / min_ratio) & (chroma_shift < chroma)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """uint8 0 / 255 mask with every background region that does not reach the border set to 255."""
    h, w = mask.shape
    outside = np.zeros((h + 2, w + 2), np.uint8)  # a zero frame joins all border regions
    outside[1:-1, 1:-1] = mask
    cv2.floodFill(outside, None, (0, 0), 255)  # now 0 only in the holes
    return mask | ~outside[1:-1, 1:-1]


def gradient_magnitude(image: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Colour edge strength of a float32 H x W x 3 image at the flat pixel indices ``at`` (int N):
    the largest channel's |d/dx| + |d/dy| (3 x 3 Sobel), float32 N."""
    dx = cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=3).reshape(-1, 3)[at]  # N x 3
    dy = cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=3).reshape(-1, 3)[at]
    return channel_max(np.abs(dx) + np.abs(dy))


def outline_edge_ratio(mask: np.ndarray, image: np.ndarray, model: np.ndarray, band_px: int) -> tuple[np.ndarray, np.ndarray]:
    """Per 8-connected blob of ``mask``: summed :func:`gradient_magnitude` of ``image`` over that
    of ``model`` (float32 H x W x 3 each) along its outline.

    The outline is the band ``dilate(mask) - erode(mask)`` of diameter ``band_px``. Returns the
    blob labels (int32 H x W, 0 = background) and the ratio per label (float N + 1; 1 for 0).
    """
    count, labels = cv2.connectedComponents(mask, connectivity=8)
    kernel = _ellipse(band_px)
    band = np.flatnonzero((cv2.dilate(mask, kernel) > 0) & (cv2.erode(mask, kernel) == 0))  # flat indices, B
    # A band pixel outside every blob counts for a blob within reach (the largest label there).
    reach = cv2.dilate(labels.astype(np.float32), kernel).ravel()[band].astype(np.int64)
    own = labels.ravel()[band]
    band_labels = np.where(own > 0, own, reach)
    image_sum = np.bincount(band_labels, gradient_magnitude(image, band), count)
    model_sum = np.bincount(band_labels, gradient_magnitude(model, band), count)
    ratio = (image_sum + 1.0) / (model_sum + 1.0)
    ratio[0] = 1.0
    return labels, ratio


class OnlineBackgroundSubtractor:
    """Online background subtraction for one static camera: ``apply(frame) -> mask``, frames in order.

    See the module docstring for the model. ``threshold``: largest per-channel colour difference
    (8-bit levels, after exposure correction) a hypothesis explains; ``shadow_min_ratio`` and
    ``shadow_chroma``: the shadow test; ``memory``: the support cap in frames (a candidate that
    stays for that many frames becomes background however long the old one was there);
    ``close_px``: closing diameter before hole filling; ``band_px``: width of the outline band of
    the edge test; ``protect_px``: how far around an object blob the background is kept;
    ``ghost_edge_ratio`` < 1 < ``object_edge_ratio``: the edge-test decisions. The pixel sizes are
    for 1080-row images, scaled to the frames' height at the first frame.

    The first frame becomes the background and gets an empty mask. All frames must have the
    first one's size. When an image of the empty scene exists (a *background plate*), feed it
    first: the model then starts clean, and people present from the first frame are segmented
    too (on the synthetic Wildtrack rig: pooled IoU 0.85 instead of 0.68, see the README).
    """

    def __init__(
        self,
        threshold: float = 12.0,
        shadow_min_ratio: float = 0.35,
        shadow_chroma: float = 0.02,
        memory: int = 60,
        close_px: float = 28.0,
        band_px: float = 12.0,
        protect_px: float = 20.0,
        ghost_edge_ratio: float = 0.67,
        object_edge_ratio: float = 1.1,
    ) -> None:
        if threshold <= 0 or memory < 2:
            raise ValueError(f"need threshold > 0 and memory >= 2, got {threshold} and {memory}")
        if not 0.0 < shadow_min_ratio <= 1.0 or shadow_chroma < 0:
            raise ValueError(f"need 0 < shadow_min_ratio <= 1 and shadow_chroma >= 0, got {shadow_min_ratio} and {shadow_chroma}")
        if not 0.0 < ghost_edge_ratio <= 1.0 <= object_edge_ratio:
            raise ValueError(f"need 0 < ghost_edge_ratio <= 1 <= object_edge_ratio, got {ghost_edge_ratio}, {object_edge_ratio}")
        if min(close_px, band_px, protect_px) < 0:
            raise ValueError(f"pixel sizes must be >= 0, got {close_px}, {band_px}, {protect_px}")
        self.threshold = float(threshold)
        self.shadow_min_ratio = float(shadow_min_ratio)
        self.shadow_chroma = float(shadow_chroma)
        self.memory = int(memory)
        self.sizes_at_reference = (close_px, band_px, protect_px)
        self.ghost_edge_ratio = float(ghost_edge_ratio)
        self.object_edge_ratio = float(object_edge_ratio)
        self.background: np.ndarray | None = None  # float32 H x W x 3, exposure of the first frame

    def _start(self, frame: np.ndarray) -> None:
        """Scale the pixel sizes to ``frame`` (float32 H x W x 3) and make it the background."""
        rows = frame.shape[0]
        close, band, protect = self.sizes_at_reference
        self.close_kernel = _ellipse(scaled_px(close, rows))
        self.band_px = scaled_px(band, rows, minimum=3)
        self.protect_kernel = _ellipse(scaled_px(protect, rows))
        self.sample_step = sample_step(rows)
        # The model's arrays are C-contiguous: the update writes through their flat views.
        self.background = frame.copy()
        self.background_support = np.ones(frame.shape[:2], np.float32)
        self.candidate = frame.copy()
        self.candidate_support = np.zeros(frame.shape[:2], np.float32)
        self.protected = np.zeros(frame.shape[:2], bool)

    def warm_up(self, frames: Sequence[np.ndarray]) -> None:
        """Learn the background from ``frames`` (uint8 H x W x 3 BGR, a sample of the video in time
        order) before the first :meth:`apply`: a look-ahead that replaces the background plate.

        The model starts from :func:`estimate_plate` of the frames, then takes every frame as in
        :meth:`apply` (a person in the plate who moves away later in the sample is a ghost there,
        and is absorbed); of that only the background is kept (support 1, as a plate fed first).
        """
        if self.background is not None:
            raise ValueError("warm_up must come before the first frame")
        self.apply(estimate_plate(frames, self.threshold))
        for image in frames:
            self.apply(image)
        self._start(self.background)

    def apply(self, image: np.ndarray) -> np.ndarray:
        """Take the next uint8 H x W x 3 BGR frame; return its uint8 H x W mask (255 = person)."""
        if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
            raise ValueError(f"frames must be uint8 H x W x 3 BGR, got {image.dtype} with shape {image.shape}")
        if self.background is None:
            self._start(image.astype(np.float32))
            return np.zeros(image.shape[:2], np.uint8)
        if image.shape != self.background.shape:
            raise ValueError(
                f"frame is {image.shape[1]}x{image.shape[0]}, the first one was {self.background.shape[1]}x{self.background.shape[0]} (W x H)"
            )
        frame = self._correct_exposure(image)  # float32 H x W x 3
        differs = self._learn(frame)
        mask = self._silhouettes(frame, differs)
        return self._resolve_ghosts(frame, mask)

    def _correct_exposure(self, image: np.ndarray) -> np.ndarray:
        """uint8 ``image`` as float32 divided by its per-channel gain over the background (median ratio on a grid)."""
        return divided(image, exposure_gain(image, self.background, self.sample_step))

    def _learn(self, frame: np.ndarray) -> np.ndarray:
        """Update both hypotheses with ``frame``; return where it differs from the background (flat pixel indices, int D).

        The background's running mean runs over the whole image; everything else only where the
        background does not explain the frame (flat indices ``off``, N of them, a minority).
        """
        bg, bg_support = self.background, self.background_support  # H x W x 3, H x W
        on_bg = colour_distance(frame, bg) <= self.threshold  # H x W
        # Running means over the explained frames (rate 1 / support, support capped at memory;
        # rate 0 leaves the background as it is).
        bg_support += on_bg & (bg_support < self.memory)
        rate = on_bg / bg_support  # H x W float32
        step = cv2.subtract(frame, bg)
        cv2.add(bg, cv2.multiply(step, cv2.merge([rate, rate, rate]), dst=step), dst=bg)
        # Off the background: the candidate explains the colour (running mean), or a new one
        # starts there (rate 1, support 1); support is >= 1 after either.
        off = np.flatnonzero(~on_bg)  # N
        bg_rows, cand_rows = bg.reshape(-1, 3), self.candidate.reshape(-1, 3)  # views, H W x 3
        colour, cand = frame.reshape(-1, 3)[off], cand_rows[off]  # N x 3
        on_cand = channel_max(np.abs(colour - cand)) <= self.threshold  # N, as colour_distance
        support = self.candidate_support.ravel()[off]
        support = np.where(on_cand, support + (support < self.memory), np.float32(1.0))
        cand += (colour - cand) * (1.0 / support)[:, None]
        # The candidate becomes background with more support than it, or at the cap (``memory``).
        old_support = bg_support.ravel()[off]
        swap = on_cand & ((support > old_support) | (support >= self.memory)) & ~self.protected.ravel()[off]
        cand_rows[off] = np.where(swap[:, None], bg_rows[off], cand)
        self.candidate_support.ravel()[off] = np.where(swap, old_support, support)
        bg_rows[off[swap]] = cand[swap]
        bg_support.ravel()[off[swap]] = support[swap]
        return off[~swap]

    def _silhouettes(self, frame: np.ndarray, differs: np.ndarray) -> np.ndarray:
        """Foreground (the flat pixel indices ``differs`` less shadows), closed and hole-filled: uint8 0 / 255."""
        colour, model = frame.reshape(-1, 3)[differs], self.background.reshape(-1, 3)[differs]  # D x 3
        mask = np.zeros(frame.shape[:2], np.uint8)
        mask.ravel()[differs[~shadow_like(colour, model, self.shadow_min_ratio, self.shadow_chroma)]] = 255
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self.close_kernel)
        return fill_holes(mask)

    def _resolve_ghosts(self, frame: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """Absorb the ghost blobs of ``mask`` into the background, protect the object blobs; the mask without ghosts."""
        labels, ratio = outline_edge_ratio(mask, frame, self.background, self.band_px)
        ghost = np.flatnonzero((ratio < self.ghost_edge_ratio)[labels])  # flat pixel indices
        bg_rows, cand_rows = self.background.reshape(-1, 3), self.candidate.reshape(-1, 3)
        cand_rows[ghost] = bg_rows[ghost]
        self.candidate_support.ravel()[ghost] = 1.0
        bg_rows[ghost] = frame.reshape(-1, 3)[ghost]  # keeps its support: the ghost's colour is now the ground's
        mask.ravel()[ghost] = 0
        objects = (ratio > self.object_edge_ratio).astype(np.uint8)[labels]
        self.protected = cv2.dilate(objects, self.protect_kernel) > 0
        return mask


WARMUP_FRAMES = 30  # frames sampled for :meth:`OnlineBackgroundSubtractor.warm_up` by default


def online_masks(
    index: DatasetIndex, todo: Sequence[tuple[int, int]], warmup_frames: int = WARMUP_FRAMES, **options
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Masks of ``todo`` from one :class:`OnlineBackgroundSubtractor` (``options``) per camera.

    With ``warmup_frames`` > 0 each subtractor is first warmed up
    (:meth:`~OnlineBackgroundSubtractor.warm_up`) on that many of the camera's frames spread
    evenly over the whole dataset, so a frame's mask depends on the sample too; 0: truly online,
    a frame's mask depends on that frame and the earlier ones only. Then each requested camera's
    frames are fed in frame order from the first one up to its last requested frame (a resumed
    run recomputes them and produces the same masks as an uninterrupted one); the requested ones
    are yielded.
    """
    if warmup_frames < 0:
        raise ValueError(f"warmup_frames must be >= 0 (0 = no warm-up), got {warmup_frames}")
    sample = [index.frames[i] for i in evenly_spaced(len(index.frames), warmup_frames)]
    size = mask_size(index)
    frames_of_view: dict[int, set[int]] = {}
    for view, frame in todo:
        frames_of_view.setdefault(view, set()).add(frame)
    for view, wanted in sorted(frames_of_view.items()):
        subtractor = OnlineBackgroundSubtractor(**options)
        if sample:
            subtractor.warm_up([read_image(index.image_paths[frame][view], size) for frame in sample])
        last = max(wanted)
        for frame in index.frames:
            if frame > last:
                break
            mask = subtractor.apply(read_image(index.image_paths[frame][view], size))
            if frame in wanted:
                yield view, frame, mask


# --------------------------------------------------------------------------------------------
# Offline (OpenCV, a warm-up pass over all frames)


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
        raise ValueError(f"offline background method must be one of {sorted(DEFAULT_THRESHOLD)}, got {method!r}")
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


def clean_foreground(raw: np.ndarray, open_px: int = 3, close_px: int = 7, median_px: int = 0) -> np.ndarray:
    """Raw OpenCV subtractor output uint8 H x W (0, 127 = shadow, 255) -> uint8 mask of 0 / 255.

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


def offline_masks(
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
    """Learn each requested camera over all its frames with OpenCV, then classify ``todo``.

    ``warmup_passes`` passes over the camera's frames (in frame order) learn the model before
    the classification pass (``learningRate = 0``), at the fixed ``learning_rate`` or, when
    None, at the running-average rate ``1 / min(n, history)`` of the n-th warm-up frame (every
    frame counts the same; OpenCV's automatic rate would let the first frames' people become
    background modes). The other arguments are those of :func:`make_subtractor` and
    :func:`clean_foreground`; pixel sizes are at the stored image size.
    """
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


# --------------------------------------------------------------------------------------------
# The source


def background_masks(
    index: DatasetIndex, todo: Sequence[tuple[int, int]], method: str = "online", warmup_frames: int = WARMUP_FRAMES, **options
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Source ``background``: the masks of ``todo`` by ``method``, "online" (default), "mog2" or "knn".

    ``warmup_frames`` (online only; in the signature so that ``source.json`` records it) and
    ``options``, the keyword arguments of :class:`OnlineBackgroundSubtractor`, go to
    :func:`online_masks`; for mog2 and knn ``options`` are those of :func:`offline_masks`
    (whose warm-up is a pass over all frames).
    """
    if index.image_paths is None:
        raise DatasetError(index.root / "Image_subsets", "background subtraction needs the camera images")
    if method not in METHODS:
        raise ValueError(f"background method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "online":
        return online_masks(index, todo, warmup_frames, **options)
    return offline_masks(index, todo, method, **options)
