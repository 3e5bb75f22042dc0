"""View-consistent augmentation: resize then crop each view, with the camera adjusted to match,
and one rigid world shift per sample.

For one view the transform maps stored-image pixels to network-input pixels by
``u' = (u + 0.5) * s - 0.5 - x0`` (and likewise for v), i.e. an OpenCV resize to
``round(s_img * size)`` followed by a crop at ``(x0, y0)`` (negative offsets pad with zeros).
Images, silhouettes, boxes and intrinsics all go through the same :class:`ViewTransform`, so a
world point projects onto the transformed image where the transformed image shows it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from pvhdet.geometry import Camera


@dataclass(frozen=True)
class ViewTransform:
    """Resize the view to ``resized`` (H, W), then crop an ``out`` (H, W) window at ``(x0, y0)``."""

    resized: tuple[int, int]
    x0: int
    y0: int
    out: tuple[int, int]

    def apply_image(self, image: np.ndarray, interpolation: int = cv2.INTER_AREA) -> np.ndarray:
        """image: H x W (x C) at any stored size -> out_H x out_W (x C), zero padded."""
        rh, rw = self.resized
        big = cv2.resize(image, (rw, rh), interpolation=interpolation if rw < image.shape[1] else cv2.INTER_LINEAR)
        oh, ow = self.out
        canvas = np.zeros((oh, ow, *big.shape[2:]), dtype=big.dtype)
        sx, sy = max(self.x0, 0), max(self.y0, 0)  # source window start
        dx, dy = max(-self.x0, 0), max(-self.y0, 0)  # destination start
        w = min(rw - sx, ow - dx)
        h = min(rh - sy, oh - dy)
        if w > 0 and h > 0:
            canvas[dy : dy + h, dx : dx + w] = big[sy : sy + h, sx : sx + w]
        return canvas

    def content_box(self) -> tuple[float, float, float, float]:
        """The part of the output that shows the image, not zero padding, as pixel-edge coordinates
        ``(u0, v0, u1, v1)``: output pixels ``u0 + 0.5 .. u1 - 0.5`` are image content (the
        whole output ``(-0.5, -0.5, W - 0.5, H - 0.5)`` unless the resize was smaller than it)."""
        rh, rw = self.resized
        oh, ow = self.out
        dx, dy = max(-self.x0, 0), max(-self.y0, 0)  # where the image starts in the output
        w = min(rw - max(self.x0, 0), ow - dx)
        h = min(rh - max(self.y0, 0), oh - dy)
        return (dx - 0.5, dy - 0.5, dx + max(w, 0) - 0.5, dy + max(h, 0) - 0.5)

    def apply_camera(self, camera: Camera) -> Camera:
        """The camera of the transformed view (camera at any image size)."""
        return camera.resized(*self.resized).cropped(self.x0, self.y0, *self.out)

    def apply_points(self, uv: np.ndarray, size: tuple[int, int]) -> np.ndarray:
        """Pixel coordinates N x 2 in an image of ``size`` (H, W) -> transformed pixel coordinates."""
        sx, sy = self.resized[1] / size[1], self.resized[0] / size[0]
        out = np.asarray(uv, dtype=np.float64).copy()
        out[..., 0] = (out[..., 0] + 0.5) * sx - 0.5 - self.x0
        out[..., 1] = (out[..., 1] + 0.5) * sy - 0.5 - self.y0
        return out

    def apply_boxes(self, boxes: np.ndarray, size: tuple[int, int]) -> np.ndarray:
        """Boxes N x 4 (xmin, ymin, xmax, ymax) in an image of ``size`` -> transformed boxes."""
        corners = self.apply_points(boxes.reshape(-1, 2, 2), size)
        return corners.reshape(-1, 4)


@dataclass(frozen=True)
class WorldShift:
    """One rigid shift of the world frame for a whole sample: world points move by ``-c`` and
    every camera with them (``t' = t + R c``), so images, cameras and targets stay consistent
    while the scene slides under the fixed BEV grid. This is the paper's "noise on the extrinsic
    translation" as its reference code does it (TrackTacular ``pedestrian_dataset.py``: one
    offset per sample, not independent noise per camera). ``c`` is 3 metres, z = 0."""

    c: np.ndarray

    def apply_points(self, xy: np.ndarray) -> np.ndarray:
        """Ground positions N x 2 metres in the shifted frame."""
        return np.asarray(xy, dtype=np.float64) - self.c[:2]

    def apply_camera(self, camera: Camera) -> Camera:
        """The camera in the shifted frame (same pixels for the same physical points)."""
        return replace(camera, t=camera.t + camera.R @ self.c)


@dataclass(frozen=True)
class Augmentation:
    """Random per-view resize by U(scale_range) and random crop back to the network size, and one
    world shift per sample, uniform in +-``world_shift_m`` along x and y (0 = none)."""

    scale_range: tuple[float, float] = (0.8, 1.2)
    world_shift_m: float = 0.0

    def sample_shift(self, rng: np.random.Generator) -> WorldShift:
        xy = rng.uniform(-self.world_shift_m, self.world_shift_m, size=2) if self.world_shift_m > 0 else np.zeros(2)
        return WorldShift(np.array([xy[0], xy[1], 0.0]))

    def sample(self, out: tuple[int, int], rng: np.random.Generator) -> ViewTransform:
        s = rng.uniform(*self.scale_range)
        rh, rw = int(round(out[0] * s)), int(round(out[1] * s))
        x0 = int(rng.integers(min(0, rw - out[1]), max(0, rw - out[1]) + 1))
        y0 = int(rng.integers(min(0, rh - out[0]), max(0, rh - out[0]) + 1))
        return ViewTransform(resized=(rh, rw), x0=x0, y0=y0, out=out)


NO_SHIFT = WorldShift(np.zeros(3))


def identity_transform(out: tuple[int, int]) -> ViewTransform:
    """Plain resize to the network size (evaluation)."""
    return ViewTransform(resized=out, x0=0, y0=0, out=out)
